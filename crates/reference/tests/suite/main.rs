//! The reference simulator's integration tests, one binary: the dissertation's worked examples
//! and theorems on the simulated laws, each module one topic.

mod chapter3_examples;
mod consensus_theorems;
// LEAD-TODO restore after the law port: mod coordination_response;
mod delay;
mod double_integrator;
// LEAD-TODO restore after the law port: mod robot_testbed;
// LEAD-TODO restore after the law port: mod robot_tracking;
// LEAD-TODO restore after the law port: mod satisficing_spiral;
// LEAD-TODO restore after the law port: mod satisficing_testbed;
// LEAD-TODO restore after the law port: mod spacecraft_agent;
// LEAD-TODO restore after the law port: mod spacecraft_cases;
// LEAD-TODO restore after the law port: mod spacecraft_faults;
// LEAD-TODO restore after the law port: mod spacecraft_lyapunov;
// LEAD-TODO restore after the law port: mod spacecraft_report;
// LEAD-TODO restore after the law port: mod spacecraft_scenarios;
// LEAD-TODO restore after the law port: mod spacecraft_support;
// LEAD-TODO restore after the law port: mod uav_tracking;
