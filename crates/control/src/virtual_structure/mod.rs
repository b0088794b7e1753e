//! The virtual structure of Sec. 4.2.2–4.2.3: the coordination vector ξ, the formation pattern
//! ξ^d, and the dynamics (4.8) of one local instantiation ξ_i under the controls (4.9)–(4.11).
//!
//! ξ = [r_F, v_F, q_F, ω_F, λ_F, λ̇_F] has 19 components (Sec. 4.2.2). Frames: `r_F`, `v_F` are
//! inertial; `q_F` is the attitude of the formation frame `F_F` with respect to the inertial frame
//! `F_O`; `ω_F` is the formation's angular velocity expressed in `F_F` (the body-frame convention of
//! (4.8), see [`crate::attitude`]); `λ_F` are the expansion factors along the `F_F` axes
//! (`Λ = diag(λ_F)` scales the place-holders in (4.1); `λ_F = [1, 1, 1]` is the nominal size).
//!
//! The per-agent entry points are [`rate`] (ξ̇_i, needed by (4.2)) and [`step`] (advance ξ_i over
//! one control period); both take this agent's ξ_i, its weighted neighbour set `&[(a_ij, &ξ_j)]`,
//! the current pattern and its tracking error `e_Ti`. [`InstantiationAgent`] runs one
//! instantiation on its own, as the illustrative example of Sec. 4.2.3 (Fig. 4.4) does.

mod dynamics;
mod instantiation;

pub use dynamics::{
    GainError, VirtualControls, VirtualStructureGains, controls, goal_feedback_gain, rate, step,
};
pub use instantiation::{INSTANTIATION_STATE_LEN, InstantiationAgent, InstantiationGains};

use crate::attitude::{self, QuaternionError};
use nalgebra::{Matrix3, Quaternion, SVector, UnitQuaternion, Vector3, Vector4};

/// Number of components of the flat coordination vector (Sec. 4.2.2: 3 + 3 + 4 + 3 + 3 + 3).
pub const XI_LEN: usize = 19;

/// Names of the 19 flat components, in [`CoordinationVector::to_array`] order (for telemetry
/// headers and error messages).
pub const XI_COMPONENT_NAMES: [&str; XI_LEN] = [
    "r_F.x",
    "r_F.y",
    "r_F.z",
    "v_F.x",
    "v_F.y",
    "v_F.z",
    "q_F.x",
    "q_F.y",
    "q_F.z",
    "q_F.w",
    "omega_F.x",
    "omega_F.y",
    "omega_F.z",
    "lambda_F.x",
    "lambda_F.y",
    "lambda_F.z",
    "lambda_dot_F.x",
    "lambda_dot_F.y",
    "lambda_dot_F.z",
];

/// One instantiation ξ_i = [r_Fi, v_Fi, q_Fi, ω_Fi, λ_Fi, λ̇_Fi] of the coordination vector
/// (Sec. 4.2.1, 4.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinationVector {
    /// `r_F`: position of the virtual centre, inertial coordinates (m).
    pub position: Vector3<f64>,
    /// `v_F`: velocity of the virtual centre, inertial coordinates (m/s).
    pub velocity: Vector3<f64>,
    /// `q_F`: attitude of the formation frame with respect to the inertial frame, kept in
    /// canonical form `q̄ ≥ 0` by [`step`] and [`CoordinationVector::from_slice`].
    pub attitude: UnitQuaternion<f64>,
    /// `ω_F`: angular velocity of the formation frame, formation-frame coordinates (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// `λ_F`: expansion/contraction factors along the formation axes (1 = nominal size).
    pub expansion: Vector3<f64>,
    /// `λ̇_F`: their rates (1/s).
    pub expansion_rate: Vector3<f64>,
}

/// A flat 19-vector could not be read as a coordination vector.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CoordinationVectorError {
    /// The slice does not have 19 components.
    #[error(
        "a coordination vector has {XI_LEN} components [r_F(3), v_F(3), q_F(4, scalar last), omega_F(3), lambda_F(3), lambda_dot_F(3)], found {found}"
    )]
    WrongLength {
        /// Length found.
        found: usize,
    },
    /// A component is NaN or infinite.
    #[error(
        "coordination vector component {index} ({name}) is {value}; every component must be finite"
    )]
    NonFinite {
        /// Index in the flat layout.
        index: usize,
        /// Its name from [`XI_COMPONENT_NAMES`].
        name: &'static str,
        /// The value found.
        value: f64,
    },
    /// The quaternion part cannot be normalised.
    #[error("coordination vector attitude q_F (components 6..10): {0}")]
    Attitude(#[from] QuaternionError),
}

