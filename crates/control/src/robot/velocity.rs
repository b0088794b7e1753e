//! The two velocity controllers of Sec. 5.3.2 — saturation (5.58)/(5.59) and discontinuous
//! (5.56)/(5.57) — as kinematic laws `φ(t, χ)` with the generalized time derivative that the
//! nonsmooth backstepping law (5.61) needs.

use super::model::RobotParams;
use crate::trajectory::{Pose, ReferenceSample};
use crate::uav::{
    ChainedCoordinates, ClfState, SaturationController, TrackingError, TransformedInputs,
    VelocityCommand, VelocityLimits, VelocityTracker,
};
use nalgebra::Vector2;

/// `sgn(a, b, c)`: `b` if `a < 0`, `0` if `a = 0`, `c` if `a > 0` (Sec. 5.3.2).
///
/// ```
/// use control::robot::sgn;
/// assert_eq!((sgn(-1.0, 2.0, 3.0), sgn(0.0, 2.0, 3.0), sgn(1.0, 2.0, 3.0)), (2.0, 0.0, 3.0));
/// ```
pub fn sgn(a: f64, b: f64, c: f64) -> f64 {
    if a < 0.0 {
        b
    } else if a > 0.0 {
        c
    } else {
        0.0
    }
}

/// A kinematic law `[v^c, ω^c] = φ(t, χ)` usable under nonsmooth backstepping.
pub trait VelocityLaw: VelocityTracker {
    /// The minimum-norm element `μ` of the generalized time derivative of `φ` along the
    /// motion with actual velocities `ξ = (v, ω)` (see [`SaturationVelocityController`] and
    /// [`DiscontinuousVelocityController`] for what that is for each law).
    fn phi_rate(
        &self,
        pose: &Pose,
        reference: &ReferenceSample,
        xi: VelocityCommand,
    ) -> Vector2<f64>;

    /// `λ` of (5.53) and `k` of (5.55), used by the backstepping term `(∂V₀/∂χ g)ᵀ`.
    fn clf_constants(&self) -> (f64, f64);
}

/// The saturation velocity controller (5.58)/(5.59): the UAV law of Lemma 5.2.3 with λ for m,
/// `v^c = sat(v_r cos x₀ − η_v x₂, v_min, v_max)`, `ω^c = sat(ω_r + η_ω x̄₀, −ω_max, ω_max)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SaturationVelocityController {
    /// The shared law of Sec. 5.2.
    pub law: SaturationController,
}

impl SaturationVelocityController {
    /// With Table 5.2's limits, λ and gains.
    ///
    /// ```
    /// use control::robot::{RobotParams, SaturationVelocityController};
    /// use control::trajectory::{Pose, ReferenceSample};
    /// use control::uav::VelocityTracker;
    /// let p = RobotParams::table_5_2();
    /// let c = SaturationVelocityController::new(&p);
    /// let r = ReferenceSample { pose: Pose::new(0.01, 0.0, 0.0), v: 0.17, omega: 0.0, ..Default::default() };
    /// let cmd = c.velocity_command(&Pose::default(), &r);
    /// assert!((cmd.v - (0.17 + 3.0 * 0.01)).abs() < 1e-12 && cmd.omega.abs() < 1e-12);
    /// ```
    pub fn new(params: &RobotParams) -> Self {
        Self {
            law: SaturationController {
                limits: params.limits,
                clf: params.clf,
                gains: params.gains,
            },
        }
    }
}

impl VelocityTracker for SaturationVelocityController {
    fn velocity_command(&self, measured: &Pose, reference: &ReferenceSample) -> VelocityCommand {
        self.law.track(measured, reference).command
    }
}

