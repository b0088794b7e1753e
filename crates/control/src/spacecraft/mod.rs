//! Rigid spacecraft of Sec. 4.2: the state `X_i = [r_i, v_i, q_i, ω_i]`, the plant (4.3)/(4.4),
//! the desired states (4.1)/(4.2) from a coordination vector, the tracking laws (4.6)/(4.7) with
//! per-axis saturation, and the tracking errors.
//!
//! Frames: `r_i`, `v_i` and the force `f_i` are inertial (`F_O`); `q_i` is the attitude of the
//! body frame `F_i` with respect to `F_O`; `ω_i` and the torque `τ_i` are body-frame coordinates
//! (the convention of (4.4), see [`crate::attitude`]).
//!
//! Per agent, one control update is: [`desired_state`] (4.1) → [`tracking_error`] (`e_Ti`, fed to
//! the virtual structure) → [`crate::virtual_structure::rate`] (ξ̇_i) → [`desired_rate`] (4.2) →
//! [`control`] (4.6)/(4.7) saturated → [`plant_step`] at the plant step `dt`, control held.

mod desired;
mod law;
mod tracking;

pub use desired::{Desired, PlaceHolder, desired, desired_rate, desired_state};
pub use law::{
    GyroscopicTerm, SpacecraftControl, TrackingGains, control, control_force, control_torque,
    saturate,
};
pub use tracking::{TrackingError, state_error, tracking_error};

use crate::attitude::{self, QuaternionError};
use crate::integrate::rk4_step;
use nalgebra::{Matrix3, Quaternion, SVector, UnitQuaternion, Vector3, Vector4};

/// Number of components of the flat spacecraft state `[r, v, q (x, y, z, w), ω]`.
pub const STATE_LEN: usize = 13;

/// Names of the 13 flat components, in [`SpacecraftState::to_array`] order.
pub const STATE_COMPONENT_NAMES: [&str; STATE_LEN] = [
    "r.x", "r.y", "r.z", "v.x", "v.y", "v.z", "q.x", "q.y", "q.z", "q.w", "omega.x", "omega.y",
    "omega.z",
];

/// The state `X_i = [r_i, v_i, q_i, ω_i]` of one spacecraft (Sec. 4.2.3); also used for the
/// desired state `X_i^d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpacecraftState {
    /// `r_i`: position, inertial (m).
    pub position: Vector3<f64>,
    /// `v_i`: velocity, inertial (m/s).
    pub velocity: Vector3<f64>,
    /// `q_i`: attitude of the body frame with respect to the inertial frame.
    pub attitude: UnitQuaternion<f64>,
    /// `ω_i`: angular velocity, body-frame coordinates (rad/s).
    pub angular_velocity: Vector3<f64>,
}

/// A flat 13-vector could not be read as a spacecraft state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpacecraftStateError {
    /// Wrong number of components.
    #[error(
        "a spacecraft state has {STATE_LEN} components [r(3), v(3), q(4, scalar last), omega(3)], found {found}"
    )]
    WrongLength {
        /// Length found.
        found: usize,
    },
    /// A component is NaN or infinite.
    #[error(
        "spacecraft state component {index} ({name}) is {value}; every component must be finite"
    )]
    NonFinite {
        /// Index in the flat layout.
        index: usize,
        /// Its name from [`STATE_COMPONENT_NAMES`].
        name: &'static str,
        /// The value found.
        value: f64,
    },
    /// The quaternion cannot be normalised.
    #[error("spacecraft attitude q (components 6..10): {0}")]
    Attitude(#[from] QuaternionError),
}

