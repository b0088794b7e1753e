//! The tracking laws of Sec. 4.2.3: force (4.6), torque (4.7), and per-axis actuator saturation.

use super::{Desired, SpacecraftParams, SpacecraftState};
use crate::attitude;
use nalgebra::{Matrix3, Vector3};

/// Which gyroscopic feed-forward term the torque law uses.
///
/// With (4.7) as printed, `½ω × J(ω + ω^d)`, the derivative of the spacecraft part of (4.12) is
/// `V̇_sp = −ṽᵀK_vṽ − ω̃ᵀK_ωω̃ − ½ω̃·(ω^d × Jω̃)` rather than (4.13): Lemma 4.2.1's
/// `−½ω_s × Jδω` should read `−ω_s × Jδω`. The extra term vanishes when `ω^d = 0` or `J ∝ I`,
/// and is dominated — (4.13) `≤ 0` still holds — whenever `λ_min(K_ω) ≥ ½‖ω^d‖·‖J‖₂`, which
/// slow formation manoeuvres satisfy. [`GyroscopicTerm::Exact`] adds `½ω^d × Jω̃` and makes
/// (4.13) hold exactly for every gain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GyroscopicTerm {
    /// `½ω × J(ω + ω^d)`, (4.7) as printed (the default).
    #[default]
    AsPrinted,
    /// `½ω × J(ω + ω^d) + ½ω^d × J(ω − ω^d)`: (4.13) holds exactly.
    Exact,
}

/// Tracking gains of spacecraft `i` for (4.6)/(4.7).
///
/// ```
/// use control::spacecraft::TrackingGains;
/// let g = TrackingGains::uniform(0.01, 0.2);
/// assert_eq!(g.attitude_stiffness, 0.01);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingGains {
    /// `K_ri` (1/s², symmetric positive definite).
    pub position_stiffness: Matrix3<f64>,
    /// `K_vi` (1/s, symmetric positive definite).
    pub velocity_damping: Matrix3<f64>,
    /// `k_qi` (N m, > 0).
    pub attitude_stiffness: f64,
    /// `K_ωi` (N m s, symmetric positive definite).
    pub rate_damping: Matrix3<f64>,
    /// The gyroscopic term of (4.7).
    pub gyroscopic: GyroscopicTerm,
}

impl TrackingGains {
    /// `K_r = stiffness·I`, `K_v = damping·I`, `k_q = stiffness`, `K_ω = damping·I`, (4.7) as printed.
    pub fn uniform(stiffness: f64, damping: f64) -> Self {
        let i = Matrix3::identity();
        Self {
            position_stiffness: i * stiffness,
            velocity_damping: i * damping,
            attitude_stiffness: stiffness,
            rate_damping: i * damping,
            gyroscopic: GyroscopicTerm::AsPrinted,
        }
    }
}

/// A force and torque pair: the control of one spacecraft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpacecraftControl {
    /// `f_i` (N, inertial axes).
    pub force: Vector3<f64>,
    /// `τ_i` (N m, body axes).
    pub torque: Vector3<f64>,
}

/// The control force (4.6), unsaturated: `f_i = m_i(v̇_i^d − K_ri(r_i − r_i^d) − K_vi(v_i − v_i^d))`.
pub fn control_force(
    state: &SpacecraftState,
    desired: &Desired,
    params: &SpacecraftParams,
    gains: &TrackingGains,
) -> Vector3<f64> {
    let r_err = state.position - desired.state.position;
    let v_err = state.velocity - desired.state.velocity;
    (desired.rate.acceleration - gains.position_stiffness * r_err - gains.velocity_damping * v_err)
        * params.mass
}

/// The control torque (4.7), unsaturated:
/// `τ_i = J_i ω̇_i^d + ½ω_i × J_i(ω_i + ω_i^d) − k_qi q̂(q_i^{d*} q_i) − K_ωi(ω_i − ω_i^d)`,
/// with `q̂(q^{d*}q)` taken the short way round ([`attitude::error_vector`]) and all angular
/// velocities in body frames (`ω̃ = ω_i − ω_i^d`, as Lemma 4.2.1). See [`GyroscopicTerm`] for the
/// optional correction that makes (4.13) exact.
pub fn control_torque(
    state: &SpacecraftState,
    desired: &Desired,
    params: &SpacecraftParams,
    gains: &TrackingGains,
) -> Vector3<f64> {
    let j = &params.inertia;
    let omega = &state.angular_velocity;
    let omega_d = &desired.state.angular_velocity;
    let omega_err = omega - omega_d;
    let mut gyroscopic = omega.cross(&(j * (omega + omega_d))) * 0.5;
    if gains.gyroscopic == GyroscopicTerm::Exact {
        gyroscopic += omega_d.cross(&(j * omega_err)) * 0.5;
    }
    j * desired.rate.angular_acceleration + gyroscopic
        - attitude::error_vector(&desired.state.attitude, &state.attitude)
            * gains.attitude_stiffness
        - gains.rate_damping * omega_err
}

