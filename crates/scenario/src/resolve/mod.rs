//! From the raw file to a validated [`Scenario`]: defaults, ranges, consistency.
//!
//! Each section has its own resolver; this module orders them (the number of agents N comes
//! from `[topology]`, or from the agent section when `[topology]` is absent) and picks the
//! agent section ([`AgentSection`]), which becomes the scenario's [`Agents`].

mod check;
mod claims;
mod consensus;
mod double_integrator;
mod expect;
mod faults;
mod formation;
mod graph;
mod links;
mod run;
mod stability;
mod study;
mod timing;
mod topology;
mod uavs;
mod virtual_structure;

use crate::error::{ScenarioError, Source};
use crate::model::{Agents, ConsensusLaw, Scenario};
use crate::raw::{
    RawConsensus, RawDoubleIntegrator, RawScenario, RawStudy, RawVehicle, RawVirtualStructure, S,
};

pub use run::{DEFAULT_DT, MAX_TELEMETRY_ROWS, MAX_TICKS};
pub use topology::MAX_AGENTS;

/// The largest scenario text [`Scenario::from_toml_str`] parses: 4 MiB. Parsing holds several
/// times the text's size (every value with its place in the file), so the bound keeps a
/// scenario's memory far below a gigabyte. The largest shipped scenario, the staggered
/// 1,000-agent ring, is 11 kB, and its resolved form (every edge listed) 50 kB; a ring of
/// [`MAX_AGENTS`] resolves to well under a megabyte.
pub const MAX_SCENARIO_BYTES: usize = 4 * 1024 * 1024;

