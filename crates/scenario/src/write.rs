//! The resolved scenario written back as TOML, every default filled in, in the file's schema:
//! the [`Scenario`] is turned into the file's own structs ([`crate::raw`]), which serialize.
//!
//! Parsing the output again gives an equal [`Scenario`]. A single graph is written as an
//! adjacency matrix (row = receiver) up to [`ADJACENCY_MAX_AGENTS`] agents and as an edge list
//! above; the graphs of a switching set are always edge lists. A list of rows of numbers (a
//! matrix, an edge list) is written one row per line.

use control::links::{Delay, LinkModel};
use topology::{Digraph, Switching};

use crate::model::{
    Agents, ConsensusLaw, Expect, Fault, FaultKind, Heal, Mode, Record, Run, Scenario, Scheme,
    Timing,
};
use crate::raw::{
    Count, EdgeWeight, Finite, Matrix, NoMore, NonNegative, NumberOr, OneOrList, Positive,
    Probability, RawClaims, RawConsensus, RawDelayRange, RawEdge, RawExpect, RawFault,
    RawFaultKind, RawGraph, RawHeal, RawLinks, RawMode, RawOverride, RawRecord, RawRun,
    RawScenario, RawScheme, RawSwitchMode, RawSwitching, RawTiming, RawTopology, S,
};

mod double_integrator;
mod formation;
mod study;
mod virtual_structure;

/// Largest N for which graphs are written as matrices rather than edge lists.
pub(crate) const ADJACENCY_MAX_AGENTS: usize = 10;

/// The first line of every resolved file.
const HEADER: &str = "# Resolved scenario: every default filled in (docs/SCENARIOS.md).\n";

impl Scenario {
    /// The scenario as TOML with every default filled in (what `flotilla validate` prints and
    /// the run folder keeps as `scenario.toml`). Parsing it again gives an equal scenario.
    ///
    /// ```
    /// use scenario::Scenario;
    /// let text = "name = \"pair\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let s = Scenario::from_toml_str(text, "pair.toml").unwrap();
    /// let resolved = s.to_resolved_toml();
    /// assert!(resolved.contains("dt = 0.01"));
    /// assert_eq!(Scenario::from_toml_str(&resolved, "resolved.toml").unwrap(), s);
    /// ```
    pub fn to_resolved_toml(&self) -> String {
        let raw = self.to_raw();
        let body = toml::to_string(&raw).unwrap_or_else(|e| {
            // Invariant: the raw tree holds only finite numbers, integers, strings, booleans,
            // lists and tables (absent keys are `None`, left out), all of which TOML holds.
            unreachable!("a resolved scenario does not serialize: {e}")
        });
        format!("{HEADER}{}", one_row_per_line(&body))
    }

    /// The scenario in the file's structs, every key given.
    fn to_raw(&self) -> RawScenario {
        let study = self.agents.study();
        // A study runs in one process: it has no graph, links, per-agent timing or [expect].
        let network = study.is_none();
        let (consensus, double_integrator, virtual_structure) = match &self.agents {
            Agents::Consensus {
                law: ConsensusLaw::SingleIntegrator(c),
                ..
            } => (Some(c), None, None),
            Agents::Consensus {
                law: ConsensusLaw::DoubleIntegrator(d),
                ..
            } => (None, Some(d), None),
            Agents::Consensus {
                law: ConsensusLaw::VirtualStructure(v),
                ..
            } => (None, None, Some(v)),
            Agents::Formation(_) | Agents::Study(_) => (None, None, None),
        };
        let formation = self.agents.formation();
        let mut raw = RawScenario {
            name: given(self.name.clone()),
            description: self.description.clone().map(spanned),
            run: given(run(&self.run)),
            topology: network.then(|| spanned(self.topology_raw())),
            links: network.then(|| spanned(links(&self.links))),
            timing: network.then(|| spanned(timing(&self.timing))),
            consensus: consensus.map(|c| spanned(consensus_raw(c))),
            double_integrator: double_integrator.map(|d| spanned(double_integrator::write(d))),
            virtual_structure: virtual_structure.map(|v| spanned(virtual_structure::write(v))),
            uavs: self.agents.uavs().map(|u| spanned(study::uavs(u))),
            study: study.map(|s| spanned(study::write(s))),
            fault: self.faults.iter().map(|f| spanned(fault(f))).collect(),
            expect: network.then(|| expect(&self.expect)).flatten(),
            record: given(record(&self.record)),
            claims: claims(&self.claims),
            ..Default::default()
        };
        if let Some(f) = formation {
            formation::write(&mut raw, f, self.run.dt);
        }
        raw
    }

