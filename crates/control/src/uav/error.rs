//! Error coordinates and their dynamics, (5.6)–(5.11) (and (5.48)–(5.54) for the robot, the
//! same equations with θ for ψ and λ for m).

use super::model::{VelocityCommand, VelocityLimits};
use crate::trajectory::{Pose, ReferenceSample, wrap_angle};
use nalgebra::{Matrix3x2, Vector2, Vector3};

/// The tracking error in the vehicle frame, (5.6):
/// `[x_e, y_e] = R(ψ)ᵀ [x_r − x, y_r − y]`, `ψ_e = ψ_r − ψ`.
///
/// `heading_e` is wrapped into `(−π, π]`: the same point of the plane of poses, and what keeps
/// a saturated heading loop from turning the long way round after the reference heading has
/// wound up.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TrackingError {
    /// Along-track error `x_e` (m), positive when the reference is ahead.
    pub x_e: f64,
    /// Cross-track error `y_e` (m), positive when the reference is to the left.
    pub y_e: f64,
    /// Heading error `ψ_e` (rad), wrapped into `(−π, π]`.
    pub heading_e: f64,
}

impl TrackingError {
    /// The error coordinates (5.6) of `actual` with respect to `reference`.
    ///
    /// ```
    /// use control::trajectory::Pose;
    /// use control::uav::TrackingError;
    /// // Reference 1 m straight ahead of a vehicle heading along +y.
    /// let e = TrackingError::new(&Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2), &Pose::new(0.0, 1.0, 1.6));
    /// assert!((e.x_e - 1.0).abs() < 1e-12 && e.y_e.abs() < 1e-12);
    /// ```
    pub fn new(actual: &Pose, reference: &Pose) -> Self {
        let (s, c) = actual.heading.sin_cos();
        let (dx, dy) = (reference.x - actual.x, reference.y - actual.y);
        Self {
            x_e: c * dx + s * dy,
            y_e: -s * dx + c * dy,
            heading_e: wrap_angle(reference.heading - actual.heading),
        }
    }

    /// The inverse of (5.6): the reference pose that has this error with respect to `actual`
    /// (its heading is `actual.heading + heading_e`, i.e. determined modulo 2π).
    pub fn reference_pose(&self, actual: &Pose) -> Pose {
        let (s, c) = actual.heading.sin_cos();
        Pose::new(
            actual.x + c * self.x_e - s * self.y_e,
            actual.y + s * self.x_e + c * self.y_e,
            actual.heading + self.heading_e,
        )
    }

    /// Position error `‖(x_e, y_e)‖ = ‖(x_r − x, y_r − y)‖` (m).
    pub fn position_norm(&self) -> f64 {
        self.x_e.hypot(self.y_e)
    }

    /// The tracking-error dynamics (5.7) under a command, as `[ẋ_e, ẏ_e, ψ̇_e]`.
    pub fn derivative(
        &self,
        reference: &ReferenceSample,
        command: VelocityCommand,
    ) -> Vector3<f64> {
        Vector3::new(
            command.omega * self.y_e - command.v + reference.v * self.heading_e.cos(),
            -command.omega * self.x_e + reference.v * self.heading_e.sin(),
            reference.omega - command.omega,
        )
    }
}

/// The chained-form coordinates (5.9): `(x₀, x₁, x₂) = (ψ_e, y_e, −x_e)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ChainedCoordinates {
    /// `x₀ = ψ_e`.
    pub x0: f64,
    /// `x₁ = y_e`.
    pub x1: f64,
    /// `x₂ = −x_e`.
    pub x2: f64,
}

impl From<TrackingError> for ChainedCoordinates {
    fn from(e: TrackingError) -> Self {
        Self {
            x0: e.heading_e,
            x1: e.y_e,
            x2: -e.x_e,
        }
    }
}

impl From<ChainedCoordinates> for TrackingError {
    fn from(c: ChainedCoordinates) -> Self {
        Self {
            x_e: -c.x2,
            y_e: c.x1,
            heading_e: c.x0,
        }
    }
}

