//! When each agent updates, in ticks (BRIEF §2, stepped mode).
//!
//! Agent i updates at ticks k with k ≥ o_i and (k − o_i) mod m_i = 0, where m_i = period_i / dt
//! and o_i = start_offset_i / dt (scenario validation makes both whole numbers in stepped
//! mode); between updates it holds its value. Its step h is its own period m_i · dt — the
//! staggered start times and 0.4–0.6 s sample times of Sec. 4.2.4, made reproducible.

use scenario::Scenario;

/// Update ticks and steps of every agent.
#[derive(Debug, Clone, PartialEq)]
pub struct UpdateClock {
    period_ticks: Vec<u64>,
    offset_ticks: Vec<u64>,
    dt: f64,
}

impl UpdateClock {
    /// The clock of `scenario`'s agents.
    pub fn new(scenario: &Scenario) -> Self {
        let dt = scenario.run.dt;
        let ticks = |secs: &f64| (secs / dt).round().max(0.0) as u64;
        Self {
            period_ticks: scenario
                .timing
                .periods_secs
                .iter()
                .map(|s| ticks(s).max(1))
                .collect(),
            offset_ticks: scenario
                .timing
                .start_offsets_secs
                .iter()
                .map(ticks)
                .collect(),
            dt,
        }
    }

    /// Whether agent `i` updates at tick `k`.
    pub fn updates_at(&self, i: usize, k: u64) -> bool {
        let (m, o) = (self.period_ticks[i], self.offset_ticks[i]);
        k >= o && (k - o).is_multiple_of(m)
    }

    /// Agent `i`'s step h in seconds.
    pub fn step_secs(&self, i: usize) -> f64 {
        self.period_ticks[i] as f64 * self.dt
    }

    /// Agent `i`'s period in ticks.
    pub fn period_ticks(&self, i: usize) -> u64 {
        self.period_ticks[i]
    }
}
