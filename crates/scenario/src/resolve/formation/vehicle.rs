//! `[vehicle]`, `[vehicle.tracking]` and `[[vehicle.override]]`: each spacecraft's mass,
//! inertia, actuator limits (Sec. 4.2.4) and tracking gains of (4.6)/(4.7).

use std::ops::Range;

use control::formation::SecondOrderDesign;
use control::spacecraft::{GyroscopicTerm, SpacecraftParams, TrackingGains};
use nalgebra::{Matrix3, Vector3};

use super::super::check;
use super::values::{matrix3, number_or_vector3};
use crate::error::{ScenarioError, Source};
use crate::raw::{
    Finite, NonNegative, OneOrList, Positive, RawGyroscopic, RawMatrix3, RawTracking, RawVehicle, S,
};
use crate::value::Given;

/// Resolves the spacecraft of `[vehicle]` for `n` agents.
pub(crate) fn resolve(
    raw: &S<RawVehicle>,
    n: usize,
    src: &Source,
) -> Result<(Vec<SpacecraftParams>, Vec<TrackingGains>), ScenarioError> {
    let v = raw.get_ref();
    let mut overrides: Vec<Option<usize>> = vec![None; n];
    for (k, o) in v.overrides.iter().enumerate() {
        let agent = check::agent_id(src, &o.get_ref().agent, n, None)?;
        if let Some(_first) = overrides[agent.index()] {
            return Err(src.error(
                o.span(),
                format!("a second [[vehicle.override]] for agent {agent}: give each agent at most one override"),
            ));
        }
        overrides[agent.index()] = Some(k);
    }
    let base_tracking = v
        .tracking
        .as_ref()
        .map(|t| partial_tracking(t.get_ref(), src, "tracking"))
        .transpose()?
        .unwrap_or_default();
    let mut params = Vec::with_capacity(n);
    let mut gains = Vec::with_capacity(n);
    for (i, o) in overrides.iter().enumerate() {
        let o = o.map(|k| &v.overrides[k]);
        let here = o.map_or(raw.span(), |o| o.span());
        let ov = o.map(|o| o.get_ref());
        let a = wire::AgentId::from_index(i);
        let mass = match ov.and_then(|o| o.mass.as_ref()).or(v.mass.as_ref()) {
            Some(m) => m.get_ref().get(),
            None => {
                return Err(src.error(
                    here,
                    format!("missing key `mass` for agent {a}: give mass = kg in [vehicle] (for every agent) or in agent {a}'s [[vehicle.override]]"),
                ));
            }
        };
        let inertia = match ov.and_then(|o| o.inertia.as_ref()).or(v.inertia.as_ref()) {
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
            ov.and_then(|o| o.force_limit.as_ref())
                .or(v.force_limit.as_ref()),
            "force_limit",
            "a force limit in N per axis",
        )?;
        let torque_limit = limit(
            src,
            ov.and_then(|o| o.torque_limit.as_ref())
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
        let own = ov
            .and_then(|o| o.tracking.as_ref())
            .map(|t| partial_tracking(t.get_ref(), src, "tracking"))
            .transpose()?
            .unwrap_or_default();
        let tracking_span = ov
            .and_then(|o| o.tracking.as_ref().map(|t| t.span()))
            .or_else(|| v.tracking.as_ref().map(|t| t.span()))
            .unwrap_or(raw.span());
        gains.push(own.over(&base_tracking).complete(src, tracking_span, a)?);
    }
    Ok((params, gains))
}

/// A per-axis limit: a number for all three axes or `[x, y, z]`, each ≥ 0; absent = none.
fn limit(
    src: &Source,
    v: Option<&S<OneOrList<Finite>>>,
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

/// A symmetric matrix, positive definite (`strict`) or semi-definite.
pub(crate) fn positive_definite(
    src: &Source,
    v: &S<RawMatrix3>,
    key: &str,
    what: &str,
    strict: bool,
) -> Result<Matrix3<f64>, ScenarioError> {
    let m = matrix3(src, v, key, what)?;
    let scale = m.norm().max(1.0);
    if (m - m.transpose()).norm() > 1e-12 * scale {
        return Err(src.error(
            v.span(),
            format!("{key} is not symmetric: expected {what}, a symmetric matrix"),
        ));
    }
    let min = m.symmetric_eigenvalues().min();
    let (ok, kind) = if strict {
        (min > 0.0, "positive definite (every eigenvalue > 0)")
    } else {
        (
            min >= -1e-12 * scale,
            "positive semi-definite (every eigenvalue ≥ 0)",
        )
    };
    if ok {
        Ok(m)
    } else {
        Err(src.error(
            v.span(),
            format!(
                "{key} has the eigenvalue {}: expected {what}, {kind}",
                check::tidy(min)
            ),
        ))
    }
}

/// Tracking gains as written in one table; unset fields are inherited.
#[derive(Debug, Clone, Copy, Default)]
struct PartialTracking {
    design: Option<SecondOrderDesign>,
    position_stiffness: Option<Matrix3<f64>>,
    velocity_damping: Option<Matrix3<f64>>,
    attitude_stiffness: Option<f64>,
    rate_damping: Option<Matrix3<f64>>,
    gyroscopic: Option<GyroscopicTerm>,
}

/// The rise-time design of Sec. 4.2.3 from `rise_time` and `damping_ratio` (default 1).
pub(crate) fn design(
    src: &Source,
    rise_time: Option<&S<Positive>>,
    damping_ratio: Option<&S<NonNegative>>,
) -> Result<Option<SecondOrderDesign>, ScenarioError> {
    match (rise_time, damping_ratio) {
        (None, None) => Ok(None),
        (None, Some(z)) => Err(src.error(
            z.span(),
            "damping_ratio belongs to the rise-time design of Sec. 4.2.3: give rise_time = seconds too (or give the gains themselves)",
        )),
        (Some(t), z) => {
            let zeta = z.value_or(1.0);
            Ok(SecondOrderDesign::from_rise_time(t.get_ref().get(), zeta).ok())
        }
    }
}

fn partial_tracking(
    t: &RawTracking,
    src: &Source,
    table: &str,
) -> Result<PartialTracking, ScenarioError> {
    let m = |v: &Option<S<RawMatrix3>>, key: &str, what: &str| {
        v.as_ref()
            .map(|v| positive_definite(src, v, &format!("{table}.{key}"), what, true))
            .transpose()
    };
    Ok(PartialTracking {
        design: design(src, t.rise_time.as_ref(), t.damping_ratio.as_ref())?,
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
        attitude_stiffness: t.attitude_stiffness.value(),
        rate_damping: m(&t.rate_damping, "rate_damping", "K_ω of (4.7) in N m s")?,
        gyroscopic: t.gyroscopic.as_ref().map(|g| match g.get_ref() {
            RawGyroscopic::AsPrinted => GyroscopicTerm::AsPrinted,
            RawGyroscopic::Exact => GyroscopicTerm::Exact,
        }),
    })
}

impl PartialTracking {
    /// `self` over `base`: explicit gains here, then gains designed here, then `base`'s.
    fn over(&self, base: &PartialTracking) -> PartialTracking {
        let designed = self.design.map(|d| d.tracking_gains());
        PartialTracking {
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
        agent: wire::AgentId,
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
