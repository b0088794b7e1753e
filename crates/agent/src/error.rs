//! What can stop an agent.

use transport::TransportError;

/// Why an agent process ended with an error.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The transport failed (router unreachable, session closed…).
    #[error("transport failure: {0}")]
    Transport(#[from] TransportError),
    /// The scenario has no law this agent can run.
    #[error(
        "scenario `{0}` has neither [consensus], [vehicle] nor [study.satisficing]: agents run one of those"
    )]
    NoLaw(String),
    /// Vehicle formations run stepped only, for now.
    #[error(
        "scenario `{0}` has vehicles ([vehicle] or [uavs]) in wall mode; vehicles run in stepped mode (set [run] mode = \"stepped\")"
    )]
    WallFormation(String),
    /// The law cannot go on from the current state.
    #[error("at tick {tick}: {reason}")]
    Law {
        /// The tick.
        tick: u64,
        /// Why, in the law's words.
        reason: String,
    },
    /// A study whose example does not run as agent processes.
    #[error(
        "scenario `{0}` is a single-vehicle tracking study (Sec. 5.2.4 or 5.3), which runs in one process; run it with `flotilla simulate` (of the studies, only [study.satisficing] launches as agent processes)"
    )]
    StudyInOneProcess(String),
    /// The resume file does not describe this agent's state.
    #[error("bad resume state: {0}")]
    Resume(String),
    /// The agent id is outside the scenario.
    #[error("agent {id} is outside 1…{agents}; pick an id the scenario has")]
    NoSuchAgent {
        /// The id given, 1-based.
        id: u32,
        /// Agents in the scenario.
        agents: usize,
    },
    /// The resume state does not fit the scenario.
    #[error("the resume state has {got} components, the scenario's ξ has {expected}")]
    ResumeShape {
        /// Components given.
        got: usize,
        /// Components expected.
        expected: usize,
    },
    /// Nothing arrived for too long while waiting.
    #[error(
        "stalled for {secs} s at tick {tick} waiting for {what}; is the router up and every agent running?"
    )]
    Stalled {
        /// The tick.
        tick: u64,
        /// What was awaited.
        what: String,
        /// How long.
        secs: u64,
    },
    /// The inbound channels closed (the session ended) while waiting.
    #[error("the session closed at tick {tick} while waiting for {what}")]
    Closed {
        /// The tick.
        tick: u64,
        /// What was awaited.
        what: String,
    },
}
