//! The supervisor process (`flotilla supervisor`): the start semaphore and the end of the run
//! (BRIEF §2; docs/PROTOCOL.md §9.3). It waits until all N agents' liveliness tokens exist,
//! announces the common start, follows the agents' statuses, and sends `Finish` once every
//! live agent has finished. A restarted supervisor (`recover`) asks the agents where the run
//! stands instead of starting it again.

mod runtime;

pub use runtime::{SupervisorConfig, SupervisorError, SupervisorReport, run};
