//! Desired states (4.1) and their derivatives (4.2) of spacecraft `i` from its coordination
//! vector instantiation ξ_i and its place-holder in the virtual structure.
//!
//! With `C = C_OF(q_F)` ([`crate::attitude::inertial_from_formation`]), `Λ = diag(λ_F)`,
//! `p = Λ r_iF^d`, `ṗ = Λ̇ r_iF^d`, `p̈ = Λ̈ r_iF^d` (formation coordinates) and `ω_F` in formation
//! coordinates (so `[ω_F]_O × (C p) = C(ω_F × p)`):
//!
//! - (4.1) `r^d = r_F + C p`, `v^d = v_F + C(ṗ + ω_F × p)`, `q^d = q_F q_iF^d`,
//!   `ω^d = C_{iF}(q_iF^d) ω_F` — the same vector as `[ω_F]_O` of (4.1), expressed in the desired
//!   body frame `F_i^d` as (4.4)–(4.7) need; it equals `ω_F` when `q_iF^d = q_I`.
//! - (4.2) `v̇^d = v̇_F + C(p̈ + 2ω_F × ṗ + ω̇_F × p + ω_F × (ω_F × p))`, `q̇^d = q̇_F q_iF^d`,
//!   `ω̇^d = C_{iF}(q_iF^d) ω̇_F`.
//!
//! **Deviation from the printed (4.2):** the printed `v̇^d` lacks the centripetal term
//! `ω_F × (ω_F × C Λ r_iF^d)`. It is included here because it is part of the exact derivative of
//! (4.1) (the test differentiates (4.1) numerically), and the proof of Theorem 4.2.1 needs the
//! desired states to satisfy (4.5) exactly.

use super::{SpacecraftState, StateRate};
use crate::attitude;
use crate::virtual_structure::{CoordinationRate, CoordinationVector};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// The place-holder of spacecraft `i` in the virtual structure: its desired position `r_iF^d`
/// (formation coordinates, at nominal size `λ_F = 1`) and attitude `q_iF^d` relative to the
/// formation frame, both constant within a rigid formation (Sec. 4.2.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaceHolder {
    /// `r_iF^d` (m, formation frame).
    pub position: Vector3<f64>,
    /// `q_iF^d`: attitude of the desired body frame with respect to the formation frame.
    pub attitude: UnitQuaternion<f64>,
}

impl PlaceHolder {
    /// A place-holder at `position` with the formation's own orientation (`q_iF^d = q_I`).
    ///
    /// ```
    /// use control::spacecraft::PlaceHolder;
    /// let mothership = PlaceHolder::aligned(nalgebra::Vector3::new(0.0, 0.0, 1000.0));
    /// assert_eq!(mothership.attitude, nalgebra::UnitQuaternion::identity());
    /// ```
    pub fn aligned(position: Vector3<f64>) -> Self {
        Self {
            position,
            attitude: UnitQuaternion::identity(),
        }
    }
}

/// The desired state `X_i^d` with its derivative `Ẋ_i^d`, what (4.6)/(4.7) need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Desired {
    /// `X_i^d` of (4.1).
    pub state: SpacecraftState,
    /// `Ẋ_i^d` of (4.2).
    pub rate: StateRate,
}

/// `q_F q_iF^d` and the sign (±1) that made it canonical (so `q̇^d` can follow the same sign).
fn desired_attitude(xi: &CoordinationVector, place: &PlaceHolder) -> (UnitQuaternion<f64>, f64) {
    let raw = xi.attitude * place.attitude;
    let canonical = attitude::canonical(&raw);
    let sign = if canonical.coords == raw.coords {
        1.0
    } else {
        -1.0
    };
    (canonical, sign)
}

/// `C_{iF}(q_iF^d)`: formation coordinates → desired body coordinates.
fn desired_body_from_formation(place: &PlaceHolder) -> Matrix3<f64> {
    attitude::body_from_reference(&place.attitude)
}

/// The desired state (4.1) of the spacecraft at `place` given ξ_i (see the module doc for the
/// frames). `q^d` is returned in canonical form (`q̄ ≥ 0`).
///
/// ```
/// use control::spacecraft::{desired_state, PlaceHolder};
/// use control::virtual_structure::CoordinationVector;
/// use nalgebra::{UnitQuaternion, Vector3};
/// // formation turned +90° about z, twice its nominal size: (1, 0, 0) goes to (0, 2, 0)
/// let xi = CoordinationVector::at_rest(Vector3::zeros(),
///     UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2), Vector3::repeat(2.0));
/// let x_d = desired_state(&xi, &PlaceHolder::aligned(Vector3::x()));
/// assert!((x_d.position - Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
/// ```
pub fn desired_state(xi: &CoordinationVector, place: &PlaceHolder) -> SpacecraftState {
    let c = xi.inertial_from_formation();
    let p = xi.expansion.component_mul(&place.position);
    let p_dot = xi.expansion_rate.component_mul(&place.position);
    let omega_f = &xi.angular_velocity;
    SpacecraftState {
        position: xi.position + c * p,
        velocity: xi.velocity + c * (p_dot + omega_f.cross(&p)),
        attitude: desired_attitude(xi, place).0,
        angular_velocity: desired_body_from_formation(place) * omega_f,
    }
}

