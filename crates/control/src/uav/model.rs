//! The UAV/autopilot models (5.1)–(5.3), the input constraint set 𝒰₁ (5.4), the reference
//! margins of (5.5) and the parameters of Table 5.1.

use crate::integrate::rk4_step;
use crate::trajectory::{Pose, ReferenceEnvelope};
use nalgebra::{Vector3, Vector4};

/// A velocity command `(v^c, ω^c)` to the autopilots (or to a robot's velocity loop).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct VelocityCommand {
    /// Commanded speed `v^c` (m/s).
    pub v: f64,
    /// Commanded heading rate `ω^c` (rad/s).
    pub omega: f64,
}

/// The input constraint set 𝒰₁ of (5.4) — `0 < v_min ≤ v^c ≤ v_max`, `|ω^c| ≤ ω_max` — which is
/// also the robot's (5.45).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VelocityLimits {
    /// Stall speed `v_min` (m/s), > 0 for a UAV.
    pub v_min: f64,
    /// Maximum speed `v_max` (m/s).
    pub v_max: f64,
    /// Maximum heading rate `ω_max` (rad/s).
    pub omega_max: f64,
}

impl VelocityLimits {
    /// Whether a command lies in 𝒰₁ (5.4), boundaries included.
    ///
    /// ```
    /// use control::uav::{VelocityCommand, VelocityLimits};
    /// let u1 = VelocityLimits { v_min: 8.0, v_max: 13.0, omega_max: 0.671 };
    /// assert!(u1.contains(VelocityCommand { v: 8.0, omega: -0.671 }));
    /// assert!(!u1.contains(VelocityCommand { v: 7.9, omega: 0.0 }));
    /// ```
    pub fn contains(&self, command: VelocityCommand) -> bool {
        (self.v_min..=self.v_max).contains(&command.v)
            && (-self.omega_max..=self.omega_max).contains(&command.omega)
    }

    /// The command clipped into 𝒰₁, component by component.
    pub fn clip(&self, command: VelocityCommand) -> VelocityCommand {
        VelocityCommand {
            v: command.v.clamp(self.v_min, self.v_max),
            omega: command.omega.clamp(-self.omega_max, self.omega_max),
        }
    }
}

/// The margins `ε` that keep the reference inside the limits: (5.5) (`ε_v`, `ε_ω`, the same on
/// both sides) or (5.47) (`ε_v1`, `ε_v2`, `ε_ω1`, `ε_ω2`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReferenceMargins {
    /// `ε_v` of (5.5) / `ε_v1` of (5.47): `v_r ≥ v_min + eps_v_low`.
    pub eps_v_low: f64,
    /// `ε_v` of (5.5) / `ε_v2` of (5.47): `v_r ≤ v_max − eps_v_high`.
    pub eps_v_high: f64,
    /// `ε_ω` of (5.5) / `ε_ω1` of (5.47): `ω_r ≥ −ω_max + eps_omega_low`.
    pub eps_omega_low: f64,
    /// `ε_ω` of (5.5) / `ε_ω2` of (5.47): `ω_r ≤ ω_max − eps_omega_high`.
    pub eps_omega_high: f64,
}

impl ReferenceMargins {
    /// The symmetric margins `ε_v`, `ε_ω` of (5.5).
    pub const fn symmetric(eps_v: f64, eps_omega: f64) -> Self {
        Self {
            eps_v_low: eps_v,
            eps_v_high: eps_v,
            eps_omega_low: eps_omega,
            eps_omega_high: eps_omega,
        }
    }

    /// The reference envelope (5.5)/(5.47) inside `limits`.
    ///
    /// ```
    /// use control::uav::UavParams;
    /// let p = UavParams::table_5_1();
    /// let env = p.margins.envelope(&p.limits);
    /// // Table 5.1: v_r ∈ [9.5, 11.5] m/s, ω_r ∈ [−0.471, 0.471] rad/s.
    /// assert!((env.v_low - 9.5).abs() < 1e-12 && (env.v_high - 11.5).abs() < 1e-12);
    /// assert!((env.omega_high - 0.471).abs() < 1e-12);
    /// ```
    pub fn envelope(&self, limits: &VelocityLimits) -> ReferenceEnvelope {
        ReferenceEnvelope {
            v_low: limits.v_min + self.eps_v_low,
            v_high: limits.v_max - self.eps_v_high,
            omega_low: -limits.omega_max + self.eps_omega_low,
            omega_high: limits.omega_max - self.eps_omega_high,
        }
    }
}

/// The design constants of the CLF of Theorem 5.2.2 and of `W` (5.14): `m` of the change of
/// variables `x̄₀ = m x₀ + x₁/π₁` (λ in (5.53)), `k₁` (k in (5.55)), `γ₀, γ₁, γ₂`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClfGains {
    /// `m` (λ in Sec. 5.3), > 0.
    pub m: f64,
    /// `k₁` (k in Sec. 5.3), > 1/2.
    pub k1: f64,
    /// `γ₀` > 0.
    pub gamma0: f64,
    /// `γ₁` ∈ (0, 1).
    pub gamma1: f64,
    /// `γ₂` ∈ (0, 1).
    pub gamma2: f64,
}

