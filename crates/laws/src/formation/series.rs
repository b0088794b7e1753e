//! The quantities of Figs. 4.6–4.9 from a formation run's samples: per-instant snapshots of the
//! agents, the average coordination error, each spacecraft's position and attitude tracking
//! errors, the relative errors of Fig. 4.8, and the controls.
//!
//! Stepped runs are grouped by tick. Wall runs share no ticks, so they are sampled on a time grid
//! with each agent's newest sample at or before the grid time (a zero-order hold, not older than
//! `stale_secs`).

use std::collections::BTreeMap;

use control::attitude::aligned_distance;
use control::formation::average_coordination_error;
use control::spacecraft::SpacecraftState;
use control::virtual_structure::CoordinationVector;
use rundata::Sample;
use scenario::Mode;

use crate::Scenario;

/// One agent at one instant, decoded.
#[derive(Debug, Clone, Copy)]
pub struct AgentPoint {
    /// 0-based agent.
    pub agent: usize,
    /// ξ_i.
    pub xi: CoordinationVector,
    /// X_i.
    pub state: SpacecraftState,
    /// X_i^d.
    pub desired: SpacecraftState,
    /// `[f_x, f_y, f_z, τ_x, τ_y, τ_z]`.
    pub controls: [f64; 6],
    /// `‖X_i − X_i^d‖`.
    pub tracking: f64,
}

impl AgentPoint {
    /// Decodes a vehicle sample; `None` if it is not a spacecraft sample.
    pub fn of(s: &Sample) -> Option<Self> {
        let v = s.vehicle.as_ref()?;
        let c = v.controls.get(..6)?;
        Some(Self {
            agent: s.agent.index(),
            xi: CoordinationVector::from_slice(&s.xi).ok()?,
            state: SpacecraftState::from_slice(&v.state).ok()?,
            desired: SpacecraftState::from_slice(&v.desired).ok()?,
            controls: [c[0], c[1], c[2], c[3], c[4], c[5]],
            tracking: v.tracking_error,
        })
    }

    /// `‖r_i − r_i^d‖` (m), Fig. 4.7.
    pub fn position_error(&self) -> f64 {
        (self.state.position - self.desired.position).norm()
    }

    /// `‖q_i − q_i^d‖` (sign-aligned), Fig. 4.7.
    pub fn attitude_error(&self) -> f64 {
        aligned_distance(&self.state.attitude, &self.desired.attitude)
    }
}

/// The agents recorded at one instant, in agent order.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Simulated time (s).
    pub time: f64,
    /// The agents present.
    pub agents: Vec<AgentPoint>,
}

impl Snapshot {
    /// Agent `i` (0-based), if present.
    pub fn agent(&self, i: usize) -> Option<&AgentPoint> {
        self.agents.iter().find(|a| a.agent == i)
    }

    /// Fig. 4.6: `(1/N) Σ ‖ξ_i − ξ̄‖` over the agents present.
    pub fn coordination_error(&self) -> f64 {
        let xis: Vec<CoordinationVector> = self.agents.iter().map(|a| a.xi).collect();
        average_coordination_error(&xis)
    }

    /// Fig. 4.8 (1-based agents as in the text): `|‖r1−r2‖ − ‖r1−r6‖|`, `|‖r3−r7‖ − ‖r5−r9‖|`,
    /// `‖q1−q4‖`, `‖q4−q7‖`, `‖q7−q1‖`; `None` unless agents 1–7 and 9 are present.
    pub fn relative_errors(&self) -> Option<[f64; 5]> {
        let s = |k: usize| self.agent(k - 1).map(|a| a.state);
        let (s1, s2, s3, s4, s5) = (s(1)?, s(2)?, s(3)?, s(4)?, s(5)?);
        let (s6, s7, s9) = (s(6)?, s(7)?, s(9)?);
        let d = |a: &SpacecraftState, b: &SpacecraftState| (a.position - b.position).norm();
        let q =
            |a: &SpacecraftState, b: &SpacecraftState| aligned_distance(&a.attitude, &b.attitude);
        Some([
            (d(&s1, &s2) - d(&s1, &s6)).abs(),
            (d(&s3, &s7) - d(&s5, &s9)).abs(),
            q(&s1, &s4),
            q(&s4, &s7),
            q(&s7, &s1),
        ])
    }
}

/// The snapshots of a run, in time order (module doc).
pub fn snapshots(samples: &[Sample], scenario: &Scenario) -> Vec<Snapshot> {
    match scenario.run.mode {
        Mode::Stepped => by_tick(samples),
        Mode::Wall => {
            let dt = scenario.run.dt();
            let step = dt * scenario.record.every().max(1) as f64;
            let longest = scenario
                .timing
                .periods_secs()
                .iter()
                .copied()
                .fold(dt, f64::max);
            on_time_grid(samples, step, longest + 2.0 * step)
        }
    }
}

