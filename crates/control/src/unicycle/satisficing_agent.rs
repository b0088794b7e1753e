//! One robot of the satisficing formation of Sec. 4.3 as a plain struct, for a distributed run:
//! its own copy `s_i` of the formation parameter, its pose, its tracker (4.31), and its share
//! of the formation measure (4.29).
//!
//! (4.29) is a sum over the robots, `F = Σ β_i V_i`, and so are `∂F/∂x ẋ` and `∂F/∂s`
//! ([`FormationTerms`]). Each robot publishes its own terms; each robot adds up its own and its
//! neighbours' in agent order and advances its `s_i` by (4.30). On a complete graph with
//! perfect links every robot sees the same sum and the same `s`, and the run is the
//! centralized [`SpiralClosedLoop`] exactly (tested bit for bit); on a sparser graph each robot
//! runs (4.30) on its neighbourhood's share of `F`.
//!
//! Per tick: [`SatisficingAgent::evaluate`] at the current pose and `s_i` (what it publishes),
//! [`SatisficingAgent::hold`] with the summed terms, [`SatisficingAgent::step_by`] `dt`
//! (RK4 with `(v, ω)` held, `s_i ← s_i + ṡ_i dt` kept in `[s₁, s₂]`) — the order of
//! [`SpiralClosedLoop::step`].
//!
//! As a [`Law`] (docs/PROTOCOL.md §9.8) the robot publishes `[s_i, β_i V_i, β_i ∂V_i/∂x_i ẋ_i,
//! β_i ∂V_i/∂s]`, its parameter and its share of (4.29) at the tick; each update adds the shares
//! of itself and of the neighbours heard **in agent order** (the centralized sum's order, so
//! the sum is bit-identical to it) and holds `(v_i, ω_i)` and `ṡ_i` of (4.30); its snapshot
//! records `ξ = [s_i]`, `state = [x, y, φ, x_h, y_h]`, `desired = z^d`, `controls = [v, ω,
//! u_x, u_y]`.

use super::{SatisficingTracker, SpiralClosedLoop, SpiralFormation, TrackerOutput};
use crate::law::{Heard, Law, Snapshot, Step};
use crate::satisficing::{FormationTerms, ParameterLaw, SatisficingError};
use crate::trajectory::Pose;
use crate::uav::{VelocityCommand, step_kinematics};
use wire::{AgentId, Measures, VehicleSample};

/// Components of a satisficing robot's published state: `s` and the three terms of (4.29).
pub const SATISFICING_STATE_LEN: usize = 4;

/// One robot of the spiral formation (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct SatisficingAgent {
    /// Which robot of the formation (0-based), i.e. which place `z_i^d(s)` it tracks.
    index: usize,
    formation: SpiralFormation,
    law: ParameterLaw,
    tracker: SatisficingTracker,
    pose: Pose,
    s: f64,
    /// `(v, ω)` and `ṡ_i` of the latest update, held over the step.
    held: Option<(VelocityCommand, f64)>,
    /// The plant step of [`Law::advance`], seconds.
    dt: f64,
    /// The tracker at the current pose and `s`, or why it could not be formed.
    output: Result<TrackerOutput, SatisficingError>,
    /// What the robot publishes: `s` and its share of (4.29).
    published: [f64; SATISFICING_STATE_LEN],
    /// `max_j |s_i − s_j|` over the neighbours of the latest update.
    sync_error: f64,
}

impl SatisficingAgent {
    /// Robot `index` of `formation`, at `pose` with parameter `s`, stepped by `dt` seconds as a
    /// [`Law`].
    pub fn new(
        index: usize,
        formation: SpiralFormation,
        law: ParameterLaw,
        tracker: SatisficingTracker,
        pose: Pose,
        s: f64,
    ) -> Self {
        let mut agent = Self {
            index,
            formation,
            law,
            tracker,
            pose,
            s,
            held: None,
            dt: 0.0,
            output: Err(SatisficingError::NonFinite { what: "the pose" }),
            published: [s, 0.0, 0.0, 0.0],
            sync_error: 0.0,
        };
        agent.refresh();
        agent
    }