impl ChainedCoordinates {
    /// The simplified error dynamics (5.8) under transformed inputs `(u₀, u₁)`.
    pub fn derivative(&self, reference: &ReferenceSample, u: TransformedInputs) -> Vector3<f64> {
        let w = reference.omega - u.u0;
        Vector3::new(
            u.u0,
            w * self.x2 + reference.v * self.x0.sin(),
            -w * self.x1 + u.u1,
        )
    }
}

/// The transformed inputs of (5.8): `u₀ = ω_r − ω^c`, `u₁ = v^c − v_r cos x₀`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TransformedInputs {
    /// `u₀ = ω_r − ω^c`.
    pub u0: f64,
    /// `u₁ = v^c − v_r cos x₀`.
    pub u1: f64,
}

impl TransformedInputs {
    /// `(u₀, u₁)` of a command, given the reference and `x₀ = ψ_e`.
    pub fn from_command(command: VelocityCommand, reference: &ReferenceSample, x0: f64) -> Self {
        Self {
            u0: reference.omega - command.omega,
            u1: command.v - reference.v * x0.cos(),
        }
    }

    /// The command of `(u₀, u₁)`: `v^c = u₁ + v_r cos x₀`, `ω^c = ω_r − u₀` (after Lemma 5.2.3).
    pub fn to_command(self, reference: &ReferenceSample, x0: f64) -> VelocityCommand {
        VelocityCommand {
            v: self.u1 + reference.v * x0.cos(),
            omega: reference.omega - self.u0,
        }
    }

    /// As the vector `[u₀, u₁]`.
    pub fn to_vector(self) -> Vector2<f64> {
        Vector2::new(self.u0, self.u1)
    }
}

/// The time-varying input box 𝒰₂ (5.10): `ω̲ ≤ u₀ ≤ ω̄`, `v̲ ≤ u₁ ≤ v̄` with
/// `ω̲ = ω_r − ω_max`, `ω̄ = ω_r + ω_max`, `v̲ = v_min − v_r cos x₀`, `v̄ = v_max − v_r cos x₀`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InputBounds {
    /// `ω̲`.
    pub omega_low: f64,
    /// `ω̄`.
    pub omega_high: f64,
    /// `v̲`.
    pub v_low: f64,
    /// `v̄`.
    pub v_high: f64,
}

impl InputBounds {
    /// 𝒰₂ (5.10) for the current reference and `x₀`.
    pub fn new(limits: &VelocityLimits, reference: &ReferenceSample, x0: f64) -> Self {
        let vr_cos = reference.v * x0.cos();
        Self {
            omega_low: reference.omega - limits.omega_max,
            omega_high: reference.omega + limits.omega_max,
            v_low: limits.v_min - vr_cos,
            v_high: limits.v_max - vr_cos,
        }
    }

    /// Whether `(u₀, u₁)` lies in 𝒰₂.
    pub fn contains(&self, u: TransformedInputs) -> bool {
        (self.omega_low..=self.omega_high).contains(&u.u0)
            && (self.v_low..=self.v_high).contains(&u.u1)
    }
}

/// The CLF coordinates `x = [x̄₀, x₁, x₂]` of (5.11), with `x̄₀ = m x₀ + x₁/π₁` and
/// `π₁ = √(x₁² + x₂² + 1)` (χ of (5.53) with λ = m for the robot).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ClfState {
    /// `x̄₀`.
    pub xbar0: f64,
    /// `x₁ = y_e`.
    pub x1: f64,
    /// `x₂ = −x_e`.
    pub x2: f64,
}

impl ClfState {
    /// `π₁ = √(x₁² + x₂² + 1)`.
    pub fn pi1(&self) -> f64 {
        (self.x1 * self.x1 + self.x2 * self.x2 + 1.0).sqrt()
    }

    /// `π₂ = √(x̄₀² + 1)`.
    pub fn pi2(&self) -> f64 {
        (self.xbar0 * self.xbar0 + 1.0).sqrt()
    }

    /// From chained coordinates with the constant `m` (λ): `x̄₀ = m x₀ + x₁/π₁`.
    pub fn from_chained(c: ChainedCoordinates, m: f64) -> Self {
        let pi1 = (c.x1 * c.x1 + c.x2 * c.x2 + 1.0).sqrt();
        Self {
            xbar0: m * c.x0 + c.x1 / pi1,
            x1: c.x1,
            x2: c.x2,
        }
    }

