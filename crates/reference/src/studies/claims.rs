//! A claim of the dissertation about one of its figures, checked on a run.

use serde::Serialize;

/// One statement of the text (with the equation, lemma or figure it comes from), whether it
/// holds on this run, and the measured value and limit it was decided on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    /// A short stable key, e.g. `"stays-below-upper-bound"`.
    pub id: String,
    /// What the text says, and where.
    pub statement: String,
    /// Whether it holds on this run.
    pub holds: bool,
    /// The measured value it was decided on, if it is a number.
    pub value: Option<f64>,
    /// The limit the value was compared with, if any.
    pub limit: Option<f64>,
}

impl Claim {
    /// A claim decided by `holds`, with an optional measured value and limit.
    ///
    /// ```
    /// let c = reference::studies::Claim::new("x", "F ≤ F_U (Lemma 4.3.1)", 0.19 <= 0.2, Some(0.19), Some(0.2));
    /// assert!(c.holds && c.value == Some(0.19));
    /// ```
    pub fn new(
        id: impl Into<String>,
        statement: impl Into<String>,
        holds: bool,
        value: Option<f64>,
        limit: Option<f64>,
    ) -> Self {
        Self {
            id: id.into(),
            statement: statement.into(),
            holds,
            value,
            limit,
        }
    }
}