impl CoordinationVector {
    /// A virtual structure at rest: given `r_F`, `q_F`, `λ_F`, all rates zero.
    ///
    /// ```
    /// use control::virtual_structure::CoordinationVector;
    /// use nalgebra::{UnitQuaternion, Vector3};
    /// let xi = CoordinationVector::at_rest(Vector3::zeros(), UnitQuaternion::identity(), Vector3::repeat(1.0));
    /// assert_eq!(xi.to_array().len(), 19);
    /// assert_eq!(xi.to_array()[9], 1.0); // q̄ of the identity, scalar last
    /// ```
    pub fn at_rest(
        position: Vector3<f64>,
        attitude: UnitQuaternion<f64>,
        expansion: Vector3<f64>,
    ) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            attitude: attitude::canonical(&attitude),
            angular_velocity: Vector3::zeros(),
            expansion,
            expansion_rate: Vector3::zeros(),
        }
    }

    /// The flat form `[r_F, v_F, q_F (x, y, z, w), ω_F, λ_F, λ̇_F]` (19 components).
    pub fn to_array(&self) -> [f64; XI_LEN] {
        self.to_vector().into()
    }

    /// The flat form as a nalgebra vector (same layout as [`CoordinationVector::to_array`]).
    pub fn to_vector(&self) -> SVector<f64, XI_LEN> {
        let mut x = SVector::<f64, XI_LEN>::zeros();
        x.fixed_rows_mut::<3>(0).copy_from(&self.position);
        x.fixed_rows_mut::<3>(3).copy_from(&self.velocity);
        x.fixed_rows_mut::<4>(6).copy_from(&self.attitude.coords);
        x.fixed_rows_mut::<3>(10).copy_from(&self.angular_velocity);
        x.fixed_rows_mut::<3>(13).copy_from(&self.expansion);
        x.fixed_rows_mut::<3>(16).copy_from(&self.expansion_rate);
        x
    }

    /// Reads the flat form. Checks the length and that every component is finite; the quaternion
    /// is renormalised (unless already unit to 1e-12, so that a `to_array`/`from_slice` round trip
    /// is bit-exact) and put in canonical form `q̄ ≥ 0`.
    ///
    /// ```
    /// use control::virtual_structure::{CoordinationVector, CoordinationVectorError};
    /// let mut flat = [0.0; 19];
    /// flat[9] = 2.0; // q_F = [0, 0, 0, 2] → identity after renormalisation
    /// let xi = CoordinationVector::from_slice(&flat).unwrap();
    /// assert_eq!(xi.attitude.w, 1.0);
    /// assert!(matches!(CoordinationVector::from_slice(&flat[..18]),
    ///                  Err(CoordinationVectorError::WrongLength { found: 18 })));
    /// ```
    pub fn from_slice(values: &[f64]) -> Result<Self, CoordinationVectorError> {
        if values.len() != XI_LEN {
            return Err(CoordinationVectorError::WrongLength {
                found: values.len(),
            });
        }
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(CoordinationVectorError::NonFinite {
                index,
                name: XI_COMPONENT_NAMES[index],
                value,
            });
        }
        let v3 = |k: usize| Vector3::new(values[k], values[k + 1], values[k + 2]);
        let attitude = attitude::from_scalar_last([values[6], values[7], values[8], values[9]])?;
        Ok(Self {
            position: v3(0),
            velocity: v3(3),
            attitude,
            angular_velocity: v3(10),
            expansion: v3(13),
            expansion_rate: v3(16),
        })
    }

    /// Wraps a raw flat vector without normalising the quaternion — for integrator stages, where
    /// the quaternion is off the unit sphere by the integration error and must be used as it is.
    pub(crate) fn from_vector_unchecked(x: &SVector<f64, XI_LEN>) -> Self {
        let v3 = |k: usize| Vector3::new(x[k], x[k + 1], x[k + 2]);
        Self {
            position: v3(0),
            velocity: v3(3),
            attitude: UnitQuaternion::new_unchecked(Quaternion::from_vector(Vector4::new(
                x[6], x[7], x[8], x[9],
            ))),
            angular_velocity: v3(10),
            expansion: v3(13),
            expansion_rate: v3(16),
        }
    }

    /// Renormalises the quaternion of a raw integrator result and puts it in canonical form.
    pub(crate) fn from_vector_normalised(x: &SVector<f64, XI_LEN>) -> Self {
        let mut xi = Self::from_vector_unchecked(x);
        xi.attitude = attitude::canonical(&UnitQuaternion::new_normalize(xi.attitude.into_inner()));
        xi
    }

    /// `ξ_i − ξ_j` as a flat 19-vector, with the quaternion part taken in the hemisphere of
    /// `self` (`q_i − q_j` becomes `q_i + q_j` when `q_i·q_j < 0`), so that `‖·‖²` is the
    /// sign-blind distance used by E_G, E_S and V (4.12).
    pub fn difference(&self, other: &Self) -> SVector<f64, XI_LEN> {
        let mut d = self.to_vector() - other.to_vector();
        let dq = attitude::aligned_difference(&self.attitude, &other.attitude);
        d.fixed_rows_mut::<4>(6).copy_from(&dq);
        d
    }

    /// `C_OF(q_F)` of (4.1): formation-frame coordinates to inertial ones.
    pub fn inertial_from_formation(&self) -> Matrix3<f64> {
        attitude::inertial_from_formation(&self.attitude)
    }
}

