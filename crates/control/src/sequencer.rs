//! The discrete-event supervisor G of Figs. 4.2/4.3: it walks the sequence of formation patterns
//! `P^(k) = ξ^{d(k)}`, k = 1, …, K (Sec. 4.2.2), declaring the current pattern accomplished when
//! every live agent is within its goal, synchronisation and tracking thresholds for a hold time,
//! and announcing a common start tick for the next pattern.
//!
//! The machine is built for a distributed runtime in which the supervisor is its own process:
//!
//! - It is evaluated only at **check ticks** (every `C` ticks: `k mod C = 0`), from the
//!   [`Measures`](wire::Measures) every live agent reported for that tick (the performance measures
//!   `z_Fi` of Fig. 4.3: goal-seeking and synchronisation errors of ξ_i, and the tracking
//!   error of the vehicle).
//! - A decision taken at check tick k takes effect at tick **k + L** (a lookahead L ≥ 1), so
//!   the verdict can reach every agent before it applies: all agents switch at the same tick.
//!   Once decided, a transition is committed (it happens even if the supervisor dies before
//!   k + L, because the agents have already been told).
//! - While the supervisor is **dead** (between the `kill-supervisor` and `restart-supervisor`
//!   faults) nothing is decided and the agents hold the current pattern. A restarted supervisor
//!   resumes at the current pattern with its hold timer restarted ([`Sequencer::restart`], or
//!   [`Sequencer::resume`] for a new process that learned the position from the agents).
//!
//! Pattern indices are 0-based here; users see them 1-based.

use wire::Measures;

/// Completion thresholds of the predicate (each compared with `≤`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Largest goal-seeking error `‖ξ_i − ξ^d‖` allowed (the term E_G of Sec. 4.2.3, per agent).
    pub goal: f64,
    /// Largest synchronisation error allowed (E_S of Sec. 4.2.3, per agent: the largest
    /// `‖ξ_i − ξ_j‖` over the neighbour values it last used).
    pub sync: f64,
    /// Largest tracking error `‖X_i − X_i^d‖` allowed (`√e_Ti`, Sec. 4.2.3).
    pub tracking: f64,
}

/// How the supervisor runs; all times in ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SequencerConfig {
    /// Number of patterns K ≥ 1 in the sequence.
    pub patterns: usize,
    /// C ≥ 1: the supervisor checks at the ticks k with `k mod C = 0`.
    pub check_every_ticks: u64,
    /// L ≥ 1: a decision at check tick k starts the next pattern at tick k + L.
    pub lookahead_ticks: u64,
    /// The completion thresholds.
    pub thresholds: Thresholds,
    /// How long (ticks) every live agent must have been within the thresholds, measured from the
    /// first check tick of an unbroken run of successful checks; 0 completes at the first one.
    pub hold_ticks: u64,
}

/// A [`SequencerConfig`] that cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SequencerError {
    /// No patterns.
    #[error("the pattern sequence is empty; give at least one [[pattern]]")]
    NoPatterns,
    /// C = 0.
    #[error("the check interval is 0 ticks; the supervisor must check every C ≥ 1 ticks")]
    CheckEvery,
    /// L = 0.
    #[error(
        "the lookahead is 0 ticks; a decision must take effect at least one tick after it is taken (L ≥ 1) so that it can reach every agent"
    )]
    Lookahead,
    /// A threshold is negative or not a number.
    #[error("the {name} threshold is {value}; it must be a number ≥ 0")]
    Threshold {
        /// "goal", "sync" or "tracking".
        name: &'static str,
        /// The value found.
        value: f64,
    },
}

impl SequencerConfig {
    /// Checks K ≥ 1, C ≥ 1, L ≥ 1 and thresholds ≥ 0 (an infinite threshold is allowed: that
    /// measure is then not checked).
    pub fn validate(&self) -> Result<(), SequencerError> {
        if self.patterns == 0 {
            return Err(SequencerError::NoPatterns);
        }
        if self.check_every_ticks == 0 {
            return Err(SequencerError::CheckEvery);
        }
        if self.lookahead_ticks == 0 {
            return Err(SequencerError::Lookahead);
        }
        let t = &self.thresholds;
        for (name, value) in [("goal", t.goal), ("sync", t.sync), ("tracking", t.tracking)] {
            if value.is_nan() || value < 0.0 {
                return Err(SequencerError::Threshold { name, value });
            }
        }
        Ok(())
    }
}

