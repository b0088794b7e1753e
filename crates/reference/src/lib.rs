//! The centralized reference simulator (`flotilla simulate`): the same laws for all agents in
//! one loop, written apart from the agent runtime so that it can check it.
//!
//! Pure: no I/O, no clock, no threads. What it produces ([`Sample`], [`Event`], message
//! counters) is the data model the recorder writes for both the reference and distributed
//! runs.
//!
//! - [`simulate`]: whatever the scenario's agents are — [`simulate_agents`] for the kinds that
//!   run as processes, [`studies::simulate_study`] for the single-process worked examples;
//! - [`predicted_final`], [`predicted_rate`], [`predicted_sampled_rate`], [`predicted_delay`]:
//!   what theory says.

mod agents;
pub mod claims;
pub mod formation_series;
mod prediction;
pub mod studies;

pub use agents::{AgentsOutcome, PatternSpan, simulate_agents};
pub use prediction::{
    DelayMargins, DelayPrediction, Prediction, predicted_delay, predicted_final, predicted_rate,
    predicted_sampled_rate,
};

use rundata::Observer;
use scenario::{Agents, Scenario};

/// Why the reference could not run a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// A scenario whose agents do not run as processes was given to [`simulate_agents`].
    #[error("scenario `{scenario}` is a single-process study; run it with reference::simulate")]
    OneProcess {
        /// The scenario's name.
        scenario: String,
    },
    /// An agent's law could not be built.
    #[error(transparent)]
    Law(#[from] rules::LawError),
    /// The supervisor's configuration was refused.
    #[error("the pattern sequencer refused its configuration: {0}")]
    Sequencer(String),
    /// A study could not run.
    #[error(transparent)]
    Study(#[from] studies::StudyError),
}

/// How a reference run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Agents that run as processes.
    Agents(AgentsOutcome),
    /// A single-process worked example.
    Study(studies::StudyOutcome),
}

/// Runs `scenario` in one process, reporting to `observer`.
///
/// ```
/// let text = "name = \"s\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
/// let scenario = scenario::Scenario::from_toml_str(text, "s.toml").unwrap();
/// let outcome = reference::simulate(&scenario, &mut rundata::Collect::default()).unwrap();
/// assert!(matches!(outcome, reference::Outcome::Agents(_)));
/// ```
pub fn simulate(
    scenario: &Scenario,
    observer: &mut dyn Observer,
) -> Result<Outcome, ReferenceError> {
    match &scenario.agents {
        Agents::Consensus { .. } | Agents::Formation(_) => {
            Ok(Outcome::Agents(simulate_agents(scenario, observer)?))
        }
        Agents::Study(study) => Ok(Outcome::Study(studies::simulate_study(
            scenario, study, observer,
        )?)),
    }
}
