//! The law a topology report is for: which scheme of chapter 3 the agents run, with its gain.

use serde::Serialize;

/// The law a report is for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "scheme", rename_all = "snake_case")]
pub enum Scheme {
    /// The continuous scheme (3.3) with C replaced by γC, run as forward Euler at each agent's
    /// step.
    Continuous {
        /// The gain γ > 0 of Sec. 3.3.1.
        gamma: f64,
    },
    /// The discrete scheme (3.1) with the same self weight α_ii > 0 for every agent.
    Discrete {
        /// α_ii.
        self_weight: f64,
    },
    /// Double-integrator consensus (see [`DoubleIntegratorAnalysis`]), run as forward Euler at
    /// the agents' step; it gets a report of its own ([`DoubleIntegratorGraphReport`]).
    DoubleIntegrator {
        /// The velocity gain γ ≥ 0.
        gamma: f64,
    },
}
