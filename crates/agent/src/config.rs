//! What an agent process is told when it starts.

use std::sync::Arc;

use laws::Scenario;
use rules::{Graphs, Resume, Watched};
use wire::AgentId;
use wire::keys::RunId;

/// The configuration of one agent process, with the scenario's graphs worked out once.
#[derive(Debug, Clone)]
pub struct AgentConfig {
    /// The resolved scenario (every agent reads the same file); private, as `graphs` are
    /// worked out from it.
    scenario: Arc<Scenario>,
    /// This agent.
    pub agent: AgentId,
    /// The run this agent belongs to.
    pub run_id: RunId,
    /// Set when the agent is restarted after a kill (`--resume FILE`).
    pub resume: Option<Resume>,
    /// The scenario's graphs ([`Graphs::of`]).
    graphs: Arc<Graphs>,
}

impl AgentConfig {
    /// Agent `agent` of run `run_id` on `scenario`, resuming from `resume` if given.
    pub fn new(
        scenario: Arc<Scenario>,
        agent: AgentId,
        run_id: RunId,
        resume: Option<Resume>,
    ) -> Self {
        let graphs = Arc::new(Graphs::of(&scenario));
        Self {
            scenario,
            agent,
            run_id,
            resume,
            graphs,
        }
    }

    /// The resolved scenario.
    pub fn scenario(&self) -> &Arc<Scenario> {
        &self.scenario
    }

    /// The scenario's graphs.
    pub fn graphs(&self) -> &Arc<Graphs> {
        &self.graphs
    }

    /// Whose liveliness this agent watches (the watch rule, [`Graphs::watched_by`]).
    pub fn watched(&self) -> Watched {
        self.graphs.watched_by(self.agent)
    }
}
