//! **The wall clock** (docs/PROTOCOL.md §9.6): a wall-mode agent runs the stepped rules on
//! ticks paced by its monotonic clock. Tick k begins `k·dt/time_scale` wall seconds after the
//! run's origin (the supervisor's `Start`): the agent publishes what the publication and
//! telemetry rules say. Its update of tick k is due half a tick later, so that the publications
//! of tick k, sent at its beginning, have half a tick to arrive (the reference hears them at
//! tick k); a message slower than that is heard a tick late. An agent that falls behind runs
//! the ticks it owes back to back, its plant integrating every one. Its update of tick k is
//!
//! - **missed** if, when the agent reaches it, its next update (tick k + m_i) is already due;
//!   it is made all the same, with the values the reception rule names, so that the law
//!   integrates every period as the reference does (skipping it froze ξ_i for a period, and
//!   the jump in the desired state set off the formation feedback: docs/RELIABILITY.md);
//! - **late** if it starts more than a tenth of its period after it was due;
//! - on time otherwise.
//!
//! A run may hold updates back on purpose (`[timing] lateness`, [`InjectedLateness`]): the
//! update of tick k is then due that much later, reproducibly by the run's seed.
//!
//! Pure: the caller reads the clock and passes the instant in.

use scenario::Scenario;
use wire::AgentId;

/// How an update went on the wall clock (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpdateVerdict {
    /// Started within a tenth of the period of its due instant.
    OnTime,
    /// Started later than that, but before the next update was due.
    Late,
    /// Started after the next update was already due (made all the same, late).
    Missed,
}

/// The share of a period by which an update may start after its due instant and still be on
/// time.
pub const LATE_AFTER_PERIOD_SHARE: f64 = 0.1;

/// A run's tick grid on the wall clock (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallClock {
    tick_ns: f64,
}

impl WallClock {
    /// The wall clock of `scenario`: ticks of `dt / time_scale` wall seconds.
    ///
    /// ```
    /// # let text = "name = \"w\"\n[run]\nmode = \"wall\"\ndt = 0.1\nduration = 2.0\ntime_scale = 4.0\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let clock = rules::WallClock::of(&laws::Scenario::from_toml_str(text, "w.toml").unwrap());
    /// assert_eq!(clock.due_ns(4), 100_000_000); // 4 ticks of 25 ms
    /// assert_eq!(clock.tick_at(99_999_999), 3);
    /// ```
    pub fn of<L>(scenario: &Scenario<L>) -> Self {
        Self::new(scenario.run.dt() / scenario.run.time_scale())
    }

    /// A grid of ticks `tick_wall_secs` wall seconds long.
    pub fn new(tick_wall_secs: f64) -> Self {
        Self {
            tick_ns: tick_wall_secs * 1e9,
        }
    }

    /// Wall seconds per tick.
    pub fn tick_wall_secs(&self) -> f64 {
        self.tick_ns / 1e9
    }

    /// When tick `k` is due, in nanoseconds after the run's origin.
    pub fn due_ns(&self, k: u64) -> u64 {
        (k as f64 * self.tick_ns).round() as u64
    }

    /// When the update of tick `k` is due, in nanoseconds after the origin: half a tick after
    /// the tick begins (module doc).
    pub fn update_due_ns(&self, k: u64) -> u64 {
        ((k as f64 + 0.5) * self.tick_ns).round() as u64
    }

    /// The latest tick due at `elapsed_ns` after the origin: where a restarted agent's clock
    /// stands.
    pub fn tick_at(&self, elapsed_ns: u64) -> u64 {
        let mut k = (elapsed_ns as f64 / self.tick_ns).floor() as u64;
        // Rounding in due_ns may put the grid a nanosecond either side of the division.
        while k > 0 && self.due_ns(k) > elapsed_ns {
            k -= 1;
        }
        while self.due_ns(k + 1) <= elapsed_ns {
            k += 1;
        }
        k
    }

    /// The verdict on the update of tick `k` of an agent with a period of `period_ticks`,
    /// reached at `now_ns` after the origin (module doc).
    ///
    /// ```
    /// use rules::{UpdateVerdict, WallClock};
    /// let clock = WallClock::new(0.01); // 10 ms ticks; a period of 5 ticks is 50 ms
    /// let due = clock.update_due_ns(10); // 105 ms
    /// assert_eq!(clock.verdict(10, 5, due + 4_000_000), UpdateVerdict::OnTime);
    /// assert_eq!(clock.verdict(10, 5, due + 6_000_000), UpdateVerdict::Late);
    /// assert_eq!(clock.verdict(10, 5, due + 50_000_000), UpdateVerdict::Missed);
    /// ```
    pub fn verdict(&self, k: u64, period_ticks: u64, now_ns: u64) -> UpdateVerdict {
        let period_ticks = period_ticks.max(1);
        if now_ns >= self.update_due_ns(k + period_ticks) {
            return UpdateVerdict::Missed;
        }
        let late_after = LATE_AFTER_PERIOD_SHARE * period_ticks as f64 * self.tick_ns;
        if now_ns.saturating_sub(self.update_due_ns(k)) as f64 > late_after {
            UpdateVerdict::Late
        } else {
            UpdateVerdict::OnTime
        }
    }
}

/// The lateness a wall run injects (`[timing] lateness`): which updates are held back and by
/// how much, each a pure function of the run's seed, the agent and the tick, so that a rerun
/// holds back the same updates by the same delays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InjectedLateness {
    seed: u64,
    share: f64,
    min_secs: f64,
    max_secs: f64,
    time_scale: f64,
}

