//! The centralized reference simulator (`flotilla simulate`): the same laws for all agents in
//! one loop, written apart from the agent runtime so that it can check it.
//!
//! Pure: no I/O, no clock, no threads. What it produces ([`Sample`], [`Event`], [`Counters`])
//! is the data model the recorder writes for both the reference and distributed runs.

mod consensus;
mod formation;
mod lifecycle;
mod output;
mod prediction;
pub mod studies;
mod timing;
mod uav_layer;

pub use consensus::{ConsensusOutcome, ReferenceError, simulate_consensus};
pub use formation::{FormationError, FormationOutcome, PatternSpan, simulate_formation};
pub use lifecycle::{Lifecycle, Membership, TimedFault, fault_ticks};
pub use output::{Collect, Counters, Event, EventKind, Observer, Sample};
pub use prediction::{Prediction, predicted_final, predicted_rate, predicted_sampled_rate};
pub use timing::UpdateClock;
