//! The supervisor process (`flotilla supervisor`): the start semaphore, the discrete-event
//! pattern sequencer G of Fig. 4.3, and the end of the run (docs/PROTOCOL.md §9.3,
//! §9.7).
//!
//! It waits until all N agents' liveliness tokens exist and announces the common start. For
//! formations it then answers every check tick with a [`wire::Decision`] — the state of the pure
//! state machine `control::sequencer::Sequencer` after its check, evaluated from the measures
//! the live agents reported for that tick. It sends `Finish` once every live agent has finished.
//! A restarted supervisor (`recover`) rebuilds the sequencer from the latest decision the agents
//! hold and continues: no pattern is skipped or repeated.

mod book;
mod config;
mod inbound;
mod runtime;

pub use book::CheckBook;
pub use config::{SupervisorConfig, SupervisorError, SupervisorReport};
pub use runtime::run;
