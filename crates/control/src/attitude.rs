//! The quaternion conventions of Sec. 4.2.1, expressed on nalgebra's [`UnitQuaternion`].
//!
//! **The dissertation's quaternion** is scalar-last, `q = [q̂ᵀ, q̄]ᵀ` with `q̂ = a·sin(φ/2)` and
//! `q̄ = cos(φ/2)`, and the canonical form restricts `0 ≤ φ ≤ π`, i.e. `q̄ ≥ 0`. nalgebra stores
//! its quaternion as `coords = [i, j, k, w]`, which is the same scalar-last layout, so the flat
//! 4-vectors used on the wire and in ξ are exactly `q.coords` ([`to_scalar_last`],
//! [`from_scalar_last`]).
//!
//! **The product** written in Sec. 4.2.1,
//! `qp = [q̄p̂ + p̄q̂ + q̂×p̂ ; q̄p̄ − q̂ᵀp̂]`, is the Hamilton product, i.e. nalgebra's `q * p`
//! ([`product_scalar_last`] is the literal formula, tested against `*`). The conjugate
//! `q* = [−q̂ᵀ, q̄]ᵀ` is nalgebra's `conjugate()`; the identity `q_I = [0, 0, 0, 1]ᵀ` is
//! `UnitQuaternion::identity()`.
//!
//! **Frames.** If `q` is the attitude of frame `F_a` with respect to `F_b`, the dissertation's
//! direction-cosine matrix `C_ab = (2q̄² − 1)I + 2q̂q̂ᵀ − 2q̄q̂^×` maps `b`-coordinates to
//! `a`-coordinates, `[p]_a = C_ab[p]_b` ([`body_from_reference`]). It is the *transpose* of
//! nalgebra's rotation matrix of the same quaternion, which maps `a`-coordinates to
//! `b`-coordinates ([`reference_from_body`]). In (4.1), `C_OF(q_F)` maps formation-frame
//! coordinates to inertial ones, so `C_OF(q_F) = C_FO(q_F)ᵀ` is nalgebra's rotation matrix of
//! `q_F` ([`inertial_from_formation`]).
//!
//! **Angular velocity is expressed in the body frame** of the rotating frame: `ω_i` in `F_i`,
//! `ω_F` in `F_F`. That is the frame in which the kinematics (4.4) and `½Ω(ω)q` of (4.8) hold as
//! written — both equal `q̇ = ½ q ⊗ (ω, 0)` ([`kinematics_rate`]) — and the frame of Euler's
//! equations `Jω̇ = −ω×Jω + τ` in (4.4) and (4.8), on which the torques (4.7) and (4.10) act.
//!
//! **Errors and the q/−q sign.** `q` and `−q` are the same attitude. Every error this crate
//! forms is made sign-blind by aligning hemispheres first: the attitude error
//! `q_e = q^{d*} q` is taken in canonical form `q̄_e ≥ 0` ([`attitude_error`], [`error_vector`]),
//! which is the same as replacing `q^d` by `−q^d` whenever `q·q^d < 0`; the difference
//! `q̃ = q − q^d` of (4.12) and of `e_Ti` is formed with the same choice ([`aligned_difference`]),
//! so `‖q̃‖² = 2 − 2|q·q^d|`. Errors thus always measure, and torques always drive along, the
//! short way round (rotation angle ≤ π).

use nalgebra::{Matrix3, Matrix4, Quaternion, UnitQuaternion, Vector3, Vector4};

/// A scalar-last 4-vector could not be turned into a unit quaternion.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum QuaternionError {
    /// A component is NaN or infinite.
    #[error(
        "quaternion component {index} is {value}, not a finite number; send finite scalar-last [x, y, z, w] values"
    )]
    NonFinite {
        /// Index of the offending component in `[x, y, z, w]`.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// All components are (nearly) zero, so there is no direction to normalise to.
    #[error(
        "quaternion [x, y, z, w] has norm {norm:e}, too close to zero to normalise; an attitude needs a non-zero quaternion such as [0, 0, 0, 1]"
    )]
    ZeroNorm {
        /// The norm found.
        norm: f64,
    },
}

