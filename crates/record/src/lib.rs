//! The run folder (BRIEF §5): `scenario.toml`, `summary.json`, `events.jsonl`,
//! `telemetry.csv` and `plots/*.png`, written for the reference simulator and for distributed
//! runs alike from the same data model ([`reference::Sample`], [`reference::Event`]).
//!
//! This crate does file I/O and drawing; it knows nothing of tokio or Zenoh.

mod folder;
mod fonts;
pub mod formation;
mod plots;
mod series;
pub mod studies;
mod summary;
pub mod uavs;

pub use folder::{RecordError, RunFolder, write_run_folder};
pub use fonts::ensure_font;
pub use series::Disagreement;
pub use summary::{
    Check, ConsensusSummary, DEFAULT_TOLERANCE, ExpectSummary, FaultSummary, FormationSummary,
    RunData, Summary, summarize,
};
