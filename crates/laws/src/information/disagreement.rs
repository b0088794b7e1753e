//! Samples regrouped by tick: the disagreement over time, the time it takes to reach a
//! tolerance, and the measured exponential decay rate.

use std::collections::BTreeMap;

use control::consensus::disagreement;
use rundata::Sample;

/// The disagreement max_{i,j} ‖ξ_i − ξ_j‖_∞ among the agents recorded at each tick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Disagreement {
    /// (time, disagreement) per recorded tick, in time order.
    pub points: Vec<(f64, f64)>,
}

impl Disagreement {
    /// Groups `samples` by tick (any order) and measures each tick's spread. Only ticks with at
    /// least two agents recorded count.
    pub fn from_samples(samples: &[Sample]) -> Self {
        let mut by_tick: BTreeMap<u64, (f64, Vec<&[f64]>)> = BTreeMap::new();
        for s in samples {
            let entry = by_tick
                .entry(s.tick)
                .or_insert_with(|| (s.time, Vec::new()));
            entry.1.push(&s.xi);
        }
        let points = by_tick
            .into_values()
            .filter(|(_, xs)| xs.len() >= 2)
            .map(|(t, xs)| (t, disagreement(xs)))
            .collect();
        Self { points }
    }

    /// Wall mode: agents update on their own clocks, so their samples share no tick. On a grid
    /// of `step` seconds from 0 to the last sample, each agent contributes its newest sample at
    /// or before the grid time (a zero-order hold, as a neighbour would see it).
    pub fn on_time_grid(samples: &[Sample], step: f64) -> Self {
        let mut by_agent: BTreeMap<usize, Vec<(f64, &[f64])>> = BTreeMap::new();
        for s in samples {
            by_agent
                .entry(s.agent.index())
                .or_default()
                .push((s.time, &s.xi));
        }
        for series in by_agent.values_mut() {
            series.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let t_end = samples.iter().map(|s| s.time).fold(0.0, f64::max);
        let steps = if step > 0.0 {
            (t_end / step).floor() as usize
        } else {
            0
        };
        let mut points = Vec::with_capacity(steps + 1);
        for g in 0..=steps {
            let t = g as f64 * step;
            let held: Vec<&[f64]> = by_agent
                .values()
                .filter_map(|series| {
                    let k = series.partition_point(|(ts, _)| *ts <= t + 1e-12);
                    (k > 0).then(|| series[k - 1].1)
                })
                .collect();
            if held.len() >= 2 {
                points.push((t, disagreement(held)));
            }
        }
        Self { points }
    }

    /// The series a run's mode calls for: per tick (stepped) or on a grid of `dt` (wall).
    pub fn of_run(samples: &[Sample], mode: scenario::Mode, dt: f64) -> Self {
        match mode {
            scenario::Mode::Stepped => Self::from_samples(samples),
            scenario::Mode::Wall => Self::on_time_grid(samples, dt),
        }
    }

    /// The disagreement at the first recorded tick.
    pub fn initial(&self) -> Option<f64> {
        self.points.first().map(|p| p.1)
    }

    /// The earliest time from which the disagreement stays ≤ `tolerance` until the end, if
    /// it ends inside the tolerance.
    ///
    /// ```
    /// let d = laws::information::Disagreement { points: vec![(0.0, 1.0), (1.0, 0.1), (2.0, 0.3), (3.0, 0.01)] };
    /// assert_eq!(d.time_to_tolerance(0.2), Some(3.0));
    /// assert_eq!(d.time_to_tolerance(0.001), None);
    /// ```
    pub fn time_to_tolerance(&self, tolerance: f64) -> Option<f64> {
        let last_outside = self.points.iter().rposition(|p| p.1 > tolerance);
        match last_outside {
            None => self.points.first().map(|p| p.0),
            Some(k) => self.points.get(k + 1).map(|p| p.0),
        }
    }

    /// The measured exponential decay rate: minus the least-squares slope of ln(disagreement)
    /// over time, fitted on the asymptotic stretch where the disagreement has fallen below a
    /// tenth of its initial value but is still above round-off (10⁻⁹ of it). None when the
    /// stretch has fewer than ten points.
    pub fn measured_rate(&self) -> Option<f64> {
        let d0 = self.initial()?;
        if d0 <= 0.0 {
            return None;
        }
        let start = self.points.iter().position(|p| p.1 <= 0.1 * d0)?;
        let floor = (1e-9 * d0).max(1e-13);
        let window: Vec<(f64, f64)> = self.points[start..]
            .iter()
            .take_while(|p| p.1 > floor)
            .map(|p| (p.0, p.1.ln()))
            .collect();
        if window.len() < 10 {
            return None;
        }
        let n = window.len() as f64;
        let mean_t = window.iter().map(|p| p.0).sum::<f64>() / n;
        let mean_y = window.iter().map(|p| p.1).sum::<f64>() / n;
        let cov: f64 = window.iter().map(|p| (p.0 - mean_t) * (p.1 - mean_y)).sum();
        let var: f64 = window.iter().map(|p| (p.0 - mean_t).powi(2)).sum();
        (var > 0.0).then(|| -cov / var)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(agent: usize, tick: u64, xi: f64) -> Sample {
        Sample {
            agent: wire::AgentId::from_index(agent),
            tick,
            time: tick as f64 * 0.1,
            xi: vec![xi],
            vehicle: None,
        }
    }

    #[test]
    fn the_rate_of_a_pure_exponential_is_recovered() {
        let mut samples = Vec::new();
        for k in 0..400 {
            let d = (-0.7 * k as f64 * 0.1).exp();
            samples.push(sample(1, k, d));
            samples.push(sample(0, k, 0.0));
        }
        let rate = Disagreement::from_samples(&samples)
            .measured_rate()
            .unwrap();
        assert!((rate - 0.7).abs() < 1e-9, "rate {rate}");
    }

    #[test]
    fn the_time_grid_holds_each_agents_newest_value() {
        let at = |agent, time: f64, xi: f64| Sample {
            agent: wire::AgentId::from_index(agent),
            tick: 0,
            time,
            xi: vec![xi],
            vehicle: None,
        };
        let samples = [
            at(0, 0.0, 0.0),
            at(1, 0.0, 4.0),
            at(1, 0.5, 2.0),
            at(0, 0.7, 1.0),
        ];
        let d = Disagreement::on_time_grid(&samples, 0.25);
        let values: Vec<f64> = d.points.iter().map(|p| p.1).collect();
        assert_eq!(values, vec![4.0, 4.0, 2.0]);
    }

    #[test]
    fn ticks_with_a_single_agent_do_not_count() {
        let d = Disagreement::from_samples(&[sample(0, 0, 1.0), sample(1, 1, 2.0)]);
        assert!(d.points.is_empty());
    }
}
