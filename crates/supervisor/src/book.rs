//! The supervisor's bookkeeping of check ticks, without I/O: which agents reported which
//! measures for which check tick, and when the next check may be decided (docs/PROTOCOL.md §9.7).
//!
//! Stepped, a check waits for every live agent's measures (and, at a fault tick, for the
//! launcher's resume). On the wall clock nobody waits for anybody: a check is decided once every
//! live agent has reported it or moved past it (a restarted agent, or a status lost), with the
//! measures that came; a check nobody reported is passed over.

use std::collections::{BTreeMap, BTreeSet};

use control::sequencer::{Sequencer, SequencerConfig, SequencerState, Transition};
use rules::Schedule;
use scenario::Mode;
use wire::{AgentId, Decision, Measures};

/// The checks a supervisor has to answer, and what it has heard for them.
#[derive(Debug, Clone)]
pub struct CheckBook {
    sequencer: Sequencer,
    every: u64,
    last_tick: u64,
    next_check: u64,
    measures: BTreeMap<u64, BTreeMap<AgentId, Measures>>,
    /// The latest stamp each agent reported, in any phase.
    latest: BTreeMap<AgentId, u64>,
    mode: Mode,
}

impl CheckBook {
    /// A supervisor at the start of the run.
    pub fn new(
        config: SequencerConfig,
        ticks: u64,
        mode: Mode,
    ) -> Result<Self, control::sequencer::SequencerError> {
        Ok(Self::from(Sequencer::new(config)?, config, ticks, 0, mode))
    }

    /// A supervisor restarted at tick `restart_tick`, rebuilt from the latest decision the agents
    /// hold (`None` if the first supervisor decided nothing). Its first check is the first check
    /// tick from the restart on that the decision does not already answer.
    pub fn recover(
        config: SequencerConfig,
        ticks: u64,
        decision: Option<Decision>,
        restart_tick: u64,
        mode: Mode,
    ) -> Result<Self, control::sequencer::SequencerError> {
        let mut sequencer = match decision {
            Some(d) => Sequencer::recover(config, state_of(&d))?,
            None => Sequencer::new(config)?,
        };
        sequencer.restart(restart_tick);
        let every = config.check_every_ticks;
        let first = (restart_tick.div_ceil(every) * every)
            .max(decision.map_or(0, |d| d.check_stamp + every));
        Ok(Self::from(sequencer, config, ticks, first, mode))
    }

    fn from(
        sequencer: Sequencer,
        config: SequencerConfig,
        ticks: u64,
        next_check: u64,
        mode: Mode,
    ) -> Self {
        Self {
            sequencer,
            every: config.check_every_ticks,
            last_tick: ticks,
            next_check,
            measures: BTreeMap::new(),
            latest: BTreeMap::new(),
            mode,
        }
    }

    /// Notes that `agent` reported a status of tick `stamp`, in any phase.
    pub fn seen(&mut self, agent: AgentId, stamp: u64) {
        let latest = self.latest.entry(agent).or_insert(stamp);
        *latest = (*latest).max(stamp);
    }

    /// Notes agent `agent`'s measures at `stamp` (ignored unless it is a check still to decide).
    pub fn record(&mut self, agent: AgentId, stamp: u64, measures: Measures) {
        if stamp >= self.next_check && stamp.is_multiple_of(self.every) && stamp <= self.last_tick {
            self.measures
                .entry(stamp)
                .or_default()
                .insert(agent, measures);
        }
    }

