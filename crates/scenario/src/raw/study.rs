//! `[study]` as written: the single-process worked examples of Sec. 4.3.3 (`[study.satisficing]`),
//! Sec. 5.2.4 (`[study.uav]`) and Sec. 5.3 (`[study.robot]`).
//!
//! Every table rejects unknown keys; [`crate::resolve`] checks ranges, fills defaults and builds
//! the [`crate::Study`].

use serde::{Deserialize, Serialize};

use super::{
    AboveHalf, Finite, Fixed, Fraction, NonNegative, NumberOr, Numbers, OneOrList, OpenUnit,
    Positive, S, WholeNumber,
};

/// A list of points `[[x, y], …]` or of rows of `N` numbers, each with its span.
pub(crate) type Rows<const N: usize> = S<Vec<S<Numbers<N>>>>;

/// `sigma = 1.5` or `sigma = "square"`, `turn_radius = 40.0` or `turn_radius = "tightest"`: a
/// number > 0 or a name (checked when resolving).
pub(crate) type NameOrNumber = NumberOr<Positive, String>;

/// `[study]`: exactly one of the example tables, and whether its claims are `[expect]` checks.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawStudy {
    pub expect_claims: Option<S<bool>>,
    pub not_held: Option<S<Vec<S<String>>>>,
    pub satisficing: Option<S<RawSatisficing>>,
    pub uav: Option<S<RawUav>>,
    pub robot: Option<S<RawRobot>>,
}

/// `[study.satisficing]`: the two-robot spiral of Sec. 4.3.3.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSatisficing {
    pub separation: Option<S<Positive>>,
    pub omega0: Option<S<Finite>>,
    pub s_range: Option<S<Numbers<2>>>,
    pub f_upper: Option<S<Positive>>,
    pub sigma: Option<S<NameOrNumber>>,
    pub cost: Option<S<NameOrNumber>>,
    pub beta: Option<S<Positive>>,
    pub v0: Option<S<Positive>>,
    pub delta: Option<S<Positive>>,
    pub offset: Option<S<Positive>>,
    pub kappa: Option<S<Positive>>,
    pub nu_fraction: Option<S<Fraction>>,
    pub weight: Option<S<Fixed<Positive, 2>>>,
    pub initial_errors: Option<S<Fixed<Numbers<2>, 2>>>,
    pub initial_headings: Option<S<Numbers<2>>>,
    pub initial_measure: Option<S<Positive>>,
    pub distance_changes: Option<S<Vec<S<Numbers<3>>>>>,
    pub noise: Option<S<RawNoise>>,
}

/// `[study.uav]`: UAV tracking with velocity and heading-rate constraints, Sec. 5.2.4.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUav {
    pub plant: Option<S<RawUavPlant>>,
    pub control_period: Option<S<Positive>>,
    pub settle_tolerance: Option<S<Positive>>,
    pub limits: Option<S<RawUavLimits>>,
    pub controller: Option<S<RawUavGains>>,
    pub autopilot: Option<S<RawAutopilot>>,
    pub reference: Option<S<RawReference>>,
    pub initial: Option<S<RawStudyInitial>>,
    pub noise: Option<S<RawNoise>>,
    pub uncertainty: Option<S<RawUncertainty>>,
    #[serde(rename = "case", default, skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<S<RawUavCase>>,
    #[serde(rename = "sweep", default, skip_serializing_if = "Vec::is_empty")]
    pub sweeps: Vec<S<RawSweep>>,
}

/// `plant = "kinematic" | "autopilot"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawUavPlant {
    Kinematic,
    Autopilot,
}

/// `[study.uav.limits]`: 𝒰₁ (5.4) and the margins of (5.5).
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUavLimits {
    pub v_min: Option<S<Positive>>,
    pub v_max: Option<S<Finite>>,
    pub omega_max: Option<S<Positive>>,
    pub eps_v: Option<S<Positive>>,
    pub eps_omega: Option<S<Positive>>,
}

/// `[study.uav.controller]`: the CLF constants of Theorem 5.2.2 and the gains of Lemma 5.2.3.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUavGains {
    pub m: Option<S<Positive>>,
    pub k1: Option<S<AboveHalf>>,
    pub gamma0: Option<S<Positive>>,
    pub gamma1: Option<S<OpenUnit>>,
    pub gamma2: Option<S<OpenUnit>>,
    pub eta_omega: Option<S<Positive>>,
    pub eta_v: Option<S<Positive>>,
}

/// `[study.robot.controller]`: λ of (5.53), k of (5.55), the gains of (5.58)/(5.59) and K of
/// (5.61).
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobotGains {
    pub lambda: Option<S<Positive>>,
    pub k: Option<S<AboveHalf>>,
    pub gamma0: Option<S<Positive>>,
    pub gamma1: Option<S<OpenUnit>>,
    pub gamma2: Option<S<OpenUnit>>,
    pub eta_omega: Option<S<Positive>>,
    pub eta_v: Option<S<Positive>>,
    pub backstepping_gain: Option<S<OneOrList<Positive>>>,
}