    /// Back to chained coordinates: `x₀ = x̄₀/m − x₁/(m π₁)`.
    pub fn to_chained(&self, m: f64) -> ChainedCoordinates {
        ChainedCoordinates {
            x0: self.x0(m),
            x1: self.x1,
            x2: self.x2,
        }
    }

    /// `x₀ = x̄₀/m − x₁/(m π₁)`.
    pub fn x0(&self, m: f64) -> f64 {
        (self.xbar0 - self.x1 / self.pi1()) / m
    }

    /// As the vector `[x̄₀, x₁, x₂]`.
    pub fn to_vector(&self) -> Vector3<f64> {
        Vector3::new(self.xbar0, self.x1, self.x2)
    }

    /// The drift `f₁(t, x)` of (5.11).
    pub fn f1(&self, m: f64, reference: &ReferenceSample) -> Vector3<f64> {
        let pi1 = self.pi1();
        let sin_x0 = self.x0(m).sin();
        Vector3::new(
            self.x2 / pi1 * reference.omega
                + (1.0 + self.x2 * self.x2) / pi1.powi(3) * reference.v * sin_x0,
            self.x2 * reference.omega + reference.v * sin_x0,
            -reference.omega * self.x1,
        )
    }

    /// The input matrix `g₁(t, x)` of (5.11) (columns: `u₀`, `u₁`).
    pub fn g1(&self, m: f64) -> Matrix3x2<f64> {
        let pi1 = self.pi1();
        Matrix3x2::new(
            m - self.x2 / pi1,
            -self.x1 * self.x2 / pi1.powi(3),
            -self.x2,
            0.0,
            self.x1,
            1.0,
        )
    }

