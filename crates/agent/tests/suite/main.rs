//! The agent runtime's integration tests, one binary: N agents (and a supervisor) as tasks on
//! the in-memory transport, against the reference.

mod finish_wait;
mod memory_formation;
mod memory_run;
mod rejection;
