//! The supervisor's bookkeeping of check ticks, without I/O: which agents reported which
//! measures for which check tick, and when the next check may be decided (docs/PROTOCOL.md §9.7).

use std::collections::{BTreeMap, BTreeSet};

use control::sequencer::{AgentMeasures, Sequencer, SequencerConfig, SequencerState, Transition};
use scenario::Scenario;
use wire::Decision;

/// The checks a supervisor has to answer, and what it has heard for them.
#[derive(Debug, Clone)]
pub struct CheckBook {
    sequencer: Sequencer,
    every: u64,
    last_tick: u64,
    next_check: u64,
    measures: BTreeMap<u64, BTreeMap<usize, AgentMeasures>>,
}

impl CheckBook {
    /// A supervisor at the start of the run.
    pub fn new(
        config: SequencerConfig,
        ticks: u64,
    ) -> Result<Self, control::sequencer::SequencerError> {
        Ok(Self::from(Sequencer::new(config)?, config, ticks, 0))
    }

    /// A supervisor restarted at tick `restart_tick`, rebuilt from the latest decision the agents
    /// hold (`None` if the first supervisor decided nothing).
    pub fn recover(
        config: SequencerConfig,
        ticks: u64,
        decision: Option<Decision>,
        restart_tick: u64,
    ) -> Result<Self, control::sequencer::SequencerError> {
        let mut sequencer = match decision {
            Some(d) => Sequencer::recover(config, state_of(&d))?,
            None => Sequencer::new(config)?,
        };
        sequencer.restart(restart_tick);
        let first = restart_tick.div_ceil(config.check_every_ticks) * config.check_every_ticks;
        Ok(Self::from(sequencer, config, ticks, first))
    }

    fn from(sequencer: Sequencer, config: SequencerConfig, ticks: u64, next_check: u64) -> Self {
        Self {
            sequencer,
            every: config.check_every_ticks,
            last_tick: ticks,
            next_check,
            measures: BTreeMap::new(),
        }
    }

    /// Notes agent `agent`'s measures at `stamp` (ignored unless it is a check still to decide).
    pub fn record(&mut self, agent: usize, stamp: u64, measures: AgentMeasures) {
        if stamp >= self.next_check && stamp.is_multiple_of(self.every) && stamp <= self.last_tick {
            self.measures
                .entry(stamp)
                .or_default()
                .insert(agent, measures);
        }
    }

    /// The next check tick this supervisor may decide now, if any: every live agent reported
    /// for it, the supervisor is alive for it under the fault schedule, and — at a fault tick —
    /// the launcher has resumed it (so membership is settled).
    pub fn ready(
        &self,
        scenario: &Scenario,
        alive: &[bool],
        resumed: &BTreeSet<u64>,
    ) -> Option<u64> {
        let c = self.next_check;
        if c > self.last_tick || !scenario.supervisor_alive_at(c) {
            return None;
        }
        if scenario.fault_ticks().contains(&c) && !resumed.contains(&c) {
            return None;
        }
        let heard = self.measures.get(&c);
        let complete = alive
            .iter()
            .enumerate()
            .filter(|(_, a)| **a)
            .all(|(i, _)| heard.is_some_and(|m| m.contains_key(&i)));
        complete.then_some(c)
    }

    /// Decides check tick `c` (from [`CheckBook::ready`]) for `alive` agents: the sequencer's
    /// check, and the decision to publish.
    pub fn decide(&mut self, c: u64, alive: &[bool]) -> Decision {
        let heard = self.measures.remove(&c).unwrap_or_default();
        let measures: Vec<Option<AgentMeasures>> = (0..alive.len())
            .map(|i| {
                if alive[i] {
                    heard.get(&i).copied()
                } else {
                    None
                }
            })
            .collect();
        self.sequencer.check(c, &measures);
        self.next_check = c + self.every;
        decision_of(c, &self.sequencer.state())
    }

    /// Patterns completed.
    pub fn completed(&self) -> usize {
        self.sequencer.completed()
    }
}

fn state_of(d: &Decision) -> SequencerState {
    SequencerState {
        current: d.current as usize,
        current_start: d.current_start,
        pending: d.pending.map(|(next, start_tick)| Transition {
            next: next as usize,
            start_tick,
        }),
        completed: d.completed as usize,
    }
}

fn decision_of(check_stamp: u64, s: &SequencerState) -> Decision {
    Decision {
        check_stamp,
        current: s.current as u32,
        current_start: s.current_start,
        pending: s.pending.map(|t| (t.next as u32, t.start_tick)),
        completed: s.completed as u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use control::sequencer::Thresholds;

    fn config() -> SequencerConfig {
        SequencerConfig {
            patterns: 2,
            check_every_ticks: 10,
            lookahead_ticks: 5,
            thresholds: Thresholds {
                goal: 1.0,
                sync: 1.0,
                tracking: 1.0,
            },
            hold_ticks: 10,
        }
    }

    fn scenario() -> Scenario {
        let text = "name = \"b\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
        Scenario::from_toml_str(text, "b.toml").unwrap()
    }

    #[test]
    fn a_check_waits_for_every_live_agent_and_decides_in_order() {
        let s = scenario();
        let mut book = CheckBook::new(config(), 100).unwrap();
        let good = AgentMeasures::default();
        let alive = [true, true];
        book.record(0, 0, good);
        assert_eq!(
            book.ready(&s, &alive, &BTreeSet::new()),
            None,
            "agent 2 not heard yet"
        );
        assert_eq!(
            book.ready(&s, &[true, false], &BTreeSet::new()),
            Some(0),
            "a dead agent is not waited for"
        );
        book.record(1, 0, good);
        assert_eq!(book.ready(&s, &alive, &BTreeSet::new()), Some(0));
        let d = book.decide(0, &alive);
        assert_eq!((d.check_stamp, d.current, d.completed), (0, 0, 0));
        book.record(0, 5, good); // not a check tick: ignored
        for tick in [10, 20] {
            book.record(0, tick, good);
            book.record(1, tick, good);
            book.decide(tick, &alive);
        }
        assert_eq!(
            book.completed(),
            1,
            "held from 0 to 10 ticks: pattern 1 complete at 10"
        );
    }

    #[test]
    fn a_recovered_book_starts_at_the_first_check_after_the_restart() {
        let d = Decision {
            check_stamp: 40,
            current: 1,
            current_start: 35,
            pending: None,
            completed: 1,
        };
        let book = CheckBook::recover(config(), 100, Some(d), 53).unwrap();
        assert_eq!(book.next_check, 60);
        assert_eq!(book.completed(), 1);
    }
}