    /// `ẋ = f₁ + g₁ u` (5.11).
    pub fn derivative(
        &self,
        m: f64,
        reference: &ReferenceSample,
        u: TransformedInputs,
    ) -> Vector3<f64> {
        self.f1(m, reference) + self.g1(m) * u.to_vector()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn reference(v: f64, omega: f64) -> ReferenceSample {
        ReferenceSample {
            pose: Pose::default(),
            v,
            omega,
            dv_dt: 0.0,
            domega_dt: 0.0,
        }
    }

    #[test]
    fn error_coordinates_by_hand() {
        // Vehicle at (1, 1) heading 90°; reference at (0, 3) heading 180°.
        // Inertial error (−1, 2) rotated by −90°: x_e = 2, y_e = 1; ψ_e = 90°.
        let e = TrackingError::new(
            &Pose::new(1.0, 1.0, std::f64::consts::FRAC_PI_2),
            &Pose::new(0.0, 3.0, std::f64::consts::PI),
        );
        assert!((e.x_e - 2.0).abs() < 1e-12 && (e.y_e - 1.0).abs() < 1e-12);
        assert!((e.heading_e - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let c = ChainedCoordinates::from(e);
        assert_eq!((c.x0, c.x1, c.x2), (e.heading_e, e.y_e, -e.x_e));
        // x̄₀ = m x₀ + x₁/π₁ with m = 2: π₁ = √(1 + 4 + 1) = √6.
        let chi = ClfState::from_chained(c, 2.0);
        assert!(
            (chi.xbar0 - (2.0 * std::f64::consts::FRAC_PI_2 + 1.0 / 6f64.sqrt())).abs() < 1e-12
        );
    }

    #[test]
    fn u2_is_the_image_of_u1() {
        // A command is in 𝒰₁ exactly when its transformed inputs are in 𝒰₂ (5.10).
        let limits = VelocityLimits {
            v_min: 8.0,
            v_max: 13.0,
            omega_max: 0.671,
        };
        let r = reference(10.0, 0.2);
        let x0 = 0.4;
        let b = InputBounds::new(&limits, &r, x0);
        for &(v, w) in &[
            (8.0, 0.671),
            (13.0, -0.671),
            (10.0, 0.0),
            (7.99, 0.0),
            (10.0, 0.7),
        ] {
            let cmd = VelocityCommand { v, omega: w };
            let u = TransformedInputs::from_command(cmd, &r, x0);
            assert_eq!(limits.contains(cmd), b.contains(u), "{v} {w}");
            let back = u.to_command(&r, x0);
            assert!((back.v - v).abs() < 1e-12 && (back.omega - w).abs() < 1e-12);
        }
    }

    proptest! {
        #[test]
        fn error_coordinates_round_trip(
            x in -500.0..500.0f64, y in -500.0..500.0f64, h in -10.0..10.0f64,
            xr in -500.0..500.0f64, yr in -500.0..500.0f64, hr in -10.0..10.0f64,
            m in 0.5..5.0f64,
        ) {
            let actual = Pose::new(x, y, h);
            let reference = Pose::new(xr, yr, hr);
            let e = TrackingError::new(&actual, &reference);
            // (5.6) preserves distance.
            prop_assert!((e.position_norm() - actual.distance_to(&reference)).abs() < 1e-9);
            // (5.6) → (5.9) → (5.11) → back.
            let chi = ClfState::from_chained(ChainedCoordinates::from(e), m);
            let back = TrackingError::from(chi.to_chained(m));
            prop_assert!((back.x_e - e.x_e).abs() < 1e-9 && (back.y_e - e.y_e).abs() < 1e-9);
            prop_assert!((back.heading_e - e.heading_e).abs() < 1e-9);
            let r = back.reference_pose(&actual);
            prop_assert!((r.x - xr).abs() < 1e-9 && (r.y - yr).abs() < 1e-9);
            prop_assert!((wrap_angle(r.heading - hr)).abs() < 1e-9);
        }

        #[test]
        fn error_dynamics_agree_with_finite_differences_of_the_poses(
            xe in -50.0..50.0f64, ye in -50.0..50.0f64, he in -3.0..3.0f64,
            v in 8.0..13.0f64, w in -0.6..0.6f64, vr in 9.5..11.5f64, wr in -0.47..0.47f64,
            m in 0.5..5.0f64,
        ) {
            // Move vehicle and reference by their kinematics for a short time h and compare the
            // change of (5.6), (5.9) and (5.11) with (5.7), (5.8) and f₁ + g₁u.
            let actual = Pose::new(3.0, -2.0, 0.3);
            let e0 = TrackingError { x_e: xe, y_e: ye, heading_e: he };
            let refp = e0.reference_pose(&actual);
            let r = ReferenceSample { pose: refp, v: vr, omega: wr, dv_dt: 0.0, domega_dt: 0.0 };
            let cmd = VelocityCommand { v, omega: w };
            let h = 1e-6;
            let step = |p: Pose, v: f64, w: f64, h: f64| crate::trajectory::Segment { start: p, v, omega: w, duration_s: h }.end();
            let e1 = TrackingError::new(&step(actual, v, w, h), &step(refp, vr, wr, h));
            let em = TrackingError::new(&step(actual, v, w, -h), &step(refp, vr, wr, -h));
            let fd = Vector3::new(e1.x_e - em.x_e, e1.y_e - em.y_e, wrap_angle(e1.heading_e - em.heading_e)) / (2.0 * h);
            let d57 = e0.derivative(&r, cmd);
            prop_assert!((fd - d57).norm() < 1e-5 * (1.0 + d57.norm()), "{fd} vs {d57}");
            let c0 = ChainedCoordinates::from(e0);
            let u = TransformedInputs::from_command(cmd, &r, c0.x0);
            let d58 = c0.derivative(&r, u);
            prop_assert!((Vector3::new(d57[2], d57[1], -d57[0]) - d58).norm() < 1e-9);
            let chi = |e: TrackingError| ClfState::from_chained(ChainedCoordinates::from(e), m).to_vector();
            let fd_chi = (chi(e1) - chi(em)) / (2.0 * h);
            let d511 = ClfState::from_chained(c0, m).derivative(m, &r, u);
            prop_assert!((fd_chi - d511).norm() < 1e-5 * (1.0 + d511.norm()), "{fd_chi} vs {d511}");
        }
    }
}