/// Per-axis saturation: each component clamped to `[−limit_k, limit_k]`; `None` passes through.
/// A NaN component stays NaN (inputs are validated upstream).
///
/// ```
/// use control::spacecraft::saturate;
/// use nalgebra::Vector3;
/// let f = saturate(&Vector3::new(3.0, -0.5, -7.0), Some(&Vector3::repeat(2.0)));
/// assert_eq!(f, Vector3::new(2.0, -0.5, -2.0));
/// ```
pub fn saturate(value: &Vector3<f64>, limit: Option<&Vector3<f64>>) -> Vector3<f64> {
    match limit {
        None => *value,
        Some(l) => Vector3::from_fn(|k, _| value[k].clamp(-l[k].abs(), l[k].abs())),
    }
}

/// The applied control of spacecraft `i`: (4.6) and (4.7), each saturated per axis to the limits
/// in `params` (Sec. 4.2.4's actuator saturation).
///
/// ```
/// use control::spacecraft::*;
/// use nalgebra::{UnitQuaternion, Vector3};
/// let mut params = SpacecraftParams::unsaturated(150.0, Vector3::new(50.0, 50.0, 80.0));
/// params.force_limit = Some(Vector3::repeat(1.0));
/// let here = SpacecraftState::at_rest(Vector3::zeros(), UnitQuaternion::identity());
/// let target = SpacecraftState::at_rest(Vector3::new(100.0, 0.0, 0.0), UnitQuaternion::identity());
/// let still = StateRate { velocity: Vector3::zeros(), acceleration: Vector3::zeros(),
///     attitude_rate: nalgebra::Quaternion::new(0.0, 0.0, 0.0, 0.0), angular_acceleration: Vector3::zeros() };
/// let u = control(&here, &Desired { state: target, rate: still }, &params, &TrackingGains::uniform(0.01, 0.2));
/// assert_eq!(u.force, Vector3::new(1.0, 0.0, 0.0)); // 150 kg · 0.01 · 100 m = 150 N, saturated to 1 N
/// ```
pub fn control(
    state: &SpacecraftState,
    desired: &Desired,
    params: &SpacecraftParams,
    gains: &TrackingGains,
) -> SpacecraftControl {
    SpacecraftControl {
        force: saturate(
            &control_force(state, desired, params, gains),
            params.force_limit.as_ref(),
        ),
        torque: saturate(
            &control_torque(state, desired, params, gains),
            params.torque_limit.as_ref(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::super::{StateRate, plant_rate};
    use super::*;
    use nalgebra::{Quaternion, UnitQuaternion};
    use proptest::prelude::*;

    prop_compose! {
        fn any_state()(v in prop::array::uniform13(-1e3..1e3f64), w in -1.0..1.0f64) -> SpacecraftState {
            let mut flat = v;
            for q in &mut flat[6..10] { *q /= 1e3; }
            flat[9] += 1.5 * w.signum() + w;
            SpacecraftState::from_slice(&flat).expect("finite, non-zero quaternion")
        }
    }
    prop_compose! {
        fn any_desired()(s in any_state(), a in prop::array::uniform6(-1e2..1e2f64)) -> Desired {
            let rate = StateRate {
                velocity: s.velocity,
                acceleration: Vector3::new(a[0], a[1], a[2]),
                attitude_rate: crate::attitude::kinematics_rate(&s.attitude, &s.angular_velocity),
                angular_acceleration: Vector3::new(a[3], a[4], a[5]),
            };
            Desired { state: s, rate }
        }
    }

    fn params() -> SpacecraftParams {
        let mut p = SpacecraftParams::unsaturated(150.0, Vector3::new(40.0, 55.0, 80.0));
        p.inertia[(0, 1)] = 3.0;
        p.inertia[(1, 0)] = 3.0;
        p
    }

    proptest! {
        #[test]
        fn saturated_controls_never_exceed_their_per_axis_limits(
            x in any_state(), d in any_desired(),
            f_lim in prop::array::uniform3(0.0..5.0f64), t_lim in prop::array::uniform3(0.0..1e-2f64),
            stiff in 1e-4..10.0f64, damp in 1e-4..10.0f64,
        ) {
            let mut p = params();
            p.force_limit = Some(Vector3::from(f_lim));
            p.torque_limit = Some(Vector3::from(t_lim));
            let u = control(&x, &d, &p, &TrackingGains::uniform(stiff, damp));
            for k in 0..3 {
                prop_assert!(u.force[k].abs() <= f_lim[k], "force {} > {}", u.force[k], f_lim[k]);
                prop_assert!(u.torque[k].abs() <= t_lim[k], "torque {} > {}", u.torque[k], t_lim[k]);
            }
            // and inside the limits the law is applied unchanged
            let raw = control_force(&x, &d, &p, &TrackingGains::uniform(stiff, damp));
            for k in 0..3 {
                if raw[k].abs() <= f_lim[k] { prop_assert_eq!(u.force[k], raw[k]); }
            }
        }

        #[test]
        fn torque_is_blind_to_quaternion_signs(x in any_state(), d in any_desired()) {
            let g = TrackingGains::uniform(0.5, 1.0);
            let t = control_torque(&x, &d, &params(), &g);
            let mut flipped = x;
            flipped.attitude = UnitQuaternion::new_unchecked(-x.attitude.into_inner());
            let mut flipped_d = d;
            flipped_d.state.attitude = UnitQuaternion::new_unchecked(-d.state.attitude.into_inner());
            prop_assert_eq!(control_torque(&flipped, &d, &params(), &g), t);
            prop_assert_eq!(control_torque(&x, &flipped_d, &params(), &g), t);
        }

        #[test]
        fn spacecraft_lyapunov_rate_is_4_13_up_to_the_gyroscopic_term(x in any_state(), d in any_desired()) {
            // V_sp,i = ½r̃ᵀK_r r̃ + ½ṽᵀṽ + k_q‖q̃‖² + ½ω̃ᵀJω̃ along the unsaturated closed loop.
            let p = params();
            for gyro in [GyroscopicTerm::AsPrinted, GyroscopicTerm::Exact] {
                let g = TrackingGains { gyroscopic: gyro, ..TrackingGains::uniform(0.7, 1.3) };
                let u = SpacecraftControl { force: control_force(&x, &d, &p, &g), torque: control_torque(&x, &d, &p, &g) };
                let xr = plant_rate(&x, &u, &p);
                let (r_e, v_e) = (x.position - d.state.position, x.velocity - d.state.velocity);
                let w_e = x.angular_velocity - d.state.angular_velocity;
                let q_e = crate::attitude::aligned_difference(&x.attitude, &d.state.attitude);
                let sign = crate::attitude::hemisphere_sign(&x.attitude, &d.state.attitude);
                let q_e_dot = xr.attitude_rate.coords - d.rate.attitude_rate.coords * sign;
                let v_dot = r_e.dot(&(g.position_stiffness * (xr.velocity - d.rate.velocity)))
                    + v_e.dot(&(xr.acceleration - d.rate.acceleration))
                    + 2.0 * g.attitude_stiffness * q_e.dot(&q_e_dot)
                    + w_e.dot(&(p.inertia * (xr.angular_acceleration - d.rate.angular_acceleration)));
                let mut expected = -v_e.dot(&(g.velocity_damping * v_e)) - w_e.dot(&(g.rate_damping * w_e));
                if gyro == GyroscopicTerm::AsPrinted {
                    expected -= 0.5 * w_e.dot(&d.state.angular_velocity.cross(&(p.inertia * w_e)));
                }
                let scale = 1.0 + expected.abs() + v_e.norm_squared() + w_e.norm_squared() * 100.0;
                prop_assert!((v_dot - expected).abs() < 1e-9 * scale, "{gyro:?}: {v_dot} vs {expected}");
            }
        }
    }

    #[test]
    fn tracking_turns_the_short_way_even_from_the_other_hemisphere() {
        // Desired attitude q^d; actual 0.5 rad away but stored as −q. The torque must bring it
        // back directly, never through the long (2π − 0.5) way.
        let p = params();
        let g = TrackingGains {
            attitude_stiffness: 20.0,
            ..TrackingGains::uniform(2.0, 40.0)
        };
        let q_d = UnitQuaternion::from_euler_angles(0.3, 0.2, -0.1);
        let q0 = q_d * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5);
        let mut x = SpacecraftState::at_rest(Vector3::zeros(), q0);
        x.attitude = UnitQuaternion::new_unchecked(-q0.into_inner());
        let d = Desired {
            state: SpacecraftState::at_rest(Vector3::zeros(), q_d),
            rate: StateRate {
                velocity: Vector3::zeros(),
                acceleration: Vector3::zeros(),
                attitude_rate: Quaternion::new(0.0, 0.0, 0.0, 0.0),
                angular_acceleration: Vector3::zeros(),
            },
        };
        let mut worst: f64 = 0.0;
        for _ in 0..3000 {
            let u = control(&x, &d, &p, &g);
            x = super::super::plant_step(&x, &u, &p, 0.05);
            worst = worst.max(x.attitude.angle_to(&q_d));
        }
        assert!(
            worst <= 0.5 + 1e-9,
            "went the long way: max error {worst} rad"
        );
        assert!(
            x.attitude.angle_to(&q_d) < 1e-3,
            "final error {}",
            x.attitude.angle_to(&q_d)
        );
    }
}