/// Below this deviation of `‖q‖²` from 1 a quaternion is taken as it is, unrenormalised, so that a
/// `to_scalar_last` / `from_scalar_last` round trip is bit-exact (see [`from_scalar_last`]).
pub const UNIT_NORM_TOLERANCE: f64 = 1e-12;

/// The scalar-last 4-vector `[q̂ᵀ, q̄]ᵀ = [x, y, z, w]` of `q` (Sec. 4.2.1).
///
/// ```
/// use control::attitude::to_scalar_last;
/// use nalgebra::UnitQuaternion;
/// assert_eq!(to_scalar_last(&UnitQuaternion::identity()), [0.0, 0.0, 0.0, 1.0]);
/// ```
pub fn to_scalar_last(q: &UnitQuaternion<f64>) -> [f64; 4] {
    let c = &q.coords;
    [c[0], c[1], c[2], c[3]]
}

/// The canonical unit quaternion (`q̄ ≥ 0`) of a scalar-last 4-vector `[x, y, z, w]`.
///
/// The vector is renormalised unless `‖q‖²` is already within [`UNIT_NORM_TOLERANCE`] of 1, in
/// which case it is kept bit for bit; so `from_scalar_last(to_scalar_last(q))` returns exactly
/// `canonical(q)`. Errors on non-finite components or a (near-)zero norm.
///
/// ```
/// use control::attitude::{from_scalar_last, to_scalar_last};
/// let q = from_scalar_last([0.0, 0.0, -2.0, -2.0]).unwrap();
/// // normalised and flipped to the canonical hemisphere q̄ ≥ 0
/// let v = to_scalar_last(&q);
/// assert!((v[2] - 0.5f64.sqrt()).abs() < 1e-15 && (v[3] - 0.5f64.sqrt()).abs() < 1e-15);
/// ```
pub fn from_scalar_last(v: [f64; 4]) -> Result<UnitQuaternion<f64>, QuaternionError> {
    if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(QuaternionError::NonFinite { index, value });
    }
    let raw = Quaternion::from_vector(Vector4::from(v));
    let norm_squared = raw.norm_squared();
    if norm_squared < 1e-24 {
        return Err(QuaternionError::ZeroNorm {
            norm: norm_squared.sqrt(),
        });
    }
    let unit = if (norm_squared - 1.0).abs() <= UNIT_NORM_TOLERANCE {
        UnitQuaternion::new_unchecked(raw)
    } else {
        UnitQuaternion::new_normalize(raw)
    };
    Ok(canonical(&unit))
}

/// The canonical representative of `±q`: `q̄ ≥ 0` (Sec. 4.2.1, `0 ≤ φ ≤ π`).
///
/// For `q̄ = 0` exactly (φ = π), the first non-zero component of `q̂` is made positive, so the
/// choice is a deterministic function of the attitude.
///
/// ```
/// use control::attitude::canonical;
/// use nalgebra::{Quaternion, UnitQuaternion};
/// let q = UnitQuaternion::new_normalize(Quaternion::new(-1.0, 0.0, 0.0, 1.0));
/// assert!(canonical(&q).w > 0.0);
/// ```
pub fn canonical(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let c = &q.coords;
    let first_nonzero_imag = [c[0], c[1], c[2]]
        .into_iter()
        .find(|x| *x != 0.0)
        .unwrap_or(0.0);
    if c[3] < 0.0 || (c[3] == 0.0 && first_nonzero_imag < 0.0) {
        UnitQuaternion::new_unchecked(-q.into_inner())
    } else {
        *q
    }
}

