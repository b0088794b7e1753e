//! The resolved scenario: every default filled in, every value validated, graphs built.
//!
//! This is what the reference simulator, the agents, the supervisor and the launcher consume.
//! It is produced only by [`crate::Scenario::from_toml_str`], so holding one means the file
//! was valid. Agent indices are 0-based here; the file and every message use 1…N.

use control::links::{LinkId, LinkModel};
use topology::{Digraph, Schedule, Switching};
use wire::AgentId;

use crate::formula::Formula;

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The scenario's name (`name = "…"`), used for run folders and the run id.
    pub name: String,
    /// Optional free text.
    pub description: Option<String>,
    /// `[run]`: time base, mode, seed.
    pub run: Run,
    /// `[topology]`: the graph or the switching set.
    pub topology: Topology,
    /// `[links]`: impairments per directed link.
    pub links: Links,
    /// `[timing]`: per-agent control periods and start offsets.
    pub timing: Timing,
    /// What the agents run.
    pub agents: Agents,
    /// `[[fault]]`: the fault schedule, sorted by time.
    pub faults: Vec<Fault>,
    /// `[expect]`: self-checks.
    pub expect: Expect,
    /// `[record]`: what the run folder keeps.
    pub record: Record,
    /// `[claims]`: the text's claims the run checks, each with the verdict the file states.
    pub claims: Vec<crate::claims::ClaimCheck>,
}

/// What the agents of a scenario run: exactly one kind, so that every consumer holds one
/// exhaustive `match` and the compiler names each place a new kind must be handled.
#[derive(Debug, Clone, PartialEq)]
#[expect(
    clippy::large_enum_variant,
    reason = "the consensus variant holds its UAV layer inline (`uavs: Option<UavTrail>`), the shape the other crates match on; a scenario holds one Agents"
)]
pub enum Agents {
    /// Information-only agents running a consensus law (chapter 3, or a law that extends it);
    /// with `[uavs]`, each also flies a fixed-wing UAV in trail on its state ξᵢ as the
    /// formation's clock (Sec. 5.2).
    Consensus {
        /// The consensus law.
        law: ConsensusLaw,
        /// `[uavs]`: the UAV layer, if any (`crate::uav_trail_model`).
        uavs: Option<crate::uav_trail_model::UavTrail>,
    },
    /// `[vehicle]`, `[formation]`, `[[pattern]]`, `[sequencer]`: spacecraft in formation
    /// (Sec. 4.2).
    Formation(Box<crate::formation_model::Formation>),
    /// `[study]`: one of the dissertation's worked examples (Sec. 4.3.3, 5.2.4, 5.3).
    Study(Box<crate::study_model::Study>),
}

/// The law information-only agents run: each is its own scenario section, and a new law is a
/// new variant (docs/EXTENDING.md).
#[derive(Debug, Clone, PartialEq)]
pub enum ConsensusLaw {
    /// `[consensus]`: the single-integrator laws (3.1), (3.3) and (3.7) of chapter 3.
    SingleIntegrator(Consensus),
    /// `[double_integrator]`: double-integrator consensus (`crate::double_integrator_model`).
    DoubleIntegrator(crate::double_integrator_model::DoubleIntegrator),
    /// `[virtual_structure]`: instantiations of the coordination vector on their own, Sec. 4.2.3's
    /// illustrative example (`crate::virtual_structure_model`).
    VirtualStructure(crate::virtual_structure_model::VirtualStructure),
}

impl ConsensusLaw {
    /// How many numbers each agent publishes.
    pub fn state_len(&self) -> usize {
        match self {
            ConsensusLaw::SingleIntegrator(c) => c.components(),
            ConsensusLaw::DoubleIntegrator(d) => 2 * d.components(),
            ConsensusLaw::VirtualStructure(_) => {
                control::virtual_structure::INSTANTIATION_STATE_LEN
            }
        }
    }
}

impl Agents {
    /// The chapter-3 consensus law, for `[consensus]` scenarios.
    pub fn consensus(&self) -> Option<&Consensus> {
        match self {
            Agents::Consensus {
                law: ConsensusLaw::SingleIntegrator(c),
                ..
            } => Some(c),
            Agents::Consensus {
                law: ConsensusLaw::DoubleIntegrator(_) | ConsensusLaw::VirtualStructure(_),
                ..
            }
            | Agents::Formation(_)
            | Agents::Study(_) => None,
        }
    }

    /// The UAV layer, for `[consensus]` scenarios with `[uavs]`.
    pub fn uavs(&self) -> Option<&crate::uav_trail_model::UavTrail> {
        match self {
            Agents::Consensus { uavs, .. } => uavs.as_ref(),
            Agents::Formation(_) | Agents::Study(_) => None,
        }
    }

