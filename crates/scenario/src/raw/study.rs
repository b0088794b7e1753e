//! `[study]` as written: the single-process worked examples of Sec. 4.3.3 (`[study.satisficing]`),
//! Sec. 5.2.4 (`[study.uav]`) and Sec. 5.3 (`[study.robot]`).
//!
//! Every table rejects unknown keys; [`crate::resolve`] checks ranges, fills defaults and builds
//! the [`crate::Study`].

use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};

use super::{RawNumOrList, S};

/// A list of points `[[x, y], …]` or of rows of numbers, each with its span.
pub(crate) type Rows = S<Vec<S<Vec<S<f64>>>>>;

/// A list of numbers, each with its span.
pub(crate) type Numbers = S<Vec<S<f64>>>;

/// `[study]`: exactly one of the example tables, and whether its claims are `[expect]` checks.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawStudy {
    pub expect_claims: Option<S<bool>>,
    pub satisficing: Option<S<RawSatisficing>>,
    pub uav: Option<S<RawUav>>,
    pub robot: Option<S<RawRobot>>,
}

/// A value written as a name or as a number: `sigma = "square"` or `sigma = 1.5`,
/// `turn_radius = "tightest"` or `turn_radius = 40.0`.
#[derive(Debug, Clone)]
pub(crate) enum RawNameOrNumber {
    /// A name.
    Name(String),
    /// A number.
    Number(f64),
}

impl<'de> Deserialize<'de> for RawNameOrNumber {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = RawNameOrNumber;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a quoted name or a number")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawNameOrNumber, E> {
                Ok(RawNameOrNumber::Name(v.to_string()))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawNameOrNumber, E> {
                Ok(RawNameOrNumber::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawNameOrNumber, E> {
                Ok(RawNameOrNumber::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawNameOrNumber, E> {
                Ok(RawNameOrNumber::Number(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// `[study.satisficing]`: the two-robot spiral of Sec. 4.3.3.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSatisficing {
    pub separation: Option<S<f64>>,
    pub omega0: Option<S<f64>>,
    pub s_range: Option<Numbers>,
    pub f_upper: Option<S<f64>>,
    pub sigma: Option<S<RawNameOrNumber>>,
    pub cost: Option<S<RawNameOrNumber>>,
    pub beta: Option<S<f64>>,
    pub v0: Option<S<f64>>,
    pub delta: Option<S<f64>>,
    pub offset: Option<S<f64>>,
    pub kappa: Option<S<f64>>,
    pub nu_fraction: Option<S<f64>>,
    pub weight: Option<Numbers>,
    pub initial_errors: Option<Rows>,
    pub initial_headings: Option<Numbers>,
    pub initial_measure: Option<S<f64>>,
}

/// `[study.uav]`: UAV tracking with velocity and heading-rate constraints, Sec. 5.2.4.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUav {
    pub plant: Option<S<RawUavPlant>>,
    pub control_period: Option<S<f64>>,
    pub settle_tolerance: Option<S<f64>>,
    pub limits: Option<S<RawUavLimits>>,
    pub controller: Option<S<RawUavGains>>,
    pub autopilot: Option<S<RawAutopilot>>,
    pub reference: Option<S<RawReference>>,
    pub initial: Option<S<RawStudyInitial>>,
    pub noise: Option<S<RawNoise>>,
    pub uncertainty: Option<S<RawUncertainty>>,
    #[serde(rename = "case", default)]
    pub cases: Vec<S<RawUavCase>>,
    #[serde(rename = "sweep", default)]
    pub sweeps: Vec<S<RawSweep>>,
}

/// `plant = "kinematic" | "autopilot"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawUavPlant {
    Kinematic,
    Autopilot,
}

/// `[study.uav.limits]`: 𝒰₁ (5.4) and the margins of (5.5).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUavLimits {
    pub v_min: Option<S<f64>>,
    pub v_max: Option<S<f64>>,
    pub omega_max: Option<S<f64>>,
    pub eps_v: Option<S<f64>>,
    pub eps_omega: Option<S<f64>>,
}

/// `[study.uav.controller]`: the CLF constants of Theorem 5.2.2 and the gains of Lemma 5.2.3.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUavGains {
    pub m: Option<S<f64>>,
    pub k1: Option<S<f64>>,
    pub gamma0: Option<S<f64>>,
    pub gamma1: Option<S<f64>>,
    pub gamma2: Option<S<f64>>,
    pub eta_omega: Option<S<f64>>,
    pub eta_v: Option<S<f64>>,
}

/// `[study.robot.controller]`: λ of (5.53), k of (5.55), the gains of (5.58)/(5.59) and K of
/// (5.61).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobotGains {
    pub lambda: Option<S<f64>>,
    pub k: Option<S<f64>>,
    pub gamma0: Option<S<f64>>,
    pub gamma1: Option<S<f64>>,
    pub gamma2: Option<S<f64>>,
    pub eta_omega: Option<S<f64>>,
    pub eta_v: Option<S<f64>>,
    pub backstepping_gain: Option<S<RawNumOrList>>,
}

/// `[study.uav.autopilot]`: `α_ψ`, `α_v` of (5.1).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAutopilot {
    pub alpha_psi: Option<S<f64>>,
    pub alpha_v: Option<S<f64>>,
}

/// `[study.*.reference]`: waypoints joined by fillets, or `(v, ω, duration)` pieces.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawReference {
    pub waypoints: Option<Rows>,
    pub speeds: Option<S<RawNumOrList>>,
    pub turn_radius: Option<S<RawNameOrNumber>>,
    pub start: Option<Numbers>,
    pub pieces: Option<Rows>,
    pub threats: Option<Rows>,
}

