//! The resolved scenario: every default filled in, every value validated, graphs built.
//!
//! This is what the reference simulator, the agents, the supervisor and the launcher consume.
//! It is produced only by [`crate::Scenario::from_toml_str`], so holding one means the file
//! was valid. Agent indices are 0-based here; the file and every message use 1…N.

use control::links::{LinkId, LinkModel};
use topology::{Digraph, Schedule, Switching};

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
    /// `[timing]`: per-agent control periods and start offsets (wall mode).
    pub timing: Timing,
    /// `[consensus]`: present for information-only scenarios (chapter 3).
    pub consensus: Option<Consensus>,
    /// `[uavs]`: with `[consensus]`, a fixed-wing UAV on every agent flown in trail on the
    /// agents' clock ξᵢ (Sec. 5.2 trackers; `crate::uav_trail_model`).
    pub uavs: Option<crate::uav_trail_model::UavTrail>,
    /// `[study]`: present for the single-process worked examples (Sec. 4.3.3, 5.2.4, 5.3).
    pub study: Option<crate::study_model::Study>,
    /// `[vehicle]`, `[formation]`, `[[pattern]]`, `[sequencer]`: spacecraft in formation (Sec. 4.2).
    pub formation: Option<crate::formation_model::Formation>,
    /// `[[fault]]`: the fault schedule, sorted by time.
    pub faults: Vec<Fault>,
    /// `[expect]`: self-checks.
    pub expect: Expect,
    /// `[record]`: what the run folder keeps.
    pub record: Record,
}

impl Scenario {
    /// The ticks at which faults happen (k = round(at/dt)), where every stepped agent holds.
    pub fn fault_ticks(&self) -> std::collections::BTreeSet<u64> {
        self.faults
            .iter()
            .map(|f| (f.at / self.run.dt).round() as u64)
            .collect()
    }

    /// Whether the supervisor is alive at `tick` under the fault schedule: faults at a tick take
    /// effect at that tick, before the supervisor's check of that tick (docs/PROTOCOL.md §9).
    pub fn supervisor_alive_at(&self, tick: u64) -> bool {
        let mut alive = true;
        for f in &self.faults {
            if (f.at / self.run.dt).round() as u64 > tick {
                continue;
            }
            match f.kind {
                FaultKind::KillSupervisor => alive = false,
                FaultKind::RestartSupervisor => alive = true,
                FaultKind::Kill(_) | FaultKind::Restart(_) => {}
            }
        }
        alive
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

/// The clock of a run (BRIEF §2).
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

/// The healing rule applied when agents die (BRIEF §2: "a ring heals by joining its two
/// neighbours").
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
    /// SIGKILL agent (0-based).
    Kill(usize),
    /// Start agent (0-based) again.
    Restart(usize),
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
}

/// `[record]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Keep one telemetry row per agent every this many control updates (≥ 1). The last
    /// update is always kept.
    pub every: u64,
}
