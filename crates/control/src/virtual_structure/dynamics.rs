//! The virtual-structure dynamics (4.8) of one instantiation ξ_i and its controls (4.9)–(4.11),
//! for any weighted neighbour set.
//!
//! The dissertation writes (4.9)–(4.11) for the bidirectional ring, with the two neighbours
//! ξ_{i−1}, ξ_{i+1} at weight 1. Here the neighbour terms are summed over a weighted set
//! `&[(a_ij, &ξ_j)]`: `−Σ_j a_ij [K_S(r_Fi − r_Fj) + D_S(v_Fi − v_Fj)]` and likewise for the
//! attitude (`k_S q̂(q_Fj* q_Fi)`) and expansion. The ring at weight 1 is exactly the printed law.
//! With symmetric weights (`a_ij = a_ji`) the Lyapunov function of (4.12), summing each undirected
//! edge once, is non-increasing ([`crate::formation::virtual_structure_lyapunov`]).

use super::{CoordinationRate, CoordinationVector, FormationPattern, XI_LEN};
use crate::attitude;
use crate::integrate::rk4_step;
use nalgebra::{Matrix3, Vector3};

/// The gains of (4.8)–(4.11) shared by every instantiation.
///
/// ```
/// use control::virtual_structure::VirtualStructureGains;
/// use nalgebra::Matrix3;
/// let mut gains = VirtualStructureGains::uniform(1.0, 2.0);
/// gains.formation_feedback = Matrix3::identity() * 5.0; // K_F: formation feedback on
/// assert!(gains.validate().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualStructureGains {
    /// `m_F`: virtual mass (> 0). It cancels in `v̇_F = f_F/m_F` with (4.9).
    pub virtual_mass: f64,
    /// `J_F`: virtual inertia (symmetric positive definite).
    pub virtual_inertia: Matrix3<f64>,
    /// `K_G`: goal stiffness of (4.9) and (4.11) (symmetric positive definite).
    pub goal_stiffness: Matrix3<f64>,
    /// `k_G`: goal attitude stiffness of (4.10) (> 0).
    pub goal_attitude_stiffness: f64,
    /// `D_G`: nominal goal damping, the `e_Ti → 0` limit of `Γ_Gi` (symmetric positive definite).
    pub goal_damping: Matrix3<f64>,
    /// `K_F`: formation-feedback gain, `Γ_Gi = D_G + K_F e_Ti` (symmetric positive semi-definite;
    /// zero turns formation feedback off).
    pub formation_feedback: Matrix3<f64>,
    /// `K_S`: synchronisation stiffness of (4.9) and (4.11) (symmetric positive semi-definite).
    pub sync_stiffness: Matrix3<f64>,
    /// `k_S`: synchronisation attitude stiffness of (4.10) (≥ 0).
    pub sync_attitude_stiffness: f64,
    /// `D_S`: synchronisation damping of (4.9)–(4.11) (symmetric positive semi-definite).
    pub sync_damping: Matrix3<f64>,
}

/// A gain of [`VirtualStructureGains`] is outside the range the convergence proof needs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainError {
    /// A gain has a NaN or infinite entry.
    #[error("gain {name} has a non-finite entry; give finite numbers")]
    NonFinite {
        /// Which gain.
        name: &'static str,
    },
    /// A scalar gain is out of range.
    #[error("gain {name} is {value}, but it must be {requirement}")]
    OutOfRange {
        /// Which gain.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be ("> 0", "≥ 0").
        requirement: &'static str,
    },
    /// A matrix gain is not symmetric.
    #[error("gain matrix {name} is not symmetric; Theorem 4.2.1 needs symmetric gain matrices")]
    NotSymmetric {
        /// Which gain.
        name: &'static str,
    },
    /// A matrix gain has an eigenvalue out of range.
    #[error(
        "gain matrix {name} has smallest eigenvalue {min_eigenvalue:e}, but it must be {requirement}"
    )]
    NotDefinite {
        /// Which gain.
        name: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
        /// "positive definite" or "positive semi-definite".
        requirement: &'static str,
    },
}

