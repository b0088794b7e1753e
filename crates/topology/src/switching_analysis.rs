//! Switching topologies: the spanning-tree verdicts of a graph set and of its union, and the
//! union-over-window condition of Thm 3.4.1 (discrete) / Thm 3.4.2 (continuous), made
//! measurable on a realised [`Schedule`].
//!
//! The theorems ask for a sequence of contiguous, uniformly bounded windows whose unions each
//! have a spanning tree. Over a finite run this is measured greedily, tick by tick (a tick is
//! the atomic update of both the discrete law and the sampled continuous law the agents run):
//! a window starts where the previous one ended and closes at the first tick whose graph
//! completes a spanning tree in the union of the window's graphs. The run is then described by
//! the number of windows, the longest one, and the tail after the last complete window (whose
//! union, by construction, has no spanning tree).

use crate::equilibrium::check_initial;
use crate::error::AnalysisError;
use crate::graph::{Digraph, Edge};
use crate::schedule::Schedule;
use crate::spanning::SpanningVerdict;

/// The verdicts of Sec. 3.4 for a finite graph set Ḡ_s.
#[derive(Debug, Clone, PartialEq)]
pub struct SwitchingVerdict {
    /// Number of agents.
    pub agents: usize,
    /// Each graph's own verdict, in the set's order.
    pub graphs: Vec<SpanningVerdict>,
    /// The verdict for the union of all graphs (Sec. 3.2).
    pub union: SpanningVerdict,
    /// The leader (0-based): the union's only root. A single root is a component of its own
    /// with no link from the others, so it has no incoming link in any graph (Sec. 3.4.3,
    /// Fig. 3.12).
    pub leader: Option<usize>,
}

impl SwitchingVerdict {
    /// Analyses a graph set: each graph, the union, the leader.
    ///
    /// ```
    /// use topology::{Digraph, Edge, SwitchingVerdict};
    /// // Neither 1 → 2 nor 2 → 3 spans alone; together they make a line rooted at agent 1.
    /// let a = Digraph::new(3, [Edge { from: 0, to: 1, weight: 1.0 }]).unwrap();
    /// let b = Digraph::new(3, [Edge { from: 1, to: 2, weight: 1.0 }]).unwrap();
    /// let v = SwitchingVerdict::of(&[a, b]).unwrap();
    /// assert!(v.graphs.iter().all(|g| !g.has_spanning_tree));
    /// assert!(v.union.has_spanning_tree);
    /// assert_eq!(v.leader, Some(0));
    /// ```
    pub fn of(graphs: &[Digraph]) -> Result<Self, AnalysisError> {
        let first = graphs.first().ok_or(AnalysisError::NoGraphs)?;
        let union = Digraph::union(graphs)?.spanning_verdict();
        let leader = match union.roots.as_slice() {
            [only] => Some(*only),
            _ => None,
        };
        Ok(Self {
            agents: first.agents(),
            graphs: graphs.iter().map(Digraph::spanning_verdict).collect(),
            union,
            leader,
        })
    }

    /// The predicted common value when a leader exists: every agent converges to the leader's
    /// ξ(0), since the leader's own update has no neighbour (ξ̇ = 0, or `ξ[k+1] = ξ[k]`) and every
    /// window's union has a spanning tree, necessarily rooted at it. This presumes the windows
    /// condition holds ([`WindowCheck::frequently_enough`]). `Ok(None)` without a leader: the
    /// equilibrium of a switching set then depends on the switching sequence.
    ///
    /// ```
    /// use topology::{Digraph, Edge, SwitchingVerdict};
    /// let a = Digraph::new(3, [Edge { from: 0, to: 1, weight: 1.0 }]).unwrap();
    /// let b = Digraph::new(3, [Edge { from: 1, to: 2, weight: 1.0 }]).unwrap();
    /// let v = SwitchingVerdict::of(&[a, b]).unwrap();
    /// let initial = [vec![0.2], vec![0.4], vec![0.6]];
    /// assert_eq!(v.predicted(&initial).unwrap(), Some(vec![0.2]));
    /// ```
    pub fn predicted(&self, initial: &[Vec<f64>]) -> Result<Option<Vec<f64>>, AnalysisError> {
        check_initial(initial, self.agents)?;
        Ok(self.leader.map(|k| initial[k].clone()))
    }
}