impl Thresholds {
    /// Whether every measure an agent reported at a check tick (the `z_Fi` and `z_i` of
    /// Fig. 4.3) is within its threshold; a NaN measure never is.
    ///
    /// ```
    /// use control::sequencer::Thresholds;
    /// let t = Thresholds { goal: 1.0, sync: 1.0, tracking: 1.0 };
    /// let m = wire::Measures { goal_error: 0.5, sync_error: 0.5, tracking_error: 2.0 };
    /// assert!(!t.admit(&m));
    /// ```
    pub fn admit(&self, m: &Measures) -> bool {
        m.goal_error <= self.goal && m.sync_error <= self.sync && m.tracking_error <= self.tracking
    }
}

/// A committed change of pattern: `next` is in force from `start_tick` on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transition {
    /// The next pattern (0-based).
    pub next: usize,
    /// The first tick at which it applies (decision tick + L).
    pub start_tick: u64,
}

/// The outcome of [`Sequencer::check`] at one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Nothing was evaluated: not a check tick, the supervisor is dead, a transition is already
    /// committed but not yet in force, or every pattern is complete.
    NotChecked,
    /// Evaluated; the current pattern continues. `within_since` is the first check tick of the
    /// current run of successful checks, if the last check succeeded.
    Continue {
        /// The pattern in force (0-based).
        current: usize,
        /// Start of the run of successful checks, if any.
        within_since: Option<u64>,
    },
    /// The current pattern is accomplished; `next` is `None` after the last pattern.
    Complete {
        /// The pattern completed (0-based).
        completed: usize,
        /// The next pattern and its start tick.
        next: Option<Transition>,
    },
}

/// What a [`Sequencer`] knows besides its configuration and hold timer (see
/// [`Sequencer::state`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SequencerState {
    /// The pattern in force (0-based).
    pub current: usize,
    /// The tick from which it has been in force.
    pub current_start: u64,
    /// A committed transition not yet in force.
    pub pending: Option<Transition>,
    /// Patterns accomplished.
    pub completed: usize,
}

/// The supervisor's state machine (module doc).
///
/// ```
/// use control::sequencer::*;
/// let config = SequencerConfig {
///     patterns: 2, check_every_ticks: 10, lookahead_ticks: 5, hold_ticks: 20,
///     thresholds: Thresholds { goal: 0.1, sync: 0.1, tracking: 0.1 },
/// };
/// let mut g = Sequencer::new(config).unwrap();
/// let good = [Some(wire::Measures::default()); 3];
/// assert_eq!(g.check(10, &good), Verdict::Continue { current: 0, within_since: Some(10) });
/// assert_eq!(g.check(20, &good), Verdict::Continue { current: 0, within_since: Some(10) });
/// let done = g.check(30, &good); // held for 20 ticks
/// assert_eq!(done, Verdict::Complete { completed: 0, next: Some(Transition { next: 1, start_tick: 35 }) });
/// assert_eq!((g.pattern_at(34), g.pattern_at(35)), (0, 1));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Sequencer {
    config: SequencerConfig,
    current: usize,
    current_start: u64,
    pending: Option<Transition>,
    within_since: Option<u64>,
    alive: bool,
    completed: usize,
}

impl Sequencer {
    /// A live supervisor at pattern 0, in force from tick 0.
    pub fn new(config: SequencerConfig) -> Result<Self, SequencerError> {
        Self::resume(config, 0, 0)
    }

    /// A supervisor that (re)starts at pattern `current`, in force since `current_start`, with
    /// the patterns before it complete and its hold timer empty — what a restarted supervisor
    /// process builds from the agents' reports. `current` is clamped to the last pattern.
    pub fn resume(
        config: SequencerConfig,
        current: usize,
        current_start: u64,
    ) -> Result<Self, SequencerError> {
        config.validate()?;
        let current = current.min(config.patterns - 1);
        Ok(Self {
            config,
            current,
            current_start,
            pending: None,
            within_since: None,
            alive: true,
            completed: current,
        })
    }

    /// Its state after the last check: what the supervisor publishes at every check tick and
    /// what a restarted supervisor rebuilds itself from ([`Sequencer::recover`]).
    pub fn state(&self) -> SequencerState {
        SequencerState {
            current: self.current,
            current_start: self.current_start,
            pending: self.pending,
            completed: self.completed,
        }
    }

