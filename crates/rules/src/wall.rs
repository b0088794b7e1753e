//! **The wall clock** (docs/PROTOCOL.md §9.6): a wall-mode agent runs the stepped rules on
//! ticks paced by its monotonic clock. Tick k begins `k·dt/time_scale` wall seconds after the
//! run's origin (the supervisor's `Start`): the agent publishes what the publication and
//! telemetry rules say. Its update of tick k is due half a tick later, so that the publications
//! of tick k, sent at its beginning, have half a tick to arrive (the reference hears them at
//! tick k); a message slower than that is heard a tick late. An agent that falls behind runs
//! the ticks it owes back to back, its plant integrating every one. Its update of tick k is
//!
//! - **missed** (skipped: the law holds its value) if, when the agent reaches it, its next
//!   update (tick k + m_i) is already due — unless its previous update was missed: an agent
//!   that stays behind still updates at least every other period, late;
//! - **late** if it starts more than a tenth of its period after it was due;
//! - on time otherwise.
//!
//! Pure: the caller reads the clock and passes the instant in.

use scenario::Scenario;

/// How an update went on the wall clock (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpdateVerdict {
    /// Started within a tenth of the period of its due instant.
    OnTime,
    /// Started later than that, but before the next update was due.
    Late,
    /// Not made: the next update was already due.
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
    /// reached at `now_ns` after the origin, when its previous update was missed or not
    /// (module doc).
    ///
    /// ```
    /// use rules::{UpdateVerdict, WallClock};
    /// let clock = WallClock::new(0.01); // 10 ms ticks; a period of 5 ticks is 50 ms
    /// let due = clock.update_due_ns(10); // 105 ms
    /// assert_eq!(clock.verdict(10, 5, due + 4_000_000, false), UpdateVerdict::OnTime);
    /// assert_eq!(clock.verdict(10, 5, due + 6_000_000, false), UpdateVerdict::Late);
    /// assert_eq!(clock.verdict(10, 5, due + 50_000_000, false), UpdateVerdict::Missed);
    /// // Never two missed in a row:
    /// assert_eq!(clock.verdict(10, 5, due + 50_000_000, true), UpdateVerdict::Late);
    /// ```
    pub fn verdict(
        &self,
        k: u64,
        period_ticks: u64,
        now_ns: u64,
        previous_missed: bool,
    ) -> UpdateVerdict {
        let period_ticks = period_ticks.max(1);
        if !previous_missed && now_ns >= self.update_due_ns(k + period_ticks) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn tick_at_is_the_latest_tick_due(tick_us in 1u64..1_000_000, elapsed_ns in 0u64..1 << 50) {
            let clock = WallClock::new(tick_us as f64 * 1e-6);
            let k = clock.tick_at(elapsed_ns);
            prop_assert!(clock.due_ns(k) <= elapsed_ns);
            prop_assert!(clock.due_ns(k + 1) > elapsed_ns);
        }

        #[test]
        fn an_update_is_missed_exactly_when_the_next_is_due_and_the_last_was_made(
            tick_us in 1u64..100_000, k in 0u64..1_000_000, period in 1u64..50, after_ns in 0u64..1 << 40,
            previous_missed: bool,
        ) {
            let clock = WallClock::new(tick_us as f64 * 1e-6);
            let now = clock.update_due_ns(k) + after_ns;
            let verdict = clock.verdict(k, period, now, previous_missed);
            prop_assert_eq!(
                verdict == UpdateVerdict::Missed,
                !previous_missed && now >= clock.update_due_ns(k + period)
            );
            if verdict == UpdateVerdict::OnTime {
                prop_assert!(after_ns as f64 <= 0.1 * period as f64 * tick_us as f64 * 1e3 + 1.0);
            }
        }
    }
}