/// A stretch of ticks `[start_tick, end_tick)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickSpan {
    /// First tick.
    pub start_tick: u64,
    /// First tick after the span.
    pub end_tick: u64,
}

impl TickSpan {
    /// Length in ticks.
    pub fn ticks(&self) -> u64 {
        self.end_tick - self.start_tick
    }
}

/// The union-over-window check of Thm 3.4.1/3.4.2 on a realised schedule (see the module
/// documentation for how windows are cut).
#[derive(Debug, Clone, PartialEq)]
pub struct WindowCheck {
    /// Tick length in seconds.
    pub dt: f64,
    /// Ticks analysed: `[0, total_ticks)`.
    pub total_ticks: u64,
    /// Number of complete windows (each a union with a spanning tree).
    pub windows: u64,
    /// The longest complete window (the first of equal length); `None` if there is none.
    pub longest: Option<TickSpan>,
    /// The ticks after the last complete window; their union has no spanning tree. `None` if
    /// the last window ends with the run.
    pub tail: Option<TickSpan>,
}

impl WindowCheck {
    /// Splits the realised `schedule` over `graphs` into windows (ticks of `dt` seconds).
    ///
    /// ```
    /// use topology::{Digraph, Edge, Schedule, Switching, WindowCheck};
    /// let a = Digraph::new(3, [Edge { from: 0, to: 1, weight: 1.0 }]).unwrap();
    /// let b = Digraph::new(3, [Edge { from: 1, to: 2, weight: 1.0 }]).unwrap();
    /// // a for 0.5 s, b for 0.5 s, … over 2 s at dt = 0.1 s.
    /// let s = Schedule::realise(&Switching::Cycle { dwell: vec![0.5] }, 2, 0.1, 20, 0);
    /// let check = WindowCheck::of(&[a, b], &s, 0.1).unwrap();
    /// // Windows [0, 6), [6, 11), [11, 16): each closes at the first tick that brings the
    /// // missing graph; ticks 16…19 hold only b.
    /// assert_eq!(check.windows, 3);
    /// assert!((check.longest_window_secs().unwrap() - 0.6).abs() < 1e-12);
    /// assert!((check.tail_secs() - 0.4).abs() < 1e-12);
    /// assert!(check.frequently_enough());
    /// ```
    pub fn of(graphs: &[Digraph], schedule: &Schedule, dt: f64) -> Result<Self, AnalysisError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(AnalysisError::BadStep { secs: dt });
        }
        let verdict = SwitchingVerdict::of(graphs)?;
        let n = verdict.agents;
        let total = schedule.total_ticks();
        let mut window = Accumulator::new(n);
        let mut window_start = 0;
        let mut windows = 0;
        let mut longest: Option<TickSpan> = None;
        let mut close = |span: TickSpan, count: u64, windows: &mut u64| {
            *windows += count;
            if longest.is_none_or(|l| span.ticks() > l.ticks()) {
                longest = Some(span);
            }
        };
        for (segment, end) in schedule.segments_with_end() {
            let (start, end) = (segment.start_tick, end.min(total));
            if start >= end {
                continue;
            }
            let graph = graphs
                .get(segment.graph)
                .ok_or(AnalysisError::GraphOutOfRange {
                    graph: segment.graph,
                    graphs: graphs.len(),
                })?;
            // Tick `start` adds this graph to the window.
            window.add(graph);
            if !window.has_spanning_tree() {
                continue;
            }
            close(
                TickSpan {
                    start_tick: window_start,
                    end_tick: start + 1,
                },
                1,
                &mut windows,
            );
            window = Accumulator::new(n);
            window_start = start + 1;
            if window_start == end {
                continue;
            }
            if verdict.graphs[segment.graph].has_spanning_tree {
                // Every further tick of the segment is a one-tick window of its own.
                close(
                    TickSpan {
                        start_tick: start + 1,
                        end_tick: start + 2,
                    },
                    end - window_start,
                    &mut windows,
                );
                window_start = end;
            } else {
                window.add(graph);
            }
        }
        let tail = (window_start < total).then_some(TickSpan {
            start_tick: window_start,
            end_tick: total,
        });
        Ok(Self {
            dt,
            total_ticks: total,
            windows,
            longest,
            tail,
        })
    }

    /// The longest complete window in seconds.
    pub fn longest_window_secs(&self) -> Option<f64> {
        self.longest.map(|w| w.ticks() as f64 * self.dt)
    }

    /// The time after the last complete window, in seconds (0 if none).
    pub fn tail_secs(&self) -> f64 {
        self.tail.map_or(0.0, |t| t.ticks() as f64 * self.dt)
    }

    /// The finite-horizon reading of "the union has a spanning tree frequently enough": at
    /// least one complete window, and a tail no longer than the longest window (a longer tail
    /// suggests the condition stopped holding; the theorems' second part says consensus then
    /// fails if it never holds again).
    pub fn frequently_enough(&self) -> bool {
        match self.longest {
            Some(l) => self.tail.is_none_or(|t| t.ticks() <= l.ticks()),
            None => false,
        }
    }
}