    /// The same robot with plant step `dt` seconds for [`Law::advance`].
    pub fn with_step(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// Re-evaluates the tracker at the current pose and `s`, and what the robot publishes.
    fn refresh(&mut self) {
        self.output = self.evaluate();
        let t = self.output.as_ref().map(|o| o.terms).unwrap_or_default();
        self.published = [self.s, t.measure, t.rate_x, t.rate_s];
    }

    /// The robots of a centralized closed loop, each with its own copy of `s`.
    ///
    /// ```
    /// use control::trajectory::Pose;
    /// use control::unicycle::{SatisficingAgent, SatisficingTracker, SpiralClosedLoop, SpiralFormation};
    /// let sim = SpiralClosedLoop::dissertation(
    ///     SpiralFormation::dissertation(1.0),
    ///     SatisficingTracker::dissertation(0.2, 0.1, 0.5),
    ///     0.5,
    ///     0.01,
    ///     [Pose::new(5.0, 0.0, 1.5), Pose::new(-5.0, 0.0, 1.6)],
    /// );
    /// let [a, b] = SatisficingAgent::of_closed_loop(&sim);
    /// assert_eq!((a.s(), b.s()), (sim.s, sim.s));
    /// assert_eq!(b.pose(), &sim.poses[1]);
    /// ```
    pub fn of_closed_loop(sim: &SpiralClosedLoop) -> [Self; 2] {
        std::array::from_fn(|i| {
            Self::new(i, sim.formation, sim.law, sim.tracker, sim.poses[i], sim.s)
        })
    }

    /// The pose now.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// `s_i` now.
    pub fn s(&self) -> f64 {
        self.s
    }

    /// The parameter law (4.30) it runs.
    pub fn law(&self) -> &ParameterLaw {
        &self.law
    }

    /// Its tracker (4.31) at the current pose and `s_i`: the control it would apply and its
    /// share of `F` (4.29).
    pub fn evaluate(&self) -> Result<TrackerOutput, SatisficingError> {
        let f = &self.formation;
        self.tracker.update(
            &self.pose,
            f.desired(self.index, self.s),
            f.d_desired_ds(self.index, self.s),
        )
    }

    /// The update: hold `own.command` (from [`Self::evaluate`] at this tick) and `ṡ_i` of
    /// (4.30) from `total`, the terms summed over this robot and the neighbours it heard.
    /// Returns `ṡ_i`.
    pub fn hold(&mut self, own: &TrackerOutput, total: &FormationTerms) -> f64 {
        let dx0_ds = self.formation.d_virtual_center_ds(self.s).norm();
        let s_dot = self.law.s_dot(self.s, total, dx0_ds);
        self.held = Some((own.command, s_dot));
        s_dot
    }

    /// One step of `dt_s` with the held `(v, ω)` and `ṡ_i` (standing still, `s_i` fixed,
    /// before the first update).
    pub fn step_by(&mut self, dt_s: f64) {
        if let Some((command, s_dot)) = self.held {
            self.pose = step_kinematics(&self.pose, command, dt_s);
            self.s = self.law.advance(self.s, s_dot, dt_s);
        }
        self.refresh();
    }
}

/// A neighbour's `s_j` and share of (4.29), from its published state.
fn neighbour_share(value: &[f64]) -> Option<(f64, FormationTerms)> {
    match *value {
        [s, measure, rate_x, rate_s] => Some((
            s,
            FormationTerms {
                measure,
                rate_x,
                rate_s,
            },
        )),
        _ => None,
    }
}

impl Law for SatisficingAgent {
    fn state(&self) -> &[f64] {
        &self.published
    }