    /// The spacecraft formation, for `[vehicle]` scenarios.
    pub fn formation(&self) -> Option<&crate::formation_model::Formation> {
        match self {
            Agents::Formation(f) => Some(f),
            Agents::Consensus { .. } | Agents::Study(_) => None,
        }
    }

    /// The worked example, for `[study]` scenarios.
    pub fn study(&self) -> Option<&crate::study_model::Study> {
        match self {
            Agents::Study(s) => Some(s),
            Agents::Consensus { .. } | Agents::Formation(_) => None,
        }
    }
}

/// `[run]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Stepped (reproducible, logical ticks) or wall (timers).
    pub mode: Mode,
    /// Seconds of simulated time per tick; > 0.
    pub dt: f64,
    /// Simulated seconds; > 0.
    pub duration: f64,
    /// Seed of every random decision of the run.
    pub seed: u64,
    /// Wall mode: simulated seconds per wall second; > 0.
    pub time_scale: f64,
}

impl Run {
    /// Number of ticks K = round(duration / dt); ticks run 0…K.
    pub fn ticks(&self) -> u64 {
        (self.duration / self.dt).round() as u64
    }
}

impl Scenario {
    /// The uniform link delay in whole ticks (`[links] delay = d·dt` on every link, no jitter),
    /// rounded as the reception rule rounds it; `None` when delays are random or differ.
    ///
    /// ```
    /// let text = "name = \"s\"\n[run]\ndt = 0.01\nduration = 1.0\n[links]\ndelay = 0.03\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let s = scenario::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// assert_eq!(s.uniform_delay_ticks(), Some(3));
    /// ```
    pub fn uniform_delay_ticks(&self) -> Option<u64> {
        let secs = self.links.uniform_fixed_delay_secs()?;
        Some((secs / self.run.dt).round().max(0.0) as u64)
    }
}

/// The clock of a run (docs/PROTOCOL.md §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Logical ticks; exactly reproducible.
    Stepped,
    /// Each agent on its own timer.
    Wall,
}

/// `[topology]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Number of agents N.
    pub agents: usize,
    /// The graph set Ḡ_s; one graph for a fixed topology.
    pub graphs: Vec<Digraph>,
    /// How the active graph changes.
    pub switching: Switching,
    /// What happens to the graph when an agent dies.
    pub heal: Heal,
}

impl Topology {
    /// The realised switching schedule of a run.
    pub fn schedule(&self, run: &Run) -> Schedule {
        Schedule::realise(
            &self.switching,
            self.graphs.len(),
            run.dt,
            run.ticks(),
            run.seed,
        )
    }

    /// Whether more than one graph may be active during the run.
    pub fn is_switching(&self) -> bool {
        !matches!(self.switching, Switching::Fixed)
    }

    /// Every link any graph of the set has, as one graph (the union of Sec. 3.2).
    pub fn union(&self) -> Digraph {
        match Digraph::union(&self.graphs) {
            Ok(g) => g,
            // Invariant: validation built every graph on `agents` agents.
            Err(e) => unreachable!("graphs of one scenario have different sizes: {e}"),
        }
    }

    /// The leader of a leader-following set (Sec. 3.4.3): the one agent that no graph of the
    /// set has a link into, provided every other agent is reachable from it in the union (so
    /// the union has a spanning tree rooted at it). Consensus then converges to the leader's
    /// ξ(0), which is the predicted equilibrium of a switching set. 0-based.
    pub fn leader(&self) -> Option<usize> {
        let union = self.union();
        match union.roots().as_slice() {
            // A root without in-links is the only root: nothing can reach it.
            &[root] if union.in_neighbours(root).is_empty() => Some(root),
            _ => None,
        }
    }
}

/// The healing rule applied when agents die (docs/PROTOCOL.md §9.4): by default a ring heals
/// by joining the two neighbours of the dead agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heal {
    /// [`Digraph::bypassing`]: link each dead agent's live senders to its live receivers.
    Bypass,
    /// Leave the graph as it is, minus the dead agents' links.
    None,
}

/// `[links]`: a default model and per-link overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct Links {
    /// Applies to every link without an override.
    pub default: LinkModel,
    /// `[[links.override]]`, 0-based links.
    pub overrides: Vec<(LinkId, LinkModel)>,
}

impl Links {
    /// The model of one directed link.
    pub fn model(&self, link: LinkId) -> &LinkModel {
        self.overrides
            .iter()
            .find(|(l, _)| *l == link)
            .map_or(&self.default, |(_, m)| m)
    }