/// The derivative (4.2) of the desired state, given ξ_i and ξ̇_i (from
/// [`crate::virtual_structure::rate`]); includes the centripetal term the printed (4.2) omits.
pub fn desired_rate(
    xi: &CoordinationVector,
    xi_rate: &CoordinationRate,
    place: &PlaceHolder,
) -> StateRate {
    let c = xi.inertial_from_formation();
    let p = xi.expansion.component_mul(&place.position);
    let p_dot = xi.expansion_rate.component_mul(&place.position);
    let p_ddot = xi_rate
        .expansion_acceleration
        .component_mul(&place.position);
    let omega_f = &xi.angular_velocity;
    let omega_f_dot = &xi_rate.angular_acceleration;
    let relative_acceleration = p_ddot
        + omega_f.cross(&p_dot) * 2.0
        + omega_f_dot.cross(&p)
        + omega_f.cross(&omega_f.cross(&p));
    let sign = desired_attitude(xi, place).1;
    StateRate {
        velocity: xi.velocity + c * (p_dot + omega_f.cross(&p)),
        acceleration: xi_rate.acceleration + c * relative_acceleration,
        attitude_rate: xi_rate.attitude_rate * place.attitude.into_inner() * sign,
        angular_acceleration: desired_body_from_formation(place) * omega_f_dot,
    }
}