/// Stepped runs: one snapshot per recorded tick.
pub fn by_tick(samples: &[Sample]) -> Vec<Snapshot> {
    let mut ticks: BTreeMap<u64, Snapshot> = BTreeMap::new();
    for s in samples {
        if let Some(p) = AgentPoint::of(s) {
            ticks
                .entry(s.tick)
                .or_insert_with(|| Snapshot {
                    time: s.time,
                    agents: Vec::new(),
                })
                .agents
                .push(p);
        }
    }
    ticks
        .into_values()
        .map(|mut snap| {
            snap.agents.sort_by_key(|a| a.agent);
            snap.agents.dedup_by_key(|a| a.agent);
            snap
        })
        .collect()
}

fn on_time_grid(samples: &[Sample], step: f64, stale_secs: f64) -> Vec<Snapshot> {
    let mut by_agent: BTreeMap<usize, Vec<(f64, AgentPoint)>> = BTreeMap::new();
    for s in samples {
        if let Some(p) = AgentPoint::of(s) {
            by_agent
                .entry(s.agent.index())
                .or_default()
                .push((s.time, p));
        }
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
    (0..=steps)
        .map(|g| {
            let t = g as f64 * step;
            let agents = by_agent
                .values()
                .filter_map(|series| {
                    let k = series.partition_point(|(ts, _)| *ts <= t + 1e-9);
                    (k > 0 && t - series[k - 1].0 <= stale_secs).then(|| series[k - 1].1)
                })
                .collect();
            Snapshot { time: t, agents }
        })
        .filter(|s| !s.agents.is_empty())
        .collect()
}

/// Agent `i`'s own samples, in time order.
pub fn agent_series(samples: &[Sample], i: usize) -> Vec<(f64, AgentPoint)> {
    let mut v: Vec<(f64, AgentPoint)> = samples
        .iter()
        .filter(|s| s.agent.index() == i)
        .filter_map(|s| AgentPoint::of(s).map(|p| (s.time, p)))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// `∫ f dt` of a time series by the trapezoid rule.
pub fn integral(series: &[(f64, f64)]) -> f64 {
    series
        .windows(2)
        .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use wire::VehicleSample;

    fn sample(agent: usize, tick: u64, x: f64) -> Sample {
        let xi = CoordinationVector::at_rest(
            nalgebra::Vector3::new(x, 0.0, 0.0),
            nalgebra::UnitQuaternion::identity(),
            nalgebra::Vector3::repeat(1.0),
        );
        let state = SpacecraftState::at_rest(
            nalgebra::Vector3::new(x + 1.0, 0.0, 0.0),
            nalgebra::UnitQuaternion::identity(),
        );
        let desired = SpacecraftState::at_rest(
            nalgebra::Vector3::new(x, 0.0, 0.0),
            nalgebra::UnitQuaternion::identity(),
        );
        Sample {
            agent: wire::AgentId::from_index(agent),
            tick,
            time: tick as f64 * 0.1,
            xi: xi.to_array().to_vec(),
            vehicle: Some(VehicleSample {
                state: state.to_array().to_vec(),
                desired: desired.to_array().to_vec(),
                controls: vec![0.0; 6],
                tracking_error: 1.0,
                goal_error: 0.0,
                sync_error: 0.0,
            }),
        }
    }

    #[test]
    fn ticks_group_agents_and_measure_fig_4_6_and_4_7() {
        let samples = [sample(1, 0, 2.0), sample(0, 0, 0.0), sample(0, 1, 1.0)];
        let snaps = by_tick(&samples);
        assert_eq!(snaps.len(), 2);
        assert_eq!(
            snaps[0].agents.iter().map(|a| a.agent).collect::<Vec<_>>(),
            [0, 1]
        );
        // ξ positions 0 and 2: mean 1, each 1 away
        assert!((snaps[0].coordination_error() - 1.0).abs() < 1e-15);
        assert!((snaps[0].agents[0].position_error() - 1.0).abs() < 1e-15);
        assert_eq!(snaps[0].agents[0].attitude_error(), 0.0);
        assert!(snaps[0].relative_errors().is_none());
    }

    #[test]
    fn the_time_grid_holds_but_forgets_stale_agents() {
        let mut late = sample(1, 0, 2.0);
        late.time = 0.05;
        let samples = [sample(0, 0, 0.0), late, sample(0, 30, 0.0)];
        let snaps = on_time_grid(&samples, 1.0, 1.5);
        let present: Vec<(f64, usize)> = snaps.iter().map(|s| (s.time, s.agents.len())).collect();
        // t = 0: agent 1 has not reported yet; t = 1: both held; t = 2: both stale (dropped);
        // t = 3: agent 0's new sample only
        assert_eq!(present, [(0.0, 1), (1.0, 2), (3.0, 1)]);
        assert!((integral(&[(0.0, 0.0), (2.0, 2.0)]) - 2.0).abs() < 1e-15);
    }
}
