//! The two-robot spiral closed loop of Sec. 4.3.3: satisficing controls (4.31) on each robot
//! and the formation parameter `s` driven by (4.30).

use super::{SatisficingTracker, SpiralFormation, TrackerOutput, off_axis_point};
use crate::satisficing::{ClassK, FormationTerms, ParameterLaw, SatisficingError};
use crate::trajectory::Pose;
use crate::uav::{VelocityCommand, step_kinematics};
use nalgebra::Vector2;

/// The spiral example: two unicycles, their trackers, and the shared parameter `s`.
///
/// Sampled like the agents run it: at each step both trackers and `ṡ` are evaluated at the
/// current state, then the unicycles are integrated with RK4 with their `(v, ω)` held and `s`
/// advances by `ṡ·dt` (kept in `[s₁, s₂]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpiralClosedLoop {
    /// The formation pattern.
    pub formation: SpiralFormation,
    /// The parameter law (4.30).
    pub law: ParameterLaw,
    /// The controller of each robot (the same for both).
    pub tracker: SatisficingTracker,
    /// Robot poses (robot 1 at index 0).
    pub poses: [Pose; 2],
    /// Formation parameter `s`.
    pub s: f64,
    /// Time (s).
    pub t_s: f64,
}

/// What one step of the spiral loop computed (at the step's start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpiralStep {
    /// Time (s).
    pub t_s: f64,
    /// `s`.
    pub s: f64,
    /// `ṡ` of (4.30).
    pub s_dot: f64,
    /// The summed terms: `F` (4.29), `∂F/∂x ẋ`, `∂F/∂s`.
    pub terms: FormationTerms,
    /// Each robot's tracker output.
    pub robots: [TrackerOutput; 2],
    /// Whether each robot's `u_i` lies in its robust satisficing set `S_R` (checked
    /// independently of how `u_i` was built).
    pub robust: [bool; 2],
}

impl SpiralClosedLoop {
    /// The text's setting: `s ∈ [0, 5]`, `F_U = 0.2`, `σ(V) = V²` in (4.30), with the
    /// unstated constants `v₀`, `δ` given here, the formation, tracker and initial poses.
    pub fn dissertation(
        formation: SpiralFormation,
        tracker: SatisficingTracker,
        v0: f64,
        delta: f64,
        poses: [Pose; 2],
    ) -> Self {
        let law = ParameterLaw {
            s1: 0.0,
            s2: 5.0,
            v0,
            delta,
            f_upper: 0.2,
            sigma: ClassK::Square,
        };
        Self {
            formation,
            law,
            tracker,
            poses,
            s: law.s1,
            t_s: 0.0,
        }
    }

    /// Poses whose off-axis points sit at `z_i^d(s) + errors[i]`, with the given headings.
    pub fn poses_with_errors(
        formation: &SpiralFormation,
        offset_m: f64,
        s: f64,
        errors: [Vector2<f64>; 2],
        headings_rad: [f64; 2],
    ) -> [Pose; 2] {
        std::array::from_fn(|i| {
            let z = formation.desired(i, s) + errors[i];
            let h = headings_rad[i];
            Pose::new(z.x - offset_m * h.cos(), z.y - offset_m * h.sin(), h)
        })
    }

    /// The formation measure `F` (4.29) at the current state.
    pub fn measure(&self) -> f64 {
        (0..2)
            .map(|i| {
                let e = off_axis_point(&self.poses[i], self.tracker.offset_m)
                    - self.formation.desired(i, self.s);
                self.tracker.beta * 0.5 * e.norm_squared()
            })
            .sum()
    }

    /// Controls, terms and `ṡ` at the current state, without advancing.
    pub fn evaluate(&self) -> Result<SpiralStep, SatisficingError> {
        self.evaluate_seen(&self.poses)
    }

