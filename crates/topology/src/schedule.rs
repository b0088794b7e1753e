//! Switching schedules for dynamically changing interaction topologies (Sec. 3.4).
//!
//! A schedule says which graph of a finite set Ḡ_s is active at each tick. All schedules are
//! pure functions of their parameters and the run's seed, so every agent process computes the
//! same sequence on its own. Switch times are rounded to whole ticks of the run's `dt`: the
//! dissertation's dwell times τ_i of (3.9) are then multiples of `dt`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// How the active graph changes over time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Switching {
    /// One graph for the whole run (Sec. 3.3).
    Fixed,
    /// Graph `sequence[k]` (0-based) from time `at[k]` seconds until `at[k + 1]`.
    Schedule {
        /// Switch times in seconds, starting at 0 and increasing.
        at: Vec<f64>,
        /// 0-based graph indices, as many as `at`.
        sequence: Vec<usize>,
    },
    /// Graphs 1, 2, …, M, 1, 2, … in order; the k-th dwell is `dwell[k mod len]` seconds.
    Cycle {
        /// Dwell times in seconds, cycled.
        dwell: Vec<f64>,
    },
    /// Each segment's graph drawn uniformly from the set and its dwell time uniformly from the
    /// finite set `dwell` (the dwell-time model of Thm 3.4.2), seeded by the run's seed.
    Random {
        /// The finite set τ̄ of dwell times in seconds.
        dwell: Vec<f64>,
    },
}

/// One stretch of constant topology: graph `graph` from tick `start_tick` on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Segment {
    /// First tick of the segment.
    pub start_tick: u64,
    /// 0-based index into the graph set.
    pub graph: usize,
}

/// The realised sequence of graphs over a run, in ticks.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Schedule {
    segments: Vec<Segment>,
    total_ticks: u64,
}

/// The stream id that separates switching draws from every other seeded draw of a run.
const SWITCHING_STREAM: u64 = 0x5357_4954_4348; // "SWITCH"

