//! `[vehicle]`, `[vehicle.tracking]` and `[[vehicle.override]]`: what the agents are (rigid
//! spacecraft, (4.3)/(4.4)), each one's mass, inertia and actuator limits (Sec. 4.2.4), and the
//! gains of its tracking laws (4.6)/(4.7) — given, or from the rise-time design of Sec. 4.2.3.
//! A key of `[vehicle]` holds for every spacecraft; an override gives one agent its own.

use std::ops::Range;

use control::formation::SecondOrderDesign;
use control::spacecraft::{GyroscopicTerm, SpacecraftParams, TrackingGains};
use nalgebra::{Matrix3, Vector3};
use scenario::{At, Finite, NonNegative, OneOrList, Positive, ScenarioError, Source, check};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use super::values::{Matrix3Value, number_or_vector3, positive_definite};

/// `[vehicle]`: the vehicle model and the physical parameters of every spacecraft.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// What the agents are, model = "spacecraft" for rigid spacecraft in deep space, (4.3)/(4.4).
    pub model: VehicleModel,
    /// The spacecraft's mass in kg: of every agent without its own in an override.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Positive>,
    /// The inertia tensor J_i in kg m²: a number (times I), the principal moments [Jx, Jy, Jz]
    /// or three rows; symmetric positive definite.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<At<Matrix3Value>>,
    /// A force limit in N per axis: one number for all three axes or [x, y, z], each ≥ 0
    /// (absent: no saturation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_limit: Option<At<OneOrList<Finite>>>,
    /// A torque limit in N m per axis: one number for all three axes or [x, y, z], each ≥ 0
    /// (absent: no saturation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<At<OneOrList<Finite>>>,
    /// The gains of the tracking laws (4.6)/(4.7) of every spacecraft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking: Option<At<Tracking>>,
    /// One agent's own values; the keys it does not give are `[vehicle]`'s.
    #[serde(rename = "override", default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<At<VehicleOverride>>,
}

/// The vehicle model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum VehicleModel {
    /// Rigid spacecraft in deep space, (4.3)/(4.4), tracking their desired states by (4.6)/(4.7).
    Spacecraft,
}

/// `[[vehicle.override]]`: one agent's own values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleOverride {
    /// The agent, 1…N.
    pub agent: At<i64>,
    /// The spacecraft's mass in kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Positive>,
    /// The inertia tensor J_i in kg m²: a number (times I), the principal moments [Jx, Jy, Jz]
    /// or three rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<At<Matrix3Value>>,
    /// A force limit in N per axis: one number for all three axes or [x, y, z], each ≥ 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_limit: Option<At<OneOrList<Finite>>>,
    /// A torque limit in N m per axis: one number for all three axes or [x, y, z], each ≥ 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<At<OneOrList<Finite>>>,
    /// Its own tracking gains, over those of `[vehicle.tracking]`: tracking = { … }.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking: Option<At<Tracking>>,
}

/// The gains of (4.6)/(4.7): given, or designed from a rise time (Sec. 4.2.3). A gain given
/// here is used before one designed here, and both before the gains of `[vehicle.tracking]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Tracking {
    /// A rise time in seconds: K_r = k₂I, K_v = k₁I, k_q = k₂, K_ω = k₁I from the second-order
    /// design of Sec. 4.2.3, for the gains not given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rise_time: Option<Positive>,
    /// A damping ratio ζ of the rise-time design (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<At<NonNegative>>,
    /// K_r of (4.6) in 1/s²: a number (times I), a diagonal or three rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_stiffness: Option<At<Matrix3Value>>,
    /// K_v of (4.6) in 1/s: a number (times I), a diagonal or three rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_damping: Option<At<Matrix3Value>>,
    /// k_q of (4.7) in N m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude_stiffness: Option<Positive>,
    /// K_ω of (4.7) in N m s: a number (times I), a diagonal or three rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_damping: Option<At<Matrix3Value>>,
    /// The gyroscopic term of (4.7): "as-printed" (the default) or "exact".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyroscopic: Option<Gyroscopic>,
}

/// The gyroscopic term of (4.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Gyroscopic {
    /// ½ω × J(ω + ω^d), (4.7) as printed.
    AsPrinted,
    /// ½ω × J(ω + ω^d) + ½ω^d × J(ω − ω^d): the Lyapunov derivative (4.13) holds exactly.
    Exact,
}

impl From<Gyroscopic> for GyroscopicTerm {
    fn from(g: Gyroscopic) -> Self {
        match g {
            Gyroscopic::AsPrinted => GyroscopicTerm::AsPrinted,
            Gyroscopic::Exact => GyroscopicTerm::Exact,
        }
    }
}

