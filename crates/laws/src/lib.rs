//! Flotilla's laws, each in its own module with everything that is its own: the law (an
//! `impl control::law::Law`, or the `control` types it builds), its scenario section as one
//! serde type whose fields document and check themselves, its checks against the rest of the
//! scenario, its telemetry columns, its part of the run folder (summary blocks, `[expect]`
//! checks, claims, figures) and what theory says about it. The rest of Flotilla asks a law
//! through [`LawSpec`] and never decides by its kind.
//!
//! **Registering a law is one line** of the list below: its variant and its section type.
//! `docs/EXTENDING.md` walks through adding one.
//!
//! Pure: no I/O, no clock, no runtime.

mod registry;
mod spec;

pub mod information;

pub use spec::{
    Body, Compared, LawError, LawReport, LawSpec, MEASURES_BLOCK, Processes, Rebuilt, RunView,
    Simulator, Tables, Theory,
};

registry::laws! {
    Formation => formation::FormationLaw,
    Consensus => consensus::ConsensusLaw,
    UavTrail => uav_trail::UavTrailLaw,
    DoubleIntegrator => double_integrator::DoubleIntegratorLaw,
    VirtualStructure => virtual_structure::VirtualStructureLaw,
    BoundedConsensus => bounded::BoundedConsensusLaw,
    Python => python::PythonLaw,
    Study => study::StudyLaw,
}

/// A scenario of this build: the run-level sections and one of its laws.
pub type Scenario = scenario::Scenario<AnyLaw>;

/// The law of `agent` in `scenario`: from its initial state, or from `resumed`. The one place
/// a scenario becomes the law an agent runs; the reference and every agent process build
/// their laws here.
pub fn build_law(
    scenario: &Scenario,
    agent: wire::AgentId,
    resumed: Option<rules::Resumed<'_>>,
) -> Result<Box<dyn control::law::Law>, LawError> {
    let agents = scenario.topology.agents();
    if agent.index() >= agents {
        return Err(LawError::NoSuchAgent { agent, agents });
    }
    let schedule = rules::Schedule::of(scenario);
    scenario
        .law
        .spec()
        .build(scenario, &schedule, agent, resumed)
}

/// The number of values every `State` of `scenario`'s agents carries, or `None` for a
/// worked example that runs in one process.
pub fn state_len(scenario: &Scenario) -> Option<usize> {
    match scenario.law.spec().processes() {
        Processes::Agents { state_len } => Some(state_len),
        Processes::OneProcess { .. } => None,
    }
}

/// The JSON Schema of a scenario file of this build, pretty-printed and ending in a newline:
/// what `flotilla schema` prints, and the text of `docs/scenario.schema.json`.
pub fn schema_text() -> String {
    let schema = Scenario::json_schema();
    let mut text = serde_json::to_string_pretty(&schema).unwrap_or_else(|e| {
        // Invariant: a schema is plain JSON.
        unreachable!("the schema does not serialize: {e}")
    });
    text.push('\n');
    text
}