/// `[study.*.initial]`: the vehicle's pose at t = 0.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawStudyInitial {
    pub pose: Option<Numbers>,
    pub error: Option<Numbers>,
    pub speed: Option<S<f64>>,
    pub turn_rate: Option<S<f64>>,
}

/// `[study.*.noise]`: white Gaussian noise on the measured pose.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawNoise {
    pub position: Option<S<f64>>,
    pub heading: Option<S<f64>>,
}

/// `[study.uav.uncertainty]`: the input uncertainty `Δu` of Lemma 5.2.5.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUncertainty {
    pub u0: Option<S<f64>>,
    pub u1: Option<S<f64>>,
}

/// `[[study.uav.case]]`: one controller flown on the common reference.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUavCase {
    pub name: S<String>,
    pub controller: S<RawUavController>,
    pub natural_frequency: Option<S<f64>>,
    pub nominal_speed: Option<S<f64>>,
    pub gains: Option<Numbers>,
    pub noise: Option<S<bool>>,
    pub uncertainty: Option<S<bool>>,
}

/// `controller = "saturation" | "clipped-kanayama"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawUavController {
    Saturation,
    ClippedKanayama,
}

/// `[[study.uav.sweep]]`: seeded starting poses around the reference's start.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSweep {
    pub name: S<String>,
    pub count: S<i64>,
    pub position: S<f64>,
    pub heading: S<f64>,
    pub claim: Option<S<bool>>,
}

/// `[study.robot]`: the mobile robot of Sec. 5.3.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobot {
    pub control_period: Option<S<f64>>,
    pub settle_tolerance: Option<S<f64>>,
    pub vehicle: Option<S<RawRobotVehicle>>,
    pub limits: Option<S<RawRobotLimits>>,
    pub controller: Option<S<RawRobotGains>>,
    pub reference: Option<S<RawReference>>,
    pub initial: Option<S<RawStudyInitial>>,
    pub noise: Option<S<RawNoise>>,
    #[serde(rename = "case", default)]
    pub cases: Vec<S<RawRobotCase>>,
}

/// `[study.robot.vehicle]`: mass and inertia of (5.44).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobotVehicle {
    pub mass: Option<S<f64>>,
    pub inertia: Option<S<f64>>,
}

/// `[study.robot.limits]`: (5.45), the margins of (5.47) and the actuator limits.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobotLimits {
    pub v_min: Option<S<f64>>,
    pub v_max: Option<S<f64>>,
    pub omega_max: Option<S<f64>>,
    pub eps_v1: Option<S<f64>>,
    pub eps_v2: Option<S<f64>>,
    pub eps_omega1: Option<S<f64>>,
    pub eps_omega2: Option<S<f64>>,
    pub force_max: Option<S<f64>>,
    pub torque_max: Option<S<f64>>,
}

/// `[[study.robot.case]]`: one velocity law on one plant.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobotCase {
    pub name: S<String>,
    pub law: S<RawRobotLaw>,
    pub plant: Option<S<RawRobotPlant>>,
    pub noise: Option<S<bool>>,
}

/// `law = "saturation" | "discontinuous"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawRobotLaw {
    Saturation,
    Discontinuous,
}

/// `plant = "kinematic" | "backstepping"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawRobotPlant {
    Kinematic,
    Backstepping,
}
