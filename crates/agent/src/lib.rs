//! The agent process runtime (`flotilla agent`): one agent of the run, its law
//! (`control::law::Law`, built by `laws::build_law`) on the stepped or the wall clock, talking
//! to its neighbours over a [`transport::Transport`].
//!
//! - [`mailbox`]: what arrived from in-neighbours, by sender and stamp (the `rules::Inbox` of
//!   the reception rule);
//! - `io`: publishers, merged subscriptions, inbound checking (`wire::accept`);
//! - `ticks`: the tick loop on either clock, stepped or wall (docs/PROTOCOL.md §9, §9.6): it
//!   moves messages and keeps time, asks `rules` for every rule, and lets the law decide;
//! - `timing` / `clock`: what the agent measures of its own timing (§9.10), on its monotonic
//!   clock;
//! - [`run`]: wiring it together.

mod clock;
mod config;
mod error;
mod io;
pub mod mailbox;
mod obey;
mod runtime;
mod ticks;
mod timing;

pub use clock::origin_now;
pub use config::AgentConfig;
pub use error::AgentError;
pub use runtime::run;
pub use ticks::{AgentReport, Ending};
