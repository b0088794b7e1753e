//! Tracking errors of spacecraft `i`: the error state `X̃_i = X_i − X_i^d`, the performance
//! measure `e_Ti = ‖X̃_i‖²` of Sec. 4.2.3 (fed back into the virtual structure through
//! `Γ_Gi = D_G + K_F e_Ti`), and the position and attitude errors plotted in Fig. 4.7.
//!
//! The quaternion part `q̃ = q − q^d` is formed with `q^d` moved into the hemisphere of `q`
//! ([`crate::attitude::aligned_difference`]): `q` and `−q` are the same attitude, so `e_Ti` and
//! `‖q − q^d‖` never count an attitude that is close as far away; `‖q̃‖² = 2 − 2|q·q^d| ≤ 2`.
//! The angular-velocity part is the body-frame difference `ω_i − ω_i^d` of Lemma 4.2.1.

use super::{STATE_LEN, SpacecraftState};
use crate::attitude;
use nalgebra::SVector;

/// The tracking errors of one spacecraft at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingError {
    /// `e_Ti = ‖X̃_i‖² = ‖r̃‖² + ‖ṽ‖² + ‖q̃‖² + ‖ω̃‖²` (Sec. 4.2.3).
    pub squared_norm: f64,
    /// `‖r_i − r_i^d‖` (m), Fig. 4.7.
    pub position: f64,
    /// `‖q_i − q_i^d‖`, sign-aligned, Fig. 4.7 (`2 sin(θ/4)` for a rotation angle θ).
    pub attitude: f64,
}

/// `X̃_i = X_i − X_i^d` as a flat 13-vector `[r̃, ṽ, q̃, ω̃]`, `q̃` sign-aligned (module doc).
pub fn state_error(state: &SpacecraftState, desired: &SpacecraftState) -> SVector<f64, STATE_LEN> {
    let mut e = state.to_vector() - desired.to_vector();
    let dq = attitude::aligned_difference(&state.attitude, &desired.attitude);
    e.fixed_rows_mut::<4>(6).copy_from(&dq);
    e
}

/// `e_Ti` and the Fig. 4.7 errors of `state` against `desired` (`X_i^d` from
/// [`super::desired_state`]).
///
/// ```
/// use control::spacecraft::{tracking_error, SpacecraftState};
/// use nalgebra::{Quaternion, UnitQuaternion, Vector3};
/// let d = SpacecraftState::at_rest(Vector3::zeros(), UnitQuaternion::identity());
/// let mut x = SpacecraftState::at_rest(Vector3::new(3.0, 4.0, 0.0), UnitQuaternion::identity());
/// x.attitude = UnitQuaternion::new_unchecked(-Quaternion::identity()); // −q_I: the same attitude
/// let e = tracking_error(&x, &d);
/// assert_eq!((e.position, e.attitude, e.squared_norm), (5.0, 0.0, 25.0));
/// ```
pub fn tracking_error(state: &SpacecraftState, desired: &SpacecraftState) -> TrackingError {
    let e = state_error(state, desired);
    TrackingError {
        squared_norm: e.norm_squared(),
        position: e.fixed_rows::<3>(0).norm(),
        attitude: e.fixed_rows::<4>(6).norm(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn tracking_error_never_counts_the_long_way_round(
            roll in -3.0..3.0f64, pitch in -1.5..1.5f64, yaw in -3.0..3.0f64,
            axis in prop::array::uniform3(-1.0..1.0f64), angle in 0.0..std::f64::consts::PI,
            flip_actual: bool, flip_desired: bool,
        ) {
            let q_d = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
            let axis = nalgebra::Unit::try_new(Vector3::from(axis), 1e-6).unwrap_or(Vector3::z_axis());
            let q = q_d * UnitQuaternion::from_axis_angle(&axis, angle);
            let sign = |flip: bool| if flip { -1.0 } else { 1.0 };
            let mut x = SpacecraftState::at_rest(Vector3::zeros(), q);
            x.attitude = UnitQuaternion::new_unchecked(q.into_inner() * sign(flip_actual));
            let mut d = SpacecraftState::at_rest(Vector3::zeros(), q_d);
            d.attitude = UnitQuaternion::new_unchecked(q_d.into_inner() * sign(flip_desired));
            let e = tracking_error(&x, &d);
            let short = 2.0 * (angle / 4.0).sin();
            prop_assert!((e.attitude - short).abs() < 1e-12, "{} vs {}", e.attitude, short);
            prop_assert!((e.squared_norm - short * short).abs() < 1e-12);
            prop_assert!(e.attitude <= 2f64.sqrt() + 1e-12);
        }
    }

    #[test]
    fn error_state_has_the_four_parts() {
        let d = SpacecraftState::at_rest(Vector3::new(1.0, 1.0, 1.0), UnitQuaternion::identity());
        let mut x = d;
        x.velocity = Vector3::new(0.0, 2.0, 0.0);
        x.angular_velocity = Vector3::new(0.0, 0.0, -0.5);
        let e = state_error(&x, &d);
        assert_eq!(
            e.fixed_rows::<3>(3).into_owned(),
            Vector3::new(0.0, 2.0, 0.0)
        );
        assert_eq!(e[12], -0.5);
        let t = tracking_error(&x, &d);
        assert_eq!(t.squared_norm, 4.25);
        assert_eq!(t.position, 0.0);
    }
}
