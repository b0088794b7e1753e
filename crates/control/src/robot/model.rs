//! The mobile robot of Sec. 5.3: kinematics (5.43), dynamics (5.44), constraints (5.45)/(5.47)
//! and the parameters of Table 5.2.

use crate::integrate::rk4_step;
use crate::trajectory::{Pose, ReferenceEnvelope};
use crate::uav::{ClfGains, ReferenceMargins, SaturationGains, VelocityLimits};
use nalgebra::{Matrix2, SVector};

/// Force `F` (N) and torque `τ` (N·m) applied to the robot, (5.44).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ForceTorque {
    /// Force `F` along the heading (N).
    pub force_n: f64,
    /// Torque `τ` about the vertical axis (N·m).
    pub torque_n_m: f64,
}

/// Physical actuator limits `|F| ≤ F_max`, `|τ| ≤ τ_max` (Sec. 5.3.3: 30 N and 230 N·m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActuatorLimits {
    /// `F_max` (N).
    pub force_n: f64,
    /// `τ_max` (N·m).
    pub torque_n_m: f64,
}

impl ActuatorLimits {
    /// Whether `|F| ≤ F_max` and `|τ| ≤ τ_max`.
    pub fn contains(&self, u: ForceTorque) -> bool {
        u.force_n.abs() <= self.force_n && u.torque_n_m.abs() <= self.torque_n_m
    }

    /// `(F, τ)` clipped into the limits (what the motors deliver).
    pub fn clip(&self, u: ForceTorque) -> ForceTorque {
        ForceTorque {
            force_n: u.force_n.clamp(-self.force_n, self.force_n),
            torque_n_m: u.torque_n_m.clamp(-self.torque_n_m, self.torque_n_m),
        }
    }
}

/// Everything the trackers of Sec. 5.3 need.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotParams {
    /// Mass `m` (kg) of (5.44).
    pub mass_kg: f64,
    /// Moment of inertia `J` (kg·m²) of (5.44).
    pub inertia_kg_m2: f64,
    /// The constraints (5.45).
    pub limits: VelocityLimits,
    /// `ε_v1`, `ε_v2`, `ε_ω1`, `ε_ω2` of (5.47).
    pub margins: ReferenceMargins,
    /// `λ` of (5.53) (as `m`), `k` of (5.55) (as `k1`), and `γ`s for `W`.
    pub clf: ClfGains,
    /// `η_ω`, `η_v` of (5.58)/(5.59).
    pub gains: SaturationGains,
    /// `|F| ≤ 30 N`, `|τ| ≤ 230 N·m`.
    pub actuators: ActuatorLimits,
    /// The gain `K = Kᵀ > 0` of the nonsmooth backstepping law (5.61), rows first.
    pub backstepping_gain: [[f64; 2]; 2],
}

impl RobotParams {
    /// Table 5.2 with `ε_ω1 = ε_ω2 = 0.75` rad/s (Figs. 5.12–5.18): `m = 10.1` kg,
    /// `J = 0.13` kg·m², `v_min = 0.075`, `v_max = 0.24` m/s, `ω_max = 2` rad/s,
    /// `v_r ∈ [0.15, 0.19]` m/s (so `ε_v1 = 0.075`, `ε_v2 = 0.05`), `ω_r ∈ [−1.25, 1.25]`
    /// rad/s, `λ = 1`, `η_v = 3`, `η_ω = 10`; `|F| ≤ 30` N, `|τ| ≤ 230` N·m and `k = 2` from
    /// Sec. 5.3.3.
    ///
    /// Not in the text: `γ₀ = γ₁ = γ₂ = 0.5` (only `W` uses them; Table 5.1's values) and
    /// `K = 2 I` in (5.61) (the text's "k = 2 in Eq. (5.61)" may mean `K = kI`; `k` of
    /// (5.55), which (5.61) also contains, is set to 2 as well).
    ///
    /// ```
    /// let p = control::robot::RobotParams::table_5_2();
    /// let env = p.envelope();
    /// assert!((env.v_low - 0.15).abs() < 1e-12 && (env.v_high - 0.19).abs() < 1e-12);
    /// assert!((env.omega_high - 1.25).abs() < 1e-12);
    /// ```
    pub fn table_5_2() -> Self {
        Self {
            mass_kg: 10.1,
            inertia_kg_m2: 0.13,
            limits: VelocityLimits {
                v_min: 0.075,
                v_max: 0.24,
                omega_max: 2.0,
            },
            margins: ReferenceMargins {
                eps_v_low: 0.075,
                eps_v_high: 0.05,
                eps_omega_low: 0.75,
                eps_omega_high: 0.75,
            },
            clf: ClfGains {
                m: 1.0,
                k1: 2.0,
                gamma0: 0.5,
                gamma1: 0.5,
                gamma2: 0.5,
            },
            gains: SaturationGains {
                eta_omega: 10.0,
                eta_v: 3.0,
            },
            actuators: ActuatorLimits {
                force_n: 30.0,
                torque_n_m: 230.0,
            },
            backstepping_gain: [[2.0, 0.0], [0.0, 2.0]],
        }
    }