    /// Controls, terms and `ṡ` from the poses `seen` (the measured poses: an overhead camera's,
    /// with its noise) at the current `s`, without advancing.
    pub fn evaluate_seen(&self, seen: &[Pose; 2]) -> Result<SpiralStep, SatisficingError> {
        let mut outputs = Vec::with_capacity(2);
        for (i, pose) in seen.iter().enumerate() {
            let f = &self.formation;
            outputs.push(self.tracker.update(
                pose,
                f.desired(i, self.s),
                f.d_desired_ds(i, self.s),
            )?);
        }
        let robots = [outputs[0], outputs[1]];
        let terms: FormationTerms = robots.iter().map(|r| r.terms).sum();
        let s_dot = self.law.s_dot(
            self.s,
            &terms,
            self.formation.d_virtual_center_ds(self.s).norm(),
        );
        let robust = robots.map(|r| r.point.in_robust_satisficing_set(&r.u));
        Ok(SpiralStep {
            t_s: self.t_s,
            s: self.s,
            s_dot,
            terms,
            robots,
            robust,
        })
    }

    /// One step of `dt_s`: evaluate, then advance the robots and `s`.
    pub fn step(&mut self, dt_s: f64) -> Result<SpiralStep, SatisficingError> {
        let poses = self.poses;
        self.step_seen(poses, dt_s)
    }

    /// One step of `dt_s` with the controls and `ṡ` evaluated from the poses `seen`; the true
    /// poses advance under them.
    pub fn step_seen(
        &mut self,
        seen: [Pose; 2],
        dt_s: f64,
    ) -> Result<SpiralStep, SatisficingError> {
        let out = self.evaluate_seen(&seen)?;
        let commands: [VelocityCommand; 2] = out.robots.map(|r| r.command);
        for (pose, command) in self.poses.iter_mut().zip(commands) {
            *pose = step_kinematics(pose, command, dt_s);
        }
        self.s = self.law.advance(self.s, out.s_dot, dt_s);
        self.t_s += dt_s;
        Ok(out)
    }
}

/// Default constants used by the tests of Sec. 4.3.3 (the text does not state them):
/// rotation `ω₀ = 1` rad per unit `s`, off-axis distance `L = 0.2` m, `κ = 0.1`, `c = 0.5`,
/// `v₀ = 0.5` m/s, `δ = 0.01`.
pub mod example_constants {
    /// `ω₀` (rad per unit `s`).
    pub const OMEGA0_RAD: f64 = 1.0;
    /// `L` (m).
    pub const OFFSET_M: f64 = 0.2;
    /// `κ` in `b = b̲ + κ`.
    pub const KAPPA: f64 = 0.1;
    /// `c = ‖ν‖`.
    pub const NU_FRACTION: f64 = 0.5;
    /// `v₀` (m/s).
    pub const V0: f64 = 0.5;
    /// `δ`.
    pub const DELTA: f64 = 0.01;
}

#[cfg(test)]
mod tests {
    use super::example_constants::*;
    use super::*;

    const DT: f64 = 0.01;

    /// Off-axis errors giving F(x(t₀), s(t₀)) = 0.1 (below F_U) and 0.43 (above), as in
    /// Figs. 4.11 and 4.13.
    fn errors_f_0_1() -> [Vector2<f64>; 2] {
        [Vector2::new(0.2, 0.1), Vector2::new(-0.1, 0.2)]
    }

    fn errors_f_0_43() -> [Vector2<f64>; 2] {
        [Vector2::new(0.4, 0.3), Vector2::new(-0.3, 0.3)]
    }

    fn example(errors: [Vector2<f64>; 2], kappa: f64) -> SpiralClosedLoop {
        let formation = SpiralFormation::dissertation(OMEGA0_RAD);
        let tracker = SatisficingTracker::dissertation(OFFSET_M, kappa, NU_FRACTION);
        // The robots face +y, the direction of travel of the virtual centre.
        let poses =
            SpiralClosedLoop::poses_with_errors(&formation, OFFSET_M, 0.0, errors, [1.5, 1.6]);
        SpiralClosedLoop::dissertation(formation, tracker, V0, DELTA, poses)
    }

