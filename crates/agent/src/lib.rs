//! The vehicle process runtime (`flotilla agent`): one agent of the run, talking to its
//! neighbours over a [`transport::Transport`].
//!
//! - [`mailbox`]: what arrived from in-neighbours, by sender and stamp;
//! - [`consensus_agent`]: the agent's ξᵢ and its update, calling `control`'s laws with the
//!   pure link decisions (no I/O);
//! - `io`: publishers, merged subscriptions, inbound checking (`wire::accept`);
//! - `stepped` / `wall`: the two clocks of BRIEF §2 (docs/PROTOCOL.md §9);
//! - [`run`]: wiring it together.

mod config;
pub mod consensus_agent;
mod error;
mod io;
pub mod mailbox;
mod runtime;
mod stepped;
mod wall;

pub use config::{AgentConfig, Resume};
pub use error::AgentError;
pub use runtime::run;
pub use stepped::AgentReport;
