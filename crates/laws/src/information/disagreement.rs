//! Samples regrouped by tick: the disagreement over time, the time it takes to reach a
//! tolerance, and the measured exponential rate, fitted to the disagreement's upper envelope.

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

    /// The measured exponential rate of the disagreement, 1/s (negative when it grows): minus
    /// the least-squares slope of the log of its upper envelope against time, so that a decay
    /// that oscillates is measured by its peaks, not by the troughs between them.
    ///
    /// - **The stretch** starts where the disagreement has fallen to a tenth of its initial
    ///   level (the largest value of the run's first tenth: past the fast modes), or half way
    ///   through the run if it never does (a rate near zero), and ends with the last point
    ///   above the floor: round-off (10⁻⁹ of the initial value) and, for a run that ends on a
    ///   floor (its last tenth low and not growing, [`GROWTH_RATIO`]), [`NOISE_FLOOR_FACTOR`]
    ///   times the median of the run's last tenth (where noise on the links holds it up).
    /// - **The envelope** is the stretch's peaks (its local maxima) when there are at least
    ///   [`MIN_PEAKS`] of them over at least half the stretch, and the stretch itself
    ///   otherwise (a decay that does not oscillate is its own envelope).
    ///
    /// None when the envelope has too few points (fewer than [`MIN_PEAKS`] peaks, or ten
    /// points of a stretch without them).
    pub fn measured_rate(&self) -> Option<f64> {
        let points = &self.points;
        let n = points.len();
        // The initial level: the largest value of the run's first tenth (its first sample,
        // unless that falls in a trough of an oscillation).
        let d0 = points[..n.div_ceil(10)]
            .iter()
            .map(|p| p.1)
            .fold(0.0, f64::max);
        if d0 <= 0.0 {
            return None;
        }
        let tenth = n.div_ceil(10);
        let level = |at: &[(f64, f64)]| median(at.iter().map(|p| p.1).collect());
        let tail_median = level(&points[n - tenth..]);
        let before_median = level(&points[n.saturating_sub(2 * tenth)..n - tenth]);
        // The run ends on a floor when its last tenth is low and no longer grows.
        let on_a_floor = tail_median < 0.1 * d0 && tail_median <= GROWTH_RATIO * before_median;
        let mut floor = (1e-9 * d0).max(1e-13);
        if on_a_floor {
            floor = floor.max(NOISE_FLOOR_FACTOR * tail_median);
        }
        let t_mid = 0.5 * (points[0].0 + points[n - 1].0);
        let start = points
            .iter()
            .position(|p| p.1 <= 0.1 * d0 || p.0 >= t_mid)?;
        let end = points.iter().rposition(|p| p.1 > floor)?;
        let stretch = points.get(start..=end)?;
        let peaks: Vec<(f64, f64)> = stretch
            .windows(3)
            .filter(|w| w[0].1 < w[1].1 && w[1].1 >= w[2].1 && w[1].1 > floor)
            .map(|w| w[1])
            .collect();
        let span =
            |xs: &[(f64, f64)]| xs.last().map_or(0.0, |l| l.0) - xs.first().map_or(0.0, |f| f.0);
        let envelope: Vec<(f64, f64)> =
            if peaks.len() >= MIN_PEAKS && span(&peaks) >= 0.5 * span(stretch) {
                peaks
            } else if stretch.len() >= 10 {
                stretch.iter().copied().filter(|p| p.1 > floor).collect()
            } else {
                return None;
            };
        if envelope.len() < MIN_PEAKS {
            return None;
        }
        let logs: Vec<(f64, f64)> = envelope.iter().map(|p| (p.0, p.1.ln())).collect();
        slope(&logs).map(|s| -s)
    }
}

/// A decay's fit ends where the disagreement comes within this factor of the level the run
/// ends at (the noise floor, when noise holds it up).
pub const NOISE_FLOOR_FACTOR: f64 = 10.0;

/// A last tenth whose median is more than this factor above the tenth's before it grows: it
/// is not a floor (a run that diverges after a fast transient).
pub const GROWTH_RATIO: f64 = 1.1;

/// The fewest peaks that make an envelope.
pub const MIN_PEAKS: usize = 4;

/// The median of `values` (0 when empty).
///
/// ```
/// assert_eq!(laws::information::median(vec![3.0, 1.0, 2.0, 10.0]), 2.5);
/// ```
pub fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => values[n / 2],
        _ => 0.5 * (values[n / 2 - 1] + values[n / 2]),
    }
}

/// The least-squares slope of `points`; None without two distinct times.
fn slope(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    let mean_t = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / n;
    let cov: f64 = points.iter().map(|p| (p.0 - mean_t) * (p.1 - mean_y)).sum();
    let var: f64 = points.iter().map(|p| (p.0 - mean_t).powi(2)).sum();
    (var > 0.0).then(|| cov / var)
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

    /// A series of `duration` seconds sampled every `dt`.
    fn series(duration: f64, dt: f64, d: impl Fn(f64) -> f64) -> Disagreement {
        let steps = (duration / dt).round() as usize;
        Disagreement {
            points: (0..=steps)
                .map(|k| {
                    let t = k as f64 * dt;
                    (t, d(t))
                })
                .collect(),
        }
    }

    proptest::proptest! {
        /// An oscillating decay, deep (|cos|, down to zero) or shallow, is measured by its
        /// envelope: within 1 % of its rate.
        #[test]
        fn an_oscillating_decay_is_measured_by_its_envelope(
            rate in 0.2f64..2.0,
            periods in 8.0f64..40.0,
            phase in 0.0f64..std::f64::consts::TAU,
            deep: bool,
        ) {
            let duration = 16.0 / rate;
            let omega = std::f64::consts::TAU * periods / duration;
            let dt = duration / (periods * 40.0);
            let d = series(duration, dt, |t| {
                let wave = (omega * t + phase).cos();
                let shape = if deep { wave.abs() } else { 1.0 + 0.5 * wave };
                (-rate * t).exp() * shape
            });
            let measured = d.measured_rate().unwrap();
            proptest::prop_assert!((measured - rate).abs() < 0.01 * rate, "{measured} vs {rate}");
        }
    }

    #[test]
    fn a_growing_oscillation_has_a_negative_rate() {
        let d = series(60.0, 0.01, |t| {
            (-3.0 * t).exp() + 1e-3 * (0.05 * t).exp() * (1.0 + 0.5 * (2.0 * t).cos())
        });
        let measured = d.measured_rate().unwrap();
        assert!((measured + 0.05).abs() < 0.0005, "{measured}");
    }

    #[test]
    fn a_decay_onto_a_noise_floor_is_measured_above_it() {
        let d = series(60.0, 0.01, |t| {
            (-0.5 * t).exp() + 1e-7 * (1.0 + 0.5 * (37.0 * t).sin() * (5.0 * t).cos())
        });
        let measured = d.measured_rate().unwrap();
        assert!((measured - 0.5).abs() < 0.01, "{measured}");
    }

    #[test]
    fn a_slow_decay_is_measured_over_the_second_half() {
        let d = series(40.0, 0.01, |t| {
            (-0.004 * t).exp() * (1.0 + 0.3 * (3.0 * t).cos())
        });
        let measured = d.measured_rate().unwrap();
        assert!((measured - 0.004).abs() < 0.0002, "{measured}");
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