/// The product `qp` exactly as written in Sec. 4.2.1, on scalar-last 4-vectors:
/// `qp = [q̄p̂ + p̄q̂ + q̂×p̂ ; q̄p̄ − q̂ᵀp̂]`. Equal to nalgebra's Hamilton product `q * p`; kept as the
/// literal reference for tests and for readers checking the convention.
///
/// ```
/// use control::attitude::product_scalar_last;
/// // i·j = k in the Hamilton convention
/// assert_eq!(product_scalar_last(&[1.0, 0.0, 0.0, 0.0], &[0.0, 1.0, 0.0, 0.0]), [0.0, 0.0, 1.0, 0.0]);
/// ```
pub fn product_scalar_last(q: &[f64; 4], p: &[f64; 4]) -> [f64; 4] {
    let (q_hat, q_bar) = (Vector3::new(q[0], q[1], q[2]), q[3]);
    let (p_hat, p_bar) = (Vector3::new(p[0], p[1], p[2]), p[3]);
    let hat = p_hat * q_bar + q_hat * p_bar + q_hat.cross(&p_hat);
    [hat[0], hat[1], hat[2], q_bar * p_bar - q_hat.dot(&p_hat)]
}

/// The cross-product matrix `v^×` of Sec. 4.2.1, with `v × w = v^× w`.
///
/// ```
/// use control::attitude::cross_matrix;
/// use nalgebra::Vector3;
/// let (v, w) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-4.0, 0.5, 2.0));
/// assert_eq!(cross_matrix(&v) * w, v.cross(&w));
/// ```
pub fn cross_matrix(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0)
}

/// `Ω(v) = [[−v^×, v], [−vᵀ, 0]]` of Sec. 4.2.1, acting on scalar-last 4-vectors; `½Ω(ω)q` is the
/// quaternion rate of (4.8), equal to [`kinematics_rate`].
pub fn omega_matrix(v: &Vector3<f64>) -> Matrix4<f64> {
    let c = cross_matrix(v);
    let mut m = Matrix4::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-c));
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(v);
    m.fixed_view_mut::<1, 3>(3, 0).copy_from(&(-v.transpose()));
    m
}

/// The dissertation's `C_ab(q) = (2q̄² − 1)I + 2q̂q̂ᵀ − 2q̄q̂^×` (Sec. 4.2.1), where `q` is the
/// attitude of the body frame `F_a` with respect to the reference frame `F_b`: it maps reference
/// coordinates to body coordinates, `[p]_a = C_ab[p]_b`. Equal to the transpose of nalgebra's
/// rotation matrix of `q`.
///
/// ```
/// use control::attitude::body_from_reference;
/// use nalgebra::{UnitQuaternion, Vector3};
/// // A body turned +90° about z sees the reference y axis as its own x axis.
/// let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
/// let x_body = body_from_reference(&q) * Vector3::y();
/// assert!((x_body - Vector3::x()).norm() < 1e-15);
/// ```
pub fn body_from_reference(q: &Quaternion<f64>) -> Matrix3<f64> {
    let (q_hat, q_bar) = (q.imag(), q.scalar());
    Matrix3::identity() * (2.0 * q_bar * q_bar - 1.0) + q_hat * q_hat.transpose() * 2.0
        - cross_matrix(&q_hat) * (2.0 * q_bar)
}

/// `C_ba(q) = C_ab(q)ᵀ`: maps body coordinates to reference coordinates, where `q` is the attitude
/// of the body with respect to the reference. This is nalgebra's `q.to_rotation_matrix()`.
pub fn reference_from_body(q: &UnitQuaternion<f64>) -> Matrix3<f64> {
    q.to_rotation_matrix().into_inner()
}

/// `C_OF(q_F)` of (4.1): maps formation-frame coordinates `[p]_F` to inertial ones `[p]_O`, where
/// `q_F` is the attitude of the formation frame `F_F` with respect to the inertial frame `F_O`.
///
/// ```
/// use control::attitude::inertial_from_formation;
/// use nalgebra::{UnitQuaternion, Vector3};
/// // A formation turned +90° about inertial z carries its x axis onto inertial y.
/// let q_f = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
/// assert!((inertial_from_formation(&q_f) * Vector3::x() - Vector3::y()).norm() < 1e-15);
/// ```
pub fn inertial_from_formation(q_f: &UnitQuaternion<f64>) -> Matrix3<f64> {
    reference_from_body(q_f)
}

