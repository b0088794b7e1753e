//! The run-level sections of a scenario file, each one serde type that is both what the file
//! says and, resolved, what the run uses.

mod chaos;
mod expect;
pub(crate) mod faults;
mod graph;
mod links;
mod run;
mod timing;
mod topology;

pub use chaos::{Chaos, MAX_CHAOS_FAULTS};
pub use expect::{Expect, Record};
pub use faults::{Fault, FaultKind, FaultName};
pub use graph::{Edge, Graph, GraphKind, Matrix};
pub use links::{DelayRange, DelayValue, LinkOverride, Links};
pub use run::{DEFAULT_DT, MAX_TELEMETRY_ROWS, MAX_TICKS, Mode, Run};
pub use timing::Timing;
pub use topology::{Heal, MAX_AGENTS, SwitchMode, SwitchingRule, Topology};
