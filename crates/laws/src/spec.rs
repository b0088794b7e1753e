//! [`LawSpec`]: everything the rest of Flotilla asks of a law — the simulator, the agent
//! runtime, the supervisor, the launcher, the recorder and `flotilla topology` — so that none
//! of them decides anything by the kind of law.
//!
//! A law module implements [`LawSpec`] and [`Tables`] for its section type and is listed once
//! in the registry (`crate::registry`).

use std::fmt;

use control::law::Law;
use control::sequencer::SequencerConfig;
use rules::{Resumed, Schedule};
use rundata::{Check, Claim, Event, Figure, Observer, Sample};
use scenario::{ClaimId, LawTables, Measures, ScenarioError, Source};
use serde::Serialize;
use serde::de::DeserializeOwned;
use wire::AgentId;

use crate::Scenario;

/// How a law's section is read from the file: the top-level tables it owns.
pub trait Tables: Sized + Clone + fmt::Debug + PartialEq + Serialize + DeserializeOwned {
    /// The top-level tables of the law, the first of which names it (`["vehicle",
    /// "formation", "pattern", "sequencer"]`); a struct with one field per table.
    const TABLES: &'static [&'static str];

    /// Why `table`, written without the law's first table, needs it (`[formation] belongs to a
    /// formation of vehicles: add [vehicle] …`); `others` are the law tables the file has.
    fn orphan(table: &str, others: &[&str]) -> String {
        let _ = others;
        format!(
            "[{table}] belongs with [{}]: add [{}], or remove [{table}]",
            Self::TABLES[0],
            Self::TABLES[0]
        )
    }

    /// The section read from the file's law tables.
    fn read(tables: &LawTables<'_, '_>) -> Result<Self, ScenarioError> {
        tables.read(Self::TABLES)
    }

    /// The section checked against the rest of the scenario, with the defaults that depend
    /// on it filled in (`scenario` holds the section as read).
    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError>;
}

/// How the agents of a law run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Processes {
    /// One process per agent, each publishing a state of `state_len` numbers.
    Agents {
        /// Numbers in every `State` the agents publish.
        state_len: usize,
    },
    /// A worked example that runs in one process only (`flotilla simulate`).
    OneProcess {
        /// Why, for the user who asked to launch it.
        why: String,
    },
}

/// Which bodies the 3D scene draws for a law's agents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// A spacecraft at `r_i` with attitude `q_i` (state components 0–2 and 6–9).
    Spacecraft,
    /// A vehicle in the plane at `(x, y)` heading ψ (state components 0–2).
    Planar,
}

/// What a launched wall run's trajectories are compared with the reference by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compared {
    /// The first `n` components of the vehicle's state: its position.
    Position(usize),
    /// ξᵢ, for information-only agents.
    Xi,
}

/// Runs the reference simulation of a scenario derived from the run's (for claims that
/// compare the run with cases derived from it): given by the caller, so that the laws do not
/// depend on the simulator that runs them.
pub type Simulator<'a> = &'a dyn Fn(&Scenario) -> Result<rundata::Collect, String>;

/// What a finished run of agents is, for a law's part of the run folder.
#[derive(Clone, Copy)]
pub struct RunView<'a> {
    /// The resolved scenario.
    pub scenario: &'a Scenario,
    /// Every telemetry sample, in any order.
    pub samples: &'a [Sample],
    /// Every event, in time order.
    pub events: &'a [Event],
    /// Which agents are alive at the end.
    pub alive: &'a [bool],
    /// The reference simulator, for derived runs.
    pub simulate: Simulator<'a>,
}

impl fmt::Debug for RunView<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("RunView")
            .field("scenario", &self.scenario.name)
            .field("samples", &self.samples.len())
            .field("events", &self.events.len())
            .finish_non_exhaustive()
    }
}