impl InjectedLateness {
    /// The injected lateness of `scenario`, if it has any (stepped runs and the reference run
    /// on time whatever it says).
    ///
    /// ```
    /// # let text = "name = \"w\"\n[run]\nmode = \"wall\"\ndt = 0.1\nduration = 2.0\n[timing]\nlateness = { share = 0.25, min = 0.1, max = 0.3 }\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let scenario = laws::Scenario::from_toml_str(text, "w.toml").unwrap();
    /// let lateness = rules::InjectedLateness::of(&scenario).expect("given");
    /// let first = wire::AgentId::from_index(0);
    /// let held: Vec<f64> = (0..400).map(|k| lateness.hold_secs(first, k)).filter(|&h| h > 0.0).collect();
    /// assert!((70..130).contains(&held.len()));
    /// assert!(held.iter().all(|h| (0.1..=0.3).contains(h)));
    /// ```
    pub fn of<L>(scenario: &Scenario<L>) -> Option<Self> {
        let lateness = scenario.timing.lateness()?;
        let [min_secs, max_secs] = lateness.hold_secs();
        (lateness.share() > 0.0 && max_secs > 0.0).then_some(Self {
            seed: scenario.run.seed,
            share: lateness.share(),
            min_secs,
            max_secs,
            time_scale: scenario.run.time_scale(),
        })
    }

    /// How long, in simulated seconds, `agent`'s update of tick `k` is held back after it is
    /// due: 0 for an update on time, else a delay drawn uniformly from [min, max].
    pub fn hold_secs(&self, agent: AgentId, k: u64) -> f64 {
        let [held, amount] = control::links::lateness_draws(self.seed, agent.index(), k);
        if held < self.share {
            self.min_secs + (self.max_secs - self.min_secs) * amount
        } else {
            0.0
        }
    }

    /// [`InjectedLateness::hold_secs`] on the wall clock, nanoseconds (simulated seconds over
    /// `time_scale`).
    pub fn hold_wall_ns(&self, agent: AgentId, k: u64) -> u64 {
        (self.hold_secs(agent, k) / self.time_scale * 1e9).round() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn lateness(seed: u64, share: f64, min: f64, max: f64) -> InjectedLateness {
        InjectedLateness {
            seed,
            share,
            min_secs: min,
            max_secs: max,
            time_scale: 1.0,
        }
    }

    proptest! {
        #[test]
        fn the_share_of_updates_held_back_is_the_share_asked_for_on_average(
            seed: u64, share in 0.0f64..=1.0, agent in 0usize..100,
        ) {
            let l = lateness(seed, share, 0.05, 0.2);
            let n = 4_000u64;
            let id = AgentId::from_index(agent);
            let held = (0..n).filter(|&k| l.hold_secs(id, k) > 0.0).count() as f64;
            // Four standard deviations of a binomial count, and one draw either way.
            let spread = 4.0 * (n as f64 * share * (1.0 - share)).sqrt() + 1.0;
            prop_assert!((held - n as f64 * share).abs() <= spread, "{held} of {n} held for share {share}");
        }

        #[test]
        fn a_hold_lies_in_its_range_and_is_the_same_on_every_ask(
            seed: u64, agent in 0usize..1000, k: u64, min in 0.0f64..1.0, extra in 0.0f64..1.0,
        ) {
            let l = lateness(seed, 0.5, min, min + extra);
            let id = AgentId::from_index(agent);
            let hold = l.hold_secs(id, k);
            prop_assert!(hold == 0.0 || (min..=min + extra).contains(&hold));
            prop_assert_eq!(hold, l.hold_secs(id, k));
        }
    }

    #[test]
    fn agents_and_seeds_draw_apart() {
        let held = |seed: u64, agent: usize| -> Vec<u64> {
            let l = lateness(seed, 0.2, 0.1, 0.2);
            (0..200u64)
                .filter(|&k| l.hold_secs(AgentId::from_index(agent), k) > 0.0)
                .collect()
        };
        assert_ne!(held(7, 0), held(7, 1));
        assert_ne!(held(7, 0), held(8, 0));
        assert_eq!(held(7, 0), held(7, 0));
    }

    proptest! {
        #[test]
        fn tick_at_is_the_latest_tick_due(tick_us in 1u64..1_000_000, elapsed_ns in 0u64..1 << 50) {
            let clock = WallClock::new(tick_us as f64 * 1e-6);
            let k = clock.tick_at(elapsed_ns);
            prop_assert!(clock.due_ns(k) <= elapsed_ns);
            prop_assert!(clock.due_ns(k + 1) > elapsed_ns);
        }

        #[test]
        fn an_update_is_missed_exactly_when_the_next_is_due(
            tick_us in 1u64..100_000, k in 0u64..1_000_000, period in 1u64..50, after_ns in 0u64..1 << 40,
        ) {
            let clock = WallClock::new(tick_us as f64 * 1e-6);
            let now = clock.update_due_ns(k) + after_ns;
            let verdict = clock.verdict(k, period, now);
            prop_assert_eq!(
                verdict == UpdateVerdict::Missed,
                now >= clock.update_due_ns(k + period)
            );
            if verdict == UpdateVerdict::OnTime {
                prop_assert!(after_ns as f64 <= 0.1 * period as f64 * tick_us as f64 * 1e3 + 1.0);
            }
        }
    }
}
