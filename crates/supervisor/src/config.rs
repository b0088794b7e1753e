//! What a supervisor process is told, what it reports, and how it fails.

use std::sync::Arc;

use laws::Scenario;
use transport::TransportError;
use wire::keys::RunId;

/// What a supervisor process is told when it starts.
#[derive(Debug, Clone)]
pub struct SupervisorConfig {
    /// The resolved scenario.
    pub scenario: Arc<Scenario>,
    /// The run.
    pub run_id: RunId,
    /// Restarted after a kill: recover the run's position from the agents.
    pub recover: bool,
}

/// How the supervisor's part of the run went.
#[derive(Debug, Clone, PartialEq)]
pub struct SupervisorReport {
    /// Whether this supervisor sent `Start`.
    pub started_run: bool,
    /// Agents alive when the run finished.
    pub agents_alive: usize,
    /// Check ticks this supervisor decided.
    pub decisions: u64,
    /// Patterns completed when it finished.
    pub patterns_completed: usize,
}

/// Why the supervisor stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum SupervisorError {
    /// The transport failed.
    #[error("transport failure")]
    Transport(#[from] TransportError),
    /// Nothing happened for too long.
    #[error(
        "no news from the agents for {0} s; are they running and connected to the same router?"
    )]
    Idle(u64),
    /// The session ended.
    #[error("the session closed before the run finished")]
    Closed,
    /// The scenario's sequencer cannot run (validation should have caught it).
    #[error("the scenario's [sequencer] cannot run")]
    Sequencer(#[from] control::sequencer::SequencerError),
}
