//! Samples regrouped by tick: the disagreement over time, the time it takes to reach a
//! tolerance, and the measured exponential decay rate.

use std::collections::BTreeMap;

use control::consensus::disagreement;
use reference::Sample;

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

    /// The disagreement at the first recorded tick.
    pub fn initial(&self) -> Option<f64> {
        self.points.first().map(|p| p.1)
    }

    /// The earliest time from which the disagreement stays ≤ `tolerance` until the end, if
    /// it ends inside the tolerance.
    ///
    /// ```
    /// let d = record::Disagreement { points: vec![(0.0, 1.0), (1.0, 0.1), (2.0, 0.3), (3.0, 0.01)] };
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
            agent,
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
    fn ticks_with_a_single_agent_do_not_count() {
        let d = Disagreement::from_samples(&[sample(0, 0, 1.0), sample(1, 1, 2.0)]);
        assert!(d.points.is_empty());
    }
}
