//! Orchestration: embedded Zenoh router, child processes, fault schedule, recorder, progress.