/// A law's part of the run folder: its blocks of `summary.json`, its lines of the terminal
/// summary, its `[expect]` checks and claims, and its figures.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LawReport {
    /// `summary.json` blocks by key (`consensus`, `formation`, `uavs`, `study`), in order.
    pub blocks: Vec<(&'static str, serde_json::Value)>,
    /// What the terminal summary says of them.
    pub lines: Vec<String>,
    /// The law's own `[expect]` checks.
    pub checks: Vec<Check>,
    /// The dissertation's claims checked on the run.
    pub claims: Vec<Claim>,
    /// The plots to draw, `plots/<file>`.
    pub figures: Vec<Figure>,
}

/// The `summary.json` block of [`LawReport::measure`].
pub const MEASURES_BLOCK: &str = "measures";

impl LawReport {
    /// Adds `value` as the measure `name` of the run: what `flotilla sweep` tabulates, one
    /// column each (docs/EXPERIMENTS.md). The measures are one flat block of `summary.json`,
    /// [`MEASURES_BLOCK`], in the order they are added: a number, a boolean, or null for
    /// nothing measured (a number that is not finite is null).
    pub fn measure(&mut self, name: impl Into<String>, value: impl Into<serde_json::Value>) {
        let at = match self.blocks.iter().position(|(k, _)| *k == MEASURES_BLOCK) {
            Some(at) => at,
            None => {
                self.blocks.push((
                    MEASURES_BLOCK,
                    serde_json::Value::Object(Default::default()),
                ));
                self.blocks.len() - 1
            }
        };
        if let serde_json::Value::Object(measures) = &mut self.blocks[at].1 {
            measures.insert(name.into(), value.into());
        }
    }

    /// Adds the block `key` (anything that serializes).
    pub fn block(&mut self, key: &'static str, value: &impl Serialize) {
        let value = serde_json::to_value(value).unwrap_or_else(|e| {
            // Invariant: summary blocks are plain numbers, strings, lists and structs.
            unreachable!("a summary block does not serialize: {e}")
        });
        self.blocks.push((key, value));
    }

    /// Adds the claims `[claims]` lists, each with a `claim:<id>` check that passes when the
    /// run gives the verdict the file states (value 1 held, 0 not held; limit the stated one).
    pub fn listed_claims(&mut self, claims: Vec<Claim>) {
        for c in &claims {
            if let Some(expected) = c.expected {
                self.checks.push(Check {
                    name: format!("claim:{}", c.id),
                    limit: f64::from(u8::from(expected)),
                    value: Some(f64::from(u8::from(c.holds))),
                    passed: c.as_expected(),
                });
            }
        }
        self.claims.extend(claims);
    }

    /// Adds the checks of `[expect]` keys given with a limit: `value` measured, `ok(value,
    /// limit)` the verdict.
    pub fn check(
        &mut self,
        name: &str,
        limit: Option<f64>,
        value: Option<f64>,
        ok: fn(f64, f64) -> bool,
    ) {
        if let Some(limit) = limit {
            self.checks.push(Check {
                name: name.to_string(),
                limit,
                value,
                passed: value.is_some_and(|v| ok(v, limit)),
            });
        }
    }
}

/// The run folder of a launched run that a law makes from every tick's telemetry (a worked
/// example rebuilt from its agents' records): the rows and events the folder keeps, as
/// `flotilla simulate` keeps them, and the law's part of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Rebuilt {
    /// The telemetry rows the folder keeps.
    pub samples: Vec<Sample>,
    /// The events, with the law's own among them.
    pub events: Vec<Event>,
    /// The law's part of the folder.
    pub report: LawReport,
}

/// Why an agent's law could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LawError {
    /// The agent is not one of the scenario's.
    #[error("agent {agent} is outside 1…{agents}; pick an id the scenario has")]
    NoSuchAgent {
        /// The id asked for.
        agent: AgentId,
        /// The scenario's number of agents.
        agents: usize,
    },
    /// A worked example that runs in one process.
    #[error("{0}")]
    OneProcess(String),
    /// The resume state does not describe this agent's state.
    #[error("bad resume state: {0}")]
    Resume(String),
    /// A study could not run.
    #[error("{0}")]
    Study(String),
    /// A law in Python could not be loaded or built (the Python file, line and message).
    #[error("{0}")]
    Python(String),
}