    /// A live supervisor rebuilt from the state the agents hold (the last decision they
    /// received), its hold timer empty. Followed by [`Sequencer::restart`] at the restart tick it
    /// behaves exactly as the killed supervisor would after `kill()` and `restart()`.
    pub fn recover(config: SequencerConfig, state: SequencerState) -> Result<Self, SequencerError> {
        config.validate()?;
        Ok(Self {
            config,
            current: state.current.min(config.patterns - 1),
            current_start: state.current_start,
            pending: state.pending,
            within_since: None,
            alive: true,
            completed: state.completed.min(config.patterns),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SequencerConfig {
        &self.config
    }

    /// Whether `tick` is a check tick (`tick mod C = 0`).
    pub fn is_check_tick(&self, tick: u64) -> bool {
        tick.is_multiple_of(self.config.check_every_ticks)
    }

    /// The pattern (0-based) in force at `tick`, a committed transition included. Meant for
    /// ticks at or after the last [`Sequencer::check`]; non-decreasing in `tick`.
    pub fn pattern_at(&self, tick: u64) -> usize {
        match self.pending {
            Some(t) if tick >= t.start_tick => t.next,
            _ => self.current,
        }
    }

    /// The tick from which [`Sequencer::pattern_at`]`(tick)` has been in force.
    pub fn pattern_start(&self, tick: u64) -> u64 {
        match self.pending {
            Some(t) if tick >= t.start_tick => t.start_tick,
            _ => self.current_start,
        }
    }

    /// The committed transition not yet in force, if any.
    pub fn pending(&self) -> Option<Transition> {
        self.pending
    }

    /// Number of patterns accomplished so far.
    pub fn completed(&self) -> usize {
        self.completed
    }

    /// Whether every pattern is accomplished.
    pub fn is_finished(&self) -> bool {
        self.completed >= self.config.patterns
    }

    /// Whether the supervisor is alive.
    pub fn is_alive(&self) -> bool {
        self.alive
    }

    /// Puts a committed transition in force once its start tick is reached.
    fn advance(&mut self, tick: u64) {
        if let Some(t) = self.pending.filter(|t| tick >= t.start_tick) {
            self.current = t.next;
            self.current_start = t.start_tick;
            self.pending = None;
            self.within_since = None;
        }
    }

    /// Evaluates the completion predicate at `tick` from the measures of every agent
    /// (`None` for a dead agent, which does not count). Only check ticks are evaluated, only
    /// while alive, only when no transition is pending and patterns remain; with no live agent
    /// the predicate fails. Call it with non-decreasing ticks.
    pub fn check(&mut self, tick: u64, measures: &[Option<Measures>]) -> Verdict {
        self.advance(tick);
        if !self.alive || !self.is_check_tick(tick) || self.pending.is_some() || self.is_finished()
        {
            return Verdict::NotChecked;
        }
        let mut live = measures.iter().flatten().peekable();
        let any_live = live.peek().is_some();
        let within = any_live && live.all(|m| self.config.thresholds.admit(m));
        if !within {
            self.within_since = None;
            return Verdict::Continue {
                current: self.current,
                within_since: None,
            };
        }
        let since = *self.within_since.get_or_insert(tick);
        if tick - since < self.config.hold_ticks {
            return Verdict::Continue {
                current: self.current,
                within_since: Some(since),
            };
        }
        let completed = self.current;
        self.completed = completed + 1;
        self.within_since = None;
        let next = (completed + 1 < self.config.patterns).then(|| Transition {
            next: completed + 1,
            start_tick: tick + self.config.lookahead_ticks,
        });
        self.pending = next;
        Verdict::Complete { completed, next }
    }

    /// The `kill-supervisor` fault: from now on nothing is decided (a committed transition
    /// still happens; the agents already know it).
    pub fn kill(&mut self) {
        self.alive = false;
        self.within_since = None;
    }

    /// The `restart-supervisor` fault at `tick`: alive again at the current pattern, hold timer
    /// restarted.
    pub fn restart(&mut self, tick: u64) {
        self.advance(tick);
        self.alive = true;
        self.within_since = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn config(patterns: usize, c: u64, l: u64, hold: u64) -> SequencerConfig {
        SequencerConfig {
            patterns,
            check_every_ticks: c,
            lookahead_ticks: l,
            thresholds: Thresholds {
                goal: 1.0,
                sync: 1.0,
                tracking: 1.0,
            },
            hold_ticks: hold,
        }
    }

    const IN: Measures = Measures {
        goal_error: 0.5,
        sync_error: 0.5,
        tracking_error: 0.5,
    };
    const OUT: Measures = Measures {
        goal_error: 0.5,
        sync_error: 0.5,
        tracking_error: 5.0,
    };

    #[test]
    fn a_recovered_supervisor_behaves_as_the_killed_and_restarted_one() {
        let good = [Some(IN), Some(IN)];
        let mut lived = Sequencer::new(config(3, 5, 7, 5)).unwrap();
        for k in (0..=20).step_by(5) {
            lived.check(k, &good);
        }
        let at_kill = lived.state();
        assert!(
            at_kill.pending.is_some(),
            "a transition is committed when the supervisor dies"
        );
        lived.kill();
        lived.restart(27);
        let mut rebuilt = Sequencer::recover(config(3, 5, 7, 5), at_kill).unwrap();
        rebuilt.restart(27);
        assert_eq!(rebuilt, lived);
        for k in (30..=80).step_by(5) {
            assert_eq!(rebuilt.check(k, &good), lived.check(k, &good), "tick {k}");
        }
    }

    #[test]
    fn validation_names_the_problem() {
        assert_eq!(
            config(0, 1, 1, 0).validate(),
            Err(SequencerError::NoPatterns)
        );
        assert_eq!(
            config(1, 0, 1, 0).validate(),
            Err(SequencerError::CheckEvery)
        );
        assert_eq!(
            config(1, 1, 0, 0).validate(),
            Err(SequencerError::Lookahead)
        );
        let mut c = config(1, 1, 1, 0);
        c.thresholds.sync = f64::NAN;
        assert!(matches!(
            c.validate(),
            Err(SequencerError::Threshold { name: "sync", .. })
        ));
        c.thresholds.sync = f64::INFINITY;
        assert!(c.validate().is_ok());
    }

    #[test]
    fn hold_time_is_respected_and_broken_runs_restart_it() {
        let mut g = Sequencer::new(config(3, 5, 2, 10)).unwrap();
        let all = |m| [Some(m), Some(m)];
        assert_eq!(g.check(3, &all(IN)), Verdict::NotChecked); // not a check tick
        assert!(matches!(g.check(5, &all(IN)), Verdict::Continue { .. }));
        assert!(matches!(g.check(10, &all(IN)), Verdict::Continue { .. }));
        // one agent slips out: the run is broken
        assert_eq!(
            g.check(15, &[Some(IN), Some(OUT)]),
            Verdict::Continue {
                current: 0,
                within_since: None
            }
        );
        assert!(matches!(g.check(20, &all(IN)), Verdict::Continue { .. }));
        assert!(matches!(g.check(25, &all(IN)), Verdict::Continue { .. }));
        let v = g.check(30, &all(IN));
        assert_eq!(
            v,
            Verdict::Complete {
                completed: 0,
                next: Some(Transition {
                    next: 1,
                    start_tick: 32
                })
            }
        );
        // pending: nothing is evaluated until the next pattern is in force
        assert_eq!(g.pattern_at(31), 0);
        assert_eq!(g.pattern_at(32), 1);
        assert_eq!(g.pattern_start(32), 32);
        // the first check of pattern 1 starts a fresh hold timer
        assert_eq!(
            g.check(35, &all(IN)),
            Verdict::Continue {
                current: 1,
                within_since: Some(35)
            }
        );
    }

    #[test]
    fn dead_agents_do_not_count_but_nobody_alive_never_completes() {
        let mut g = Sequencer::new(config(1, 1, 1, 0)).unwrap();
        assert!(matches!(
            g.check(0, &[None, None]),
            Verdict::Continue { .. }
        ));
        let v = g.check(1, &[Some(IN), None, Some(IN)]);
        assert_eq!(
            v,
            Verdict::Complete {
                completed: 0,
                next: None
            }
        );
        assert!(g.is_finished());
        assert_eq!(g.check(2, &[Some(IN)]), Verdict::NotChecked);
        assert_eq!(g.pattern_at(100), 0);
    }

    #[test]
    fn a_dead_supervisor_decides_nothing_and_a_restarted_one_restarts_its_timer() {
        let mut g = Sequencer::new(config(2, 1, 3, 4)).unwrap();
        let ok = [Some(IN)];
        for k in 0..3 {
            assert!(matches!(g.check(k, &ok), Verdict::Continue { .. }));
        }
        g.kill();
        for k in 3..20 {
            assert_eq!(g.check(k, &ok), Verdict::NotChecked);
            assert_eq!(g.pattern_at(k), 0);
        }
        g.restart(20);
        // timer restarted at 20: completes at 24, not earlier
        for k in 20..24 {
            assert!(matches!(g.check(k, &ok), Verdict::Continue { .. }), "{k}");
        }
        assert!(matches!(g.check(24, &ok), Verdict::Complete { .. }));
        // a transition committed before a kill still happens
        let mut h = Sequencer::new(config(2, 1, 5, 0)).unwrap();
        assert!(matches!(h.check(0, &ok), Verdict::Complete { .. }));
        h.kill();
        assert_eq!(h.pattern_at(5), 1);
        h.restart(7);
        assert_eq!(h.pattern_at(7), 1);
        assert_eq!(h.completed(), 1);
    }

    #[test]
    fn resume_starts_at_the_given_pattern() {
        let g = Sequencer::resume(config(3, 1, 1, 0), 2, 40).unwrap();
        assert_eq!(
            (g.pattern_at(50), g.pattern_start(50), g.completed()),
            (2, 40, 2)
        );
        let clamped = Sequencer::resume(config(3, 1, 1, 0), 9, 0).unwrap();
        assert_eq!(clamped.pattern_at(0), 2);
    }

    /// One step of a random run: measures of three agents (None = dead), supervisor faults.
    #[derive(Debug, Clone)]
    enum Step {
        Measures([Option<bool>; 3]),
        Kill,
        Restart,
    }

    fn step() -> impl Strategy<Value = Step> {
        prop_oneof![
            20 => prop::array::uniform3(prop::option::weighted(0.9, prop::bool::weighted(0.8)))
                .prop_map(Step::Measures),
            1 => Just(Step::Kill),
            1 => Just(Step::Restart),
        ]
    }

    proptest! {
        #[test]
        fn no_pattern_is_skipped_or_repeated_and_every_completion_held(
            patterns in 1usize..5, c in 1u64..6, l in 1u64..8, hold in 0u64..15,
            steps in prop::collection::vec(step(), 1..400),
        ) {
            let mut g = Sequencer::new(config(patterns, c, l, hold)).unwrap();
            // per tick: was the supervisor alive and every live agent within at this check tick?
            let mut good_check: Vec<bool> = Vec::new();
            let mut alive = true;
            let mut completions: Vec<(usize, u64)> = Vec::new();
            let mut starts: Vec<(usize, u64)> = vec![(0, 0)];
            let mut last_pattern = 0;
            let mut faults: Vec<u64> = Vec::new();
            for (k, s) in steps.iter().enumerate() {
                let k = k as u64;
                match s {
                    Step::Kill => { g.kill(); alive = false; good_check.push(false); faults.push(k); }
                    Step::Restart => { g.restart(k); alive = true; good_check.push(false); faults.push(k); }
                    Step::Measures(m) => {
                        let measures: Vec<Option<Measures>> =
                            m.iter().map(|a| a.map(|ok| if ok { IN } else { OUT })).collect();
                        let all_in = m.iter().flatten().all(|ok| *ok) && m.iter().any(Option::is_some);
                        good_check.push(alive && g.is_check_tick(k) && all_in);
                        match g.check(k, &measures) {
                            Verdict::Complete { completed, next } => {
                                prop_assert!(alive && k.is_multiple_of(c));
                                completions.push((completed, k));
                                if let Some(t) = next {
                                    prop_assert_eq!(t.start_tick, k + l);
                                    prop_assert_eq!(t.next, completed + 1);
                                    starts.push((t.next, t.start_tick));
                                }
                            }
                            Verdict::Continue { .. } => prop_assert!(alive && k.is_multiple_of(c)),
                            Verdict::NotChecked => {}
                        }
                    }
                }
                let p = g.pattern_at(k);
                prop_assert!(p == last_pattern || p == last_pattern + 1, "jumped {last_pattern} -> {p}");
                last_pattern = p;
            }
            // completions are 0, 1, 2, … in order, each once; starts likewise
            for (n, (p, _)) in completions.iter().enumerate() { prop_assert_eq!(*p, n); }
            for (n, (p, _)) in starts.iter().enumerate() { prop_assert_eq!(*p, n); }
            prop_assert!(completions.len() <= patterns);
            prop_assert_eq!(g.completed(), completions.len());
            // every completion of pattern p at tick k: each check tick in [k − hold, k] was good
            // and inside pattern p's time
            for (p, k) in &completions {
                let start = starts[*p].1;
                let from = k.saturating_sub(hold);
                prop_assert!(from >= start, "pattern {p} completed at {k} before {hold} ticks in force");
                prop_assert!(!faults.iter().any(|f| (from..=*k).contains(f)), "a supervisor fault inside the hold of pattern {p}");
                for t in (from..=*k).filter(|t| t.is_multiple_of(c)) {
                    prop_assert!(good_check[t as usize], "pattern {p} completed at {k}, but check {t} failed");
                }
            }
        }
    }
}