    /// The next check tick this supervisor may decide now, if any (module doc): stepped, every
    /// live agent reported for it, the supervisor is alive for it under the fault schedule,
    /// and — at a fault tick — the launcher has resumed it (so membership is settled); on the
    /// wall clock, every live agent reported it or moved past it, checks nobody reported
    /// passed over.
    pub fn ready(
        &mut self,
        schedule: &Schedule,
        alive: &[bool],
        resumed: &BTreeSet<u64>,
    ) -> Option<u64> {
        loop {
            let c = self.next_check;
            if c > self.last_tick {
                return None;
            }
            let heard = self.measures.get(&c);
            let reported = |a: &AgentId| heard.is_some_and(|m| m.contains_key(a));
            let mut live = AgentId::all(alive.len()).filter(|a| alive[a.index()]);
            match self.mode {
                Mode::Stepped => {
                    if !schedule.supervisor_alive_at(c)
                        || (schedule.is_fault_tick(c) && !resumed.contains(&c))
                    {
                        return None;
                    }
                    return live.all(|a| reported(&a)).then_some(c);
                }
                Mode::Wall => {
                    let settled =
                        live.all(|a| reported(&a) || self.latest.get(&a).is_some_and(|&s| s > c));
                    if !settled {
                        return None;
                    }
                    if heard.is_some_and(|m| !m.is_empty()) {
                        return Some(c);
                    }
                    self.measures.remove(&c);
                    self.next_check = c + self.every;
                }
            }
        }
    }

    /// Decides check tick `c` (from [`CheckBook::ready`]) for `alive` agents: the sequencer's
    /// check, and the decision to publish.
    pub fn decide(&mut self, c: u64, alive: &[bool]) -> Decision {
        let heard = self.measures.remove(&c).unwrap_or_default();
        let measures: Vec<Option<Measures>> = AgentId::all(alive.len())
            .map(|a| {
                if alive[a.index()] {
                    heard.get(&a).copied()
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

    fn schedule() -> Schedule {
        let text = "name = \"b\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
        Schedule::of(&laws::Scenario::from_toml_str(text, "b.toml").unwrap())
    }

    fn id(index: usize) -> AgentId {
        AgentId::from_index(index)
    }

    #[test]
    fn a_check_waits_for_every_live_agent_and_decides_in_order() {
        let s = schedule();
        let mut book = CheckBook::new(config(), 100, Mode::Stepped).unwrap();
        let good = Measures::default();
        let alive = [true, true];
        book.record(id(0), 0, good);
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
        book.record(id(1), 0, good);
        assert_eq!(book.ready(&s, &alive, &BTreeSet::new()), Some(0));
        let d = book.decide(0, &alive);
        assert_eq!((d.check_stamp, d.current, d.completed), (0, 0, 0));
        book.record(id(0), 5, good); // not a check tick: ignored
        for tick in [10, 20] {
            book.record(id(0), tick, good);
            book.record(id(1), tick, good);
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
        let book = CheckBook::recover(config(), 100, Some(d), 53, Mode::Stepped).unwrap();
        assert_eq!(book.next_check, 60);
        assert_eq!(book.completed(), 1);
        let at_the_decided_check =
            CheckBook::recover(config(), 100, Some(d), 40, Mode::Wall).unwrap();
        assert_eq!(
            at_the_decided_check.next_check, 50,
            "check 40 is decided already: deciding it again would count its hold twice"
        );
    }

    #[test]
    fn on_the_wall_clock_a_check_is_decided_once_every_live_agent_reported_or_moved_past_it() {
        let s = schedule();
        let mut book = CheckBook::new(config(), 100, Mode::Wall).unwrap();
        let none = BTreeSet::new();
        let alive = [true, true];
        book.seen(id(0), 0);
        book.record(id(0), 0, Measures::default());
        assert_eq!(
            book.ready(&s, &alive, &none),
            None,
            "agent 2 may still report"
        );
        book.seen(id(1), 3); // agent 2 restarted at tick 3: it will never report check 0
        assert_eq!(book.ready(&s, &alive, &none), Some(0));
        book.decide(0, &alive);
        // Check 10: nobody reported it, both moved past it: passed over.
        book.seen(id(0), 12);
        book.seen(id(1), 12);
        assert_eq!(book.ready(&s, &alive, &none), None);
        assert_eq!(book.next_check, 20);
    }
}