    fn topology_raw(&self) -> RawTopology {
        let t = &self.topology;
        let mut raw = RawTopology {
            agents: given(Count::resolved(t.agents)),
            heal: given(match t.heal {
                Heal::Bypass => RawHeal::Bypass,
                Heal::None => RawHeal::None,
            }),
            ..Default::default()
        };
        match (&t.switching, t.graphs.as_slice()) {
            (Switching::Fixed, [g]) if g.agents() <= ADJACENCY_MAX_AGENTS => {
                raw.adjacency = Some(adjacency(g));
            }
            (Switching::Fixed, [g]) => raw.edges = Some(edges(g)),
            (switching, graphs) => {
                let set = graphs.iter().map(|g| {
                    spanned(RawGraph {
                        edges: Some(edges(g)),
                        ..Default::default()
                    })
                });
                raw.graphs = Some(spanned(set.collect()));
                raw.switching = switching_raw(switching).map(spanned);
            }
        }
        raw
    }
}

/// A value as the file's structs hold it (read values carry their span; written ones none).
pub(crate) fn spanned<T>(value: T) -> S<T> {
    S::new(0..0, value)
}

/// A key that is given.
pub(crate) fn given<T>(value: T) -> Option<S<T>> {
    Some(spanned(value))
}

/// A list of values, each as the file's structs hold it.
pub(crate) fn list<T>(values: impl IntoIterator<Item = T>) -> S<Vec<S<T>>> {
    spanned(values.into_iter().map(spanned).collect())
}

/// Finite numbers as a list.
pub(crate) fn finite_list(xs: &[f64]) -> S<Vec<S<Finite>>> {
    list(xs.iter().map(|&x| Finite::resolved(x)))
}

/// One number for all when every entry agrees, else the list.
pub(crate) fn one_or_list<T>(values: &[f64], wrap: impl Fn(f64) -> T) -> OneOrList<T> {
    match values.first() {
        Some(&first) if values.iter().all(|&v| v == first) => OneOrList::One(wrap(first)),
        _ => OneOrList::List(values.iter().map(|&v| spanned(wrap(v))).collect()),
    }
}

fn run(r: &Run) -> RawRun {
    RawRun {
        mode: given(match r.mode {
            Mode::Stepped => RawMode::Stepped,
            Mode::Wall => RawMode::Wall,
        }),
        dt: given(Positive::resolved(r.dt)),
        duration: given(Positive::resolved(r.duration)),
        seed: given(r.seed),
        time_scale: given(Positive::resolved(r.time_scale)),
    }
}

/// The adjacency matrix, row = receiver.
fn adjacency(g: &Digraph) -> Matrix {
    let n = g.agents();
    let row = |to: usize| {
        let weights = (0..n).map(|from| g.weight(from, to).unwrap_or(0.0));
        list(weights.map(NonNegative::resolved))
    };
    list((0..n).map(row).map(S::into_inner))
}

/// `edges = [[from, to, weight], …]`, 1-based.
fn edges(g: &Digraph) -> S<Vec<S<RawEdge>>> {
    list(g.edges().iter().map(|e| {
        RawEdge(
            spanned(e.from as i64 + 1),
            spanned(e.to as i64 + 1),
            spanned(EdgeWeight::resolved(e.weight)),
            NoMore,
        )
    }))
}

fn switching_raw(s: &Switching) -> Option<RawSwitching> {
    let (mode, dwell, at, sequence) = match s {
        Switching::Fixed => return None,
        Switching::Random { dwell } => (RawSwitchMode::Random, Some(dwell), None, None),
        Switching::Cycle { dwell } => (RawSwitchMode::Cycle, Some(dwell), None, None),
        Switching::Schedule { at, sequence } => {
            (RawSwitchMode::Schedule, None, Some(at), Some(sequence))
        }
    };
    Some(RawSwitching {
        mode: spanned(mode),
        dwell: dwell.map(|d| list(d.iter().map(|&x| Positive::resolved(x)))),
        at: at.map(|a| finite_list(a)),
        sequence: sequence.map(|q| list(q.iter().map(|&k| k as i64 + 1))),
    })
}

fn links(l: &crate::model::Links) -> RawLinks {
    let keys = |m: &LinkModel| {
        let delay = match m.delay {
            Delay::Fixed { secs } => NumberOr::Number(NonNegative::resolved(secs)),
            Delay::Uniform { min_secs, max_secs } => NumberOr::Other(RawDelayRange {
                min: spanned(NonNegative::resolved(min_secs)),
                max: spanned(NonNegative::resolved(max_secs)),
            }),
        };
        (
            given(Probability::resolved(m.dropout)),
            given(delay),
            given(NonNegative::resolved(m.jitter_secs)),
            given(NonNegative::resolved(m.noise_std)),
        )
    };
    let (dropout, delay, jitter, noise) = keys(&l.default);
    let overrides = l.overrides.iter().map(|(link, m)| {
        let (dropout, delay, jitter, noise) = keys(m);
        spanned(RawOverride {
            from: spanned(link.from as i64 + 1),
            to: spanned(link.to as i64 + 1),
            dropout,
            delay,
            jitter,
            noise,
        })
    });
    RawLinks {
        dropout,
        delay,
        jitter,
        noise,
        overrides: overrides.collect(),
    }
}

