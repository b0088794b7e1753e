//! The centralized reference for every kind of agent that runs as processes: information-only
//! agents (chapter 3), UAVs on a consensus clock (Sec. 5.2), spacecraft in formation with the
//! discrete-event supervisor G (Sec. 4.2), the satisficing robots of Sec. 4.3.3 — all N laws
//! (`laws::build_law`) in one tick loop.
//!
//! The loop follows the stepped-mode rules of docs/PROTOCOL.md §9 and is written apart from the
//! agent runtime on purpose: both build the same laws, and both ask `rules` for every rule (the
//! schedule, the graph in force healed around the dead, the reception rule, the telemetry
//! rule), but each keeps its own loop, so a stepped distributed run that reproduces these
//! numbers exactly checks them. Per tick k:
//!
//! 1. the supervisor's pattern in force at k (formations);
//! 2. every live agent publishes its state of tick k when the publication rule says so (the
//!    start of its life and the tick after each of its updates; kept in a ring of D + P + 1
//!    ticks, D the longest link delay, P the longest period) and, at the ticks of the telemetry
//!    rule, its telemetry;
//! 3. the faults of tick k happen: a killed agent stops, frozen; a restarted one is built again
//!    from its last recorded telemetry, rejoins with the values its first update would hear,
//!    publishes and records; the supervisor dies or comes back; a freeze or a partition
//!    begins or ends (wall mode: `rules::Schedule::frozen_at`, `cut_at`);
//! 4. the supervisor checks (at check ticks), from the measures published at k;
//! 5. every live agent that updates at k and is not frozen hears its in-neighbours by the
//!    reception rule (nothing over a cut link) and updates; 6. every live agent advances its
//!    plant one tick (a frozen one with its controls held).
//!
//! Cost per tick is O(edges): neighbour lists, no dense matrix (those live in `topology`, for
//! prediction only).

mod history;
mod run;

pub use run::{AgentsOutcome, PatternSpan, Stopped, simulate_agents};