    /// The delay in seconds when every link has the same fixed delay and no jitter (dropout
    /// and noise may differ); `None` when a delay is random or differs between links.
    ///
    /// ```
    /// let text = "name = \"s\"\n[run]\nduration = 1.0\n[links]\ndelay = 0.03\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let s = scenario::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// assert_eq!(s.links.uniform_fixed_delay_secs(), Some(0.03));
    /// ```
    pub fn uniform_fixed_delay_secs(&self) -> Option<f64> {
        let fixed = |m: &LinkModel| match m.delay {
            control::links::Delay::Fixed { secs } if m.jitter_secs == 0.0 => Some(secs),
            _ => None,
        };
        let secs = fixed(&self.default)?;
        self.overrides
            .iter()
            .all(|(_, m)| fixed(m) == Some(secs))
            .then_some(secs)
    }
}

/// `[timing]`: when each agent runs its control update.
///
/// Stepped mode: every period and offset is a whole number of ticks (validated), and agent i
/// updates at the ticks k = o_i/dt + m·P_i/dt (m = 0, 1, …), holding its value in between.
/// Wall mode: agent i's timer fires every P_i simulated seconds from o_i on. The step h of the
/// sampled continuous law is P_i. Defaults: P_i = dt, o_i = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    /// Control period P_i of each agent, seconds (default `run.dt`).
    pub periods_secs: Vec<f64>,
    /// Start offset o_i of each agent, seconds after the common start (default 0).
    pub start_offsets_secs: Vec<f64>,
}

/// `[consensus]`: information-only agents of chapter 3.
#[derive(Debug, Clone, PartialEq)]
pub struct Consensus {
    /// (3.3) sampled, or (3.1).
    pub scheme: Scheme,
    /// γ of Sec. 3.3.1 (C replaced by γC); continuous scheme only.
    pub gamma: f64,
    /// α_ii of (3.1); discrete scheme only.
    pub self_weight: f64,
    /// ξ_i(0) per agent; every row has the same length p ≥ 1.
    pub initial: Vec<Vec<f64>>,
    /// The common input u(t) of (3.7), one formula per component, or none.
    pub input: Option<Vec<Formula>>,
    /// With a uniform link delay of d ticks: whether the agent also uses its own value d ticks
    /// old, ξ_i[k+1] = ξ_i[k] + hγ Σ_j σ_ij (ξ_j[k−d] − ξ_i[k−d]) (Olfati-Saber and Murray,
    /// IEEE TAC 2004), instead of its current one (`false`, the default). Validated to come
    /// with the continuous scheme, the stepped clock and one fixed delay on every link.
    pub self_delay: bool,
}

impl Consensus {
    /// Dimension p of each information state.
    pub fn components(&self) -> usize {
        self.initial.first().map_or(0, Vec::len)
    }

    /// u(t) evaluated at `t`, written into `out` (zeros without an input).
    pub fn input_at(&self, t: f64, out: &mut [f64]) {
        match &self.input {
            Some(formulas) => {
                for (o, f) in out.iter_mut().zip(formulas) {
                    *o = f.eval(t);
                }
            }
            None => out.fill(0.0),
        }
    }
}

/// Which consensus law the agents run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// (3.3), or (3.7) with an input, sampled at the tick.
    Continuous,
    /// (3.1).
    Discrete,
}

/// One `[[fault]]` entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// What happens.
    pub kind: FaultKind,
    /// Simulated time in seconds.
    pub at: f64,
}

/// What a fault does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// SIGKILL the agent.
    Kill(AgentId),
    /// Start the agent again.
    Restart(AgentId),
    /// SIGKILL the supervisor.
    KillSupervisor,
    /// Start the supervisor again.
    RestartSupervisor,
}

/// `[expect]`: self-checks; a failed one makes the run exit 1. Absent keys are not checked.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Expect {
    /// Max disagreement at the end must be ≤ this.
    pub consensus_within: Option<f64>,
    /// ‖final − predicted‖_∞ must be ≤ this (needs a prediction).
    pub equilibrium_within: Option<f64>,
    /// Max disagreement at the end must be ≥ this (showing non-consensus).
    pub disagreement_above: Option<f64>,
    /// Number of live agents at the end.
    pub agents_alive: Option<usize>,
    /// Every kill must be detected within this many seconds.
    pub detection_within_secs: Option<f64>,
    /// Launched wall-mode runs: every vehicle's trajectory (its position; ξ for
    /// information-only agents) within this distance of the reference's at every recorded
    /// tick.
    pub reference_within: Option<f64>,
}

/// `[record]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Keep one telemetry row per agent every this many ticks (≥ 1); which other ticks get a
    /// row is the telemetry rule of docs/PROTOCOL.md §9.1.
    pub every: u64,
    /// `launch` also records every `State` message its recorder receives in `run.mcap`
    /// (channel `/flotilla/states`).
    pub states: bool,
}
