//! The run record: what a run's summary is computed from besides its telemetry and events,
//! written into `run.mcap` (metadata `flotilla.run`) when the run ends, so that `flotilla replay`
//! can recompute the summary from the recording alone.

use serde::{Deserialize, Serialize};
use wire::{AgentTiming, Counters};

use crate::Detection;

/// What a run's summary is computed from besides its telemetry and events.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// How long each kill took to be detected.
    pub detections: Vec<Detection>,
    /// Message counters of the whole run.
    pub counters: Counters,
    /// Wall-clock seconds the run took.
    pub wall_seconds: f64,
    /// What the run's clocks reported.
    pub timings: TimingsRecord,
    /// Whether the summary compares the run with the reference's trajectories (launched wall
    /// runs that completed): the reference is recomputed from the scenario.
    pub compared_with_reference: bool,
    /// The signal that stopped an incomplete run.
    pub interrupted_by: Option<String>,
    /// What else stopped an incomplete run (a watchdog, the router gone …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_by: Option<String>,
}

/// The timing reports of a run, as recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TimingsRecord {
    /// `flotilla simulate`.
    Reference,
    /// `flotilla launch`: each agent's lives' last reports, and the seconds from `Start` to
    /// `Finish`.
    Launched {
        /// `[i]` for agent i + 1.
        lives: Vec<Vec<AgentTiming>>,
        /// Wall seconds from `Start` to `Finish`.
        run_seconds: f64,
    },
}
