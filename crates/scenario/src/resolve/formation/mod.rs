//! The vehicle agent section of Sec. 4.2: `[vehicle]` says what the agents are (spacecraft);
//! `[formation]`, `[[pattern]]`, `[sequencer]` and the formation keys of `[expect]` say what they
//! do. Resolved into a [`Formation`].

mod sequence;
mod structure;
mod values;
mod vehicle;

use crate::error::{ScenarioError, Source};
use crate::formation_model::{Formation, VehicleModel};
use crate::model::Run;
use crate::raw::{RawScenario, RawVehicle, RawVehicleModel, S};

/// The number of agents a formation implies: its number of place-holders.
pub(crate) fn agents_hint(raw: &RawScenario) -> Option<usize> {
    raw.formation.as_ref().and_then(structure::places_count)
}

/// Resolves the vehicle sections of `raw` for `n` agents.
pub(crate) fn resolve(
    vehicle: &S<RawVehicle>,
    raw: &RawScenario,
    n: usize,
    run: &Run,
    src: &Source,
) -> Result<Formation, ScenarioError> {
    let model = match vehicle.get_ref().model.as_ref().map(|m| *m.get_ref()) {
        Some(RawVehicleModel::Spacecraft) => VehicleModel::Spacecraft,
        None => {
            return Err(src.error(
                vehicle.span(),
                "missing key `model` in [vehicle]: say what the agents are, e.g. model = \"spacecraft\"",
            ));
        }
    };
    let Some(formation) = &raw.formation else {
        return Err(src.error(
            vehicle.span(),
            "a [vehicle] scenario needs a [formation] section: the place-holders r_iF^d, the initial conditions and [formation.gains]",
        ));
    };
    let (vehicles, tracking) = vehicle::resolve(vehicle, n, src)?;
    let s = structure::resolve(formation, n, src)?;
    let patterns = sequence::patterns(&raw.pattern, &s.initial[0], src)?;
    let sequencer = sequence::sequencer(raw.sequencer.as_ref(), patterns.len(), run, src)?;
    let expect = sequence::expect(raw.expect.as_ref(), patterns.len(), src)?;
    Ok(Formation {
        model,
        vehicles,
        tracking,
        places: s.places,
        initial: s.initial,
        position_errors: s.position_errors,
        attitude_errors: s.attitude_errors,
        gains: s.gains,
        patterns,
        sequencer,
        expect,
    })
}

/// Refuses the formation sections and keys in a scenario without `[vehicle]`.
pub(crate) fn reject_without_vehicle(raw: &RawScenario, src: &Source) -> Result<(), ScenarioError> {
    let orphan = raw
        .formation
        .as_ref()
        .map(|f| (f.span(), "[formation]"))
        .or_else(|| raw.pattern.first().map(|p| (p.span(), "[[pattern]]")))
        .or_else(|| raw.sequencer.as_ref().map(|s| (s.span(), "[sequencer]")));
    if let Some((span, what)) = orphan {
        return Err(src.error(
            span,
            format!("{what} belongs to a formation of vehicles: add [vehicle] model = \"spacecraft\", or remove it"),
        ));
    }
    if let Some(e) = &raw.expect {
        let e = e.get_ref();
        for (key, v) in [
            ("coordination_within", &e.coordination_within),
            ("tracking_within", &e.tracking_within),
        ] {
            if let Some(v) = v {
                return Err(src.error(
                    v.span(),
                    format!(
                        "{key} checks a formation of vehicles ([vehicle]); this scenario has none"
                    ),
                ));
            }
        }
        if let Some(v) = &e.patterns_completed {
            return Err(src.error(
                v.span(),
                "patterns_completed checks a formation of vehicles ([vehicle]); this scenario has none",
            ));
        }
    }
    Ok(())
}
