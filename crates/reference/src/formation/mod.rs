//! The centralized reference for spacecraft formations (Sec. 4.2, the nine-spacecraft example of
//! Sec. 4.2.4): N spacecraft and N coordination-vector instantiations in one loop, with the
//! discrete-event supervisor G walking the pattern sequence.
//!
//! The loop follows the stepped-mode rules of docs/PROTOCOL.md §9.1 exactly, as the consensus
//! reference does: per tick, every live agent publishes ξ_i[k] (kept in a ring of the last D + 1
//! ticks, D the longest link delay) and its telemetry; the faults of the tick happen; the
//! supervisor checks (at check ticks) from the agents' measures; every agent that updates at k
//! (its own period and start offset, [`crate::UpdateClock`]) gathers its in-neighbours' values
//! ξ_j[k − d] per link (delay, dropout and noise from `control::links`, sender order, the graph
//! of the tick healed around the dead) and runs `control::formation::VehicleAgent::update`; then every live
//! spacecraft advances one plant step. Cost per tick is O(edges).
//!
//! Faults ([`crate::Lifecycle`]): a killed agent stops — its spacecraft is frozen at its state
//! of the kill tick (the flight computer that simulated it is gone), it leaves the completion
//! predicate, and with `heal = "bypass"` the ring closes around it. A restarted agent resumes
//! its spacecraft from its last recorded state (recorded at every fault tick, so positions are
//! continuous) and seeds ξ_i with `control::formation::seed_from_neighbours` from the values its first update
//! would use at the rejoin tick (its own last recorded ξ_i if there are none). A killed
//! supervisor decides nothing until it is restarted; the agents hold the current pattern.

mod run;

pub use run::{FormationOutcome, PatternSpan};

use scenario::Scenario;

use crate::output::Observer;

/// Why the formation reference could not run a scenario.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FormationError {
    /// The scenario has no `[vehicle]` section.
    #[error(
        "scenario `{0}` has no [vehicle] section; the formation reference needs vehicles in formation"
    )]
    NotFormation(String),
}

/// Runs the formation reference over the whole scenario, reporting to `observer`.
///
/// ```
/// let text = include_str!("../../../scenario/tests/fixtures/valid/formation-minimal.toml");
/// let scenario = scenario::Scenario::from_toml_str(text, "formation-minimal.toml").unwrap();
/// let mut out = reference::Collect::default();
/// let end = reference::simulate_formation(&scenario, &mut out).unwrap();
/// assert_eq!(end.ticks, 100);
/// assert!(out.samples.iter().all(|s| s.vehicle.is_some()));
/// ```
pub fn simulate_formation(
    scenario: &Scenario,
    observer: &mut dyn Observer,
) -> Result<FormationOutcome, FormationError> {
    let formation = scenario
        .formation
        .as_ref()
        .ok_or_else(|| FormationError::NotFormation(scenario.name.clone()))?;
    Ok(run::run(scenario, formation, observer))
}