/// The union of the graphs seen so far in a window, as an edge set.
struct Accumulator {
    agents: usize,
    present: Vec<bool>,
}

impl Accumulator {
    fn new(agents: usize) -> Self {
        Self {
            agents,
            present: vec![false; agents * agents],
        }
    }

    fn add(&mut self, graph: &Digraph) {
        for e in graph.edges() {
            self.present[e.from * self.agents + e.to] = true;
        }
    }

    fn has_spanning_tree(&self) -> bool {
        let n = self.agents;
        let edges = (0..n * n).filter(|&k| self.present[k]).map(|k| Edge {
            from: k / n,
            to: k % n,
            weight: 1.0,
        });
        match Digraph::new(n, edges) {
            Ok(g) => g.has_spanning_tree(),
            // Invariant: the edges come from valid graphs on `n` agents, each once.
            Err(e) => unreachable!("the union of valid graphs is invalid: {e}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schedule::Switching;

    fn edge(from: usize, to: usize) -> Edge {
        Edge {
            from,
            to,
            weight: 1.0,
        }
    }

    /// A set like Fig. 3.9/3.10: five agents, no graph spanning on its own; the union spans
    /// with roots 1, 2, 3 (the cycle 1 → 2 → 3 → 1 feeding 4 and 5) and is not strongly
    /// connected.
    fn five_agent_set() -> Vec<Digraph> {
        vec![
            Digraph::new(5, [edge(2, 0)]).unwrap(),
            Digraph::new(5, [edge(0, 1), edge(1, 2)]).unwrap(),
            Digraph::new(5, [edge(1, 3)]).unwrap(),
            Digraph::new(5, [edge(3, 4)]).unwrap(),
            Digraph::new(5, [edge(2, 4)]).unwrap(),
        ]
    }

    #[test]
    fn the_union_spans_where_no_graph_does_and_the_leader_appears_without_its_input() {
        let set = five_agent_set();
        let v = SwitchingVerdict::of(&set).unwrap();
        assert!(
            v.graphs
                .iter()
                .all(|g| !g.has_spanning_tree && g.roots.is_empty())
        );
        assert_eq!(v.union.roots, vec![0, 1, 2]);
        assert_eq!(v.leader, None);
        let initial: Vec<Vec<f64>> = (1..=5).map(|i| vec![0.2 * i as f64]).collect();
        assert_eq!(v.predicted(&initial).unwrap(), None);
        // Without the link 3 → 1 (Fig. 3.12's Ḡ'_s), agent 1 leads and everyone follows ξ_1(0).
        let v = SwitchingVerdict::of(&set[1..]).unwrap();
        assert_eq!(v.union.roots, vec![0]);
        assert_eq!(v.leader, Some(0));
        assert!(set[1..].iter().all(|g| g.in_neighbours(0).is_empty()));
        assert_eq!(v.predicted(&initial).unwrap(), Some(vec![0.2]));
        assert!(v.predicted(&initial[1..]).is_err());
    }

    #[test]
    fn a_fixed_spanning_graph_gives_one_tick_windows_and_no_tail() {
        let g = [Digraph::ring(4, 1.0).unwrap()];
        let s = Schedule::realise(&Switching::Fixed, 1, 0.01, 100, 0);
        let check = WindowCheck::of(&g, &s, 0.01).unwrap();
        assert_eq!(check.windows, 100);
        assert_eq!(check.longest.unwrap().ticks(), 1);
        assert_eq!(check.tail, None);
        assert!(check.frequently_enough());
    }

    #[test]
    fn a_fixed_graph_without_spanning_tree_is_all_tail() {
        let g = [Digraph::new(3, [edge(0, 1)]).unwrap()];
        let s = Schedule::realise(&Switching::Fixed, 1, 0.1, 50, 0);
        let check = WindowCheck::of(&g, &s, 0.1).unwrap();
        assert_eq!((check.windows, check.longest), (0, None));
        assert!((check.tail_secs() - 5.0).abs() < 1e-12);
        assert!(!check.frequently_enough());
    }

    #[test]
    fn a_switch_to_a_partial_graph_for_good_shows_as_a_long_tail() {
        // Cycle through the five-agent set for 10 s, then only the first graph from 10 s on.
        let set = five_agent_set();
        let mut at: Vec<f64> = (0..20).map(|k| 0.5 * k as f64).collect();
        let mut sequence: Vec<usize> = (0..20).map(|k| k % 5).collect();
        at.push(10.0);
        sequence.push(0);
        let s = Schedule::realise(&Switching::Schedule { at, sequence }, 5, 0.1, 400, 0);
        let check = WindowCheck::of(&set, &s, 0.1).unwrap();
        assert!(check.windows >= 3, "{check:?}");
        assert!(check.longest_window_secs().unwrap() <= 2.5 + 1e-9);
        assert!(check.tail_secs() > 30.0 - 1e-9);
        assert!(!check.frequently_enough());
    }

    #[test]
    fn windows_tile_the_run_and_each_union_spans() {
        let set = five_agent_set();
        let s = Schedule::realise(
            &Switching::Random {
                dwell: vec![0.2, 0.5],
            },
            5,
            0.1,
            600,
            3,
        );
        let check = WindowCheck::of(&set, &s, 0.1).unwrap();
        // Recompute independently tick by tick.
        let mut start = 0;
        let mut count = 0;
        let mut union: Vec<Digraph> = Vec::new();
        for tick in 0..600 {
            union.push(set[s.graph_at(tick)].clone());
            if Digraph::union(&union).unwrap().has_spanning_tree() {
                count += 1;
                union.clear();
                start = tick + 1;
            }
        }
        assert_eq!(check.windows, count);
        assert_eq!(check.tail.map_or(600, |t| t.start_tick), start);
        assert!(check.windows > 0);
    }

    #[test]
    fn schedules_naming_missing_graphs_are_rejected() {
        let set = five_agent_set();
        let s = Schedule::realise(
            &Switching::Schedule {
                at: vec![0.0],
                sequence: vec![7],
            },
            5,
            0.1,
            10,
            0,
        );
        let e = WindowCheck::of(&set, &s, 0.1).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the schedule uses graph 8 but the set has 5 graphs"
        );
        assert!(WindowCheck::of(&set, &s, 0.0).is_err());
        assert_eq!(WindowCheck::of(&[], &s, 0.1), Err(AnalysisError::NoGraphs));
    }
}