/// The gains `η_ω` (Table 5.1's η₀) and `η_v` (η₁) of the saturation controller (5.34)/(5.35).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SaturationGains {
    /// `η_ω`, the heading-channel gain.
    pub eta_omega: f64,
    /// `η_v`, the speed-channel gain.
    pub eta_v: f64,
}

/// The first-order autopilot constants `α_ψ`, `α_v` of (5.1).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AutopilotConstants {
    /// Heading-hold bandwidth `α_ψ` (1/s).
    pub alpha_psi: f64,
    /// Mach/velocity-hold bandwidth `α_v` (1/s).
    pub alpha_v: f64,
}

/// Everything the UAV tracker of Sec. 5.2 needs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UavParams {
    /// 𝒰₁ (5.4).
    pub limits: VelocityLimits,
    /// `ε_v`, `ε_ω` of (5.5).
    pub margins: ReferenceMargins,
    /// CLF constants of Theorem 5.2.2.
    pub clf: ClfGains,
    /// Controller gains of Lemma 5.2.3.
    pub gains: SaturationGains,
    /// Autopilot constants of (5.1).
    pub autopilot: AutopilotConstants,
}

impl UavParams {
    /// Table 5.1 (the three-foot-wingspan BYU UAV): `v_min = 8`, `v_max = 13` m/s,
    /// `ω_max = 0.671` rad/s, `ε_v = 1.5` m/s, `ε_ω = 0.2` rad/s, `α_ψ = 0.55`,
    /// `α_v = 0.192`, `m = 1`, `k₁ = 2`, `γ₀ = γ₁ = γ₂ = 0.5`, `η₀ = η_ω = 10`, `η₁ = η_v = 10`.
    ///
    /// `m = 1` is far below the bound of Theorem 5.2.2 (the text says so); see
    /// [`super::TheoreticalBounds`] for gains that satisfy the theorem.
    ///
    /// ```
    /// let p = control::uav::UavParams::table_5_1();
    /// assert_eq!((p.limits.v_min, p.limits.v_max, p.limits.omega_max), (8.0, 13.0, 0.671));
    /// assert_eq!((p.clf.m, p.clf.k1, p.gains.eta_omega, p.gains.eta_v), (1.0, 2.0, 10.0, 10.0));
    /// ```
    pub const fn table_5_1() -> Self {
        Self {
            limits: VelocityLimits {
                v_min: 8.0,
                v_max: 13.0,
                omega_max: 0.671,
            },
            margins: ReferenceMargins::symmetric(1.5, 0.2),
            clf: ClfGains {
                m: 1.0,
                k1: 2.0,
                gamma0: 0.5,
                gamma1: 0.5,
                gamma2: 0.5,
            },
            gains: SaturationGains {
                eta_omega: 10.0,
                eta_v: 10.0,
            },
            autopilot: AutopilotConstants {
                alpha_psi: 0.55,
                alpha_v: 0.192,
            },
        }
    }

    /// The reference envelope (5.5) of these parameters.
    pub fn envelope(&self) -> ReferenceEnvelope {
        self.margins.envelope(&self.limits)
    }
}

/// The UAV kinematic model (5.3): `ẋ = v^c cos ψ`, `ẏ = v^c sin ψ`, `ψ̇ = ω^c`, as the state
/// derivative of `[x, y, ψ]`. Also the robot kinematics (5.43) with `(v, ω)`.
pub fn kinematics(pose: &Vector3<f64>, command: VelocityCommand) -> Vector3<f64> {
    Vector3::new(
        command.v * pose[2].cos(),
        command.v * pose[2].sin(),
        command.omega,
    )
}

/// One RK4 step of (5.3) with the command held over `dt_s`.
///
/// ```
/// use control::trajectory::Pose;
/// use control::uav::{step_kinematics, VelocityCommand};
/// let p = step_kinematics(&Pose::default(), VelocityCommand { v: 10.0, omega: 0.0 }, 0.5);
/// assert!((p.x - 5.0).abs() < 1e-12 && p.y.abs() < 1e-12);
/// ```
pub fn step_kinematics(pose: &Pose, command: VelocityCommand, dt_s: f64) -> Pose {
    Pose::from_vector(&rk4_step(
        |_, x| kinematics(x, command),
        0.0,
        &pose.to_vector(),
        dt_s,
    ))
}

/// State of the UAV with its first-order autopilots, (5.1) without the altitude channel:
/// pose and airspeed `v`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct AutopilotState {
    /// Position and heading ψ.
    pub pose: Pose,
    /// Airspeed `v` (m/s).
    pub v: f64,
}

/// The heading command that makes (5.2) the kinematic model (5.3): `ψ^c = ψ + ω^c/α_ψ`.
pub fn heading_command(heading_rad: f64, omega_c: f64, alpha_psi: f64) -> f64 {
    heading_rad + omega_c / alpha_psi
}