    /// Adds this robot's share and the shares heard, in agent order, and holds the controls
    /// and `ṡ_i` of (4.30). Does nothing where the control does not exist ([`Law::failure`]
    /// reports it).
    fn update(&mut self, _step: &Step, heard: &[Heard<'_>]) {
        let Ok(own) = self.output else { return };
        let me = AgentId::from_index(self.index);
        let mut shares: Vec<(AgentId, f64, FormationTerms)> = heard
            .iter()
            .filter_map(|h| neighbour_share(h.value).map(|(s, t)| (h.sender, s, t)))
            .collect();
        shares.push((me, self.s, own.terms));
        shares.sort_by_key(|(j, _, _)| *j);
        let total = summed_terms(shares.iter().map(|(_, _, t)| t));
        self.sync_error = shares
            .iter()
            .map(|(_, s, _)| (s - self.s).abs())
            .fold(0.0, f64::max);
        self.hold(&own, &total);
    }

    fn advance(&mut self) {
        self.step_by(self.dt);
    }

    fn snapshot(&self, _pattern: usize) -> Snapshot {
        let p = self.pose;
        let goal_error = self.law.s2 - self.s;
        let (z, desired, controls, tracking_error) = match &self.output {
            Ok(o) => {
                // As the study records it: z^d = z − e, and ‖z − z^d‖ from those numbers.
                let desired = [o.z.x - o.error.x, o.z.y - o.error.y];
                (
                    [o.z.x, o.z.y],
                    desired.to_vec(),
                    vec![o.command.v, o.command.omega, o.u.x, o.u.y],
                    (o.z.x - desired[0]).hypot(o.z.y - desired[1]),
                )
            }
            Err(_) => ([f64::NAN; 2], Vec::new(), Vec::new(), f64::NAN),
        };
        Snapshot {
            xi: vec![self.s],
            vehicle: Some(VehicleSample {
                state: vec![p.x, p.y, p.heading, z[0], z[1]],
                desired,
                controls,
                tracking_error,
                goal_error,
                sync_error: self.sync_error,
            }),
            measures: Measures {
                goal_error,
                sync_error: self.sync_error,
                tracking_error,
            },
        }
    }

    fn failure(&self) -> Option<String> {
        self.output.as_ref().err().map(|e| {
            format!(
                "the satisficing control of robot {} does not exist at s = {}: {e}",
                AgentId::from_index(self.index),
                self.s
            )
        })
    }
}

/// The terms of `shares` added in the order given (agent order), as [`SpiralClosedLoop`] adds
/// them: `Σ β_j V_j`, `Σ β_j ∂V_j/∂x_j ẋ_j`, `Σ β_j ∂V_j/∂s`.
pub fn summed_terms<'a>(shares: impl IntoIterator<Item = &'a FormationTerms>) -> FormationTerms {
    shares.into_iter().copied().sum()
}

#[cfg(test)]
mod tests {
    use super::super::example_constants::*;
    use super::*;
    use nalgebra::Vector2;

    fn example() -> SpiralClosedLoop {
        let formation = SpiralFormation::dissertation(OMEGA0_RAD);
        let tracker = SatisficingTracker::dissertation(OFFSET_M, KAPPA, NU_FRACTION);
        let errors = [Vector2::new(0.4, 0.3), Vector2::new(-0.3, 0.3)];
        let poses =
            SpiralClosedLoop::poses_with_errors(&formation, OFFSET_M, 0.0, errors, [1.5, 1.6]);
        SpiralClosedLoop::dissertation(formation, tracker, V0, DELTA, poses)
    }

    #[test]
    fn two_agents_exchanging_their_terms_are_the_centralized_loop_bit_for_bit() {
        let dt = 0.01;
        let mut sim = example();
        let mut agents = SatisficingAgent::of_closed_loop(&sim);
        for _ in 0..35_000 {
            let step = sim.step(dt).expect("the centralized loop runs");
            let outputs = agents
                .each_ref()
                .map(|a| a.evaluate().expect("each robot's control exists"));
            let total = summed_terms(outputs.iter().map(|o| &o.terms));
            assert_eq!(total, step.terms);
            for (agent, own) in agents.iter_mut().zip(&outputs) {
                assert_eq!(agent.hold(own, &total), step.s_dot);
                agent.step_by(dt);
            }
            for (agent, pose) in agents.iter().zip(&sim.poses) {
                assert_eq!(agent.pose(), pose);
                assert_eq!(agent.s(), sim.s);
            }
        }
        assert_eq!(
            sim.s, sim.law.s2,
            "the run reached s₂ (the check covers both phases)"
        );
    }

    #[test]
    fn a_robot_that_hears_no_one_still_drives_its_own_share_of_f_down() {
        // Alone, robot 2 runs (4.30) on its own V alone: it still converges onto its place.
        let sim = example();
        let [_, mut alone] = SatisficingAgent::of_closed_loop(&sim);
        let first = alone.evaluate().expect("control exists").terms.measure;
        for _ in 0..20_000 {
            let own = alone.evaluate().expect("control exists");
            alone.hold(&own, &own.terms);
            alone.step_by(0.01);
        }
        let last = alone.evaluate().expect("control exists").terms.measure;
        assert!(alone.s() > 0.0, "s advanced");
        assert!(last < first, "its share of F fell: {first} → {last}");
    }

    #[test]
    fn before_its_first_update_a_robot_stands_still() {
        let sim = example();
        let [mut a, _] = SatisficingAgent::of_closed_loop(&sim);
        a.step_by(0.01);
        assert_eq!(a.pose(), &sim.poses[0]);
        assert_eq!(a.s(), sim.s);
    }
}