/// [`desired_state`] and [`desired_rate`] together.
pub fn desired(
    xi: &CoordinationVector,
    xi_rate: &CoordinationRate,
    place: &PlaceHolder,
) -> Desired {
    Desired {
        state: desired_state(xi, place),
        rate: desired_rate(xi, xi_rate, place),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::virtual_structure::{FormationPattern, VirtualStructureGains, rate, step};
    use std::f64::consts::FRAC_PI_4;

    /// A busy ξ trajectory: moving, turning, expanding, and accelerating in all of those.
    fn trajectory_start() -> (
        CoordinationVector,
        [CoordinationVector; 2],
        FormationPattern,
        VirtualStructureGains,
    ) {
        let xi = CoordinationVector {
            position: Vector3::new(10.0, -5.0, 2.0),
            velocity: Vector3::new(0.3, -0.2, 0.1),
            attitude: UnitQuaternion::from_euler_angles(0.2, -0.4, 1.0),
            angular_velocity: Vector3::new(0.05, -0.3, 0.4),
            expansion: Vector3::new(1.1, 0.9, 1.3),
            expansion_rate: Vector3::new(0.02, -0.03, 0.05),
        };
        let mut a = xi;
        a.position.x += 3.0;
        a.attitude = UnitQuaternion::from_euler_angles(-0.3, 0.1, 0.2);
        let mut b = xi;
        b.expansion = Vector3::new(0.7, 1.4, 1.0);
        b.angular_velocity = Vector3::new(0.2, 0.1, -0.1);
        let pattern = FormationPattern::new(
            Vector3::new(-4.0, 1.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 1.2),
            Vector3::new(1.5, 0.6, 1.0),
        );
        let mut gains = VirtualStructureGains::uniform(0.8, 0.5);
        gains.virtual_inertia = Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 0.7));
        (xi, [a, b], pattern, gains)
    }

    #[test]
    fn rate_4_2_matches_numerical_derivative_of_4_1_along_a_trajectory() {
        let (mut xi, [a, b], pattern, gains) = trajectory_start();
        let place = PlaceHolder {
            position: Vector3::new(500.0, -250.0, 100.0),
            attitude: UnitQuaternion::from_euler_angles(0.5, 0.3, -0.8),
        };
        let neighbours = [(1.0, &a), (0.5, &b)];
        let e_t = 0.4;
        let advance =
            |xi: &CoordinationVector, h: f64| step(xi, &neighbours, &pattern, e_t, &gains, h);
        let h = 1e-4;
        let mut worst_printed_gap: f64 = 0.0;
        for k in 0..5 {
            let (before, after) = (advance(&xi, -h), advance(&xi, h));
            let (d0, d1) = (
                desired_state(&before, &place),
                desired_state(&after, &place),
            );
            let here = desired_state(&xi, &place);
            let xi_rate = rate(&xi, &neighbours, &pattern, e_t, &gains);
            let analytic = desired_rate(&xi, &xi_rate, &place);
            let numeric = |f: &dyn Fn(&SpacecraftState) -> Vec<f64>| -> Vec<f64> {
                f(&d1)
                    .iter()
                    .zip(f(&d0))
                    .map(|(p, m)| (p - m) / (2.0 * h))
                    .collect()
            };
            let close = |n: Vec<f64>, a: &[f64], scale: f64, what: &str| {
                for (x, y) in n.iter().zip(a) {
                    assert!(
                        (x - y).abs() < 1e-6 * scale,
                        "step {k}, {what}: numeric {n:?} vs analytic {a:?}"
                    );
                }
            };
            close(
                numeric(&|s| s.position.as_slice().to_vec()),
                here.velocity.as_slice(),
                1e3,
                "r^d vs v^d",
            );
            close(
                numeric(&|s| s.position.as_slice().to_vec()),
                analytic.velocity.as_slice(),
                1e3,
                "r^d",
            );
            close(
                numeric(&|s| s.velocity.as_slice().to_vec()),
                analytic.acceleration.as_slice(),
                1e3,
                "v^d",
            );
            close(
                numeric(&|s| s.attitude.coords.as_slice().to_vec()),
                analytic.attitude_rate.coords.as_slice(),
                1.0,
                "q^d",
            );
            close(
                numeric(&|s| s.angular_velocity.as_slice().to_vec()),
                analytic.angular_acceleration.as_slice(),
                1.0,
                "omega^d",
            );
            // the desired attitude obeys (4.4)/(4.5) with the body-frame ω^d: q̇^d = ½ q^d ⊗ ω^d
            let kinematic = attitude::kinematics_rate(&here.attitude, &here.angular_velocity);
            assert!((kinematic.coords - analytic.attitude_rate.coords).norm() < 1e-12);
            // (4.2) as printed, without ω_F × (ω_F × CΛr), is off by the centripetal acceleration
            let c = xi.inertial_from_formation();
            let p = xi.expansion.component_mul(&place.position);
            let centripetal = c * xi.angular_velocity.cross(&xi.angular_velocity.cross(&p));
            worst_printed_gap = worst_printed_gap.max(centripetal.norm());
            xi = advance(&xi, 0.3);
        }
        assert!(
            worst_printed_gap > 1.0,
            "the centripetal term should matter here: {worst_printed_gap}"
        );
    }

    #[test]
    fn group_rotation_of_45_degrees_turns_every_place_holder_counter_clockwise() {
        // Sec. 4.2.4: eight daughters on a 1 km circle, a mothership 1 km off the plane.
        let q_f = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_4);
        let start = CoordinationVector::at_rest(
            Vector3::new(0.0, 0.0, 0.0),
            UnitQuaternion::identity(),
            Vector3::repeat(1.0),
        );
        let turned =
            CoordinationVector::at_rest(Vector3::new(0.0, 0.0, 0.0), q_f, Vector3::repeat(1.0));
        let mut places: Vec<PlaceHolder> = (0..8)
            .map(|k| {
                let a = k as f64 * FRAC_PI_4;
                PlaceHolder::aligned(Vector3::new(500.0 * a.cos(), 500.0 * a.sin(), 0.0))
            })
            .collect();
        places.push(PlaceHolder::aligned(Vector3::new(0.0, 0.0, 1000.0)));
        for place in &places {
            let before = desired_state(&start, place).position;
            let after = desired_state(&turned, place).position;
            assert!((before.norm() - after.norm()).abs() < 1e-9);
            assert!((before.z - after.z).abs() < 1e-9);
            if before.xy().norm() > 1.0 {
                assert!(
                    before.cross(&after).z > 0.0,
                    "counter-clockwise seen from +z"
                );
                let angle = after.y.atan2(after.x) - before.y.atan2(before.x);
                let angle = angle.rem_euclid(2.0 * std::f64::consts::PI);
                assert!((angle - FRAC_PI_4).abs() < 1e-12);
            }
            // each spacecraft turns with the formation
            assert!(desired_state(&turned, place).attitude.angle_to(&q_f) < 1e-12);
        }
    }

    #[test]
    fn desired_angular_velocity_is_in_the_desired_body_frame() {
        let mut xi = CoordinationVector::at_rest(
            Vector3::zeros(),
            UnitQuaternion::identity(),
            Vector3::repeat(1.0),
        );
        xi.angular_velocity = Vector3::new(0.0, 0.0, 0.1); // formation spins about its z
        let place = PlaceHolder {
            position: Vector3::zeros(),
            // the spacecraft's x axis is the formation's z axis
            attitude: UnitQuaternion::from_axis_angle(
                &Vector3::y_axis(),
                -std::f64::consts::FRAC_PI_2,
            ),
        };
        let w_d = desired_state(&xi, &place).angular_velocity;
        assert!((w_d - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12, "{w_d}");
        assert_eq!(
            desired_state(&xi, &PlaceHolder::aligned(Vector3::zeros())).angular_velocity,
            xi.angular_velocity
        );
    }
}
