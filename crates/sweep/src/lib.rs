//! The pure part of `flotilla sweep` (docs/EXPERIMENTS.md): the grid of `--set KEY=V1,V2,…`
//! and `--seeds N` ([`grid`]), a point's scenario — the base scenario's TOML with its keys set,
//! validated — and its identity, which names its run folder and makes a sweep resumable
//! ([`point`]), the row of a run read from its `summary.json` ([`row`]), `points.csv` and
//! `sweep.json` ([`table`]) and the plots as `rundata::Figure` data ([`plots`]).
//!
//! The measures themselves are the law's (`laws::LawReport::measure`, the summary's `measures`
//! block); this crate only tabulates them. Running the points and writing the files is the
//! binary's (`src/commands/sweep.rs`). Pure: no I/O, no clock, no runtime.

pub mod grid;
pub mod plots;
pub mod point;
pub mod row;
pub mod table;

pub use grid::{Axis, Grid, Key, Point};
pub use row::{Cell, Row};

/// How the points run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// `flotilla simulate`: the reference, points in parallel.
    Simulate,
    /// `flotilla launch`: one process per agent, points one after another.
    Launch,
}

impl Mode {
    /// "simulate" or "launch".
    pub fn name(self) -> &'static str {
        match self {
            Mode::Simulate => "simulate",
            Mode::Launch => "launch",
        }
    }
}

/// Why a sweep cannot be set up; each says what to write instead.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SweepError {
    /// `--set` without `=`, or a key with no values.
    #[error("--set {set}: expected KEY=V1,V2,… (a dotted scenario key and its values)")]
    NoValues {
        /// What was given.
        set: String,
    },
    /// A key that is not dotted bare keys.
    #[error(
        "--set {key}=…: `{key}` is not a dotted scenario key; write bare keys (letters, digits, _ and -) joined by dots, e.g. links.dropout"
    )]
    BadKey {
        /// The key given.
        key: String,
    },
    /// A value that is not a TOML value.
    #[error(
        "--set {key}=…: `{value}` is not a value; write a number (0.2), a boolean (true), a string (\"ring\" or a bare word), an array ([0.2,0.5]) or an inline table ({{min=0.1,max=0.3}})"
    )]
    BadValue {
        /// The key.
        key: String,
        /// The value as given.
        value: String,
    },
    /// A value listed twice for one key.
    #[error("--set {key}=…: lists {value} twice; give each value once")]
    RepeatedValue {
        /// The key.
        key: String,
        /// The value.
        value: String,
    },
    /// A key given in two `--set`.
    #[error("--set {key} is given twice; list all its values in one --set {key}=V1,V2,…")]
    RepeatedKey {
        /// The key.
        key: String,
    },
    /// `--set run.seed=…` and `--seeds N` together.
    #[error(
        "--set run.seed and --seeds both set the seed; use --seeds N for seeds 1…N, or --set run.seed=… without --seeds"
    )]
    SeedTwice,
    /// `--seeds 0`.
    #[error("--seeds must be at least 1 (seeds 1…N)")]
    NoSeeds,
    /// A grid of more points than [`grid::MAX_POINTS`].
    #[error(
        "the grid has more than {} points (each a run folder); sweep fewer values or seeds",
        grid::MAX_POINTS
    )]
    TooManyPoints,
    /// Neither `--set` nor `--seeds`.
    #[error("nothing to sweep: give at least one --set KEY=V1,V2,… or --seeds N")]
    NothingToVary,
    /// A dotted key through a value that is not a table.
    #[error(
        "--set {key}=…: {at} is not a table in the scenario (its value is of type {holds}); set {at} itself"
    )]
    NotATable {
        /// The key.
        key: String,
        /// The part of it that holds a value.
        at: String,
        /// What it holds ("float", "array" …).
        holds: &'static str,
    },
    /// The scenario refuses a point's settings.
    #[error("{point}: {message}")]
    Invalid {
        /// The point's settings, as `--set KEY=VALUE …`.
        point: String,
        /// What the scenario says is wrong.
        message: String,
    },
}