impl VelocityLaw for SaturationVelocityController {
    /// Where `φ` is unsaturated: `d v^c/dt = v̇_r cos x₀ − v_r sin x₀ ẋ₀ − η_v ẋ₂` and
    /// `d ω^c/dt = ω̇_r + η_ω ẋ̄₀`, with `ẋ₀ = ω_r − ω` (5.50a), `ẋ₂` from (5.50c) and `ẋ̄₀`
    /// from (5.54) at the actual `ξ`. Where it is saturated the derivative is 0; on the
    /// boundary the generalized derivative is the interval between the two, whose
    /// minimum-norm element is 0. At a jump of `v_r`, `ω_r` the one-sided value is used.
    fn phi_rate(
        &self,
        pose: &Pose,
        reference: &ReferenceSample,
        xi: VelocityCommand,
    ) -> Vector2<f64> {
        let c = &self.law;
        let error = TrackingError::new(pose, &reference.pose);
        let chained = ChainedCoordinates::from(error);
        let state = ClfState::from_chained(chained, c.clf.m);
        let x0 = chained.x0;
        let u = TransformedInputs::from_command(xi, reference, x0);
        let rates = state.derivative(c.clf.m, reference, u); // [ẋ̄₀, ẋ₁, ẋ₂]
        let x0_dot = u.u0;
        let v_raw = reference.v * x0.cos() - c.gains.eta_v * state.x2;
        let w_raw = reference.omega + c.gains.eta_omega * state.xbar0;
        let interior = |raw: f64, low: f64, high: f64| low < raw && raw < high;
        let l = &c.limits;
        Vector2::new(
            if interior(v_raw, l.v_min, l.v_max) {
                reference.dv_dt * x0.cos()
                    - reference.v * x0.sin() * x0_dot
                    - c.gains.eta_v * rates[2]
            } else {
                0.0
            },
            if interior(w_raw, -l.omega_max, l.omega_max) {
                reference.domega_dt + c.gains.eta_omega * rates[0]
            } else {
                0.0
            },
        )
    }

    fn clf_constants(&self) -> (f64, f64) {
        (self.law.clf.m, self.law.clf.k1)
    }
}

/// The discontinuous velocity controller (5.56)/(5.57): `u₀ = sgn(x̄₀, ω̄, ω̲)`,
/// `u₁ = sgn(x₂, v̄, v̲)`, i.e. `v^c ∈ {v_min, v_r, v_max}` by the sign of `x₂` and
/// `ω^c ∈ {ω_max, ω_r, −ω_max}` by the sign of `x̄₀`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DiscontinuousVelocityController {
    /// (5.45).
    pub limits: VelocityLimits,
    /// `λ` of (5.53).
    pub lambda: f64,
    /// `k` of (5.55) (only used by backstepping).
    pub k: f64,
}

impl DiscontinuousVelocityController {
    /// With Table 5.2's limits and λ.
    pub fn new(params: &RobotParams) -> Self {
        Self {
            limits: params.limits,
            lambda: params.clf.m,
            k: params.clf.k1,
        }
    }

    fn state(&self, pose: &Pose, reference: &ReferenceSample) -> ClfState {
        ClfState::from_chained(
            ChainedCoordinates::from(TrackingError::new(pose, &reference.pose)),
            self.lambda,
        )
    }
}

impl VelocityTracker for DiscontinuousVelocityController {
    fn velocity_command(&self, measured: &Pose, reference: &ReferenceSample) -> VelocityCommand {
        let s = self.state(measured, reference);
        let l = &self.limits;
        VelocityCommand {
            v: if s.x2 > 0.0 {
                l.v_min
            } else if s.x2 < 0.0 {
                l.v_max
            } else {
                reference.v
            },
            omega: if s.xbar0 > 0.0 {
                l.omega_max
            } else if s.xbar0 < 0.0 {
                -l.omega_max
            } else {
                reference.omega
            },
        }
    }
}

impl VelocityLaw for DiscontinuousVelocityController {
    /// `φ` is piecewise constant in `χ`: its derivative is 0 except on the switching surfaces
    /// `x₂ = 0` (where `v^c = v_r`, rate `v̇_r`) and `x̄₀ = 0` (`ω^c = ω_r`, rate `ω̇_r`).
    fn phi_rate(
        &self,
        pose: &Pose,
        reference: &ReferenceSample,
        _xi: VelocityCommand,
    ) -> Vector2<f64> {
        let s = self.state(pose, reference);
        Vector2::new(
            if s.x2 == 0.0 { reference.dv_dt } else { 0.0 },
            if s.xbar0 == 0.0 {
                reference.domega_dt
            } else {
                0.0
            },
        )
    }

