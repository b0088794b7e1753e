//! The saturation tracking controller of Lemma 5.2.3, (5.34)/(5.35), and its commands
//! `v^c = u₁ + v_r cos x₀`, `ω^c = ω_r − u₀` — which are (5.58)/(5.59) for the robot.

use super::closed_loop::VelocityTracker;
use super::error::{ChainedCoordinates, ClfState, InputBounds, TrackingError, TransformedInputs};
use super::model::{ClfGains, SaturationGains, UavParams, VelocityCommand, VelocityLimits};
use crate::trajectory::{Pose, ReferenceSample};

/// `sat(a, b, c)`: `b` if `a < b`, `c` if `a > c`, else `a` (Sec. 5.2.3; assumes `b < c`).
///
/// ```
/// use control::uav::sat;
/// assert_eq!((sat(-2.0, -1.0, 1.0), sat(0.5, -1.0, 1.0), sat(3.0, -1.0, 1.0)), (-1.0, 0.5, 1.0));
/// ```
pub fn sat(a: f64, b: f64, c: f64) -> f64 {
    if a < b {
        b
    } else if a > c {
        c
    } else {
        a
    }
}

/// Everything the saturation controller computed at one update (for telemetry and tests).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SaturationOutput {
    /// `(v^c, ω^c)`, always in 𝒰₁.
    pub command: VelocityCommand,
    /// `(u₀, u₁)` of (5.34)/(5.35), always in 𝒰₂.
    pub inputs: TransformedInputs,
    /// The error coordinates (5.6).
    pub error: TrackingError,
    /// The CLF coordinates `[x̄₀, x₁, x₂]` of (5.11).
    pub state: ClfState,
}

/// The saturation controller of Lemma 5.2.3 for one vehicle.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SaturationController {
    /// 𝒰₁ (5.4).
    pub limits: VelocityLimits,
    /// CLF constants; only `m` enters the law.
    pub clf: ClfGains,
    /// `η_ω`, `η_v`.
    pub gains: SaturationGains,
}

impl SaturationController {
    /// The controller with the limits and gains of `params`.
    ///
    /// ```
    /// use control::trajectory::{Pose, ReferenceSample};
    /// use control::uav::{SaturationController, UavParams};
    /// let p = UavParams::table_5_1();
    /// let ctrl = SaturationController::new(&p);
    /// let reference = ReferenceSample { pose: Pose::new(50.0, 20.0, 0.0), v: 10.0, omega: 0.1, ..Default::default() };
    /// let out = ctrl.track(&Pose::default(), &reference);
    /// assert!(p.limits.contains(out.command));
    /// ```
    pub fn new(params: &UavParams) -> Self {
        Self {
            limits: params.limits,
            clf: params.clf,
            gains: params.gains,
        }
    }

    /// `(u₀, u₁)` of (5.34)/(5.35): `u₀ = sat(−η_ω x̄₀, ω̲, ω̄)`, `u₁ = sat(−η_v x₂, v̲, v̄)`.
    pub fn transformed_inputs(
        &self,
        state: &ClfState,
        x0: f64,
        reference: &ReferenceSample,
    ) -> TransformedInputs {
        let b = InputBounds::new(&self.limits, reference, x0);
        TransformedInputs {
            u0: sat(
                -self.gains.eta_omega * state.xbar0,
                b.omega_low,
                b.omega_high,
            ),
            u1: sat(-self.gains.eta_v * state.x2, b.v_low, b.v_high),
        }
    }

    /// One controller update from the measured pose and the reference.
    ///
    /// The command is computed in the closed form of (5.58)/(5.59),
    /// `v^c = clamp(v_r cos x₀ − η_v x₂, v_min, v_max)`,
    /// `ω^c = clamp(ω_r + η_ω x̄₀, −ω_max, ω_max)`, which equals `u₁ + v_r cos x₀`, `ω_r − u₀`
    /// and is inside 𝒰₁ exactly, without rounding.
    pub fn track(&self, measured: &Pose, reference: &ReferenceSample) -> SaturationOutput {
        let error = TrackingError::new(measured, &reference.pose);
        let chained = ChainedCoordinates::from(error);
        let state = ClfState::from_chained(chained, self.clf.m);
        let x0 = chained.x0;
        let inputs = self.transformed_inputs(&state, x0, reference);
        let command = VelocityCommand {
            v: (reference.v * x0.cos() - self.gains.eta_v * state.x2)
                .clamp(self.limits.v_min, self.limits.v_max),
            omega: (reference.omega + self.gains.eta_omega * state.xbar0)
                .clamp(-self.limits.omega_max, self.limits.omega_max),
        };
        SaturationOutput {
            command,
            inputs,
            error,
            state,
        }
    }
}