/// The time derivative ξ̇_i of a coordination vector, from (4.8) (same layout as ξ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinationRate {
    /// `ṙ_F = v_F`.
    pub velocity: Vector3<f64>,
    /// `v̇_F = f_F / m_F` (inertial).
    pub acceleration: Vector3<f64>,
    /// `q̇_F = ½Ω(ω_F)q_F` (a raw quaternion, not unit).
    pub attitude_rate: Quaternion<f64>,
    /// `ω̇_F = J_F⁻¹(−ω_F × J_Fω_F + τ_F)` (formation frame).
    pub angular_acceleration: Vector3<f64>,
    /// `λ̇_F`.
    pub expansion_rate: Vector3<f64>,
    /// `λ̈_F = ν_F`.
    pub expansion_acceleration: Vector3<f64>,
}

impl CoordinationRate {
    /// The flat form, in the layout of [`CoordinationVector::to_array`].
    pub fn to_vector(&self) -> SVector<f64, XI_LEN> {
        let mut x = SVector::<f64, XI_LEN>::zeros();
        x.fixed_rows_mut::<3>(0).copy_from(&self.velocity);
        x.fixed_rows_mut::<3>(3).copy_from(&self.acceleration);
        x.fixed_rows_mut::<4>(6)
            .copy_from(&self.attitude_rate.coords);
        x.fixed_rows_mut::<3>(10)
            .copy_from(&self.angular_acceleration);
        x.fixed_rows_mut::<3>(13).copy_from(&self.expansion_rate);
        x.fixed_rows_mut::<3>(16)
            .copy_from(&self.expansion_acceleration);
        x
    }

    /// Reads the flat form (no checks: a rate may have any value).
    pub fn from_vector(x: &SVector<f64, XI_LEN>) -> Self {
        let v3 = |k: usize| Vector3::new(x[k], x[k + 1], x[k + 2]);
        Self {
            velocity: v3(0),
            acceleration: v3(3),
            attitude_rate: Quaternion::from_vector(Vector4::new(x[6], x[7], x[8], x[9])),
            angular_acceleration: v3(10),
            expansion_rate: v3(13),
            expansion_acceleration: v3(16),
        }
    }
}

/// A formation pattern `P = ξ^d` (Sec. 4.2.2): the desired constant coordination vector of a
/// piecewise rigid formation, so `v_F^d = ω_F^d = λ̇_F^d = 0` and only `r_F^d`, `q_F^d`, `λ_F^d`
/// are free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormationPattern {
    /// `r_F^d` (inertial, m).
    pub position: Vector3<f64>,
    /// `q_F^d` (formation frame with respect to inertial).
    pub attitude: UnitQuaternion<f64>,
    /// `λ_F^d` (1 = nominal size).
    pub expansion: Vector3<f64>,
}

