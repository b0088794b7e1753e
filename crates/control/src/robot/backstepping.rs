//! Nonsmooth backstepping from a velocity law to force and torque, (5.60)–(5.62).
//!
//! With `χ = [x̄₀, x₁, x₂]` and `ξ = [v, ω]`, the error dynamics (5.54), (5.50b), (5.50c) and
//! the dynamics (5.44) read `χ̇ = f(t, χ) + g(χ) ξ`, `ξ̇ = ν = [F/m, τ/J]` (5.60). With the
//! velocity law `φ(t, χ)` and `μ` the minimum-norm element of its generalized time
//! derivative,
//!
//! ```text
//! ν = μ − K (ξ − φ(t, χ)) − (∂V₀/∂χ g(χ))ᵀ,     [F, τ] = diag(m, J) ν     (5.61), (5.62)
//! ```
//!
//! which makes `V = V₀(χ) + ½‖ξ − φ‖²` decrease whenever `V₀` decreases along `ξ = φ`.
//!
//! The text prints `f` and `g` of (5.60) with `√(x₁² + x₂² + 1)` where (5.54) and
//! Lemma 5.2.5 have its cube; the cube is what the derivation gives and what is used here
//! (`g` is obtained from `g₁` of (5.11): `g = [g₁ e₂, −g₁ e₁]`).

use super::model::{ForceTorque, RobotParams, RobotState};
use super::velocity::VelocityLaw;
use crate::trajectory::ReferenceSample;
use crate::uav::{ChainedCoordinates, ClfState, TrackingError, VelocityCommand, clf_gradient};
use nalgebra::{Matrix2, Matrix3x2, Vector2, Vector3};

/// `g(χ)` of (5.60) (columns: `v`, `ω`).
pub fn input_matrix(state: &ClfState, lambda: f64) -> Matrix3x2<f64> {
    let g1 = state.g1(lambda);
    Matrix3x2::from_columns(&[g1.column(1).into_owned(), -g1.column(0)])
}

/// `f(t, χ)` of (5.60).
pub fn drift(state: &ClfState, lambda: f64, reference: &ReferenceSample) -> Vector3<f64> {
    let g1 = state.g1(lambda);
    let x0 = state.x0(lambda);
    state.f1(lambda, reference) + g1.column(0) * reference.omega
        - g1.column(1) * (reference.v * x0.cos())
}

/// `(∂V₀/∂χ g(χ))ᵀ`, the cross term of (5.61):
/// `[−(x̄₀/π₂) x₁x₂/π₁³ + k x₂/π₁, −(λ − x₂/π₁) x̄₀/π₂]`.
pub fn clf_cross_term(state: &ClfState, lambda: f64, k: f64) -> Vector2<f64> {
    (clf_gradient(state, k) * input_matrix(state, lambda)).transpose()
}

/// What one update of the backstepping controller computed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BacksteppingOutput {
    /// `(F, τ)` of (5.62), before any actuator clipping.
    pub force_torque: ForceTorque,
    /// The velocity law's command `φ(t, χ)`.
    pub phi: VelocityCommand,
    /// `μ`.
    pub mu: [f64; 2],
    /// The error coordinates (5.48).
    pub error: TrackingError,
}

/// The nonsmooth backstepping controller (5.61)/(5.62) around a velocity law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BacksteppingController<L> {
    /// The kinematic law `φ` ((5.56)/(5.57) or (5.58)/(5.59)).
    pub law: L,
    /// `K = Kᵀ > 0`.
    pub gain: Matrix2<f64>,
    /// `m` (kg).
    pub mass_kg: f64,
    /// `J` (kg·m²).
    pub inertia_kg_m2: f64,
}

impl<L: VelocityLaw> BacksteppingController<L> {
    /// The controller with Table 5.2's mass, inertia and `K`.
    ///
    /// ```
    /// use control::robot::{BacksteppingController, RobotParams, RobotState, SaturationVelocityController};
    /// use control::trajectory::{Pose, ReferenceSample};
    /// let p = RobotParams::table_5_2();
    /// let c = BacksteppingController::new(SaturationVelocityController::new(&p), &p);
    /// let r = ReferenceSample { pose: Pose::new(0.1, 0.0, 0.0), v: 0.17, ..Default::default() };
    /// let out = c.update(&RobotState { pose: Pose::default(), v: 0.17, omega: 0.0 }, &r);
    /// assert!(out.force_torque.force_n > 0.0); // speed up towards the reference ahead
    /// ```
    pub fn new(law: L, params: &RobotParams) -> Self {
        Self {
            law,
            gain: params.backstepping_gain_matrix(),
            mass_kg: params.mass_kg,
            inertia_kg_m2: params.inertia_kg_m2,
        }
    }

