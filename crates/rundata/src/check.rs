//! One `[expect]` check of a run, as `summary.json` reports it.

use serde::{Deserialize, Serialize};

/// One `[expect]` check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// The `[expect]` key (`claim:<id>` for a claim).
    pub name: String,
    /// The limit in the scenario.
    pub limit: f64,
    /// The measured value (null when it could not be measured).
    pub value: Option<f64>,
    /// Whether it held.
    pub passed: bool,
}
