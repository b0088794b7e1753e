//! The centralized reference simulator (`flotilla simulate`): the same laws for all agents in
//! one loop, written apart from the agent runtime so that it can check it.
//!
//! Pure: no I/O, no clock, no threads. What it produces ([`rundata::Sample`],
//! [`rundata::Event`], message counters) is the data model the recorder writes for both the
//! reference and distributed runs.
//!
//! [`simulate`]: the run of the scenario's agents ([`simulate_agents`]), or, for a worked
//! example that runs in one process, the law's own run (`laws::LawSpec::simulate_alone`).

mod agents;

pub use agents::{AgentsOutcome, PatternSpan, Stopped, simulate_agents};

use laws::{LawReport, Scenario};
use rundata::Observer;

/// Why the reference could not run a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// A scenario whose agents do not run as processes was given to [`simulate_agents`].
    #[error("scenario `{scenario}` is a single-process study; run it with reference::simulate")]
    OneProcess {
        /// The scenario's name.
        scenario: String,
    },
    /// An agent's law could not be built, or a worked example could not run.
    #[error(transparent)]
    Law(#[from] laws::LawError),
    /// The supervisor's configuration was refused.
    #[error("the pattern sequencer refused its configuration: {0}")]
    Sequencer(String),
}

/// How a reference run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Agents that run as processes.
    Agents(AgentsOutcome),
    /// A worked example that runs in one process, with its part of the run folder.
    Alone(Box<LawReport>),
}

/// Runs `scenario` in one process, reporting to `observer`.
///
/// ```
/// let text = "name = \"s\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
/// let scenario = laws::Scenario::from_toml_str(text, "s.toml").unwrap();
/// let outcome = reference::simulate(&scenario, &mut rundata::Collect::default()).unwrap();
/// assert!(matches!(outcome, reference::Outcome::Agents(_)));
/// ```
pub fn simulate(
    scenario: &Scenario,
    observer: &mut dyn Observer,
) -> Result<Outcome, ReferenceError> {
    match scenario.law.spec().simulate_alone(scenario, observer) {
        Some(report) => Ok(Outcome::Alone(Box::new(report?))),
        None => Ok(Outcome::Agents(simulate_agents(scenario, observer)?)),
    }
}

/// The reference's samples of `scenario`, for a law that compares its run with derived cases
/// (`laws::Simulator`).
pub fn collect(scenario: &Scenario) -> Result<rundata::Collect, String> {
    let mut out = rundata::Collect::default();
    simulate_agents(scenario, &mut out).map_err(|e| e.to_string())?;
    Ok(out)
}
