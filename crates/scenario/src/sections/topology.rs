//! `[topology]`: one graph, or a set of graphs with a switching rule (Sec. 3.4), and healing.

use std::ops::Range;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use topology::{Digraph, Schedule, Switching};

use super::graph::{self, Edge, Graph, GraphKeys, GraphKind, Matrix};
use super::run::Run;
use crate::at::At;
use crate::check;
use crate::error::{ScenarioError, Source};
use crate::value::{Count, Finite, Positive};

/// The most agents a scenario may have: what this machine kind runs and analyses in a working
/// session (docs/PERFORMANCE.md: a 10,000-agent ring simulates in about a second and its
/// topology is analysed in hundredths of one). Refused before anything of size N is built;
/// whether a launch of N processes fits on a host is the launcher's check against its memory.
pub const MAX_AGENTS: usize = 10_000;

/// `[topology]`: who listens to whom. One graph written directly (`adjacency`, `kind` or
/// `edges`), or a set of them in `graphs` with a `switching` rule. Without any graph the agents
/// listen to both ring neighbours (kind = "bidirectional-ring", weight 1).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Topology {
    /// The number of agents, at least 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agents: Option<At<Count>>,
    /// A weight σ_ij (0 = no link): the adjacency matrix, row i the links into agent i.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adjacency: Option<Matrix>,
    /// A graph by its shape: "ring", "bidirectional-ring", "line", "star" or "complete".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<At<GraphKind>>,
    /// The weight of every link of the graph.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<At<Positive>>,
    /// Whether a "line" or "star" has its links both ways.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bidirectional: Option<At<bool>>,
    /// The graph as directed links [from, to, weight]: `to` listens to `from` (1-based).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<At<Vec<At<Edge>>>>,
    /// A set of graphs Ḡ_s, each with the graph keys above, for a switching topology.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub graphs: Option<At<Vec<At<Graph>>>>,
    /// How the graph in force changes among `graphs`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switching: Option<At<SwitchingRule>>,
    /// What happens to the graph when an agent dies: "bypass" joins its senders to its
    /// receivers, "none" leaves the graph without its links.
    #[serde(default)]
    pub heal: Heal,
    #[serde(skip)]
    built: Built,
}

/// What a topology's keys describe, built once when the scenario is read.
#[derive(Debug, Clone, PartialEq)]
struct Built {
    agents: usize,
    graphs: Vec<Digraph>,
    switching: Switching,
}

impl Default for Built {
    fn default() -> Self {
        Self {
            agents: 0,
            graphs: Vec::new(),
            switching: Switching::Fixed,
        }
    }
}

/// `switching = { mode = …, … }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SwitchingRule {
    /// How the next graph is chosen: "random", "cycle" or "schedule".
    pub mode: At<SwitchMode>,
    /// A dwell time in seconds ("random" draws from these, "cycle" cycles them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dwell: Option<At<Vec<At<Positive>>>>,
    /// A switch time in seconds ("schedule", starting at 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<At<Vec<At<Finite>>>>,
    /// The graph in force from each switch time on, 1-based ("schedule").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequence: Option<At<Vec<At<i64>>>>,
}

/// `mode = "random" | "cycle" | "schedule"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SwitchMode {
    /// Each segment's graph and dwell time drawn at random (Thm 3.4.2's dwell-time model).
    Random,
    /// Graphs 1, 2, …, M, 1, … in order, the dwell times cycled.
    Cycle,
    /// Graph `sequence[k]` from `at[k]` seconds on.
    Schedule,
}

impl SwitchMode {
    /// The name as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            SwitchMode::Random => "random",
            SwitchMode::Cycle => "cycle",
            SwitchMode::Schedule => "schedule",
        }
    }
}

