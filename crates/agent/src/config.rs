//! What an agent process is told when it starts.

use std::sync::Arc;

use scenario::Scenario;
use serde::{Deserialize, Serialize};
use wire::keys::RunId;

/// The configuration of one agent process.
#[derive(Debug, Clone)]
pub struct AgentConfig {
    /// The resolved scenario (every agent reads the same file).
    pub scenario: Arc<Scenario>,
    /// This agent, 0-based (agent `agent + 1` to users).
    pub agent: usize,
    /// The run this agent belongs to.
    pub run_id: RunId,
    /// Set when the agent is restarted after a kill.
    pub resume: Option<Resume>,
}

/// How a restarted agent resumes (the launcher writes it as JSON, `--resume FILE`).
///
/// The agent rejoins at `tick` with the state it last recorded (BRIEF §2: a crash of the flight
/// computer does not teleport the vehicle), knowing who is dead and who rejoined when.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resume {
    /// The tick at which the agent rejoins (its restart fault's tick).
    pub tick: u64,
    /// Its information state ξᵢ as last recorded.
    pub xi: Vec<f64>,
    /// Its vehicle's physical state as last recorded, for vehicle agents.
    #[serde(default)]
    pub vehicle_state: Option<Vec<f64>>,
    /// Agents (1-based) dead at the rejoin tick.
    #[serde(default)]
    pub dead: Vec<u32>,
    /// Agents (1-based) that rejoined earlier, with their rejoin ticks.
    #[serde(default)]
    pub join_stamps: Vec<(u32, u64)>,
    /// Formation runs: the latest supervisor decision the others hold (the pattern in force).
    #[serde(default)]
    pub decision: Option<wire::Decision>,
}

impl AgentConfig {
    /// This agent's id as users and the wire see it (1-based).
    pub fn id(&self) -> u32 {
        self.agent as u32 + 1
    }
}