fn timing(t: &Timing) -> RawTiming {
    RawTiming {
        periods: given(one_or_list(&t.periods_secs, Positive::resolved)),
        start_offsets: given(one_or_list(&t.start_offsets_secs, Finite::resolved)),
    }
}

fn consensus_raw(c: &crate::model::Consensus) -> RawConsensus {
    let continuous = c.scheme == Scheme::Continuous;
    let entry = |row: &Vec<f64>| match row.as_slice() {
        [x] => OneOrList::One(Finite::resolved(*x)),
        _ => OneOrList::List(finite_list(row).into_inner()),
    };
    RawConsensus {
        scheme: given(if continuous {
            RawScheme::Continuous
        } else {
            RawScheme::Discrete
        }),
        gamma: continuous.then(|| spanned(Positive::resolved(c.gamma))),
        self_weight: (!continuous).then(|| spanned(Positive::resolved(c.self_weight))),
        initial: Some(list(c.initial.iter().map(entry))),
        input: c
            .input
            .as_ref()
            .map(|input| list(input.iter().map(|f| f.source().to_string()))),
        self_delay: c.self_delay.then(|| spanned(true)),
    }
}

/// `[claims]`, or none when the scenario lists none.
fn claims(checks: &[crate::claims::ClaimCheck]) -> Option<S<RawClaims>> {
    let keys = |held: bool| {
        let keys: Vec<String> = checks
            .iter()
            .filter(|c| c.held == held)
            .map(|c| c.id.key().to_string())
            .collect();
        (!keys.is_empty()).then(|| list(keys))
    };
    (!checks.is_empty()).then(|| {
        spanned(RawClaims {
            held: keys(true),
            not_held: keys(false),
        })
    })
}

fn fault(f: &Fault) -> RawFault {
    let (kind, agent) = match f.kind {
        FaultKind::Kill(a) => (RawFaultKind::Kill, Some(a)),
        FaultKind::Restart(a) => (RawFaultKind::Restart, Some(a)),
        FaultKind::KillSupervisor => (RawFaultKind::KillSupervisor, None),
        FaultKind::RestartSupervisor => (RawFaultKind::RestartSupervisor, None),
    };
    RawFault {
        kind: spanned(kind),
        agent: agent.map(|a| spanned(i64::from(a.get()))),
        at: spanned(Finite::resolved(f.at)),
    }
}

/// `[expect]`, or none when it checks nothing (the formation keys are added by
/// [`formation::write`]).
fn expect(e: &Expect) -> Option<S<RawExpect>> {
    let tolerance = |x: Option<f64>| x.map(|x| spanned(NonNegative::resolved(x)));
    let raw = RawExpect {
        consensus_within: tolerance(e.consensus_within),
        equilibrium_within: tolerance(e.equilibrium_within),
        disagreement_above: tolerance(e.disagreement_above),
        agents_alive: e.agents_alive.map(|k| spanned(k as i64)),
        detection_within: e
            .detection_within_secs
            .map(|x| spanned(Positive::resolved(x))),
        reference_within: tolerance(e.reference_within),
        ..Default::default()
    };
    (*e != Expect::default()).then(|| spanned(raw))
}

fn record(r: &Record) -> RawRecord {
    RawRecord {
        every: given(Count::resolved(
            usize::try_from(r.every).unwrap_or(usize::MAX),
        )),
        states: r.states.then(|| spanned(true)),
    }
}

/// `key = [[…], […]]` of numbers written one row per line, for matrices and edge lists.
fn one_row_per_line(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let rows = line.split_once(" = [[").and_then(|(key, rest)| {
            let inner = rest.strip_suffix("]]")?;
            let numeric = inner
                .chars()
                .all(|c| c.is_ascii_digit() || " .,-+e[]".contains(c));
            (numeric && !key.contains(['"', '{', '['])).then_some((key, inner))
        });
        match rows {
            Some((key, inner)) => {
                out.push_str(key);
                out.push_str(" = [\n");
                for row in inner.split("], [") {
                    out.push_str(&format!("  [{row}],\n"));
                }
                out.push_str("]\n");
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::one_row_per_line;

    #[test]
    fn lists_of_numeric_rows_get_one_row_per_line_and_nothing_else_changes() {
        let text = "adjacency = [[0.0, 1.5], [2.0, 0.0]]\nname = \"a = [[1]]\"\nx = [1.0, 2.0]\n";
        assert_eq!(
            one_row_per_line(text),
            "adjacency = [\n  [0.0, 1.5],\n  [2.0, 0.0],\n]\nname = \"a = [[1]]\"\nx = [1.0, 2.0]\n"
        );
        let parsed: toml::Table = toml::from_str(&one_row_per_line(text)).unwrap();
        assert_eq!(parsed, toml::from_str::<toml::Table>(text).unwrap());
    }
}