impl Schedule {
    /// Realises `switching` over `total_ticks` ticks of `dt` seconds for a set of `graphs`
    /// graphs. Times are rounded to the nearest tick; a dwell shorter than one tick counts as
    /// one tick so that a schedule always advances. A [`Switching::Schedule`] that does not start
    /// at time 0 is preceded by graph 0 (1 to a user); switch times that round to the same tick
    /// keep the last graph given. The times are expected in increasing order (scenario
    /// validation checks this).
    ///
    /// ```
    /// use topology::{Schedule, Switching};
    /// let s = Schedule::realise(&Switching::Cycle { dwell: vec![0.5] }, 3, 0.1, 20, 7);
    /// assert_eq!(s.graph_at(0), 0);
    /// assert_eq!(s.graph_at(5), 1);
    /// assert_eq!(s.graph_at(15), 0);
    /// ```
    pub fn realise(
        switching: &Switching,
        graphs: usize,
        dt: f64,
        total_ticks: u64,
        seed: u64,
    ) -> Self {
        let ticks_of = |secs: f64| ((secs / dt).round().max(0.0)) as u64;
        let mut segments = Vec::new();
        match switching {
            Switching::Fixed => segments.push(Segment {
                start_tick: 0,
                graph: 0,
            }),
            Switching::Schedule { at, sequence } => {
                for (&t, &graph) in at.iter().zip(sequence) {
                    segments.push(Segment {
                        start_tick: ticks_of(t),
                        graph,
                    });
                }
            }
            Switching::Cycle { dwell } => {
                let mut tick = 0;
                let mut k = 0;
                while tick <= total_ticks && !dwell.is_empty() {
                    segments.push(Segment {
                        start_tick: tick,
                        graph: k % graphs.max(1),
                    });
                    tick += ticks_of(dwell[k % dwell.len()]).max(1);
                    k += 1;
                }
            }
            Switching::Random { dwell } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(SWITCHING_STREAM);
                let mut tick = 0;
                while tick <= total_ticks && !dwell.is_empty() {
                    let graph = rng.random_range(0..graphs.max(1));
                    segments.push(Segment {
                        start_tick: tick,
                        graph,
                    });
                    tick += ticks_of(dwell[rng.random_range(0..dwell.len())]).max(1);
                }
            }
        }
        if segments.first().is_none_or(|s| s.start_tick != 0) {
            segments.insert(
                0,
                Segment {
                    start_tick: 0,
                    graph: 0,
                },
            );
        }
        // Switch times that round to the same tick: the last one wins (as `graph_at` would
        // read it), so that no segment is empty.
        let mut distinct: Vec<Segment> = Vec::with_capacity(segments.len());
        for s in segments {
            match distinct.last_mut() {
                Some(last) if last.start_tick == s.start_tick => *last = s,
                _ => distinct.push(s),
            }
        }
        Self {
            segments: distinct,
            total_ticks,
        }
    }

    /// The 0-based graph active at `tick`.
    pub fn graph_at(&self, tick: u64) -> usize {
        let k = self.segments.partition_point(|s| s.start_tick <= tick);
        self.segments[k.saturating_sub(1)].graph
    }

    /// The segments, in order, starting at tick 0.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The segments that start inside the run, with the tick at which each ends (exclusive).
    pub fn segments_with_end(&self) -> impl Iterator<Item = (Segment, u64)> + '_ {
        let end = self.total_ticks + 1;
        self.segments
            .iter()
            .enumerate()
            .filter(move |(_, s)| s.start_tick < end)
            .map(move |(k, s)| {
                let next = self
                    .segments
                    .get(k + 1)
                    .map_or(end, |n| n.start_tick.min(end));
                (*s, next)
            })
    }

    /// Number of ticks the schedule covers.
    pub fn total_ticks(&self) -> u64 {
        self.total_ticks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_schedules_are_reproducible_and_use_every_graph() {
        let sw = Switching::Random {
            dwell: vec![0.5, 1.0],
        };
        let a = Schedule::realise(&sw, 5, 0.01, 10_000, 42);
        let b = Schedule::realise(&sw, 5, 0.01, 10_000, 42);
        let c = Schedule::realise(&sw, 5, 0.01, 10_000, 43);
        assert_eq!(a, b);
        assert_ne!(a, c);
        for g in 0..5 {
            assert!(
                a.segments().iter().any(|s| s.graph == g),
                "graph {g} never drawn"
            );
        }
        for w in a.segments().windows(2) {
            let dwell = w[1].start_tick - w[0].start_tick;
            assert!(
                dwell == 50 || dwell == 100,
                "dwell {dwell} ticks not in the set"
            );
        }
    }

    #[test]
    fn a_fixed_schedule_follows_its_times() {
        let sw = Switching::Schedule {
            at: vec![0.0, 2.0, 5.0],
            sequence: vec![0, 2, 1],
        };
        let s = Schedule::realise(&sw, 3, 0.5, 20, 0);
        assert_eq!(
            (s.graph_at(3), s.graph_at(4), s.graph_at(9), s.graph_at(10)),
            (0, 2, 2, 1)
        );
        let ends: Vec<(u64, u64)> = s
            .segments_with_end()
            .map(|(seg, end)| (seg.start_tick, end))
            .collect();
        assert_eq!(ends, vec![(0, 4), (4, 10), (10, 21)]);
    }

    #[test]
    fn switch_times_within_one_tick_leave_no_empty_segment() {
        let sw = Switching::Schedule {
            at: vec![0.0, 0.001, 1.0],
            sequence: vec![1, 2, 0],
        };
        let s = Schedule::realise(&sw, 3, 0.1, 20, 0);
        assert_eq!(s.segments().len(), 2);
        assert_eq!(s.graph_at(0), 2);
        assert!(s.segments_with_end().all(|(seg, end)| end > seg.start_tick));
    }
}
