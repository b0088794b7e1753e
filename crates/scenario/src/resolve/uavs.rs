//! `[uavs]`: a fixed-wing UAV of Sec. 5.2 on every information-only agent, flown in trail on the
//! agents' consensus clock ξᵢ (`crate::uav_trail_model`).
//!
//! The information layer is `[consensus]`, which must then be the dynamic consensus (3.7) on a
//! scalar ξᵢ (p = 1) with a common input (normally `u = 1`): ξᵢ is agent i's copy of the
//! formation's path time. The limits, gains, autopilot constants and reference are those of
//! `[study.uav]`, checked by the same code; the reference must lie inside the envelope (5.5).

use control::uav::TrackingError;

use super::study::{reference, uav_params};
use crate::error::{ScenarioError, Source};
use crate::model::{Consensus, Scheme};
use crate::raw::{RawScenario, RawUavPlant, RawUavs, Rows, S};
use crate::study_model::UavPlant;
use crate::uav_trail_model::UavTrail;
use crate::value::Given;

/// Path time between consecutive UAVs (s) when `spacing` is not given.
pub(crate) const DEFAULT_SPACING_SECS: f64 = 5.0;

/// `[uavs]` needs `[consensus]`: refused, at `[uavs]`, in a scenario without it (checked before
/// the agent section is chosen, so that the error points at `[uavs]`).
pub(crate) fn require_consensus(raw: &RawScenario, src: &Source) -> Result<(), ScenarioError> {
    let (Some(uavs), None) = (&raw.uavs, &raw.consensus) else {
        return Ok(());
    };
    let other = match (&raw.vehicle, &raw.study) {
        (Some(_), _) => " (this one has [vehicle], whose spacecraft fly their own formation)",
        (None, Some(_)) => " (this one has [study], a single-process example)",
        (None, None) => "",
    };
    Err(src.error(
        uavs.span(),
        format!("[uavs] flies a UAV on every information-only agent, on the agent's consensus state ξᵢ as its clock, so it needs [consensus]{other}: add [consensus] with initial = [[0.0], …] (one entry per agent) and input = [\"1\"], or remove [uavs]"),
    ))
}

/// Resolves `[uavs]` for the `n` agents of `consensus`; `scenario` is the whole file, for the
/// keys of other sections that `[uavs]` constrains.
pub(crate) fn resolve(
    raw: &S<RawUavs>,
    scenario: &RawScenario,
    consensus: &Consensus,
    n: usize,
    src: &Source,
) -> Result<UavTrail, ScenarioError> {
    check_clock(scenario, consensus, src)?;
    let u = raw.get_ref();
    let params = uav_params(
        src,
        u.limits.as_ref(),
        u.controller.as_ref(),
        u.autopilot.as_ref(),
    )?;
    let plant = match u.plant.as_ref().map(|p| *p.get_ref()) {
        None | Some(RawUavPlant::Autopilot) => UavPlant::Autopilot,
        Some(RawUavPlant::Kinematic) => UavPlant::Kinematic,
    };
    let reference = reference(src, raw, u.reference.as_ref(), "uavs", &params.envelope())?;
    let spacing_secs = u.spacing.value_or(DEFAULT_SPACING_SECS);
    let initial_errors = match &u.initial_errors {
        Some(rows) => initial_errors(src, rows, n)?,
        None => vec![TrackingError::default(); n],
    };
    if let (UavPlant::Kinematic, Some(s)) = (plant, &u.initial_speed) {
        return Err(src.error(
            s.span(),
            "`initial_speed` is the autopilot plant's airspeed at t = 0; the kinematic plant (5.3) flies v^c exactly — remove it or set plant = \"autopilot\"",
        ));
    }
    let initial_speed = u.initial_speed.value_or(reference.trajectory.sample(0.0).v);
    Ok(UavTrail {
        params,
        plant,
        reference,
        spacing_secs,
        initial_errors,
        initial_speed,
    })
}

/// The information layer must be a clock: the continuous scheme (3.7) on a scalar ξᵢ with a
/// common input.
fn check_clock(
    scenario: &RawScenario,
    consensus: &Consensus,
    src: &Source,
) -> Result<(), ScenarioError> {
    let c = scenario.consensus.as_ref();
    let c_span = c.map_or(0..0, |c| c.span());
    if consensus.scheme == Scheme::Discrete {
        let span = c
            .and_then(|c| c.get_ref().scheme.as_ref().map(|s| s.span()))
            .unwrap_or(c_span);
        return Err(src.error(
            span,
            "scheme = \"discrete\" has no input, but the UAVs fly on ξᵢ as their formation clock, advanced by the common input of (3.7): use scheme = \"continuous\" with input = [\"1\"]",
        ));
    }
    let p = consensus.components();
    if p != 1 {
        let span = c
            .and_then(|c| c.get_ref().initial.as_ref().map(|i| i.span()))
            .unwrap_or(c_span);
        return Err(src.error(
            span,
            format!("initial has {p} components per agent, but the UAVs fly on ξᵢ as their formation clock: give one component per agent, e.g. initial = [[0.0], [0.0], …] (p = 1, the path time in seconds)"),
        ));
    }
    if consensus.input.is_none() {
        return Err(src.error(
            c_span,
            "[consensus] has no `input`, but the UAVs fly on ξᵢ as their formation clock and the clock must advance: add input = [\"1\"] (the common input u = 1 of (3.7): one second of path time per second)",
        ));
    }
    Ok(())
}

/// `initial_errors`: one `[x_e, y_e, ψ_e]` (5.6) per UAV.
fn initial_errors(
    src: &Source,
    v: &Rows<3>,
    n: usize,
) -> Result<Vec<TrackingError>, ScenarioError> {
    let rows = v.get_ref();
    if rows.len() != n {
        return Err(src.error(
            v.span(),
            format!(
                "initial_errors has {} row(s) but the topology has {n} agents: give one [x_e, y_e, ψ_e] per UAV",
                rows.len()
            ),
        ));
    }
    Ok(rows
        .iter()
        .map(|row| {
            let [x_e, y_e, heading_e] = row.get_ref().get();
            TrackingError {
                x_e,
                y_e,
                heading_e,
            }
        })
        .collect())
}