fn check_matrix(name: &'static str, m: &Matrix3<f64>, strict: bool) -> Result<(), GainError> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(GainError::NonFinite { name });
    }
    let scale = m.norm().max(1.0);
    if (m - m.transpose()).norm() > 1e-12 * scale {
        return Err(GainError::NotSymmetric { name });
    }
    let min_eigenvalue = m.symmetric_eigenvalues().min();
    let (ok, requirement) = if strict {
        (min_eigenvalue > 0.0, "positive definite")
    } else {
        (min_eigenvalue >= -1e-12 * scale, "positive semi-definite")
    };
    if ok {
        Ok(())
    } else {
        Err(GainError::NotDefinite {
            name,
            min_eigenvalue,
            requirement,
        })
    }
}

fn check_scalar(name: &'static str, value: f64, strict: bool) -> Result<(), GainError> {
    if !value.is_finite() {
        return Err(GainError::NonFinite { name });
    }
    let (ok, requirement) = if strict {
        (value > 0.0, "> 0")
    } else {
        (value >= 0.0, "≥ 0")
    };
    if ok {
        Ok(())
    } else {
        Err(GainError::OutOfRange {
            name,
            value,
            requirement,
        })
    }
}

impl VirtualStructureGains {
    /// Isotropic gains for examples and tests: `m_F = 1`, `J_F = I`, `K_G = K_S = stiffness·I`,
    /// `k_G = k_S = stiffness`, `D_G = D_S = damping·I`, no formation feedback (`K_F = 0`).
    pub fn uniform(stiffness: f64, damping: f64) -> Self {
        let i = Matrix3::identity();
        Self {
            virtual_mass: 1.0,
            virtual_inertia: i,
            goal_stiffness: i * stiffness,
            goal_attitude_stiffness: stiffness,
            goal_damping: i * damping,
            formation_feedback: Matrix3::zeros(),
            sync_stiffness: i * stiffness,
            sync_attitude_stiffness: stiffness,
            sync_damping: i * damping,
        }
    }

    /// Checks the conditions of Sec. 4.2.3 / Theorem 4.2.1: `m_F > 0`; `J_F`, `K_G`, `D_G`
    /// symmetric positive definite; `k_G > 0`; `K_F`, `K_S`, `D_S` symmetric positive
    /// semi-definite; `k_S ≥ 0`. (The text asks `K_F > 0` when feedback is on; `K_F = 0` is its
    /// "no formation feedback" case, so semi-definite is accepted.)
    pub fn validate(&self) -> Result<(), GainError> {
        check_scalar("m_F (virtual_mass)", self.virtual_mass, true)?;
        check_matrix("J_F (virtual_inertia)", &self.virtual_inertia, true)?;
        check_matrix("K_G (goal_stiffness)", &self.goal_stiffness, true)?;
        check_scalar(
            "k_G (goal_attitude_stiffness)",
            self.goal_attitude_stiffness,
            true,
        )?;
        check_matrix("D_G (goal_damping)", &self.goal_damping, true)?;
        check_matrix("K_F (formation_feedback)", &self.formation_feedback, false)?;
        check_matrix("K_S (sync_stiffness)", &self.sync_stiffness, false)?;
        check_scalar(
            "k_S (sync_attitude_stiffness)",
            self.sync_attitude_stiffness,
            false,
        )?;
        check_matrix("D_S (sync_damping)", &self.sync_damping, false)
    }
}

