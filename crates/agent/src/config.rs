//! What an agent process is told when it starts.

use std::sync::Arc;

use rules::Resume;
use scenario::Scenario;
use wire::AgentId;
use wire::keys::RunId;

/// The configuration of one agent process.
#[derive(Debug, Clone)]
pub struct AgentConfig {
    /// The resolved scenario (every agent reads the same file).
    pub scenario: Arc<Scenario>,
    /// This agent.
    pub agent: AgentId,
    /// The run this agent belongs to.
    pub run_id: RunId,
    /// Set when the agent is restarted after a kill (`--resume FILE`).
    pub resume: Option<Resume>,
}