impl SpacecraftState {
    /// A spacecraft at rest at `position` with `attitude`.
    ///
    /// ```
    /// use control::spacecraft::SpacecraftState;
    /// use nalgebra::{UnitQuaternion, Vector3};
    /// let x = SpacecraftState::at_rest(Vector3::new(500.0, 0.0, 0.0), UnitQuaternion::identity());
    /// assert_eq!(x.to_array()[9], 1.0);
    /// ```
    pub fn at_rest(position: Vector3<f64>, attitude: UnitQuaternion<f64>) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            attitude: attitude::canonical(&attitude),
            angular_velocity: Vector3::zeros(),
        }
    }

    /// The flat form `[r, v, q (x, y, z, w), ω]`.
    pub fn to_array(&self) -> [f64; STATE_LEN] {
        self.to_vector().into()
    }

    /// The flat form as a nalgebra vector.
    pub fn to_vector(&self) -> SVector<f64, STATE_LEN> {
        let mut x = SVector::<f64, STATE_LEN>::zeros();
        x.fixed_rows_mut::<3>(0).copy_from(&self.position);
        x.fixed_rows_mut::<3>(3).copy_from(&self.velocity);
        x.fixed_rows_mut::<4>(6).copy_from(&self.attitude.coords);
        x.fixed_rows_mut::<3>(10).copy_from(&self.angular_velocity);
        x
    }

    /// Reads the flat form: length and finiteness checked, quaternion renormalised (unless unit to
    /// 1e-12, so round trips are bit-exact) and made canonical (`q̄ ≥ 0`).
    pub fn from_slice(values: &[f64]) -> Result<Self, SpacecraftStateError> {
        if values.len() != STATE_LEN {
            return Err(SpacecraftStateError::WrongLength {
                found: values.len(),
            });
        }
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SpacecraftStateError::NonFinite {
                index,
                name: STATE_COMPONENT_NAMES[index],
                value,
            });
        }
        let v3 = |k: usize| Vector3::new(values[k], values[k + 1], values[k + 2]);
        Ok(Self {
            position: v3(0),
            velocity: v3(3),
            attitude: attitude::from_scalar_last([values[6], values[7], values[8], values[9]])?,
            angular_velocity: v3(10),
        })
    }

    /// Wraps a raw flat vector, quaternion as it is (integrator stages).
    pub(crate) fn from_vector_unchecked(x: &SVector<f64, STATE_LEN>) -> Self {
        let v3 = |k: usize| Vector3::new(x[k], x[k + 1], x[k + 2]);
        Self {
            position: v3(0),
            velocity: v3(3),
            attitude: UnitQuaternion::new_unchecked(Quaternion::from_vector(Vector4::new(
                x[6], x[7], x[8], x[9],
            ))),
            angular_velocity: v3(10),
        }
    }
}

/// The time derivative of a spacecraft state: `[ṙ, v̇, q̇, ω̇]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateRate {
    /// `ṙ` (inertial).
    pub velocity: Vector3<f64>,
    /// `v̇` (inertial).
    pub acceleration: Vector3<f64>,
    /// `q̇` (a raw quaternion).
    pub attitude_rate: Quaternion<f64>,
    /// `ω̇` (body frame).
    pub angular_acceleration: Vector3<f64>,
}

impl StateRate {
    /// The flat form, in the layout of [`SpacecraftState::to_array`].
    pub fn to_vector(&self) -> SVector<f64, STATE_LEN> {
        let mut x = SVector::<f64, STATE_LEN>::zeros();
        x.fixed_rows_mut::<3>(0).copy_from(&self.velocity);
        x.fixed_rows_mut::<3>(3).copy_from(&self.acceleration);
        x.fixed_rows_mut::<4>(6)
            .copy_from(&self.attitude_rate.coords);
        x.fixed_rows_mut::<3>(10)
            .copy_from(&self.angular_acceleration);
        x
    }
}

/// Physical parameters of one spacecraft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpacecraftParams {
    /// `m_i` (kg, > 0).
    pub mass: f64,
    /// `J_i`: inertia tensor in body axes (kg m², symmetric positive definite).
    pub inertia: Matrix3<f64>,
    /// Per-axis force limits `|f_x|, |f_y|, |f_z| ≤ limit` (N, inertial axes); `None` = unsaturated.
    pub force_limit: Option<Vector3<f64>>,
    /// Per-axis torque limits `|τ_x|, |τ_y|, |τ_z| ≤ limit` (N m, body axes); `None` = unsaturated.
    pub torque_limit: Option<Vector3<f64>>,
}