/// The section that says what the agents are.
#[derive(Clone, Copy)]
enum AgentSection<'a> {
    /// `[consensus]`: information-only agents (chapter 3).
    Consensus(&'a S<RawConsensus>),
    /// `[double_integrator]`: information-only agents, double-integrator consensus.
    DoubleIntegrator(&'a S<RawDoubleIntegrator>),
    /// `[virtual_structure]`: instantiations of the coordination vector on their own.
    VirtualStructure(&'a S<RawVirtualStructure>),
    /// `[study]`: a single-process worked example (Sec. 4.3.3, 5.2.4, 5.3).
    Study(&'a S<RawStudy>),
    /// `[vehicle]`: spacecraft in formation (Sec. 4.2), with the number of place-holders.
    Vehicle {
        section: &'a S<RawVehicle>,
        places: Option<usize>,
    },
}

impl<'a> AgentSection<'a> {
    /// The agent section of `raw`; exactly one must be present.
    fn of(raw: &'a RawScenario, src: &Source) -> Result<Self, ScenarioError> {
        // Every agent section the file has, in order of precedence.
        let present: Vec<(Self, &str, std::ops::Range<usize>)> = [
            raw.vehicle.as_ref().map(|section| {
                let places = formation::agents_hint(raw);
                (
                    AgentSection::Vehicle { section, places },
                    "[vehicle]",
                    section.span(),
                )
            }),
            raw.consensus
                .as_ref()
                .map(|c| (AgentSection::Consensus(c), "[consensus]", c.span())),
            raw.double_integrator.as_ref().map(|d| {
                let section = AgentSection::DoubleIntegrator(d);
                (section, "[double_integrator]", d.span())
            }),
            raw.virtual_structure.as_ref().map(|v| {
                let section = AgentSection::VirtualStructure(v);
                (section, "[virtual_structure]", v.span())
            }),
            raw.study
                .as_ref()
                .map(|s| (AgentSection::Study(s), "[study]", s.span())),
        ]
        .into_iter()
        .flatten()
        .collect();
        if !matches!(present.first(), Some((AgentSection::Vehicle { .. }, _, _))) {
            formation::reject_without_vehicle(raw, src)?;
        }
        match present.as_slice() {
            [(section, _, _)] => Ok(*section),
            [] => Err(src.error(
                0..0,
                "missing section [consensus]: a scenario says what its agents run, e.g. [consensus] initial = [[0.1], [0.2]] (or spacecraft in [vehicle], or a worked example in [study])",
            )),
            [(_, first, _), (_, second, span), ..] => Err(src.error(
                span.clone(),
                format!("a scenario has one agent section, but this one has {first} and {second}: keep one of them"),
            )),
        }
    }

    /// The number of agents the section implies, if any.
    fn agents_hint(&self) -> Option<usize> {
        match self {
            AgentSection::Consensus(c) => consensus::agents_hint(c),
            AgentSection::DoubleIntegrator(d) => double_integrator::agents_hint(d),
            AgentSection::VirtualStructure(v) => virtual_structure::agents_hint(v),
            AgentSection::Study(s) => study::agents_hint(s),
            AgentSection::Vehicle { places, .. } => *places,
        }
    }
}

impl Scenario {
    /// Parses and validates a scenario written in TOML. `file_name` only labels errors
    /// (`file:line:column: message`); nothing is read from disk.
    ///
    /// ```
    /// use scenario::Scenario;
    /// let text = "name = \"pair\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let s = Scenario::from_toml_str(text, "pair.toml").unwrap();
    /// assert_eq!(s.topology.agents, 2);
    /// let bad = text.replace("duration = 1.0", "duration = -1.0");
    /// let e = Scenario::from_toml_str(&bad, "pair.toml").unwrap_err();
    /// assert_eq!((e.line, e.column), (3, 12));
    /// assert!(e.to_string().starts_with("pair.toml:3:12: duration = -1 must be > 0"));
    /// ```
    pub fn from_toml_str(text: &str, file_name: &str) -> Result<Scenario, ScenarioError> {
        let src = Source::new(file_name, text);
        if text.len() > MAX_SCENARIO_BYTES {
            return Err(src.error(
                0..0,
                format!(
                    "the scenario is {} bytes, more than the {MAX_SCENARIO_BYTES} (4 MiB) a scenario may have (scenario::MAX_SCENARIO_BYTES)",
                    text.len()
                ),
            ));
        }
        let raw: RawScenario = toml::from_str(text).map_err(|e| src.toml_error(&e))?;
        resolve(&raw, &src)
    }
}

fn resolve(raw: &RawScenario, src: &Source) -> Result<Scenario, ScenarioError> {
    let name = name(raw, src)?;
    let description = raw.description.as_ref().map(|d| d.get_ref().clone());
    let run = run::resolve(raw.run.as_ref(), src)?;
    uavs::require_consensus(raw, src)?;
    let section = AgentSection::of(raw, src)?;
    let topology = topology::resolve(raw.topology.as_ref(), section.agents_hint(), &run, src)?;
    let n = topology.agents;
    let links = links::resolve(raw.links.as_ref(), n, src)?;
    let timing = timing::resolve(raw.timing.as_ref(), n, &run, src)?;
    let agents = match section {
        AgentSection::Consensus(c) => {
            let law = consensus::resolve(c, n, &run, src)?;
            consensus::check_self_delay(c, &law, &links, &run, src)?;
            let uavs = match &raw.uavs {
                Some(u) => Some(uavs::resolve(u, raw, &law, n, src)?),
                None => None,
            };
            Agents::Consensus {
                law: ConsensusLaw::SingleIntegrator(law),
                uavs,
            }
        }
        AgentSection::VirtualStructure(v) => Agents::Consensus {
            law: ConsensusLaw::VirtualStructure(virtual_structure::resolve(v, n, src)?),
            uavs: None,
        },
        AgentSection::DoubleIntegrator(d) => Agents::Consensus {
            law: ConsensusLaw::DoubleIntegrator(double_integrator::resolve(d, n, src)?),
            uavs: None,
        },
        AgentSection::Study(s) => Agents::Study(Box::new(study::resolve(s, raw, &run, src)?)),
        AgentSection::Vehicle { section, .. } => {
            Agents::Formation(Box::new(formation::resolve(section, raw, n, &run, src)?))
        }
    };
    let faults = faults::resolve(&raw.fault, n, &run, src)?;
    let expect = expect::resolve(raw.expect.as_ref(), &topology, src)?;
    let record = expect::record(raw.record.as_ref());
    let claims = claims::resolve(raw.claims.as_ref(), &agents, src)?;
    run::check_telemetry(
        &run,
        topology.agents,
        record.every,
        telemetry_span(raw),
        src,
    )?;
    let scenario = Scenario {
        name,
        description,
        run,
        topology,
        links,
        timing,
        agents,
        faults,
        expect,
        record,
        claims,
    };
    stability::check(&scenario, stability_span(raw), src)?;
    Ok(scenario)
}

/// `name`: non-empty, letters, digits, `-`, `_` and `.` only (it names run folders and is part
/// of every key expression).
fn name(raw: &RawScenario, src: &Source) -> Result<String, ScenarioError> {
    let Some(name) = &raw.name else {
        return Err(src.error(
            0..0,
            "missing key `name`: give the scenario a name, e.g. name = \"consensus-six\"",
        ));
    };
    let text = name.get_ref();
    let fine = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if fine {
        Ok(text.clone())
    } else {
        Err(src.error(
            name.span(),
            format!("name = {text:?} is not usable: expected letters, digits, '-', '_' or '.' only (it names the run folder and the run id)"),
        ))
    }
}

/// Where the telemetry-size error points: `[record] every`, else `duration`.
fn telemetry_span(raw: &RawScenario) -> std::ops::Range<usize> {
    let every = raw
        .record
        .as_ref()
        .and_then(|r| r.get_ref().every.as_ref().map(|e| e.span()));
    let duration = raw
        .run
        .as_ref()
        .and_then(|r| r.get_ref().duration.as_ref().map(|d| d.span()));
    every.or(duration).unwrap_or(0..0)
}

/// Where the step-size error points: the gain, else the periods, else dt, else the section.
fn stability_span(raw: &RawScenario) -> std::ops::Range<usize> {
    let c = raw.consensus.as_ref();
    c.and_then(|c| c.get_ref().gamma.as_ref().map(|g| g.span()))
        .or_else(|| {
            raw.timing
                .as_ref()
                .and_then(|t| t.get_ref().periods.as_ref().map(|p| p.span()))
        })
        .or_else(|| {
            raw.run
                .as_ref()
                .and_then(|r| r.get_ref().dt.as_ref().map(|d| d.span()))
        })
        .or_else(|| c.map(|c| c.span()))
        .unwrap_or(0..0)
}