/// What `[vehicle]` resolves to: the section with its defaults, and each spacecraft's
/// parameters and tracking gains.
pub(crate) struct Resolved {
    pub section: Vehicle,
    pub params: Vec<SpacecraftParams>,
    pub tracking: Vec<TrackingGains>,
}

/// Resolves `[vehicle]` for `n` agents.
pub(crate) fn resolve(
    vehicle: &At<Box<Vehicle>>,
    n: usize,
    src: &Source,
) -> Result<Resolved, ScenarioError> {
    let v: &Vehicle = vehicle;
    let mut overrides: Vec<Option<&At<VehicleOverride>>> = vec![None; n];
    for o in &v.overrides {
        let agent = check::agent_id(src, &o.agent, n, None)?;
        if overrides[agent.index()].is_some() {
            return Err(src.error(
                o.span(),
                format!("a second [[vehicle.override]] for agent {agent}: give each agent at most one override"),
            ));
        }
        overrides[agent.index()] = Some(o);
    }
    let base = v
        .tracking
        .as_ref()
        .map(|t| Partial::of(t, src))
        .transpose()?
        .unwrap_or_default();
    let mut params = Vec::with_capacity(n);
    let mut gains = Vec::with_capacity(n);
    for (i, o) in overrides.iter().enumerate() {
        let here = o.map_or(vehicle.span(), |o| o.span());
        let a = AgentId::from_index(i);
        let mass = match o.and_then(|o| o.mass).or(v.mass) {
            Some(m) => m.get(),
            None => {
                return Err(src.error(
                    here,
                    format!("missing key `mass` for agent {a}: give mass = kg in [vehicle] (for every agent) or in agent {a}'s [[vehicle.override]]"),
                ));
            }
        };
        let inertia = match o.and_then(|o| o.inertia.as_ref()).or(v.inertia.as_ref()) {
            Some(j) => {
                positive_definite(src, j, "inertia", "the inertia tensor J_i in kg m²", true)?
            }
            None => {
                return Err(src.error(
                    here,
                    format!("missing key `inertia` for agent {a}: give inertia = [Jx, Jy, Jz] (kg m², principal moments) or three rows in [vehicle] or in agent {a}'s [[vehicle.override]]"),
                ));
            }
        };
        let force_limit = limit(
            src,
            o.and_then(|o| o.force_limit.as_ref())
                .or(v.force_limit.as_ref()),
            "force_limit",
            "a force limit in N per axis",
        )?;
        let torque_limit = limit(
            src,
            o.and_then(|o| o.torque_limit.as_ref())
                .or(v.torque_limit.as_ref()),
            "torque_limit",
            "a torque limit in N m per axis",
        )?;
        params.push(SpacecraftParams {
            mass,
            inertia,
            force_limit,
            torque_limit,
        });
        let own = o
            .and_then(|o| o.tracking.as_ref())
            .map(|t| Partial::of(t, src))
            .transpose()?
            .unwrap_or_default();
        let tracking_span = o
            .and_then(|o| o.tracking.as_ref().map(At::span))
            .or_else(|| v.tracking.as_ref().map(At::span))
            .unwrap_or(vehicle.span());
        gains.push(own.over(&base).complete(src, tracking_span, a)?);
    }
    let mut section = v.clone();
    if let Some(t) = &mut section.tracking {
        **t = t.with_defaults();
        t.gyroscopic.get_or_insert(Gyroscopic::AsPrinted);
    }
    for o in &mut section.overrides {
        if let Some(t) = &mut o.tracking {
            **t = t.with_defaults();
        }
    }
    Ok(Resolved {
        section,
        params,
        tracking: gains,
    })
}

impl Tracking {
    /// The table with its rise-time design's damping ratio filled in.
    fn with_defaults(&self) -> Self {
        let mut t = self.clone();
        if t.rise_time.is_some() {
            t.damping_ratio
                .get_or_insert(At::unwritten(NonNegative::known(1.0)));
        }
        t
    }
}

/// A per-axis limit: a number for all three axes or `[x, y, z]`, each ≥ 0; absent = none.
fn limit(
    src: &Source,
    v: Option<&At<OneOrList<Finite>>>,
    key: &str,
    what: &str,
) -> Result<Option<Vector3<f64>>, ScenarioError> {
    let Some(v) = v else { return Ok(None) };
    let l = number_or_vector3(src, v, key, what)?;
    if let Some(bad) = l.iter().find(|x| **x < 0.0) {
        return Err(src.error(
            v.span(),
            format!("{key} has {bad} < 0: expected {what} ≥ 0 (omit the key for no saturation)"),
        ));
    }
    Ok(Some(l))
}