    /// The reduced-authority case of Figs. 5.19–5.21: `ε_ω1 = ε_ω2 = 0.2` rad/s with
    /// `|ω^c| ≤ 1.45` rad/s, i.e. `ω_max = 1.45` and `|ω_r| ≤ 1.25`.
    pub fn table_5_2_reduced_authority() -> Self {
        let mut p = Self::table_5_2();
        p.limits.omega_max = 1.45;
        p.margins.eps_omega_low = 0.2;
        p.margins.eps_omega_high = 0.2;
        p
    }

    /// `K` of (5.61) as a matrix.
    pub fn backstepping_gain_matrix(&self) -> Matrix2<f64> {
        let k = &self.backstepping_gain;
        Matrix2::new(k[0][0], k[0][1], k[1][0], k[1][1])
    }

    /// The reference envelope (5.47).
    pub fn envelope(&self) -> ReferenceEnvelope {
        self.margins.envelope(&self.limits)
    }
}

/// The robot's state for the dynamic model: pose and the velocities `ξ = (v, ω)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct RobotState {
    /// Position and heading θ.
    pub pose: Pose,
    /// Linear velocity `v` (m/s).
    pub v: f64,
    /// Angular velocity `ω` (rad/s).
    pub omega: f64,
}

impl RobotState {
    fn to_vector(self) -> SVector<f64, 5> {
        SVector::<f64, 5>::new(
            self.pose.x,
            self.pose.y,
            self.pose.heading,
            self.v,
            self.omega,
        )
    }

    fn from_vector(s: &SVector<f64, 5>) -> Self {
        Self {
            pose: Pose::new(s[0], s[1], s[2]),
            v: s[3],
            omega: s[4],
        }
    }
}

/// The kinematics (5.43) and dynamics (5.44) `m v̇ = F`, `J ω̇ = τ` as the derivative of
/// `[x, y, θ, v, ω]`.
pub fn dynamics(
    state: &SVector<f64, 5>,
    input: ForceTorque,
    mass_kg: f64,
    inertia_kg_m2: f64,
) -> SVector<f64, 5> {
    SVector::<f64, 5>::new(
        state[3] * state[2].cos(),
        state[3] * state[2].sin(),
        state[4],
        input.force_n / mass_kg,
        input.torque_n_m / inertia_kg_m2,
    )
}

/// One RK4 step of (5.43)/(5.44) with `(F, τ)` held over `dt_s`.
///
/// ```
/// use control::robot::{step_dynamics, ForceTorque, RobotParams, RobotState};
/// let p = RobotParams::table_5_2();
/// let s = step_dynamics(&RobotState::default(), ForceTorque { force_n: 10.1, torque_n_m: 0.0 }, &p, 1.0);
/// assert!((s.v - 1.0).abs() < 1e-12 && (s.pose.x - 0.5).abs() < 1e-12); // a = 1 m/s²
/// ```
pub fn step_dynamics(
    state: &RobotState,
    input: ForceTorque,
    params: &RobotParams,
    dt_s: f64,
) -> RobotState {
    let next = rk4_step(
        |_, s| dynamics(s, input, params.mass_kg, params.inertia_kg_m2),
        0.0,
        &state.to_vector(),
        dt_s,
    );
    RobotState::from_vector(&next)
}