/// The formation-feedback gain `Γ_Gi = D_G + K_F e_Ti` of Sec. 4.2.3, with `e_Ti = ‖X̃_i‖²` the
/// tracking error of spacecraft `i` ([`crate::spacecraft::TrackingError::squared_norm`]). A large
/// tracking error slows instantiation `i` down; `K_F = 0` gives `Γ_Gi = D_G`.
///
/// ```
/// use control::virtual_structure::{goal_feedback_gain, VirtualStructureGains};
/// let mut g = VirtualStructureGains::uniform(1.0, 2.0);
/// g.formation_feedback = nalgebra::Matrix3::identity() * 10.0;
/// assert_eq!(goal_feedback_gain(&g, 0.5)[(0, 0)], 2.0 + 10.0 * 0.5);
/// ```
pub fn goal_feedback_gain(gains: &VirtualStructureGains, tracking_error_sq: f64) -> Matrix3<f64> {
    gains.goal_damping + gains.formation_feedback * tracking_error_sq
}

/// The virtual controls on one instantiation: force (4.9), torque (4.10), expansion effort (4.11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualControls {
    /// `f_Fi` of (4.9), inertial.
    pub force: Vector3<f64>,
    /// `τ_Fi` of (4.10), formation frame.
    pub torque: Vector3<f64>,
    /// `ν_Fi` of (4.11).
    pub expansion_effort: Vector3<f64>,
}

/// The controls (4.9)–(4.11) of instantiation ξ_i, with the neighbour terms summed over the
/// weighted set `neighbours = [(a_ij, ξ_j)]`:
///
/// - (4.9)  `f_Fi = m_F(−K_G(r_Fi − r_F^d) − Γ_Gi v_Fi − Σ_j a_ij [K_S(r_Fi − r_Fj) + D_S(v_Fi − v_Fj)])`
/// - (4.10) `τ_Fi = −k_G q̂(q_F^{d*}q_Fi) − Γ_Gi ω_Fi − Σ_j a_ij [k_S q̂(q_Fj* q_Fi) + D_S(ω_Fi − ω_Fj)]`
/// - (4.11) `ν_Fi = −K_G(λ_Fi − λ_F^d) − Γ_Gi λ̇_Fi − Σ_j a_ij [K_S(λ_Fi − λ_Fj) + D_S(λ̇_Fi − λ̇_Fj)]`
///
/// with `Γ_Gi = D_G + K_F e_Ti` ([`goal_feedback_gain`]). The quaternion errors `q̂(·)` are taken
/// the short way round ([`attitude::error_vector`]), so the sign of any `q` is irrelevant.
pub fn controls(
    xi: &CoordinationVector,
    neighbours: &[(f64, &CoordinationVector)],
    pattern: &FormationPattern,
    tracking_error_sq: f64,
    gains: &VirtualStructureGains,
) -> VirtualControls {
    let gamma = goal_feedback_gain(gains, tracking_error_sq);
    let (k_s, d_s, k_s_att) = (
        &gains.sync_stiffness,
        &gains.sync_damping,
        gains.sync_attitude_stiffness,
    );

    let mut acceleration =
        -gains.goal_stiffness * (xi.position - pattern.position) - gamma * xi.velocity;
    let mut torque = -attitude::error_vector(&pattern.attitude, &xi.attitude)
        * gains.goal_attitude_stiffness
        - gamma * xi.angular_velocity;
    let mut effort =
        -gains.goal_stiffness * (xi.expansion - pattern.expansion) - gamma * xi.expansion_rate;
    for &(weight, neighbour) in neighbours {
        acceleration -= (k_s * (xi.position - neighbour.position)
            + d_s * (xi.velocity - neighbour.velocity))
            * weight;
        torque -= (attitude::error_vector(&neighbour.attitude, &xi.attitude) * k_s_att
            + d_s * (xi.angular_velocity - neighbour.angular_velocity))
            * weight;
        effort -= (k_s * (xi.expansion - neighbour.expansion)
            + d_s * (xi.expansion_rate - neighbour.expansion_rate))
            * weight;
    }
    VirtualControls {
        force: acceleration * gains.virtual_mass,
        torque,
        expansion_effort: effort,
    }
}

