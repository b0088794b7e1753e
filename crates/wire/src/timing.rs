//! How well an agent kept time (docs/PROTOCOL.md §9.10), as it reports it in its status: its
//! updates due, done, late and missed, the periods it achieved, the age of the neighbour values
//! it used, and — stepped — its slowest tick. Wall seconds throughout, measured on the agent's
//! monotonic clock.

use serde::{Deserialize, Serialize};

use crate::AgentId;

/// A distribution of durations summarised: how many, the median, the 99th percentile and the
/// largest, in wall seconds (all 0 when `count` is 0).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Quantiles {
    /// Number of samples.
    pub count: u64,
    /// Median, wall seconds.
    pub p50_s: f64,
    /// 99th percentile, wall seconds.
    pub p99_s: f64,
    /// Largest, wall seconds.
    pub max_s: f64,
}

/// An agent's coordination updates by how they went (docs/PROTOCOL.md §9.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct UpdateCounts {
    /// Updates the schedule asked for in the ticks this life has run.
    pub due: u64,
    /// Updates made.
    pub done: u64,
    /// Updates made, but started more than a tenth of the agent's period after they were due.
    pub late: u64,
    /// Updates skipped because the next one was already due when the agent got to them.
    pub missed: u64,
}

/// The age at use of the values one in-neighbour sent: the receiver's clock when an update used
/// the value minus the sender's `sent_us`, in wall seconds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinkAge {
    /// The sender.
    pub from: AgentId,
    /// Ages at use.
    pub age_s: Quantiles,
}

/// The tick an agent spent the most working time in (waiting for messages excluded).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SlowTick {
    /// The tick.
    pub tick: u64,
    /// Wall seconds of work in it.
    pub busy_s: f64,
}

/// One agent life's timing (module doc).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct AgentTiming {
    /// Ticks this life has run.
    pub ticks: u64,
    /// Wall seconds from this life's first tick to its latest.
    pub wall_s: f64,
    /// Wall seconds of those spent working rather than waiting.
    pub busy_s: f64,
    /// Updates due, done, late and missed.
    pub updates: UpdateCounts,
    /// Wall seconds between the starts of consecutive updates.
    pub period_s: Quantiles,
    /// Wall seconds from each update's due instant to its start (wall mode; 0 when stepped).
    pub lateness_s: Quantiles,
    /// Per in-neighbour, the age of its values at use.
    pub links: Vec<LinkAge>,
    /// The tick with the most work, once a tick has run.
    pub slowest_tick: Option<SlowTick>,
}
