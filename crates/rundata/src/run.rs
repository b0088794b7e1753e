//! What a run produces, whoever runs it: telemetry samples, events and message counters.
//!
//! The reference simulator emits these directly; the launcher converts the agents' wire
//! telemetry into the same types; the recorder (`record` crate) writes them into the run folder.
//! Message counters are [`wire::Counters`], the same type the agents report.
//! One data model for both is what lets a distributed run be compared with the reference
//! number for number.

use serde::{Deserialize, Serialize};
use wire::{AgentId, VehicleSample};

/// One agent's record at one control update (a row of `telemetry.csv`; as JSON, a message of
/// `run.mcap`'s telemetry channel).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// The agent.
    pub agent: AgentId,
    /// The tick of the update.
    pub tick: u64,
    /// Simulated time in seconds.
    pub time: f64,
    /// The agent's information state ξᵢ.
    pub xi: Vec<f64>,
    /// The vehicle's record, for vehicle scenarios.
    #[serde(default, skip_serializing_if = "Option::is_none")]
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

/// What happened. Agents are written 1-based, as users see them.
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
        /// The agent.
        agent: AgentId,
    },
    /// Every survivor noticed the death of `agent` (how long it took, in wall seconds, is a
    /// measurement of the run, [`Detection`], not part of the timeline).
    Detection {
        /// The agent.
        agent: AgentId,
    },
    /// Agent `agent` was restarted.
    Restart {
        /// The agent.
        agent: AgentId,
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
    /// Agent `agent`'s liveliness token vanished outside the fault schedule: it is cut off
    /// from the run (a partition, or its host died; `flotilla launch` with external agents).
    Lost {
        /// The agent.
        agent: AgentId,
    },
    /// Agent `agent`'s token came back after it was lost, and it rejoined the run (wall mode).
    Rejoin {
        /// The agent.
        agent: AgentId,
    },
    /// Agent `agent`'s process was stopped (SIGSTOP) by the fault schedule.
    Freeze {
        /// The agent.
        agent: AgentId,
    },
    /// Agent `agent`'s process was continued (SIGCONT) after its freeze.
    Thaw {
        /// The agent.
        agent: AgentId,
    },
    /// Agent `agent`'s network link was cut by the fault schedule.
    Partition {
        /// The agent.
        agent: AgentId,
    },
    /// Agent `agent`'s network link was brought back after its partition.
    Heal {
        /// The agent.
        agent: AgentId,
    },
}

/// How long the survivors took to notice a kill: from the kill to the last survivor's report,
/// in wall seconds (0 in the reference, where everyone knows at once).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// The killed agent.
    pub agent: AgentId,
    /// The tick of the kill.
    pub tick: u64,
    /// Wall seconds from the kill to its detection by every survivor.
    pub after_s: f64,
}

/// Receives what a run produces, as it is produced.
pub trait Observer {
    /// One agent's record at one control update.
    fn sample(&mut self, sample: &Sample);
    /// An event.
    fn event(&mut self, event: &Event);
    /// A kill's detection delay.
    fn detection(&mut self, _detection: &Detection) {}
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
    /// Every detection delay, in emission order.
    pub detections: Vec<Detection>,
}

impl Observer for Collect {
    fn sample(&mut self, sample: &Sample) {
        self.samples.push(sample.clone());
    }
    fn event(&mut self, event: &Event) {
        self.events.push(event.clone());
    }
    fn detection(&mut self, detection: &Detection) {
        self.detections.push(*detection);
    }
}