/// ξ̇_i: the rigid-body dynamics (4.8) of the virtual structure under the controls (4.9)–(4.11):
/// `ṙ_F = v_F`, `m_F v̇_F = f_F`, `q̇_F = ½Ω(ω_F)q_F`, `J_F ω̇_F = −ω_F × J_Fω_F + τ_F`,
/// `λ̇_F = λ̇_F`, `λ̈_F = ν_F`. This is also the ξ̇_i that (4.2) needs.
///
/// Inputs as in [`controls`]; the gains must satisfy [`VirtualStructureGains::validate`] (a singular
/// `J_F` yields NaN). Works on unnormalised quaternions too (integrator stages).
pub fn rate(
    xi: &CoordinationVector,
    neighbours: &[(f64, &CoordinationVector)],
    pattern: &FormationPattern,
    tracking_error_sq: f64,
    gains: &VirtualStructureGains,
) -> CoordinationRate {
    let u = controls(xi, neighbours, pattern, tracking_error_sq, gains);
    let j_f = &gains.virtual_inertia;
    let omega = &xi.angular_velocity;
    let euler = -omega.cross(&(j_f * omega)) + u.torque;
    let angular_acceleration = j_f
        .lu()
        .solve(&euler)
        .unwrap_or_else(|| Vector3::repeat(f64::NAN));
    CoordinationRate {
        velocity: xi.velocity,
        acceleration: u.force / gains.virtual_mass,
        attitude_rate: attitude::kinematics_rate(&xi.attitude, omega),
        angular_acceleration,
        expansion_rate: xi.expansion_rate,
        expansion_acceleration: u.expansion_effort,
    }
}

