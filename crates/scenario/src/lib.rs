//! The Flotilla scenario file: schema, defaults and validation with precise errors.
//!
//! [`Scenario::from_toml_str`] turns the text of a scenario file into a validated
//! [`Scenario`] (every default filled in, graphs built, agent ids 0-based), or a
//! [`ScenarioError`] that names the file, line and column and says what was expected.
//! [`Scenario::to_resolved_toml`] writes the resolved scenario back in the same schema.
//! The keys are documented in `docs/SCENARIOS.md`.
//!
//! Pure: this crate parses text and never opens files; the binary reads them.

mod claims;
mod double_integrator_model;
mod error;
mod formation_model;
mod formula;
mod meaning;
mod model;
mod raw;
mod resolve;
mod study_model;
mod uav_trail_model;
mod value;
mod virtual_structure_model;
mod write;

pub use claims::{ClaimCheck, ClaimId, ClaimSubject, FormationCase};
pub use double_integrator_model::DoubleIntegrator;
pub use error::ScenarioError;
pub use formation_model::{Formation, FormationExpect, VehicleModel};
pub use formula::{Formula, FormulaError};
pub use model::{
    Agents, Consensus, ConsensusLaw, Expect, Fault, FaultKind, Heal, Links, Mode, Record, Run,
    Scenario, Scheme, Timing, Topology,
};
pub use resolve::{DEFAULT_DT, MAX_AGENTS, MAX_SCENARIO_BYTES, MAX_TELEMETRY_ROWS, MAX_TICKS};
pub use study_model::{
    InitialPose, KanayamaTuning, PathSpec, ReferencePath, RobotCase, RobotLaw, RobotPlant,
    RobotStudy, SatisficingStudy, Study, StudyKind, Sweep, UavCase, UavController, UavPlant,
    UavStudy,
};
pub use uav_trail_model::UavTrail;
pub use virtual_structure_model::VirtualStructure;