    /// `(F, τ)` of (5.62) at the robot's state and the reference.
    pub fn update(&self, state: &RobotState, reference: &ReferenceSample) -> BacksteppingOutput {
        let (lambda, k) = self.law.clf_constants();
        let error = TrackingError::new(&state.pose, &reference.pose);
        let chi = ClfState::from_chained(ChainedCoordinates::from(error), lambda);
        let phi = self.law.velocity_command(&state.pose, reference);
        let xi = VelocityCommand {
            v: state.v,
            omega: state.omega,
        };
        let mu = self.law.phi_rate(&state.pose, reference, xi);
        let mismatch = Vector2::new(xi.v - phi.v, xi.omega - phi.omega);
        let nu = mu - self.gain * mismatch - clf_cross_term(&chi, lambda, k);
        BacksteppingOutput {
            force_torque: ForceTorque {
                force_n: self.mass_kg * nu[0],
                torque_n_m: self.inertia_kg_m2 * nu[1],
            },
            phi,
            mu: [mu[0], mu[1]],
            error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::velocity::SaturationVelocityController;
    use crate::trajectory::Pose;
    use crate::uav::TransformedInputs;
    use proptest::prelude::*;

    #[test]
    fn cross_term_by_hand() {
        // x̄₀ = 1, x₁ = 1, x₂ = 1, λ = 1, k = 2: π₁ = √3, π₂ = √2.
        let s = ClfState {
            xbar0: 1.0,
            x1: 1.0,
            x2: 1.0,
        };
        let (p1, p2) = (3f64.sqrt(), 2f64.sqrt());
        let t = clf_cross_term(&s, 1.0, 2.0);
        assert!((t[0] - (-(1.0 / p2) / p1.powi(3) + 2.0 / p1)).abs() < 1e-12);
        assert!((t[1] - (-(1.0 - 1.0 / p1) / p2)).abs() < 1e-12);
    }

    proptest! {
        /// f + g ξ of (5.60) equals f₁ + g₁ u of (5.11) with u₀ = ω_r − ω, u₁ = v − v_r cos x₀.
        #[test]
        fn form_5_60_equals_form_5_11(
            xbar0 in -2.0..2.0f64, x1 in -2.0..2.0f64, x2 in -2.0..2.0f64, lambda in 0.5..3.0f64,
            v in 0.0..0.3f64, w in -2.0..2.0f64, vr in 0.15..0.19f64, wr in -1.25..1.25f64,
        ) {
            let s = ClfState { xbar0, x1, x2 };
            let r = ReferenceSample { pose: Pose::default(), v: vr, omega: wr, dv_dt: 0.0, domega_dt: 0.0 };
            let xi = VelocityCommand { v, omega: w };
            let a = drift(&s, lambda, &r) + input_matrix(&s, lambda) * Vector2::new(v, w);
            let b = s.derivative(lambda, &r, TransformedInputs::from_command(xi, &r, s.x0(lambda)));
            prop_assert!((a - b).norm() < 1e-12);
        }
    }

    #[test]
    fn backstepping_reduces_to_the_velocity_law_when_xi_equals_phi_near_zero_error() {
        // On the reference with ξ = (v_r, ω_r): φ = ξ, μ = 0 (constant reference), cross term 0.
        let p = RobotParams::table_5_2();
        let c = BacksteppingController::new(SaturationVelocityController::new(&p), &p);
        let r = ReferenceSample {
            pose: Pose::new(1.0, 1.0, 0.3),
            v: 0.17,
            omega: 0.5,
            ..Default::default()
        };
        let out = c.update(
            &RobotState {
                pose: r.pose,
                v: 0.17,
                omega: 0.5,
            },
            &r,
        );
        assert!(
            out.force_torque.force_n.abs() < 1e-12 && out.force_torque.torque_n_m.abs() < 1e-12
        );
    }
}