/// The healing rule applied when agents die (docs/PROTOCOL.md §9.4): by default a ring heals
/// by joining the two neighbours of the dead agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Heal {
    /// [`Digraph::bypassing`]: link each dead agent's live senders to its live receivers.
    #[default]
    Bypass,
    /// Leave the graph as it is, minus the dead agents' links.
    None,
}

impl Topology {
    /// The graph keys written directly in `[topology]`.
    fn graph_keys(&self) -> GraphKeys<'_> {
        GraphKeys {
            adjacency: self.adjacency.as_ref(),
            kind: self.kind.as_ref(),
            weight: self.weight.as_ref(),
            bidirectional: self.bidirectional.as_ref(),
            edges: self.edges.as_ref(),
        }
    }

    /// Number of agents N.
    pub fn agents(&self) -> usize {
        self.built.agents
    }

    /// The graph set Ḡ_s; one graph for a fixed topology.
    pub fn graphs(&self) -> &[Digraph] {
        &self.built.graphs
    }

    /// How the active graph changes.
    pub fn switching(&self) -> &Switching {
        &self.built.switching
    }

    /// The realised switching schedule of a run.
    pub fn schedule(&self, run: &Run) -> Schedule {
        Schedule::realise(
            self.switching(),
            self.graphs().len(),
            run.dt(),
            run.ticks(),
            run.seed,
        )
    }

    /// Whether more than one graph may be active during the run.
    pub fn is_switching(&self) -> bool {
        !matches!(self.switching(), Switching::Fixed)
    }

    /// Every link any graph of the set has, as one graph (the union of Sec. 3.2).
    pub fn union(&self) -> Digraph {
        match Digraph::union(self.graphs()) {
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

    /// Builds the graphs of `[topology]` (absent: the default ring) and fills in `agents` and
    /// the default graph. `hint` is the number of agents the law's section implies, `span`
    /// where the section is written.
    pub(crate) fn resolve(
        mut self,
        span: Range<usize>,
        hint: Option<usize>,
        run: &Run,
        src: &Source,
    ) -> Result<Self, ScenarioError> {
        let agents = match &self.agents {
            Some(v) => Some(at_most_max_agents(v.get(), v.span(), src)?),
            None => None,
        };
        let hint = hint
            .map(|n| at_most_max_agents(n as u64, span.clone(), src))
            .transpose()?;
        let direct = self.graph_keys();
        let direct_given = [
            direct.adjacency.map(|v| v.span()),
            direct.kind.map(|v| v.span()),
            direct.edges.map(|v| v.span()),
            direct.weight.map(|v| v.span()),
            direct.bidirectional.map(|v| v.span()),
        ]
        .into_iter()
        .flatten()
        .next();
        let (graphs, switching) = match &self.graphs {
            Some(set) => {
                if let Some(span) = direct_given {
                    return Err(src.error(
                        span,
                        "[topology] has `graphs` and a graph written directly: put every graph inside `graphs = [ … ]`",
                    ));
                }
                let graphs = graph_set(set, agents, src)?;
                let switching = match &self.switching {
                    Some(sw) => switching(sw, graphs.len(), run, src)?,
                    None if graphs.len() == 1 => Switching::Fixed,
                    None => {
                        return Err(src.error(
                            set.span(),
                            format!(
                                "a set of {} graphs needs a switching rule: add switching = {{ mode = \"random\", dwell = [seconds, …] }} (or \"cycle\", or mode = \"schedule\" with `at` and `sequence`)",
                                graphs.len()
                            ),
                        ));
                    }
                };
                (graphs, switching)
            }
            None => {
                if let Some(sw) = &self.switching {
                    return Err(src.error(
                        sw.span(),
                        "`switching` needs a set of graphs: write graphs = [ { … }, { … } ] in [topology]",
                    ));
                }
                if direct.adjacency.is_none() && direct.kind.is_none() && direct.edges.is_none() {
                    let stray = direct
                        .weight
                        .map(|v| v.span())
                        .or(direct.bidirectional.map(|v| v.span()));
                    if let Some(span) = stray {
                        return Err(src.error(
                            span,
                            "`weight` and `bidirectional` apply to `kind = …` only: add e.g. kind = \"ring\"",
                        ));
                    }
                    let ring = default_ring(agents.or(hint), span, src)?;
                    self.kind = Some(At::unwritten(GraphKind::BidirectionalRing));
                    (vec![ring], Switching::Fixed)
                } else {
                    let n = agents.or(graph::implied_agents(&direct).map(|(n, _)| n));
                    let g = graph::build(&direct, n, span, "[topology]", src)?;
                    (vec![g], Switching::Fixed)
                }
            }
        };
        let n = graphs[0].agents();
        self.agents = Some(At::new(
            self.agents.as_ref().map_or(0..0, At::span),
            Count::known(n),
        ));
        self.built = Built {
            agents: n,
            graphs,
            switching,
        };
        Ok(self)
    }
}

/// `n` agents, refused above [`MAX_AGENTS`] before anything of size `n` is built. Checked where
/// N is stated: `agents = N`, and the law's rows when they decide N. An `adjacency` needs no
/// check: a scenario text is at most [`crate::MAX_SCENARIO_BYTES`], and N×N entries of at least
/// two bytes each fit in it only for N < 1,500.
fn at_most_max_agents(n: u64, span: Range<usize>, src: &Source) -> Result<usize, ScenarioError> {
    match usize::try_from(n) {
        Ok(n) if n <= MAX_AGENTS => Ok(n),
        _ => Err(src.error(
            span,
            format!(
                "{n} agents are more than the {MAX_AGENTS} a scenario may have (scenario::MAX_AGENTS): use fewer agents"
            ),
        )),
    }
}

/// The default graph: a bidirectional ring with weight 1 on `n` agents.
fn default_ring(
    n: Option<usize>,
    span: Range<usize>,
    src: &Source,
) -> Result<Digraph, ScenarioError> {
    let Some(n) = n.filter(|&n| n > 0) else {
        return Err(src.error(
            span,
            "cannot tell the number of agents: give a graph in [topology] (e.g. kind = \"ring\", agents = 5) or the initial states (consensus.initial)",
        ));
    };
    Digraph::bidirectional_ring(n, 1.0)
        .map_err(|e| src.error(span.clone(), format!("default topology: {e}")))
}

/// `graphs = [ … ]`: every graph on the same agents.
fn graph_set(
    set: &At<Vec<At<Graph>>>,
    agents: Option<usize>,
    src: &Source,
) -> Result<Vec<Digraph>, ScenarioError> {
    let entries: &Vec<At<Graph>> = set;
    if entries.is_empty() {
        return Err(src.error(
            set.span(),
            "graphs = [] is empty: expected at least one graph { … }",
        ));
    }
    // N: `agents`, or else the first adjacency's size.
    let mut n = agents;
    let mut n_from: Option<(usize, Range<usize>)> = None;
    if n.is_none()
        && let Some((k, (size, span))) = entries
            .iter()
            .enumerate()
            .find_map(|(k, e)| graph::implied_agents(&e.graph_keys()).map(|x| (k, x)))
    {
        n = Some(size);
        n_from = Some((k, span));
    }
    let mut graphs = Vec::with_capacity(entries.len());
    for (k, entry) in entries.iter().enumerate() {
        let keys = entry.graph_keys();
        if let (Some((first, _)), Some((size, span))) = (&n_from, graph::implied_agents(&keys)) {
            let expected = n.unwrap_or(size);
            if size != expected {
                return Err(src.error(
                    span,
                    format!(
                        "graph {} has {size} agents but graph {} has {expected}: every graph of the set must be on the same agents",
                        k + 1,
                        first + 1
                    ),
                ));
            }
        }
        let label = format!("graph {} of `graphs`", k + 1);
        graphs.push(graph::build(&keys, n, entry.span(), &label, src)?);
    }
    Ok(graphs)
}

/// `switching = { … }` for a set of `m` graphs.
fn switching(
    sw: &At<SwitchingRule>,
    m: usize,
    run: &Run,
    src: &Source,
) -> Result<Switching, ScenarioError> {
    let s: &SwitchingRule = sw;
    let mode = *s.mode;
    let misplaced = |span: Range<usize>, key: &str, belongs: &str| {
        src.error(
            span,
            format!(
                "`{key}` belongs to {belongs}, not to mode = \"{}\"",
                mode.name()
            ),
        )
    };
    match mode {
        SwitchMode::Random | SwitchMode::Cycle => {
            if let Some(at) = &s.at {
                return Err(misplaced(at.span(), "at", "mode = \"schedule\""));
            }
            if let Some(seq) = &s.sequence {
                return Err(misplaced(seq.span(), "sequence", "mode = \"schedule\""));
            }
            let Some(dwell) = &s.dwell else {
                return Err(src.error(
                    sw.span(),
                    format!("mode = \"{}\" needs `dwell = [seconds, …]`: the dwell times between switches", mode.name()),
                ));
            };
            if dwell.is_empty() {
                return Err(src.error(
                    dwell.span(),
                    "dwell = [] is empty: expected at least one dwell time in seconds",
                ));
            }
            let mut times = Vec::with_capacity(dwell.len());
            for v in dwell.iter() {
                let x = v.get();
                check::whole_ticks(src, v.span(), x, run.dt(), "the topology switches on ticks")?;
                times.push(x);
            }
            Ok(if mode == SwitchMode::Random {
                Switching::Random { dwell: times }
            } else {
                Switching::Cycle { dwell: times }
            })
        }
        SwitchMode::Schedule => {
            if let Some(dwell) = &s.dwell {
                return Err(misplaced(
                    dwell.span(),
                    "dwell",
                    "mode = \"random\" or \"cycle\"",
                ));
            }
            let (Some(at), Some(sequence)) = (&s.at, &s.sequence) else {
                return Err(src.error(
                    sw.span(),
                    "mode = \"schedule\" needs `at = [seconds, …]` (starting at 0) and `sequence = [graph, …]` (1-based, one per time)",
                ));
            };
            if at.is_empty() {
                return Err(src.error(
                    at.span(),
                    "at = [] is empty: expected switch times starting with 0.0",
                ));
            }
            let mut times: Vec<f64> = Vec::with_capacity(at.len());
            for (k, v) in at.iter().enumerate() {
                let x = check::within_run(src, v.span(), v.get(), run.duration())?;
                if k == 0 && x != 0.0 {
                    return Err(src.error(v.span(), format!("at = [{x}, …] must start at 0.0: the first graph is active from the start")));
                }
                if let Some(&prev) = times.last()
                    && x <= prev
                {
                    return Err(src.error(
                        v.span(),
                        format!(
                            "at: {x} s follows {prev} s: switch times must be strictly increasing"
                        ),
                    ));
                }
                check::whole_ticks(src, v.span(), x, run.dt(), "the topology switches on ticks")?;
                times.push(x);
            }
            if sequence.len() != times.len() {
                return Err(src.error(
                    sequence.span(),
                    format!(
                        "sequence has {} entries but `at` has {}: give one graph per switch time",
                        sequence.len(),
                        times.len()
                    ),
                ));
            }
            let mut order = Vec::with_capacity(times.len());
            for v in sequence.iter() {
                let g = **v;
                if g < 1 || g as u64 > m as u64 {
                    return Err(src.error(
                        v.span(),
                        format!("sequence entry {g} is not a graph of the set: expected a 1-based index in 1…{m}"),
                    ));
                }
                order.push(g as usize - 1);
            }
            Ok(Switching::Schedule {
                at: times,
                sequence: order,
            })
        }
    }
}