/// The UAV/autopilot model (5.1) (first four equations) as the derivative of `[x, y, ψ, v]`,
/// given the heading command `ψ^c` and speed command `v^c`.
pub fn autopilot_dynamics(
    state: &Vector4<f64>,
    heading_c: f64,
    v_c: f64,
    constants: &AutopilotConstants,
) -> Vector4<f64> {
    Vector4::new(
        state[3] * state[2].cos(),
        state[3] * state[2].sin(),
        constants.alpha_psi * (heading_c - state[2]),
        constants.alpha_v * (v_c - state[3]),
    )
}

/// The reduced model (5.2) (`v = v^c`) as the derivative of `[x, y, ψ]`.
pub fn reduced_autopilot_dynamics(
    pose: &Vector3<f64>,
    heading_c: f64,
    v_c: f64,
    alpha_psi: f64,
) -> Vector3<f64> {
    Vector3::new(
        v_c * pose[2].cos(),
        v_c * pose[2].sin(),
        alpha_psi * (heading_c - pose[2]),
    )
}

/// One RK4 step of (5.1) driven by a velocity command: `ψ^c = ψ + ω^c/α_ψ` is formed at the
/// start of the step and held with `v^c` (a sampled tracker feeding the autopilots).
pub fn step_autopilot(
    state: &AutopilotState,
    command: VelocityCommand,
    constants: &AutopilotConstants,
    dt_s: f64,
) -> AutopilotState {
    let heading_c = heading_command(state.pose.heading, command.omega, constants.alpha_psi);
    let x = Vector4::new(state.pose.x, state.pose.y, state.pose.heading, state.v);
    let next = rk4_step(
        |_, s| autopilot_dynamics(s, heading_c, command.v, constants),
        0.0,
        &x,
        dt_s,
    );
    AutopilotState {
        pose: Pose::new(next[0], next[1], next[2]),
        v: next[3],
    }
}

/// The altitude-hold channel of (5.1), `ḧ = −α_h ḣ + α_h (h^c − h)`, as the derivative of
/// `[h, ḣ]`. Sec. 5.2 leaves it to the design of its ref. [27]; it is here for completeness.
pub fn altitude_dynamics(h: f64, h_dot: f64, h_c: f64, alpha_h: f64) -> (f64, f64) {
    (h_dot, -alpha_h * h_dot + alpha_h * (h_c - h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_5_1_reference_ranges_match_the_table() {
        // Table 5.1 lists v_r ∈ [9.5, 11.5] and ω_r ∈ [−0.471, 0.471]: exactly (5.5).
        let env = UavParams::table_5_1().envelope();
        assert!((env.v_low - 9.5).abs() < 1e-12 && (env.v_high - 11.5).abs() < 1e-12);
        assert!((env.omega_low + 0.471).abs() < 1e-12 && (env.omega_high - 0.471).abs() < 1e-12);
    }

    #[test]
    fn clip_puts_any_command_in_u1() {
        let l = UavParams::table_5_1().limits;
        for &(v, w) in &[(0.0, 5.0), (20.0, -5.0), (10.0, 0.1)] {
            let c = l.clip(VelocityCommand { v, omega: w });
            assert!(l.contains(c));
        }
        assert_eq!(
            l.clip(VelocityCommand {
                v: 10.0,
                omega: 0.1
            }),
            VelocityCommand {
                v: 10.0,
                omega: 0.1
            }
        );
    }

    #[test]
    fn heading_command_turns_the_reduced_model_into_the_kinematic_model() {
        // With ψ^c = ψ + ω^c/α_ψ, (5.2) gives ψ̇ = ω^c: the right-hand sides coincide.
        let pose = Vector3::new(1.0, 2.0, 0.7);
        let cmd = VelocityCommand {
            v: 10.0,
            omega: 0.3,
        };
        let alpha = 0.55;
        let reduced =
            reduced_autopilot_dynamics(&pose, heading_command(0.7, 0.3, alpha), 10.0, alpha);
        assert!((reduced - kinematics(&pose, cmd)).norm() < 1e-15);
    }

    #[test]
    fn autopilot_speed_converges_to_the_command_at_rate_alpha_v() {
        let c = UavParams::table_5_1().autopilot;
        let mut s = AutopilotState {
            pose: Pose::default(),
            v: 8.0,
        };
        let cmd = VelocityCommand {
            v: 12.0,
            omega: 0.0,
        };
        let dt = 0.01;
        for _ in 0..1000 {
            s = step_autopilot(&s, cmd, &c, dt);
        }
        // v(t) = 12 − 4 e^{−α_v t} at t = 10 s.
        let expected = 12.0 - 4.0 * (-c.alpha_v * 10.0).exp();
        assert!((s.v - expected).abs() < 1e-6, "{} vs {}", s.v, expected);
    }

    #[test]
    fn altitude_hold_settles_on_the_command() {
        let (mut h, mut hd) = (0.0, 0.0);
        let dt = 0.01;
        for _ in 0..20000 {
            let (dh, dhd) = altitude_dynamics(h, hd, 100.0, 0.5);
            h += dh * dt;
            hd += dhd * dt;
        }
        assert!((h - 100.0).abs() < 1e-3);
    }
}
