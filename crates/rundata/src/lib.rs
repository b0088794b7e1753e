//! What a Flotilla run produces, whoever runs it — the reference simulator or the agent
//! processes of a launch — as one data model: telemetry [`Sample`]s, [`Event`]s, kill
//! [`Detection`]s, the dissertation's [`Claim`]s and the `[expect]` [`Check`]s of the run, the
//! [`Figure`]s a law draws, and the [`RunRecord`] that `run.mcap` keeps for `flotilla replay`.
//!
//! A leaf crate (serde and the wire types only), so that the simulator, the recorder and the
//! launcher share it without depending on each other.

mod check;
mod claim;
pub mod figure;
mod record;
mod run;

pub use check::Check;
pub use claim::{Claim, ClaimNumber};
pub use figure::{Figure, decimate};
pub use record::{RunRecord, TimingsRecord};
pub use run::{Collect, Detection, Event, EventKind, Observer, Sample};