/// `[study.uav.autopilot]`: `α_ψ`, `α_v` of (5.1).
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAutopilot {
    pub alpha_psi: Option<S<Positive>>,
    pub alpha_v: Option<S<Positive>>,
}

/// `[study.*.reference]`: waypoints joined by fillets, or `(v, ω, duration)` pieces.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawReference {
    pub waypoints: Option<Rows<2>>,
    pub speeds: Option<S<OneOrList<Finite>>>,
    pub turn_radius: Option<S<NameOrNumber>>,
    pub start: Option<S<Numbers<3>>>,
    pub pieces: Option<Rows<3>>,
    pub threats: Option<Rows<2>>,
}

/// `[study.*.initial]`: the vehicle's pose at t = 0.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawStudyInitial {
    pub pose: Option<S<Numbers<3>>>,
    pub error: Option<S<Numbers<3>>>,
    pub speed: Option<S<Finite>>,
    pub turn_rate: Option<S<Finite>>,
}

/// `[study.*.noise]`: white Gaussian noise on the measured pose.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawNoise {
    pub position: Option<S<NonNegative>>,
    pub heading: Option<S<NonNegative>>,
}

/// `[study.uav.uncertainty]`: the input uncertainty `Δu` of Lemma 5.2.5.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUncertainty {
    pub u0: Option<S<NonNegative>>,
    pub u1: Option<S<NonNegative>>,
}

/// `[[study.uav.case]]`: one controller flown on the common reference.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUavCase {
    pub name: S<String>,
    pub controller: S<RawUavController>,
    pub natural_frequency: Option<S<Positive>>,
    pub nominal_speed: Option<S<Positive>>,
    pub gains: Option<S<Fixed<Positive, 3>>>,
    pub noise: Option<S<bool>>,
    pub uncertainty: Option<S<bool>>,
}

/// `controller = "saturation" | "clipped-kanayama"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawUavController {
    Saturation,
    ClippedKanayama,
}

/// `[[study.uav.sweep]]`: seeded starting poses around the reference's start.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSweep {
    pub name: S<String>,
    pub count: S<WholeNumber<1, 10_000>>,
    pub position: S<NonNegative>,
    pub heading: S<NonNegative>,
    pub claim: Option<S<bool>>,
}

/// `[study.robot]`: the mobile robot of Sec. 5.3.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobot {
    pub control_period: Option<S<Positive>>,
    pub settle_tolerance: Option<S<Positive>>,
    pub vehicle: Option<S<RawRobotVehicle>>,
    pub limits: Option<S<RawRobotLimits>>,
    pub controller: Option<S<RawRobotGains>>,
    pub reference: Option<S<RawReference>>,
    pub initial: Option<S<RawStudyInitial>>,
    pub noise: Option<S<RawNoise>>,
    pub wheels: Option<S<RawWheels>>,
    #[serde(rename = "case", default, skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<S<RawRobotCase>>,
}

/// `[study.robot.wheels]`: the PID wheel-velocity loop of Fig. 5.11.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawWheels {
    pub track_width: Option<S<Positive>>,
    pub volts_per_speed: Option<S<Positive>>,
    pub time_constant: Option<S<Positive>>,
    pub kp: Option<S<NonNegative>>,
    pub ki: Option<S<NonNegative>>,
    pub kd: Option<S<NonNegative>>,
    pub voltage_limit: Option<S<Positive>>,
}

/// `[study.robot.vehicle]`: mass and inertia of (5.44).
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobotVehicle {
    pub mass: Option<S<Positive>>,
    pub inertia: Option<S<Positive>>,
}

/// `[study.robot.limits]`: (5.45), the margins of (5.47) and the actuator limits.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobotLimits {
    pub v_min: Option<S<Positive>>,
    pub v_max: Option<S<Finite>>,
    pub omega_max: Option<S<Positive>>,
    pub eps_v1: Option<S<Positive>>,
    pub eps_v2: Option<S<Positive>>,
    pub eps_omega1: Option<S<Positive>>,
    pub eps_omega2: Option<S<Positive>>,
    pub force_max: Option<S<Positive>>,
    pub torque_max: Option<S<Positive>>,
}

/// `[[study.robot.case]]`: one velocity law on one plant.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobotCase {
    pub name: S<String>,
    pub law: S<RawRobotLaw>,
    pub plant: Option<S<RawRobotPlant>>,
    pub noise: Option<S<bool>>,
}

/// `law = "saturation" | "discontinuous"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawRobotLaw {
    Saturation,
    Discontinuous,
}

/// `plant = "kinematic" | "wheels" | "backstepping"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawRobotPlant {
    Kinematic,
    Wheels,
    Backstepping,
}