/// A spacecraft parameter is out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpacecraftParamsError {
    /// Mass not finite and positive.
    #[error("spacecraft mass is {0} kg; it must be a finite number > 0")]
    Mass(f64),
    /// Inertia not symmetric positive definite.
    #[error("spacecraft inertia must be a finite symmetric positive definite matrix (kg m^2): {0}")]
    Inertia(&'static str),
    /// A limit is negative or not finite.
    #[error(
        "spacecraft {which} limit on axis {axis} is {value}; limits must be finite and >= 0 (omit the limit for no saturation)"
    )]
    Limit {
        /// "force" or "torque".
        which: &'static str,
        /// 0, 1, 2 for x, y, z.
        axis: usize,
        /// The value found.
        value: f64,
    },
}

impl SpacecraftParams {
    /// Unsaturated spacecraft with a diagonal inertia.
    ///
    /// ```
    /// use control::spacecraft::SpacecraftParams;
    /// use nalgebra::Vector3;
    /// let mut daughter = SpacecraftParams::unsaturated(150.0, Vector3::new(50.0, 50.0, 80.0));
    /// daughter.force_limit = Some(Vector3::repeat(1.0));      // |f| ≤ 1 N per axis (Sec. 4.2.4)
    /// daughter.torque_limit = Some(Vector3::repeat(0.0003));  // |τ| ≤ 0.0003 N m per axis
    /// assert!(daughter.validate().is_ok());
    /// ```
    pub fn unsaturated(mass: f64, principal_inertia: Vector3<f64>) -> Self {
        Self {
            mass,
            inertia: Matrix3::from_diagonal(&principal_inertia),
            force_limit: None,
            torque_limit: None,
        }
    }

    /// Checks mass, inertia and limits.
    pub fn validate(&self) -> Result<(), SpacecraftParamsError> {
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return Err(SpacecraftParamsError::Mass(self.mass));
        }
        let j = &self.inertia;
        if j.iter().any(|x| !x.is_finite()) {
            return Err(SpacecraftParamsError::Inertia("an entry is not finite"));
        }
        if (j - j.transpose()).norm() > 1e-12 * j.norm().max(1.0) {
            return Err(SpacecraftParamsError::Inertia("it is not symmetric"));
        }
        if j.symmetric_eigenvalues().min() <= 0.0 {
            return Err(SpacecraftParamsError::Inertia(
                "it has a non-positive eigenvalue",
            ));
        }
        for (which, limit) in [("force", &self.force_limit), ("torque", &self.torque_limit)] {
            let bad = limit
                .iter()
                .flat_map(|l| l.iter().copied().enumerate())
                .find(|(_, v)| !(v.is_finite() && *v >= 0.0));
            if let Some((axis, value)) = bad {
                return Err(SpacecraftParamsError::Limit { which, axis, value });
            }
        }
        Ok(())
    }
}

/// The plant (4.3)/(4.4): `ṙ = v`, `m v̇ = f`, `q̇ = ½ q ⊗ (ω, 0)` (component form (4.4)),
/// `J ω̇ = −ω × Jω + τ`, for the applied (already saturated) control. Works on unnormalised
/// quaternions (integrator stages). A singular inertia yields NaN (see
/// [`SpacecraftParams::validate`]).
pub fn plant_rate(
    state: &SpacecraftState,
    applied: &SpacecraftControl,
    params: &SpacecraftParams,
) -> StateRate {
    let j = &params.inertia;
    let omega = &state.angular_velocity;
    let euler = -omega.cross(&(j * omega)) + applied.torque;
    StateRate {
        velocity: state.velocity,
        acceleration: applied.force / params.mass,
        attitude_rate: attitude::kinematics_rate(&state.attitude, omega),
        angular_acceleration: j
            .lu()
            .solve(&euler)
            .unwrap_or_else(|| Vector3::repeat(f64::NAN)),
    }
}

