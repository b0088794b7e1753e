//! What can stop an agent.

use laws::LawError;
use transport::TransportError;

/// Why an agent process ended with an error.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The transport failed (router unreachable, session closed…).
    #[error("transport failure")]
    Transport(#[from] TransportError),
    /// The agent's law could not be built (no such agent, a study that runs in one process, a
    /// bad resume state).
    #[error(transparent)]
    Law(#[from] LawError),
    /// The law cannot go on from the current state.
    #[error("at tick {tick}: {reason}")]
    Stopped {
        /// The tick.
        tick: u64,
        /// Why, in the law's words.
        reason: String,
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
