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
//! [`SatisficingAgent::update`] with the summed terms, [`SatisficingAgent::advance`] by `dt`
//! (RK4 with `(v, ω)` held, `s_i ← s_i + ṡ_i dt` kept in `[s₁, s₂]`) — the order of
//! [`SpiralClosedLoop::step`].

use super::{SatisficingTracker, SpiralClosedLoop, SpiralFormation, TrackerOutput};
use crate::satisficing::{FormationTerms, ParameterLaw, SatisficingError};
use crate::trajectory::Pose;
use crate::uav::{VelocityCommand, step_kinematics};

/// One robot of the spiral formation (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

impl SatisficingAgent {
    /// Robot `index` of `formation`, at `pose` with parameter `s`.
    pub fn new(
        index: usize,
        formation: SpiralFormation,
        law: ParameterLaw,
        tracker: SatisficingTracker,
        pose: Pose,
        s: f64,
    ) -> Self {
        Self {
            index,
            formation,
            law,
            tracker,
            pose,
            s,
            held: None,
        }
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
    pub fn update(&mut self, own: &TrackerOutput, total: &FormationTerms) -> f64 {
        let dx0_ds = self.formation.d_virtual_center_ds(self.s).norm();
        let s_dot = self.law.s_dot(self.s, total, dx0_ds);
        self.held = Some((own.command, s_dot));
        s_dot
    }

    /// One step of `dt_s` with the held `(v, ω)` and `ṡ_i` (standing still, `s_i` fixed,
    /// before the first update).
    pub fn advance(&mut self, dt_s: f64) {
        if let Some((command, s_dot)) = self.held {
            self.pose = step_kinematics(&self.pose, command, dt_s);
            self.s = self.law.advance(self.s, s_dot, dt_s);
        }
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
            let outputs = agents.map(|a| a.evaluate().expect("each robot's control exists"));
            let total = summed_terms(outputs.iter().map(|o| &o.terms));
            assert_eq!(total, step.terms);
            for (agent, own) in agents.iter_mut().zip(&outputs) {
                assert_eq!(agent.update(own, &total), step.s_dot);
                agent.advance(dt);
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
            alone.update(&own, &own.terms);
            alone.advance(0.01);
        }
        let last = alone.evaluate().expect("control exists").terms.measure;
        assert!(alone.s() > 0.0, "s advanced");
        assert!(last < first, "its share of F fell: {first} → {last}");
    }

    #[test]
    fn before_its_first_update_a_robot_stands_still() {
        let sim = example();
        let [mut a, _] = SatisficingAgent::of_closed_loop(&sim);
        a.advance(0.01);
        assert_eq!(a.pose(), &sim.poses[0]);
        assert_eq!(a.s(), sim.s);
    }
}