/// Advances the plant (4.3)/(4.4) over one plant step `dt` (s) with the control held: one RK4
/// step, then the quaternion renormalised and made canonical (`q̄ ≥ 0`). Pure and deterministic.
///
/// ```
/// use control::spacecraft::{plant_step, SpacecraftControl, SpacecraftParams, SpacecraftState};
/// use nalgebra::{UnitQuaternion, Vector3};
/// let params = SpacecraftParams::unsaturated(150.0, Vector3::new(50.0, 50.0, 80.0));
/// let push = SpacecraftControl { force: Vector3::new(150.0, 0.0, 0.0), torque: Vector3::zeros() };
/// let x = plant_step(&SpacecraftState::at_rest(Vector3::zeros(), UnitQuaternion::identity()), &push, &params, 1.0);
/// assert!((x.position.x - 0.5).abs() < 1e-12 && (x.velocity.x - 1.0).abs() < 1e-12);
/// ```
pub fn plant_step(
    state: &SpacecraftState,
    applied: &SpacecraftControl,
    params: &SpacecraftParams,
    dt: f64,
) -> SpacecraftState {
    let next = rk4_step::<STATE_LEN>(
        |_, x| plant_rate(&SpacecraftState::from_vector_unchecked(x), applied, params).to_vector(),
        0.0,
        &state.to_vector(),
        dt,
    );
    let mut out = SpacecraftState::from_vector_unchecked(&next);
    out.attitude = attitude::canonical(&UnitQuaternion::new_normalize(out.attitude.into_inner()));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_state_round_trips_and_rejects_bad_input() {
        let x = SpacecraftState {
            position: Vector3::new(1.0, 2.0, 3.0),
            velocity: Vector3::new(-1.0, 0.5, 0.0),
            attitude: attitude::canonical(&UnitQuaternion::from_euler_angles(0.1, 2.0, -3.0)),
            angular_velocity: Vector3::new(0.01, 0.0, -0.02),
        };
        let flat = x.to_array();
        assert_eq!(SpacecraftState::from_slice(&flat).unwrap(), x);
        let mut bad = flat;
        bad[3] = f64::INFINITY;
        assert!(matches!(
            SpacecraftState::from_slice(&bad),
            Err(SpacecraftStateError::NonFinite {
                index: 3,
                name: "v.x",
                ..
            })
        ));
        assert!(matches!(
            SpacecraftState::from_slice(&flat[..12]),
            Err(SpacecraftStateError::WrongLength { found: 12 })
        ));
    }

    #[test]
    fn torque_free_plant_conserves_energy_and_angular_momentum() {
        let params = SpacecraftParams::unsaturated(2.0, Vector3::new(1.0, 2.0, 3.0));
        let mut x = SpacecraftState {
            position: Vector3::zeros(),
            velocity: Vector3::new(1.0, 0.0, 0.0),
            attitude: UnitQuaternion::identity(),
            angular_velocity: Vector3::new(0.3, 1.0, -0.2),
        };
        let energy = |x: &SpacecraftState| {
            x.angular_velocity
                .dot(&(params.inertia * x.angular_velocity))
        };
        // inertial angular momentum R(q) J ω is constant without torque
        let momentum = |x: &SpacecraftState| x.attitude * (params.inertia * x.angular_velocity);
        let (e0, h0) = (energy(&x), momentum(&x));
        let zero = SpacecraftControl {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
        };
        for _ in 0..2000 {
            x = plant_step(&x, &zero, &params, 0.005);
            assert!(x.attitude.w >= 0.0);
        }
        assert!((energy(&x) - e0).abs() < 1e-8);
        assert!(
            (momentum(&x) - h0).norm() < 1e-8,
            "{} vs {}",
            momentum(&x),
            h0
        );
        assert!((x.position - Vector3::new(10.0, 0.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn params_validation_names_the_problem() {
        let mut p = SpacecraftParams::unsaturated(150.0, Vector3::repeat(10.0));
        assert!(p.validate().is_ok());
        p.torque_limit = Some(Vector3::new(1.0, -1.0, 1.0));
        assert!(matches!(
            p.validate(),
            Err(SpacecraftParamsError::Limit {
                which: "torque",
                axis: 1,
                ..
            })
        ));
        p.torque_limit = None;
        p.inertia[(0, 1)] = 1.0;
        assert!(matches!(
            p.validate(),
            Err(SpacecraftParamsError::Inertia(_))
        ));
        p = SpacecraftParams::unsaturated(0.0, Vector3::repeat(10.0));
        assert!(p.validate().unwrap_err().to_string().contains("mass"));
    }
}
