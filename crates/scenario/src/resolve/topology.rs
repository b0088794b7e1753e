//! `[topology]`: one graph, or a set of graphs with a switching rule (Sec. 3.4), and healing.

use std::ops::Range;

use topology::{Digraph, Switching};

use super::{check, graph};
use crate::error::{ScenarioError, Source};
use crate::model::{Heal, Run, Topology};
use crate::raw::{RawHeal, RawSwitchMode, RawSwitching, RawTopology, S};

/// The most agents a scenario may have, whichever way it states N (`[topology] agents`, or the
/// rows of an agent section such as `consensus.initial`); the command line's agent ids and
/// counts (`--id`, `--external`, `certs make --agents`) share it. 10,000 is the largest N
/// measured on a 2-core machine (docs/PERFORMANCE.md, "Scale of the analysis and the
/// reference": `topology` in hundredths of a second, `simulate` of a 200-tick ring in about a
/// second, ten times the 1,000-agent figures). Whether a launch of N processes fits on a host
/// is a separate check, against that host's memory (`launch`'s resources).
pub const MAX_AGENTS: usize = 10_000;

/// The number of agents an agent section implies (e.g. the rows of `consensus.initial`),
/// used when `[topology]` gives neither a graph nor `agents`.
pub(crate) type AgentsHint = Option<usize>;

/// Resolves `[topology]`. Without a graph (no section, or a section without `adjacency`,
/// `kind`, `edges` or `graphs`), the agents listen to both ring neighbours
/// (kind = "bidirectional-ring", weight 1), on `agents` agents or else on as many as `hint`.
pub(crate) fn resolve(
    raw: Option<&S<RawTopology>>,
    hint: AgentsHint,
    run: &Run,
    src: &Source,
) -> Result<Topology, ScenarioError> {
    let Some(raw) = raw else {
        return default_ring(hint, 0..0, Heal::Bypass, src);
    };
    let t = raw.get_ref();
    let agents = match &t.agents {
        Some(v) => Some(at_most_max_agents(v.get_ref().get(), v.span(), src)?),
        None => None,
    };
    let heal = match t.heal.as_ref().map(|h| *h.get_ref()) {
        None | Some(RawHeal::Bypass) => Heal::Bypass,
        Some(RawHeal::None) => Heal::None,
    };
    let direct = t.graph_keys();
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

    let (graphs, switching) = match &t.graphs {
        Some(set) => {
            if let Some(span) = direct_given {
                return Err(src.error(
                    span,
                    "[topology] has `graphs` and a graph written directly: put every graph inside `graphs = [ … ]`",
                ));
            }
            let graphs = graph_set(set, agents, src)?;
            let switching = match &t.switching {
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
            if let Some(sw) = &t.switching {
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
                return default_ring(agents.or(hint), raw.span(), heal, src);
            }
            let n = agents.or(graph::implied_agents(&direct).map(|(n, _)| n));
            let g = graph::build(&direct, n, raw.span(), "[topology]", src)?;
            (vec![g], Switching::Fixed)
        }
    };
    let n = graphs[0].agents();
    Ok(Topology {
        agents: n,
        graphs,
        switching,
        heal,
    })
}

/// `n` agents, refused above [`MAX_AGENTS`] before anything of size `n` is built. Checked where
/// N is stated: `agents = N`, and the agent section's rows when they decide N. An `adjacency`
/// needs no check: a scenario text is at most [`crate::MAX_SCENARIO_BYTES`], and N×N entries of
/// at least two bytes each fit in it only for N < 1,500.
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
    heal: Heal,
    src: &Source,
) -> Result<Topology, ScenarioError> {
    let n = n
        .map(|n| at_most_max_agents(n as u64, span.clone(), src))
        .transpose()?;
    let Some(n) = n.filter(|&n| n > 0) else {
        return Err(src.error(
            span,
            "cannot tell the number of agents: give a graph in [topology] (e.g. kind = \"ring\", agents = 5) or the initial states (consensus.initial)",
        ));
    };
    let ring = Digraph::bidirectional_ring(n, 1.0)
        .map_err(|e| src.error(span.clone(), format!("default topology: {e}")))?;
    Ok(Topology {
        agents: n,
        graphs: vec![ring],
        switching: Switching::Fixed,
        heal,
    })
}

/// `graphs = [ … ]`: every graph on the same agents.
fn graph_set(
    set: &S<Vec<S<crate::raw::RawGraph>>>,
    agents: Option<usize>,
    src: &Source,
) -> Result<Vec<Digraph>, ScenarioError> {
    let entries = set.get_ref();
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
            .find_map(|(k, e)| graph::implied_agents(&e.get_ref().graph_keys()).map(|x| (k, x)))
    {
        n = Some(size);
        n_from = Some((k, span));
    }
    let mut graphs = Vec::with_capacity(entries.len());
    for (k, entry) in entries.iter().enumerate() {
        let keys = entry.get_ref().graph_keys();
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
    sw: &S<RawSwitching>,
    m: usize,
    run: &Run,
    src: &Source,
) -> Result<Switching, ScenarioError> {
    let s = sw.get_ref();
    let mode = *s.mode.get_ref();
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
        RawSwitchMode::Random | RawSwitchMode::Cycle => {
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
            if dwell.get_ref().is_empty() {
                return Err(src.error(
                    dwell.span(),
                    "dwell = [] is empty: expected at least one dwell time in seconds",
                ));
            }
            let mut times = Vec::with_capacity(dwell.get_ref().len());
            for v in dwell.get_ref() {
                let x = v.get_ref().get();
                check::whole_ticks(src, v.span(), x, run.dt, "the topology switches on ticks")?;
                times.push(x);
            }
            Ok(if mode == RawSwitchMode::Random {
                Switching::Random { dwell: times }
            } else {
                Switching::Cycle { dwell: times }
            })
        }
        RawSwitchMode::Schedule => {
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
            if at.get_ref().is_empty() {
                return Err(src.error(
                    at.span(),
                    "at = [] is empty: expected switch times starting with 0.0",
                ));
            }
            let mut times: Vec<f64> = Vec::with_capacity(at.get_ref().len());
            for (k, v) in at.get_ref().iter().enumerate() {
                let x = check::within_run(src, v.span(), v.get_ref().get(), run.duration)?;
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
                check::whole_ticks(src, v.span(), x, run.dt, "the topology switches on ticks")?;
                times.push(x);
            }
            if sequence.get_ref().len() != times.len() {
                return Err(src.error(
                    sequence.span(),
                    format!(
                        "sequence has {} entries but `at` has {}: give one graph per switch time",
                        sequence.get_ref().len(),
                        times.len()
                    ),
                ));
            }
            let mut order = Vec::with_capacity(times.len());
            for v in sequence.get_ref() {
                let g = *v.get_ref();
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