impl FormationPattern {
    /// A pattern from its three free parts.
    ///
    /// ```
    /// use control::virtual_structure::FormationPattern;
    /// use nalgebra::{UnitQuaternion, Vector3};
    /// // the dissertation's Sec. 4.2.4 manoeuvre: a 45° group rotation about inertial z
    /// let p = FormationPattern::new(Vector3::zeros(),
    ///     UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 45f64.to_radians()), Vector3::repeat(1.0));
    /// assert_eq!(p.to_coordination_vector().velocity, Vector3::zeros());
    /// ```
    pub fn new(
        position: Vector3<f64>,
        attitude: UnitQuaternion<f64>,
        expansion: Vector3<f64>,
    ) -> Self {
        Self {
            position,
            attitude: attitude::canonical(&attitude),
            expansion,
        }
    }

    /// ξ^d as a full coordination vector, rates zero.
    pub fn to_coordination_vector(&self) -> CoordinationVector {
        CoordinationVector::at_rest(self.position, self.attitude, self.expansion)
    }
}

impl From<&CoordinationVector> for FormationPattern {
    /// The rigid part of a coordination vector (e.g. to hold a formation where it is).
    fn from(xi: &CoordinationVector) -> Self {
        Self::new(xi.position, xi.attitude, xi.expansion)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> CoordinationVector {
        CoordinationVector {
            position: Vector3::new(1.0, -2.0, 3.5),
            velocity: Vector3::new(0.1, 0.2, -0.3),
            attitude: UnitQuaternion::from_euler_angles(0.4, -0.2, 2.9),
            angular_velocity: Vector3::new(-0.01, 0.02, 0.03),
            expansion: Vector3::new(1.0, 1.1, 0.9),
            expansion_rate: Vector3::new(0.0, 0.01, -0.02),
        }
    }

    #[test]
    fn flat_layout_round_trips_bit_exactly() {
        let mut xi = sample();
        xi.attitude = attitude::canonical(&xi.attitude);
        let flat = xi.to_array();
        assert_eq!(&flat[6..10], xi.attitude.coords.as_slice());
        assert_eq!(flat[0..3], [1.0, -2.0, 3.5]);
        assert_eq!(flat[16..19], [0.0, 0.01, -0.02]);
        let back = CoordinationVector::from_slice(&flat).unwrap();
        assert_eq!(back.to_array(), flat);
        let rate = CoordinationRate::from_vector(&xi.to_vector());
        assert_eq!(rate.to_vector(), xi.to_vector());
    }

    #[test]
    fn from_slice_renormalises_canonicalises_and_rejects_bad_input() {
        let mut flat = sample().to_array();
        for q in &mut flat[6..10] {
            *q *= -3.0;
        }
        let xi = CoordinationVector::from_slice(&flat).unwrap();
        assert!((xi.attitude.norm() - 1.0).abs() < 1e-15);
        assert!(xi.attitude.w >= 0.0);
        assert!(xi.attitude.angle_to(&sample().attitude) < 1e-12);

        flat[12] = f64::NAN;
        let err = CoordinationVector::from_slice(&flat).unwrap_err();
        assert!(matches!(
            err,
            CoordinationVectorError::NonFinite {
                index: 12,
                name: "omega_F.z",
                ..
            }
        ));
        assert!(err.to_string().contains("omega_F.z"));

        let mut zero_q = sample().to_array();
        zero_q[6..10].fill(0.0);
        assert!(matches!(
            CoordinationVector::from_slice(&zero_q),
            Err(CoordinationVectorError::Attitude(
                QuaternionError::ZeroNorm { .. }
            ))
        ));
        assert!(matches!(
            CoordinationVector::from_slice(&[0.0; 20]),
            Err(CoordinationVectorError::WrongLength { found: 20 })
        ));
    }

    #[test]
    fn difference_is_blind_to_the_quaternion_sign() {
        let a = sample();
        let mut b = sample();
        b.position.x += 0.5;
        let d = a.difference(&b);
        b.attitude = UnitQuaternion::new_unchecked(-b.attitude.into_inner());
        assert_eq!(a.difference(&b), d);
        assert!((d.norm() - 0.5).abs() < 1e-15);
    }

    #[test]
    fn pattern_is_rigid_and_canonical() {
        let q = UnitQuaternion::new_unchecked(
            -UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3).into_inner(),
        );
        let p = FormationPattern::new(Vector3::new(1.0, 2.0, 3.0), q, Vector3::repeat(1.2));
        let xi = p.to_coordination_vector();
        assert!(xi.attitude.w > 0.0);
        assert_eq!(
            xi.velocity + xi.angular_velocity + xi.expansion_rate,
            Vector3::zeros()
        );
        assert_eq!(FormationPattern::from(&xi), p);
    }
}