    fn clf_constants(&self) -> (f64, f64) {
        (self.lambda, self.k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sample(pose: Pose, v: f64, omega: f64) -> ReferenceSample {
        ReferenceSample {
            pose,
            v,
            omega,
            dv_dt: 0.0,
            domega_dt: 0.0,
        }
    }

    #[test]
    fn discontinuous_law_by_hand() {
        let c = DiscontinuousVelocityController::new(&RobotParams::table_5_2());
        // Reference 0.1 m ahead, 0.05 m left: x₂ = −0.1 < 0 ⇒ v_max; x̄₀ = 0 + 0.05/π₁ > 0 ⇒ ω_max.
        let cmd = c.velocity_command(
            &Pose::default(),
            &sample(Pose::new(0.1, 0.05, 0.0), 0.17, 0.3),
        );
        assert_eq!((cmd.v, cmd.omega), (0.24, 2.0));
        // Behind and to the right: v_min, −ω_max.
        let cmd = c.velocity_command(
            &Pose::default(),
            &sample(Pose::new(-0.1, -0.05, 0.0), 0.17, 0.3),
        );
        assert_eq!((cmd.v, cmd.omega), (0.075, -2.0));
        // On the reference: (v_r, ω_r).
        let cmd = c.velocity_command(&Pose::default(), &sample(Pose::default(), 0.17, 0.3));
        assert_eq!((cmd.v, cmd.omega), (0.17, 0.3));
    }

    #[test]
    fn saturation_law_matches_5_58_5_59_by_hand() {
        let c = SaturationVelocityController::new(&RobotParams::table_5_2());
        // x_e = 0.02, y_e = 0.01, θ_e = 0.1: x₂ = −0.02, π₁ = √1.0005, x̄₀ = 0.1 + 0.01/π₁.
        let actual = Pose::new(0.0, 0.0, 0.0);
        let r = sample(Pose::new(0.02, 0.01, 0.1), 0.17, 0.2);
        let cmd = c.velocity_command(&actual, &r);
        let pi1 = 1.0005f64.sqrt();
        assert!((cmd.v - (0.17 * 0.1f64.cos() + 3.0 * 0.02)).abs() < 1e-12);
        assert!((cmd.omega - (0.2 + 10.0 * (0.1 + 0.01 / pi1))).abs() < 1e-12);
    }

    proptest! {
        /// μ of the saturation law is the time derivative of φ along the motion (checked by
        /// finite differences where φ is unsaturated), and 0 where it is saturated.
        #[test]
        fn saturation_phi_rate_is_the_derivative_of_phi(
            xe in -0.05..0.05f64, ye in -0.05..0.05f64, he in -0.05..0.05f64,
            v in 0.075..0.24f64, w in -2.0..2.0f64, vr in 0.15..0.19f64, wr in -1.0..1.0f64,
        ) {
            let p = RobotParams::table_5_2();
            let c = SaturationVelocityController::new(&p);
            let actual = Pose::new(0.5, 0.2, 0.4);
            let e = TrackingError { x_e: xe, y_e: ye, heading_e: he };
            let r = sample(e.reference_pose(&actual), vr, wr);
            let xi = VelocityCommand { v, omega: w };
            let mu = c.phi_rate(&actual, &r, xi);
            let h = 1e-6;
            let advance = |pose: Pose, v: f64, w: f64, h: f64| crate::trajectory::Segment { start: pose, v, omega: w, duration_s: h }.end();
            let phi_at = |h: f64| {
                let rr = sample(advance(r.pose, vr, wr, h), vr, wr);
                c.velocity_command(&advance(actual, v, w, h), &rr)
            };
            let (plus, minus) = (phi_at(h), phi_at(-h));
            let fd = Vector2::new(plus.v - minus.v, plus.omega - minus.omega) / (2.0 * h);
            let now = phi_at(0.0);
            // Skip states within a step of a saturation corner.
            let l = &p.limits;
            let clear = |x: f64, lo: f64, hi: f64, d: f64| (x - lo).abs() > d && (x - hi).abs() > d;
            prop_assume!(clear(now.v, l.v_min, l.v_max, 1e-4) && clear(now.omega, -l.omega_max, l.omega_max, 1e-3));
            prop_assert!((fd - mu).norm() < 1e-4 * (1.0 + mu.norm()), "fd {fd} vs μ {mu}");
        }
    }
}
