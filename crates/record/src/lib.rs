//! The run folder (docs/RUN-FOLDER.md): `scenario.toml`, `summary.json`, `events.jsonl`,
//! `telemetry.csv`, `plots/*.png` and `run.mcap` (recorded as the run goes), written for the reference simulator and for distributed
//! runs alike from the same data model ([`reference::Sample`], [`reference::Event`]).
//!
//! This crate does file I/O and drawing; it knows nothing of tokio or Zenoh.

mod bench_plot;
mod deviation;
mod folder;
mod fonts;
pub mod formation;
mod instantiations;
mod plots;
pub mod recording;
pub mod replay;
pub mod scene;
mod series;
pub mod studies;
mod summary;
mod timing;
mod timing_plot;
pub mod uavs;

pub use bench_plot::{BenchPoint, bench as bench_plot};
pub use deviation::{AgentDeviation, ReferenceDeviation, reference_deviation};
pub use folder::{Access, FolderDir, RecordError, RunFolder, private_folder, write_run_folder};
pub use fonts::ensure_font;
pub use recording::{CHANNELS, Live, Recording, RecordingError, StatusEntry, Tap};
pub use replay::{ReplayError, Replayed, RunRecord};
pub use series::Disagreement;
pub use summary::{
    Check, ConsensusSummary, DEFAULT_TOLERANCE, DelaySummary, ExpectSummary, FaultSummary,
    FormationSummary, RunData, RunEnd, Summary, claim_lines, summarize,
};
pub use timing::{AgentTimingSummary, LinkTimingSummary, SlowestTick, TimingSummary, Timings};
