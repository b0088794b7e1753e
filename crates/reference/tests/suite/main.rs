//! The reference simulator's integration tests, one binary: the dissertation's worked examples
//! and theorems on the simulated laws, each module one topic.

mod chapter3_examples;
mod consensus_theorems;
mod coordination_response;
mod delay;
mod double_integrator;
mod spacecraft_agent;
mod spacecraft_cases;
mod spacecraft_faults;
mod spacecraft_lyapunov;
mod spacecraft_scenarios;
mod spacecraft_support;
mod stretches;
