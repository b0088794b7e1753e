//! What a run produces, whoever runs it: telemetry samples, events and message counters.
//!
//! The reference simulator emits these directly; the launcher converts the agents' wire
//! telemetry into the same types; the recorder (`record` crate) writes them into the run folder.
//! One data model for both is what lets a distributed run be compared with the reference
//! number for number.

use serde::{Deserialize, Serialize};
use wire::VehicleSample;

/// One agent's record at one control update (a row of `telemetry.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// The agent, 0-based (written 1-based).
    pub agent: usize,
    /// The tick of the update.
    pub tick: u64,
    /// Simulated time in seconds.
    pub time: f64,
    /// The agent's information state ξᵢ.
    pub xi: Vec<f64>,
    /// The vehicle's record, for vehicle scenarios.
    pub vehicle: Option<VehicleSample>,
}

/// One line of `events.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Simulated time in seconds.
    pub time: f64,
    /// The tick at which it happened.
    pub tick: u64,
    /// What happened.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// What happened. Agent numbers are 1-based, as users see them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum EventKind {
    /// The run started with `agents` agents.
    Start {
        /// Number of agents.
        agents: usize,
    },
    /// The interaction graph switched to graph `graph` (1-based index in the switching set).
    Switch {
        /// The new graph, 1-based.
        graph: usize,
    },
    /// Agent `agent` was killed.
    Kill {
        /// 1-based.
        agent: usize,
    },
    /// The death of `agent` was detected `after_s` wall seconds after the kill.
    Detection {
        /// 1-based.
        agent: usize,
        /// Wall seconds from the kill to its detection (0 in the reference).
        after_s: f64,
    },
    /// Agent `agent` was restarted.
    Restart {
        /// 1-based.
        agent: usize,
    },
    /// The supervisor was killed.
    KillSupervisor,
    /// The supervisor was restarted.
    RestartSupervisor,
    /// Formation pattern `index` (1-based) started.
    PatternStart {
        /// 1-based pattern index.
        index: usize,
    },
    /// Formation pattern `index` (1-based) was completed.
    PatternComplete {
        /// 1-based pattern index.
        index: usize,
    },
    /// The run ended.
    End,
}

/// Message counters of a run, under the definitions of `docs/PROTOCOL.md`: `sent` counts
/// `State` publications, `received` the neighbour values used in updates, `dropped` the values
/// lost to dropout when an update wanted them, `rejected` invalid inbound messages.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    /// `State` messages published.
    pub sent: u64,
    /// Neighbour values used in updates.
    pub received: u64,
    /// Neighbour values lost to dropout.
    pub dropped: u64,
    /// Inbound messages rejected (always 0 in the reference).
    pub rejected: u64,
}

/// Receives what a run produces, as it is produced.
pub trait Observer {
    /// One agent's record at one control update.
    fn sample(&mut self, sample: &Sample);
    /// An event.
    fn event(&mut self, event: &Event);
    /// Called once per tick with the tick just completed, for progress display.
    fn progress(&mut self, _tick: u64, _total_ticks: u64) {}
}

/// An observer that keeps everything in memory (tests, small runs).
#[derive(Debug, Default, Clone)]
pub struct Collect {
    /// Every sample, in emission order.
    pub samples: Vec<Sample>,
    /// Every event, in emission order.
    pub events: Vec<Event>,
}

impl Observer for Collect {
    fn sample(&mut self, sample: &Sample) {
        self.samples.push(sample.clone());
    }
    fn event(&mut self, event: &Event) {
        self.events.push(event.clone());
    }
}