/// Advances ξ_i over one control period `h` (s): one classical RK4 step of (4.8)–(4.11) with the
/// neighbours' values, the pattern and `e_Ti` held over the step, then `q_F` renormalised and put
/// in canonical form `q̄ ≥ 0`.
///
/// A pure, deterministic function of its arguments: the reference simulator and the distributed
/// agents get bit-identical results by calling it with the same values (in the same neighbour
/// order).
///
/// ```
/// use control::virtual_structure::{step, CoordinationVector, FormationPattern, VirtualStructureGains};
/// use nalgebra::{UnitQuaternion, Vector3};
/// let gains = VirtualStructureGains::uniform(1.0, 2.0);
/// let goal = FormationPattern::new(Vector3::new(10.0, 0.0, 0.0), UnitQuaternion::identity(), Vector3::repeat(1.0));
/// let mut xi = CoordinationVector::at_rest(Vector3::zeros(), UnitQuaternion::identity(), Vector3::repeat(1.0));
/// for _ in 0..400 {
///     xi = step(&xi, &[], &goal, 0.0, &gains, 0.05);
/// }
/// assert!((xi.position.x - 10.0).abs() < 1e-3);
/// ```
pub fn step(
    xi: &CoordinationVector,
    neighbours: &[(f64, &CoordinationVector)],
    pattern: &FormationPattern,
    tracking_error_sq: f64,
    gains: &VirtualStructureGains,
    h: f64,
) -> CoordinationVector {
    let next = rk4_step::<XI_LEN>(
        |_, x| {
            let stage = CoordinationVector::from_vector_unchecked(x);
            rate(&stage, neighbours, pattern, tracking_error_sq, gains).to_vector()
        },
        0.0,
        &xi.to_vector(),
        h,
    );
    CoordinationVector::from_vector_normalised(&next)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};
    use proptest::prelude::*;

    fn goal() -> FormationPattern {
        FormationPattern::new(
            Vector3::new(1.0, -1.0, 0.5),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7),
            Vector3::new(1.2, 1.0, 0.8),
        )
    }

    prop_compose! {
        fn any_xi()(p in prop::array::uniform19(-2.0..2.0f64)) -> CoordinationVector {
            let mut flat = p;
            flat[9] += 2.5; // keep the quaternion away from zero
            CoordinationVector::from_slice(&flat).expect("finite, non-zero quaternion")
        }
    }

    #[test]
    fn at_the_goal_and_at_rest_nothing_moves() {
        let g = goal();
        let xi = g.to_coordination_vector();
        let r = rate(
            &xi,
            &[(1.0, &xi), (0.5, &xi)],
            &g,
            3.0,
            &VirtualStructureGains::uniform(2.0, 1.0),
        );
        assert!(r.to_vector().norm() < 1e-15, "{:?}", r);
    }

    #[test]
    fn fig_4_4_translation_is_a_damped_oscillator_slowed_by_formation_feedback() {
        // K_G = I, K_S = D_S = 0: r̃̈ + Γ r̃̇ + K_G r̃ = 0 with Γ = D_G + K_F e_T (Sec. 4.2.3's
        // illustrative example). Γ = 2 is critically damped: r̃(t) = (1 + t)e^{−t}.
        let mut gains = VirtualStructureGains::uniform(1.0, 2.0);
        gains.sync_stiffness = Matrix3::zeros();
        gains.sync_damping = Matrix3::zeros();
        gains.formation_feedback = Matrix3::identity();
        let g = FormationPattern::new(
            Vector3::zeros(),
            UnitQuaternion::identity(),
            Vector3::repeat(1.0),
        );
        let start = CoordinationVector::at_rest(
            Vector3::new(1.0, 0.0, 0.0),
            UnitQuaternion::identity(),
            Vector3::repeat(1.0),
        );
        let run = |e_t: f64, t_end: f64| {
            let h = 0.01;
            let mut xi = start;
            for _ in 0..(t_end / h).round() as usize {
                xi = step(&xi, &[], &g, e_t, &gains, h);
            }
            xi.position.x
        };
        let t = 3.0;
        assert!((run(0.0, t) - (1.0 + t) * (-t).exp()).abs() < 1e-8);
        // larger e_T ⇒ larger Γ ⇒ slower approach to the goal
        let slowdown: Vec<f64> = [0.0, 2.0, 8.0, 50.0].iter().map(|&e| run(e, 5.0)).collect();
        assert!(slowdown.windows(2).all(|w| w[0] < w[1]), "{slowdown:?}");
    }

    #[test]
    fn attitude_goal_seeking_turns_the_short_way_and_stays_canonical() {
        let gains = VirtualStructureGains::uniform(1.0, 2.0);
        let g = FormationPattern::new(
            Vector3::zeros(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5),
            Vector3::repeat(1.0),
        );
        // start 0.6 rad away, stored in the non-canonical hemisphere
        let q0 = g.attitude * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.6);
        let mut xi = CoordinationVector::at_rest(Vector3::zeros(), q0, Vector3::repeat(1.0));
        xi.attitude = UnitQuaternion::new_unchecked(-q0.into_inner());
        let mut max_angle: f64 = 0.0;
        for _ in 0..3000 {
            xi = step(&xi, &[], &g, 0.0, &gains, 0.02);
            assert!(xi.attitude.w >= 0.0 && (xi.attitude.norm() - 1.0).abs() < 1e-15);
            max_angle = max_angle.max(xi.attitude.angle_to(&g.attitude));
        }
        assert!(max_angle <= 0.6 + 1e-9, "overshot to {max_angle}");
        assert!(xi.attitude.angle_to(&g.attitude) < 1e-4);
    }

    proptest! {
        #[test]
        fn without_sync_gains_each_instantiation_seeks_its_goal_alone(
            xi in any_xi(), a in any_xi(), b in any_xi(), w in 0.0..3.0f64, e_t in 0.0..5.0f64,
        ) {
            // (4.9)–(4.11) with K_S = D_S = 0 (and k_S = 0) reduce to independent goal seeking.
            let mut gains = VirtualStructureGains::uniform(1.5, 0.8);
            gains.formation_feedback = Matrix3::identity() * 0.3;
            gains.sync_stiffness = Matrix3::zeros();
            gains.sync_damping = Matrix3::zeros();
            gains.sync_attitude_stiffness = 0.0;
            let g = goal();
            let alone = rate(&xi, &[], &g, e_t, &gains);
            let coupled = rate(&xi, &[(w, &a), (1.0, &b)], &g, e_t, &gains);
            prop_assert_eq!(alone, coupled);
            let gamma = goal_feedback_gain(&gains, e_t);
            let expected = -gains.goal_stiffness * (xi.position - g.position) - gamma * xi.velocity;
            prop_assert!((alone.acceleration - expected).norm() < 1e-12);
            let expected = -gains.goal_stiffness * (xi.expansion - g.expansion) - gamma * xi.expansion_rate;
            prop_assert!((alone.expansion_acceleration - expected).norm() < 1e-12);
            let torque = -attitude::error_vector(&g.attitude, &xi.attitude) * 1.5 - gamma * xi.angular_velocity;
            let expected = torque - xi.angular_velocity.cross(&xi.angular_velocity);
            prop_assert!((alone.angular_acceleration - expected).norm() < 1e-12);
        }

        #[test]
        fn neighbour_terms_are_linear_in_the_weights_and_sign_blind(
            xi in any_xi(), a in any_xi(), w in 0.0..3.0f64,
        ) {
            let gains = VirtualStructureGains::uniform(1.3, 0.7);
            let g = goal();
            let once = rate(&xi, &[(2.0 * w, &a)], &g, 0.1, &gains).to_vector();
            let twice = rate(&xi, &[(w, &a), (w, &a)], &g, 0.1, &gains).to_vector();
            prop_assert!((once - twice).norm() < 1e-12 * (1.0 + once.norm()));
            let mut flipped = a;
            flipped.attitude = UnitQuaternion::new_unchecked(-a.attitude.into_inner());
            let blind = rate(&xi, &[(2.0 * w, &flipped)], &g, 0.1, &gains).to_vector();
            prop_assert_eq!(once, blind);
        }

        #[test]
        fn step_is_deterministic_and_keeps_a_canonical_unit_quaternion(
            xi in any_xi(), a in any_xi(), b in any_xi(), h in 0.01..0.6f64,
        ) {
            let gains = VirtualStructureGains::uniform(0.5, 1.0);
            let g = goal();
            let one = step(&xi, &[(1.0, &a), (1.0, &b)], &g, 0.2, &gains, h);
            let two = step(&xi, &[(1.0, &a), (1.0, &b)], &g, 0.2, &gains, h);
            prop_assert_eq!(one.to_array(), two.to_array());
            prop_assert!((one.attitude.norm() - 1.0).abs() < 1e-15);
            prop_assert!(one.attitude.w >= 0.0);
            // and a round trip through the flat form is bit-exact, as the wire needs
            let back = CoordinationVector::from_slice(&one.to_array()).unwrap();
            prop_assert_eq!(back.to_array(), one.to_array());
        }
    }

    #[test]
    fn gain_validation_names_the_bad_gain() {
        assert!(VirtualStructureGains::uniform(1.0, 1.0).validate().is_ok());
        let mut g = VirtualStructureGains::uniform(1.0, 1.0);
        g.goal_damping = Matrix3::zeros();
        let err = g.validate().unwrap_err();
        assert!(matches!(
            err,
            GainError::NotDefinite {
                name: "D_G (goal_damping)",
                ..
            }
        ));
        assert!(err.to_string().contains("positive definite"));
        let mut g = VirtualStructureGains::uniform(1.0, 1.0);
        g.sync_stiffness[(0, 1)] = 0.3;
        assert!(matches!(
            g.validate(),
            Err(GainError::NotSymmetric {
                name: "K_S (sync_stiffness)"
            })
        ));
        let mut g = VirtualStructureGains::uniform(1.0, 1.0);
        g.sync_attitude_stiffness = -1.0;
        assert!(matches!(
            g.validate(),
            Err(GainError::OutOfRange {
                requirement: "≥ 0",
                ..
            })
        ));
        let mut g = VirtualStructureGains::uniform(1.0, 1.0);
        g.virtual_mass = f64::NAN;
        assert!(matches!(g.validate(), Err(GainError::NonFinite { .. })));
    }
}