impl VelocityTracker for SaturationController {
    fn velocity_command(&self, measured: &Pose, reference: &ReferenceSample) -> VelocityCommand {
        self.track(measured, reference).command
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uav::bounds::TheoreticalBounds;
    use crate::uav::clf::{clf_rate, w_function};
    use proptest::prelude::*;

    #[test]
    fn command_by_hand() {
        // Vehicle at the origin heading 0, reference at (2, 1) heading 0, v_r = 10, ω_r = 0.1.
        // x_e = 2, y_e = 1, ψ_e = 0 ⇒ x₀ = 0, x₁ = 1, x₂ = −2, π₁ = √6, x̄₀ = 1/√6 (m = 1).
        // v^c = 10 − 10·(−2) = 30 → 13; ω^c = 0.1 + 10/√6 = 4.18 → 0.671.
        let ctrl = SaturationController::new(&UavParams::table_5_1());
        let r = ReferenceSample {
            pose: Pose::new(2.0, 1.0, 0.0),
            v: 10.0,
            omega: 0.1,
            ..Default::default()
        };
        let out = ctrl.track(&Pose::default(), &r);
        assert!((out.state.xbar0 - 1.0 / 6f64.sqrt()).abs() < 1e-12);
        assert_eq!((out.command.v, out.command.omega), (13.0, 0.671));
        // A small error stays in the linear region: x_e = 0.01, y_e = 0.002, ψ_e = 0.
        let r = ReferenceSample {
            pose: Pose::new(0.01, 0.002, 0.0),
            v: 10.0,
            omega: 0.1,
            ..Default::default()
        };
        let out = ctrl.track(&Pose::default(), &r);
        let pi1 = (0.002f64.powi(2) + 0.01f64.powi(2) + 1.0).sqrt();
        assert!((out.command.v - (10.0 + 10.0 * 0.01)).abs() < 1e-12);
        assert!((out.command.omega - (0.1 + 10.0 * 0.002 / pi1)).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn closed_form_equals_sat_form_and_stays_in_u1_and_u2(
            xe in -300.0..300.0f64, ye in -300.0..300.0f64, he in -3.1..3.1f64,
            vr in 9.5..11.5f64, wr in -0.471..0.471f64,
        ) {
            let p = UavParams::table_5_1();
            let ctrl = SaturationController::new(&p);
            let actual = Pose::new(1.0, 2.0, 0.3);
            let e = TrackingError { x_e: xe, y_e: ye, heading_e: he };
            let r = ReferenceSample { pose: e.reference_pose(&actual), v: vr, omega: wr, ..Default::default() };
            let out = ctrl.track(&actual, &r);
            prop_assert!(p.limits.contains(out.command));
            let x0 = out.error.heading_e;
            prop_assert!(InputBounds::new(&p.limits, &r, x0).contains(out.inputs));
            let via_sat = out.inputs.to_command(&r, x0);
            prop_assert!((via_sat.v - out.command.v).abs() < 1e-9 && (via_sat.omega - out.command.omega).abs() < 1e-12);
        }

        /// Lemma 5.2.3: with m above the bound of Theorem 5.2.2 and η above κ, the saturation
        /// controller is in the feasible set: V̇ ≤ −W(x) for every state and admissible reference.
        #[test]
        fn lemma_5_2_3_saturation_control_is_feasible(
            xbar0 in -1.0..1.0f64, xbar0_exp in -4.0..1.0f64,
            x1 in -1.0..1.0f64, x2 in -1.0..1.0f64, x_exp in -4.0..3.0f64,
            vr in 9.5..11.5f64, wr in -0.471..0.471f64,
        ) {
            let (p, _) = theorem_params();
            // Errors from 10⁻⁴ to 10³ in each coordinate.
            let state = ClfState {
                xbar0: xbar0 * 10f64.powf(xbar0_exp),
                x1: x1 * 10f64.powf(x_exp),
                x2: x2 * 10f64.powf(x_exp),
            };
            let r = ReferenceSample { v: vr, omega: wr, ..Default::default() };
            let ctrl = SaturationController::new(&p);
            let u = ctrl.transformed_inputs(&state, state.x0(p.clf.m), &r);
            let v_dot = clf_rate(&state, &p.clf, &r, u);
            let w = w_function(&state, &p.clf, &p.limits, &p.margins);
            prop_assert!(w >= 0.0);
            prop_assert!(v_dot <= -w + 1e-12 * (1.0 + v_dot.abs()), "V̇ = {v_dot}, −W = {}", -w);
        }
    }

    /// Table 5.1's limits with `m` and `η` raised 10 % above the bounds of Theorem 5.2.2 and
    /// Lemma 5.2.3 (computed once).
    fn theorem_params() -> (UavParams, TheoreticalBounds) {
        static PARAMS: std::sync::OnceLock<(UavParams, TheoreticalBounds)> =
            std::sync::OnceLock::new();
        *PARAMS.get_or_init(|| TheoreticalBounds::satisfying_params(&UavParams::table_5_1(), 1.1))
    }
}