/// The quaternion kinematics of (4.4) and of the third row of (4.8),
/// `dq̂/dt = −½ω×q̂ + ½q̄ω`, `dq̄/dt = −½ω·q̂`, i.e. `q̇ = ½Ω(ω)q = ½ q ⊗ (ω, 0)` with `ω` in the
/// body frame. Takes a raw (not necessarily unit) quaternion, as integrator stages need.
///
/// ```
/// use control::attitude::kinematics_rate;
/// use nalgebra::{Quaternion, Vector3};
/// let q_dot = kinematics_rate(&Quaternion::identity(), &Vector3::new(0.0, 0.0, 2.0));
/// assert_eq!(q_dot, Quaternion::new(0.0, 0.0, 0.0, 1.0)); // (w, i, j, k)
/// ```
pub fn kinematics_rate(q: &Quaternion<f64>, omega_body: &Vector3<f64>) -> Quaternion<f64> {
    (q * Quaternion::from_imag(*omega_body)) * 0.5
}

/// `+1` if `q·p ≥ 0`, else `−1`: the sign that puts `p` in the hemisphere of `q`.
pub fn hemisphere_sign(q: &Quaternion<f64>, p: &Quaternion<f64>) -> f64 {
    if q.dot(p) < 0.0 { -1.0 } else { 1.0 }
}

/// The attitude error `q_e = q^{d*} q` of Sec. 4.2.1 — the attitude of the actual frame with
/// respect to the desired one — in canonical form `q̄_e ≥ 0`, i.e. the short way round.
///
/// ```
/// use control::attitude::attitude_error;
/// use nalgebra::{UnitQuaternion, Vector3};
/// let q_d = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.3);
/// let q = q_d * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.1);
/// assert!((attitude_error(&q_d, &q).angle() - 0.1).abs() < 1e-12);
/// ```
pub fn attitude_error(
    q_desired: &UnitQuaternion<f64>,
    q: &UnitQuaternion<f64>,
) -> UnitQuaternion<f64> {
    canonical(&(q_desired.conjugate() * q))
}

/// The vector part `q̂_e` of `q_e = q^{d*} q` taken short way round (`q̄_e ≥ 0`): the attitude
/// feedback of (4.7) and (4.10). Equals `sin(θ/2)·a`, `θ ∈ [0, π]` the rotation from `q^d` to `q`
/// about the body axis `a`. Takes raw quaternions, as integrator stages need; the sign choice is
/// [`hemisphere_sign`]`(q, q_desired)`, so `error_vector(±q^d, ±q)` is the same for all four signs.
pub fn error_vector(q_desired: &Quaternion<f64>, q: &Quaternion<f64>) -> Vector3<f64> {
    (q_desired.conjugate() * q).imag() * hemisphere_sign(q, q_desired)
}

/// `q̃ = q − q^d` of (4.12) and of `e_Ti = ‖X̃_i‖²`, with `q^d` replaced by `−q^d` when
/// `q·q^d < 0`, so that `‖q̃‖² = 2 − 2|q·q^d|` measures the short way round and matches
/// [`error_vector`] (Lemma 4.2.1: `d/dt ‖q̃‖² = (ω − ω^d)·error_vector(q^d, q)`).
pub fn aligned_difference(q: &Quaternion<f64>, q_desired: &Quaternion<f64>) -> Vector4<f64> {
    q.coords - q_desired.coords * hemisphere_sign(q, q_desired)
}