/// The rise-time design of Sec. 4.2.3 from `rise_time` and `damping_ratio` (default 1).
pub(crate) fn design(
    src: &Source,
    rise_time: Option<Positive>,
    damping_ratio: Option<&At<NonNegative>>,
) -> Result<Option<SecondOrderDesign>, ScenarioError> {
    match (rise_time, damping_ratio) {
        (None, None) => Ok(None),
        (None, Some(z)) => Err(src.error(
            z.span(),
            "damping_ratio belongs to the rise-time design of Sec. 4.2.3: give rise_time = seconds too (or give the gains themselves)",
        )),
        (Some(t), z) => {
            let zeta = z.map_or(1.0, |z| z.get());
            Ok(SecondOrderDesign::from_rise_time(t.get(), zeta).ok())
        }
    }
}

/// Tracking gains as one table gives them; unset gains are inherited.
#[derive(Debug, Clone, Copy, Default)]
struct Partial {
    design: Option<SecondOrderDesign>,
    position_stiffness: Option<Matrix3<f64>>,
    velocity_damping: Option<Matrix3<f64>>,
    attitude_stiffness: Option<f64>,
    rate_damping: Option<Matrix3<f64>>,
    gyroscopic: Option<GyroscopicTerm>,
}

impl Partial {
    /// The gains `t` gives.
    fn of(t: &Tracking, src: &Source) -> Result<Self, ScenarioError> {
        let m = |v: &Option<At<Matrix3Value>>, key: &str, what: &str| {
            v.as_ref()
                .map(|v| positive_definite(src, v, &format!("tracking.{key}"), what, true))
                .transpose()
        };
        Ok(Partial {
            design: design(src, t.rise_time, t.damping_ratio.as_ref())?,
            position_stiffness: m(
                &t.position_stiffness,
                "position_stiffness",
                "K_r of (4.6) in 1/s²",
            )?,
            velocity_damping: m(
                &t.velocity_damping,
                "velocity_damping",
                "K_v of (4.6) in 1/s",
            )?,
            attitude_stiffness: t.attitude_stiffness.map(Positive::get),
            rate_damping: m(&t.rate_damping, "rate_damping", "K_ω of (4.7) in N m s")?,
            gyroscopic: t.gyroscopic.map(GyroscopicTerm::from),
        })
    }

    /// `self` over `base`: gains given here, then designed here, then `base`'s.
    fn over(&self, base: &Partial) -> Partial {
        let designed = self.design.map(|d| d.tracking_gains());
        Partial {
            design: base.design,
            position_stiffness: self
                .position_stiffness
                .or(designed.map(|g| g.position_stiffness))
                .or(base.position_stiffness),
            velocity_damping: self
                .velocity_damping
                .or(designed.map(|g| g.velocity_damping))
                .or(base.velocity_damping),
            attitude_stiffness: self
                .attitude_stiffness
                .or(designed.map(|g| g.attitude_stiffness))
                .or(base.attitude_stiffness),
            rate_damping: self
                .rate_damping
                .or(designed.map(|g| g.rate_damping))
                .or(base.rate_damping),
            gyroscopic: self.gyroscopic.or(base.gyroscopic),
        }
    }

    /// Every gain given or designed, else an error naming the first missing one.
    fn complete(
        &self,
        src: &Source,
        span: Range<usize>,
        agent: AgentId,
    ) -> Result<TrackingGains, ScenarioError> {
        let designed = self.design.map(|d| d.tracking_gains());
        let missing = |key: &str| {
            src.error(
                span.clone(),
                format!("missing tracking gain `{key}` for agent {agent}: give it in [vehicle.tracking] or in an override's tracking = {{ … }}, or give rise_time = seconds for the design of Sec. 4.2.3"),
            )
        };
        Ok(TrackingGains {
            position_stiffness: self
                .position_stiffness
                .or(designed.map(|g| g.position_stiffness))
                .ok_or_else(|| missing("position_stiffness"))?,
            velocity_damping: self
                .velocity_damping
                .or(designed.map(|g| g.velocity_damping))
                .ok_or_else(|| missing("velocity_damping"))?,
            attitude_stiffness: self
                .attitude_stiffness
                .or(designed.map(|g| g.attitude_stiffness))
                .ok_or_else(|| missing("attitude_stiffness"))?,
            rate_damping: self
                .rate_damping
                .or(designed.map(|g| g.rate_damping))
                .ok_or_else(|| missing("rate_damping"))?,
            gyroscopic: self.gyroscopic.unwrap_or_default(),
        })
    }
}
