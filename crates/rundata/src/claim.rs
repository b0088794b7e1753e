//! A claim of the dissertation about one of its passages, checked on a run.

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
    /// The numbers the verdict rests on, named (e.g. `∫‖q1 − q4‖dt, case 1`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub numbers: Vec<ClaimNumber>,
    /// The verdict the scenario says the run gives (`[claims] held`/`not_held`, or a study's
    /// `expect_claims`); `None` when the claim is only reported.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub expected: Option<bool>,
}

/// One number behind a claim's verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimNumber {
    /// What it is.
    pub name: String,
    /// Its value.
    pub value: f64,
}

impl Claim {
    /// A claim decided by `holds`, with an optional measured value and limit.
    ///
    /// ```
    /// let c = rundata::Claim::new("x", "F ≤ F_U (Lemma 4.3.1)", 0.19 <= 0.2, Some(0.19), Some(0.2));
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
            numbers: Vec::new(),
            expected: None,
        }
    }

    /// The same claim with the numbers its verdict rests on.
    ///
    /// ```
    /// let c = rundata::Claim::new("x", "a < b", true, None, None)
    ///     .with_numbers([("a", 1.0), ("b", 2.0)]);
    /// assert_eq!(c.numbers[1].name, "b");
    /// ```
    pub fn with_numbers<'a>(mut self, numbers: impl IntoIterator<Item = (&'a str, f64)>) -> Self {
        self.numbers
            .extend(numbers.into_iter().map(|(name, value)| ClaimNumber {
                name: name.to_string(),
                value,
            }));
        self
    }

    /// The same claim with the verdict the scenario expects.
    pub fn expecting(mut self, held: Option<bool>) -> Self {
        self.expected = held;
        self
    }

    /// Whether the run gave the verdict the scenario expects (true when nothing is expected).
    pub fn as_expected(&self) -> bool {
        self.expected.is_none_or(|e| e == self.holds)
    }
}