    /// Runs until `s = s₂` and `settle_s` seconds more; returns the steps and the completion
    /// time. Asserts at every step that each `u_i` is in its robust satisficing set.
    fn run(mut sim: SpiralClosedLoop, settle_s: f64) -> (Vec<SpiralStep>, f64) {
        let mut steps = Vec::new();
        let mut completion = None;
        while completion.is_none_or(|t: f64| sim.t_s < t + settle_s) {
            let step = sim
                .step(DT)
                .expect("the satisficing control exists at every state");
            assert!(
                step.robust[0] && step.robust[1],
                "u ∉ S_R at t = {}",
                step.t_s
            );
            steps.push(step);
            if completion.is_none() && sim.s >= sim.law.s2 {
                completion = Some(sim.t_s);
            }
            assert!(
                sim.t_s < 2000.0,
                "s did not reach s₂ within 2000 s (s = {})",
                sim.s
            );
        }
        (steps, completion.unwrap_or(f64::NAN))
    }

    fn after_completion(steps: &[SpiralStep]) -> impl Iterator<Item = &SpiralStep> {
        steps.iter().skip_while(|s| s.s < 5.0)
    }

    #[test]
    fn starting_below_f_upper_the_formation_stays_below_it_and_s_completes() {
        let sim = example(errors_f_0_1(), KAPPA);
        assert!((sim.measure() - 0.1).abs() < 1e-12);
        let (steps, completion) = run(sim, 150.0);
        let f_max = steps.iter().map(|s| s.terms.measure).fold(0.0, f64::max);
        println!("F(t0) = 0.1: completion time {completion:.1} s, max F = {f_max:.5}");
        // Lemma 4.3.1: F(t₀) ≤ F_U ⇒ F(t) ≤ F_U for all t.
        assert!(f_max <= 0.2, "max F = {f_max}");
        // Fig. 4.11: F ≈ F_U while the formation moves.
        let mid = steps.iter().find(|s| s.s >= 2.5).unwrap();
        assert!(
            mid.terms.measure > 0.19,
            "F = {} at s = 2.5",
            mid.terms.measure
        );
        // Finite completion time, then F → 0 monotonically.
        assert!(completion.is_finite());
        let tail: Vec<f64> = after_completion(&steps).map(|s| s.terms.measure).collect();
        assert!(
            tail.windows(2).all(|w| w[1] <= w[0]),
            "F increased after s reached s₂"
        );
        assert!(
            *tail.last().unwrap() < 1e-6,
            "F = {} 150 s after completion",
            tail.last().unwrap()
        );
    }

    #[test]
    fn starting_above_f_upper_the_formation_falls_below_it_and_stays() {
        let sim = example(errors_f_0_43(), KAPPA);
        assert!((sim.measure() - 0.43).abs() < 1e-12);
        let (steps, completion) = run(sim, 150.0);
        let below = steps
            .iter()
            .position(|s| s.terms.measure < 0.2)
            .expect("F never fell below F_U");
        let t_below = steps[below].t_s;
        let f_max_after = steps[below..]
            .iter()
            .map(|s| s.terms.measure)
            .fold(0.0, f64::max);
        println!(
            "F(t0) = 0.43: below F_U after {t_below:.2} s (s = {:.4}), completion {completion:.1} s",
            steps[below].s
        );
        assert!(
            f_max_after <= 0.2,
            "F rose to {f_max_after} after falling below F_U"
        );
        // Proof of Theorem 4.3.2: while F ≥ F_U, Ḟ < 0, so F decreases monotonically until it
        // is below F_U.
        assert!(
            steps[..=below]
                .windows(2)
                .all(|w| w[1].terms.measure < w[0].terms.measure)
        );
        assert!(completion.is_finite());
        assert!(after_completion(&steps).last().unwrap().terms.measure < 1e-6);
    }

    #[test]
    fn a_larger_kappa_completes_sooner() {
        // b = b̲ + κ sets the gain of the satisficing control, and with F pinned near F_U the
        // formation can only move as fast as the robots close their errors.
        let times: Vec<f64> = [0.05, 0.1, 0.2, 0.5]
            .iter()
            .map(|&kappa| {
                let mut sim = example(errors_f_0_1(), kappa);
                while sim.s < sim.law.s2 {
                    sim.step(DT).unwrap();
                }
                sim.t_s
            })
            .collect();
        println!("completion times for κ = 0.05, 0.1, 0.2, 0.5: {times:?}");
        assert!(times.windows(2).all(|w| w[1] < w[0]), "{times:?}");
    }
}
