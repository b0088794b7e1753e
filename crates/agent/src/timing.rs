//! What the agent measures of its own timing (docs/PROTOCOL.md §9.10) into the
//! [`wire::AgentTiming`] of its status. The loop reads the clock and passes the instants in.

use hdrhistogram::Histogram;
use rules::UpdateVerdict;
use wire::{AgentId, AgentTiming, LinkAge, Quantiles, SlowTick, UpdateCounts};

/// Durations are kept in microseconds with two significant digits (1 % resolution)…
const SIGNIFICANT_DIGITS: u8 = 2;
/// …up to an hour; longer ones count as an hour.
const LONGEST_US: u64 = 3_600_000_000;

/// A histogram of durations in microseconds.
#[derive(Debug, Clone)]
struct Durations(Histogram<u32>);

impl Durations {
    fn new() -> Self {
        // Invariant: 1 ≤ 2·1 ≤ LONGEST_US and 2 significant digits are within hdrhistogram's
        // bounds, so this cannot fail.
        Self(
            Histogram::new_with_bounds(1, LONGEST_US, SIGNIFICANT_DIGITS)
                .expect("bounds 1 µs to an hour at 2 digits are valid"),
        )
    }

    fn record_ns(&mut self, ns: u64) {
        self.0.saturating_record(ns / 1_000);
    }

    fn quantiles(&self) -> Quantiles {
        let secs = |us: u64| us as f64 * 1e-6;
        if self.0.is_empty() {
            return Quantiles::default();
        }
        Quantiles {
            count: self.0.len(),
            p50_s: secs(self.0.value_at_quantile(0.5)),
            p99_s: secs(self.0.value_at_quantile(0.99)),
            max_s: secs(self.0.max()),
        }
    }
}

/// One life's timing, accumulated tick by tick.
#[derive(Debug, Clone)]
pub(crate) struct TimingRecorder {
    first_tick_ns: Option<u64>,
    last_tick_ns: u64,
    ticks: u64,
    busy_ns: u64,
    updates: UpdateCounts,
    last_update_ns: Option<u64>,
    period: Durations,
    lateness: Durations,
    links: Vec<(AgentId, Durations)>,
    slowest: Option<(u64, u64)>,
}

impl TimingRecorder {
    pub(crate) fn new() -> Self {
        Self {
            first_tick_ns: None,
            last_tick_ns: 0,
            ticks: 0,
            busy_ns: 0,
            updates: UpdateCounts::default(),
            last_update_ns: None,
            period: Durations::new(),
            lateness: Durations::new(),
            links: Vec::new(),
            slowest: None,
        }
    }

    /// Tick `k` ran from `started_ns` to `ended_ns`, of which `waited_ns` waiting.
    pub(crate) fn tick(&mut self, k: u64, started_ns: u64, ended_ns: u64, waited_ns: u64) {
        self.first_tick_ns.get_or_insert(started_ns);
        self.last_tick_ns = ended_ns;
        self.ticks += 1;
        let busy = ended_ns
            .saturating_sub(started_ns)
            .saturating_sub(waited_ns);
        self.busy_ns += busy;
        if self.slowest.is_none_or(|(_, b)| busy > b) {
            self.slowest = Some((k, busy));
        }
    }

    /// An update was due; `verdict` says how it went, started at `started_ns`, `late_by_ns`
    /// after its due instant (wall mode; `None` when stepped).
    pub(crate) fn update(
        &mut self,
        verdict: UpdateVerdict,
        started_ns: u64,
        late_by_ns: Option<u64>,
    ) {
        self.updates.due += 1;
        match verdict {
            UpdateVerdict::Missed => self.updates.missed += 1,
            UpdateVerdict::Late => self.updates.late += 1,
            UpdateVerdict::OnTime => {}
        }
        self.updates.done += 1;
        if let Some(previous) = self.last_update_ns.replace(started_ns) {
            self.period.record_ns(started_ns.saturating_sub(previous));
        }
        if let Some(late_by) = late_by_ns {
            self.lateness.record_ns(late_by);
        }
    }

    /// Updates made so far.
    pub(crate) fn updates_done(&self) -> u64 {
        self.updates.done
    }

    /// An update used `sender`'s value `age_ns` after it was sent.
    pub(crate) fn heard(&mut self, sender: AgentId, age_ns: u64) {
        let index = match self.links.binary_search_by_key(&sender, |(s, _)| *s) {
            Ok(index) => index,
            Err(index) => {
                self.links.insert(index, (sender, Durations::new()));
                index
            }
        };
        self.links[index].1.record_ns(age_ns);
    }

    /// The timing so far.
    pub(crate) fn report(&self) -> AgentTiming {
        let secs = |ns: u64| ns as f64 * 1e-9;
        AgentTiming {
            ticks: self.ticks,
            wall_s: secs(
                self.first_tick_ns
                    .map_or(0, |first| self.last_tick_ns.saturating_sub(first)),
            ),
            busy_s: secs(self.busy_ns),
            updates: self.updates,
            period_s: self.period.quantiles(),
            lateness_s: self.lateness.quantiles(),
            links: self
                .links
                .iter()
                .map(|(from, ages)| LinkAge {
                    from: *from,
                    age_s: ages.quantiles(),
                })
                .collect(),
            slowest_tick: self.slowest.map(|(tick, busy)| SlowTick {
                tick,
                busy_s: secs(busy),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    #[test]
    fn updates_are_counted_by_verdict_and_periods_measured_between_updates_made() {
        let mut t = TimingRecorder::new();
        t.update(UpdateVerdict::OnTime, 0, Some(0));
        t.update(UpdateVerdict::Late, 50 * MS, Some(7 * MS));
        t.update(UpdateVerdict::Missed, 100 * MS, Some(60 * MS));
        t.update(UpdateVerdict::OnTime, 150 * MS, Some(0));
        let r = t.report();
        assert_eq!(
            r.updates,
            UpdateCounts {
                due: 4,
                done: 4,
                late: 1,
                missed: 1
            }
        );
        // A missed update is made all the same: its period and lateness count.
        assert_eq!(r.period_s.count, 3);
        assert!((r.period_s.p50_s - 0.05).abs() < 0.001, "{:?}", r.period_s);
        assert!((r.period_s.max_s - 0.05).abs() < 0.001, "{:?}", r.period_s);
        assert!((r.lateness_s.max_s - 0.06).abs() < 0.001);
    }

    #[test]
    fn ticks_busy_time_and_the_slowest_tick() {
        let mut t = TimingRecorder::new();
        t.tick(0, 0, 10 * MS, 8 * MS);
        t.tick(1, 10 * MS, 30 * MS, 5 * MS);
        t.tick(2, 30 * MS, 31 * MS, 0);
        let r = t.report();
        assert_eq!(r.ticks, 3);
        assert!((r.wall_s - 0.031).abs() < 1e-12);
        assert!((r.busy_s - 0.018).abs() < 1e-12);
        assert_eq!(r.slowest_tick.map(|s| s.tick), Some(1));
    }

    #[test]
    fn ages_are_kept_per_sender_in_sender_order() {
        let mut t = TimingRecorder::new();
        let (two, five) = (AgentId::new(2).unwrap(), AgentId::new(5).unwrap());
        t.heard(five, 3 * MS);
        t.heard(two, MS);
        t.heard(five, 5 * MS);
        let r = t.report();
        let from: Vec<AgentId> = r.links.iter().map(|l| l.from).collect();
        assert_eq!(from, [two, five]);
        assert_eq!(r.links[1].age_s.count, 2);
        assert!((r.links[1].age_s.max_s - 0.005).abs() < 1e-4);
    }
}