/// What theory says about a law on the scenario's graph, for `flotilla topology`.
#[derive(Debug, Clone, PartialEq)]
pub enum Theory<'a> {
    /// Chapter 3's analysis applies, with these options; `notes` say what it assumes of the
    /// law.
    Graph {
        /// The analysis's options.
        options: topology::AnalysisOptions<'a>,
        /// What the report should add about the law.
        notes: Vec<String>,
    },
    /// No prediction for this law; the reason, said plainly.
    None(String),
}

/// Everything the rest of Flotilla asks of a law (module doc).
pub trait LawSpec: fmt::Debug + Send + Sync {
    /// The law's name as messages and reports give it (`consensus (3.3)`).
    fn name(&self) -> &'static str;

    /// The number of agents the law's section implies (its rows of initial states), if any.
    fn agents_hint(&self) -> Option<usize> {
        None
    }

    /// Which families of `[expect]` checks its runs measure.
    fn measures(&self) -> Measures;

    /// Whether it can check `claim` (`[claims]`), and if not, why.
    fn check_claim(&self, claim: ClaimId) -> Result<(), String> {
        Err(claim.needs_its_subject())
    }

    /// Why `[claims]` may not be listed with it at all, if so.
    fn refuses_claims(&self) -> Option<String> {
        None
    }

    /// How its agents run.
    fn processes(&self) -> Processes;

    /// The law of `agent`: from its initial state, or from `resumed`.
    fn build(
        &self,
        scenario: &Scenario,
        schedule: &Schedule,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
    ) -> Result<Box<dyn Law>, LawError>;

    /// The discrete-event supervisor's configuration, for laws with a pattern sequence.
    fn sequencer(&self) -> Option<SequencerConfig> {
        None
    }

    /// Whether every tick gets a telemetry row (a study rebuilt from its agents' telemetry).
    fn telemetry_every_tick(&self) -> bool {
        false
    }

    /// A worked example's own single-process run under `flotilla simulate` (its samples and
    /// events to `observer`), with its part of the run folder; `None` for laws whose
    /// reference is the run of their agents.
    fn simulate_alone(
        &self,
        scenario: &Scenario,
        observer: &mut dyn Observer,
    ) -> Option<Result<LawReport, LawError>> {
        let _ = (scenario, observer);
        None
    }

    /// A completed launch's folder made from every tick's telemetry and the timeline's events,
    /// for a law whose launched run is its worked example rebuilt; `None` for laws whose
    /// folder holds the telemetry as it arrived.
    fn rebuild_launched(
        &self,
        scenario: &Scenario,
        samples: &[Sample],
        events: &[Event],
    ) -> Option<Result<Rebuilt, LawError>> {
        let _ = (scenario, samples, events);
        None
    }

    /// Why `flotilla replay` cannot recompute this law's run folders from their recordings,
    /// if it cannot (a worked example whose summary comes from its own computation).
    fn unreplayable(&self) -> Option<String> {
        None
    }

    /// The telemetry columns after `time`, `tick`, `agent`: by default the components of the
    /// state the agents publish, `xi_1 …` (what an information-only agent's row holds).
    fn columns(&self, _scenario: &Scenario) -> Vec<String> {
        let len = match self.processes() {
            Processes::Agents { state_len } => state_len,
            Processes::OneProcess { .. } => 0,
        };
        (1..=len).map(|c| format!("xi_{c}")).collect()
    }

    /// The body the 3D scene draws for each agent, if any.
    fn body(&self) -> Option<Body> {
        None
    }

    /// What a launched wall run is compared with the reference by.
    fn compared(&self) -> Compared;

    /// Its part of the run folder of a run of its agents.
    fn report(&self, run: &RunView<'_>) -> LawReport;

    /// What theory says, for `flotilla topology`.
    fn theory<'a>(&'a self, scenario: &'a Scenario) -> Theory<'a>;
}
