//! The run folder (docs/RUN-FOLDER.md): `scenario.toml`, `summary.json`, `events.jsonl`,
//! `telemetry.csv`, `plots/*.png` and `run.mcap` (recorded as the run goes), written for the
//! reference simulator and for distributed runs alike from the same data model (`rundata`).
//! What belongs to the scenario's law — its summary blocks, checks, claims, columns and
//! figures — the law reports (`laws::LawSpec`); this crate writes and draws it.
//!
//! This crate does file I/O and drawing; it knows nothing of tokio or Zenoh.

mod bench_plot;
mod deviation;
mod folder;
mod fonts;
mod plots;
pub mod recording;
mod render;
pub mod replay;
pub mod scene;
mod summary;
mod timing;
mod timing_plot;

pub use bench_plot::{BenchPoint, bench as bench_plot};
pub use deviation::{AgentDeviation, ReferenceDeviation, reference_deviation};
pub use folder::{Access, FolderDir, RecordError, RunFolder, private_folder, write_run_folder};
pub use fonts::ensure_font;
pub use recording::{CHANNELS, Live, Recording, RecordingError, StatusEntry, Tap, run_record};
pub use render::draw_figure;
pub use replay::{ReplayError, Replayed};
pub use summary::{
    ExpectSummary, FaultSummary, LawBlocks, RunData, RunEnd, Summary, claim_lines, summarize,
};
pub use timing::{
    AgentTimingSummary, BEHIND_LATE_SHARE, Behind, LinkTimingSummary, SlowestTick, TimingSummary,
    Timings, WallPace,
};
