//! The rules of a Flotilla run, each written once, as pure functions that both tick loops —
//! the reference simulator (`reference`) and the agent runtime (`agent`) — call. The two loops
//! stay independent so that they check each other; what they share is every rule that is not
//! a loop (docs/PROTOCOL.md §9):
//!
//! | rule | here |
//! |---|---|
//! | when, in ticks: periods, offsets, faults, checks, the run's length | [`Schedule`] |
//! | which ticks get a telemetry row | [`Schedule::records_at`] |
//! | the graph in force at tick k, healed around the dead | [`Graphs`], [`healed`] |
//! | which neighbour values an update hears (§9.1) | [`Receiver::gather`] over an [`Inbox`] |
//! | how a restarted agent resumes | [`Resume`] |
//! | when a wall-mode tick is due, which updates are late or missed (§9.6) | [`WallClock`] |
//!
//! Pure: no I/O, no clock, no runtime.

mod graphs;
mod reception;
mod resume;
mod schedule;
mod wall;

pub use graphs::{GraphCache, Graphs, Watched, healed};
pub use reception::{Gathered, Inbox, Lookup, Receiver, Waiting, longest_delay_ticks};
pub use resume::{Resume, Resumed};
pub use schedule::{Checks, Schedule, TimedFault};
pub use wall::{InjectedLateness, LATE_AFTER_PERIOD_SHARE, UpdateVerdict, WallClock};
