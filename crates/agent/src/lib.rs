//! The vehicle process runtime (`flotilla agent`): one agent of the run, talking to its
//! neighbours over a [`transport::Transport`].
//!
//! - [`mailbox`]: what arrived from in-neighbours, by sender and stamp;
//! - [`law`]: what the stepped loop needs from a law; [`consensus_agent`] (chapter 3),
//!   [`formation_agent`] (Sec. 4.2 spacecraft), [`satisficing_agent`] (Sec. 4.3.3 unicycle
//!   robots) and [`uav_agent`] (Sec. 5.2 UAVs on a consensus clock) implement it, calling `control`'s laws with the
//!   pure link decisions (no I/O); [`graph_view`]: the graph each tick, healed around the dead;
//! - `io`: publishers, merged subscriptions, inbound checking (`wire::accept`);
//! - `stepped` / `wall`: the two clocks of BRIEF §2 (docs/PROTOCOL.md §9);
//! - [`run`]: wiring it together.

mod config;
pub mod consensus_agent;
mod error;
pub mod formation_agent;
pub mod graph_view;
mod io;
pub mod law;
pub mod mailbox;
mod receive;
mod runtime;
pub mod satisficing_agent;
mod stepped;
pub mod uav_agent;
mod wall;

pub use config::{AgentConfig, Resume};
pub use error::AgentError;
pub use runtime::run;
pub use stepped::AgentReport;