/// `‖q̃‖` of [`aligned_difference`]: the attitude tracking error `‖q − q^d‖` of Fig. 4.7 measured
/// the short way round; `2·sin(θ/4)` for a rotation angle `θ ∈ [0, π]` between the two attitudes.
pub fn aligned_distance(q: &Quaternion<f64>, q_desired: &Quaternion<f64>) -> f64 {
    aligned_difference(q, q_desired).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_PI_4, PI};

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    prop_compose! {
        fn any_unit()(x in -1.0..1.0f64, y in -1.0..1.0f64, z in -1.0..1.0f64, w in -1.0..1.0f64)
            -> UnitQuaternion<f64> {
            let q = Quaternion::new(w, x, y, z);
            if q.norm() < 1e-3 { UnitQuaternion::identity() } else { UnitQuaternion::new_normalize(q) }
        }
    }
    prop_compose! {
        fn any_vector()(x in -3.0..3.0f64, y in -3.0..3.0f64, z in -3.0..3.0f64) -> Vector3<f64> {
            Vector3::new(x, y, z)
        }
    }

    proptest! {
        #[test]
        fn dissertation_product_is_nalgebras_hamilton_product(q in any_unit(), p in any_unit()) {
            let literal = product_scalar_last(&to_scalar_last(&q), &to_scalar_last(&p));
            let nalgebra = to_scalar_last(&(q * p));
            for k in 0..4 {
                prop_assert!(close(literal[k], nalgebra[k], 1e-14), "{literal:?} vs {nalgebra:?}");
            }
        }

        #[test]
        fn conjugate_is_minus_vector_part_and_reverses_products(q in any_unit(), p in any_unit()) {
            let c = to_scalar_last(&q.conjugate());
            let v = to_scalar_last(&q);
            prop_assert_eq!(c, [-v[0], -v[1], -v[2], v[3]]);
            let lhs = (q * p).conjugate();
            let rhs = p.conjugate() * q.conjugate();
            prop_assert!((lhs.coords - rhs.coords).norm() < 1e-14);
            prop_assert!(((q * q.conjugate()).coords - Vector4::new(0.0, 0.0, 0.0, 1.0)).norm() < 1e-14);
        }

        #[test]
        fn dissertation_dcm_is_transpose_of_nalgebra_rotation(q in any_unit(), p in any_vector()) {
            let c_ab = body_from_reference(&q);
            prop_assert!((c_ab - reference_from_body(&q).transpose()).norm() < 1e-14);
            // [p]_a = C_ab [p]_b: nalgebra's inverse rotation takes reference coords to body coords.
            prop_assert!((c_ab * p - q.inverse_transform_vector(&p)).norm() < 1e-13);
            // C_ab is the same for q and −q.
            let minus_q = UnitQuaternion::new_unchecked(-q.into_inner());
            prop_assert!((c_ab - body_from_reference(&minus_q)).norm() < 1e-14);
        }

        #[test]
        fn omega_matrix_and_component_form_of_4_4_agree(q in any_unit(), w in any_vector()) {
            let (q_hat, q_bar) = (q.imag(), q.scalar());
            // (4.4), component by component
            let q_hat_dot = -w.cross(&q_hat) * 0.5 + w * (0.5 * q_bar);
            let q_bar_dot = -0.5 * w.dot(&q_hat);
            let from_omega = omega_matrix(&w) * q.coords * 0.5;
            let from_product = kinematics_rate(&q, &w).coords;
            for k in 0..3 {
                prop_assert!(close(q_hat_dot[k], from_omega[k], 1e-14));
                prop_assert!(close(q_hat_dot[k], from_product[k], 1e-14));
            }
            prop_assert!(close(q_bar_dot, from_omega[3], 1e-14));
            prop_assert!(close(q_bar_dot, from_product[3], 1e-14));
        }

        #[test]
        fn scalar_last_round_trip_is_bit_exact(q in any_unit()) {
            let c = canonical(&q);
            let back = from_scalar_last(to_scalar_last(&c)).unwrap();
            prop_assert_eq!(to_scalar_last(&back), to_scalar_last(&c));
            let twice = from_scalar_last(to_scalar_last(&back)).unwrap();
            prop_assert_eq!(to_scalar_last(&twice), to_scalar_last(&back));
        }

        #[test]
        fn errors_are_sign_blind_and_the_short_way_round(qd in any_unit(), q in any_unit()) {
            let neg = |u: &UnitQuaternion<f64>| UnitQuaternion::new_unchecked(-u.into_inner());
            let theta = qd.angle_to(&q); // in [0, π]
            let e = error_vector(&qd, &q);
            for (a, b) in [(neg(&qd), q), (qd, neg(&q)), (neg(&qd), neg(&q))] {
                prop_assert!((error_vector(&a, &b) - e).norm() < 1e-15);
                prop_assert!(close(aligned_distance(&b, &a), aligned_distance(&q, &qd), 1e-15));
            }
            prop_assert!(close(e.norm(), (theta / 2.0).sin(), 1e-12));
            prop_assert!(close(aligned_distance(&q, &qd), 2.0 * (theta / 4.0).sin(), 1e-12));
            prop_assert!(attitude_error(&qd, &q).w >= 0.0);
            prop_assert!((attitude_error(&qd, &q).imag() - e).norm() < 1e-15);
            // Driving along −e (as (4.7) does) rotates q back towards q^d: the short way.
            let q_e = attitude_error(&qd, &q);
            if let Some(axis) = q_e.axis() {
                prop_assert!(e.dot(&axis) >= 0.0);
                prop_assert!(q_e.angle() <= PI + 1e-12);
            }
        }
    }

    #[test]
    fn kinematics_uses_body_frame_angular_velocity() {
        // A constant body rate ω from q0 gives q(t) = q0 ⊗ exp(ωt/2) — right multiplication, the
        // body-frame convention. Differentiate numerically and compare with (4.4).
        let q0 = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        let w = Vector3::new(0.2, -0.5, 0.9);
        let q_at = |t: f64| q0 * UnitQuaternion::from_scaled_axis(w * t);
        let h = 1e-5;
        for &t in &[0.0, 0.7, 2.0] {
            let numeric = (q_at(t + h).coords - q_at(t - h).coords) / (2.0 * h);
            let analytic = kinematics_rate(&q_at(t), &w).coords;
            assert!(
                (numeric - analytic).norm() < 1e-9,
                "t = {t}: {numeric} vs {analytic}"
            );
            // The inertial-frame reading of the same ω would be left multiplication; it differs.
            let inertial = (Quaternion::from_imag(w) * q_at(t).into_inner()).coords * 0.5;
            assert!((numeric - inertial).norm() > 1e-3);
        }
    }

    #[test]
    fn formation_turned_45_degrees_about_z_moves_place_holders_counter_clockwise() {
        let q_f = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_4);
        for k in 0..8 {
            let angle = k as f64 * FRAC_PI_4;
            let p_f = Vector3::new(angle.cos(), angle.sin(), 0.3);
            let p_o = inertial_from_formation(&q_f) * p_f;
            // seen from +z, the polar angle grows by +45° (counter-clockwise); height unchanged
            let turned = p_o[1].atan2(p_o[0]) - p_f[1].atan2(p_f[0]);
            let turned = (turned + 3.0 * PI).rem_euclid(2.0 * PI) - PI;
            assert!(
                close(turned, FRAC_PI_4, 1e-12),
                "place holder {k} turned {turned}"
            );
            assert!(close(p_o[2], 0.3, 1e-15));
            assert!(p_f.cross(&p_o)[2] > 0.0);
        }
        // and C_OF is the transpose of the dissertation's formula evaluated at q_F (C_FO)
        assert!(
            (inertial_from_formation(&q_f) - body_from_reference(&q_f).transpose()).norm() < 1e-15
        );
    }

    #[test]
    fn from_scalar_last_rejects_non_finite_and_zero() {
        assert_eq!(
            from_scalar_last([0.0, f64::NAN, 0.0, 1.0])
                .map_err(|e| matches!(e, QuaternionError::NonFinite { index: 1, .. })),
            Err(true)
        );
        assert!(matches!(
            from_scalar_last([0.0; 4]),
            Err(QuaternionError::ZeroNorm { .. })
        ));
        let q = from_scalar_last([0.0, 0.0, 3.0, -4.0]).unwrap();
        assert_eq!(to_scalar_last(&q), [-0.0, -0.0, -0.6, 0.8]);
        assert!(
            from_scalar_last([0.0, 0.0, 0.0, f64::INFINITY])
                .unwrap_err()
                .to_string()
                .contains("finite")
        );
    }

    #[test]
    fn canonical_form_is_deterministic_at_half_turn() {
        let a = UnitQuaternion::new_unchecked(Quaternion::new(0.0, -1.0, 0.0, 0.0));
        let b = UnitQuaternion::new_unchecked(Quaternion::new(0.0, 1.0, 0.0, 0.0));
        assert_eq!(
            to_scalar_last(&canonical(&a)),
            to_scalar_last(&canonical(&b))
        );
        assert_eq!(canonical(&a).coords[0], 1.0);
    }
}
