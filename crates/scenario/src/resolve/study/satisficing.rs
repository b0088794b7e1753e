//! `[study.satisficing]`: the two-robot spiral of Sec. 4.3.3.

use control::satisficing::{ClassK, ParameterLaw, RobustSelection};
use control::unicycle::{DistanceChange, DistanceChanges, MAX_DISTANCE_CHANGES, SpiralFormation};

use crate::error::{ScenarioError, Source};
use crate::raw::{NameOrNumber, NumberOr, Numbers, Positive, RawSatisficing, S};
use crate::study_model::SatisficingStudy;
use crate::value::Given;

/// Defaults of the constants the text does not state (documented in docs/SCENARIOS.md).
pub(crate) mod defaults {
    /// `ω₀` (rad per unit of s).
    pub const OMEGA0: f64 = 1.0;
    /// `v₀` (m/s).
    pub const V0: f64 = 0.5;
    /// `δ`.
    pub const DELTA: f64 = 0.01;
    /// `L` (m).
    pub const OFFSET: f64 = 0.2;
    /// `κ` in `b = b̲ + κ`: with the other defaults, s reaches s₂ after ≈ 263 s, the text's
    /// "about 261 seconds".
    pub const KAPPA: f64 = 0.13;
    /// `‖ν‖`.
    pub const NU_FRACTION: f64 = 0.5;
    /// Off-axis errors giving `F(t₀) = 0.1` (Fig. 4.11).
    pub const INITIAL_ERRORS: [[f64; 2]; 2] = [[0.2, 0.1], [-0.1, 0.2]];
    /// Headings at t₀: both robots roughly face +y, the virtual centre's direction of travel.
    pub const INITIAL_HEADINGS: [f64; 2] = [1.5, 1.6];
}

/// Resolves `[study.satisficing]`; every key has a default (the text's value where it states
/// one).
pub(super) fn resolve(
    raw: &S<RawSatisficing>,
    src: &Source,
) -> Result<SatisficingStudy, ScenarioError> {
    let r = raw.get_ref();
    let (s1, s2) = match &r.s_range {
        Some(v) => {
            let [a, b] = v.get_ref().get();
            if a >= b {
                return Err(src.error(
                    v.span(),
                    format!("s_range = [{a}, {b}] is empty: expected [s₁, s₂] with s₁ < s₂"),
                ));
            }
            (a, b)
        }
        None => (0.0, 5.0),
    };
    let law = ParameterLaw {
        s1,
        s2,
        v0: r.v0.value_or(defaults::V0),
        delta: r.delta.value_or(defaults::DELTA),
        f_upper: r.f_upper.value_or(0.2),
        sigma: class_k(
            src,
            r.sigma.as_ref(),
            "sigma",
            "σ of the parameter law (4.30)",
        )?,
    };
    let mut study = SatisficingStudy {
        formation: SpiralFormation {
            separation_m: r.separation.value_or(10.0),
            omega0_rad: r.omega0.value_or(defaults::OMEGA0),
            changes: distance_changes(src, r.distance_changes.as_ref())?,
        },
        law,
        offset_m: r.offset.value_or(defaults::OFFSET),
        beta: r.beta.value_or(2.0),
        cost: class_k(
            src,
            r.cost.as_ref(),
            "cost",
            "σ_i of the state cost l_i = σ_i(V_i)",
        )?,
        selection: RobustSelection {
            kappa: r.kappa.value_or(defaults::KAPPA),
            nu_fraction: r.nu_fraction.value_or(defaults::NU_FRACTION),
        },
        weight: r
            .weight
            .as_ref()
            .map_or([1.0, 1.0], |w| w.get_ref().items().map(Positive::get)),
        initial_errors_m: r
            .initial_errors
            .as_ref()
            .map_or(defaults::INITIAL_ERRORS, |e| {
                e.get_ref().items().map(|row| row.get())
            }),
        initial_headings_rad: r
            .initial_headings
            .as_ref()
            .map_or(defaults::INITIAL_HEADINGS, |h| h.get_ref().get()),
        noise: super::noise(r.noise.as_ref()),
    };
    if let Some(v) = &r.initial_measure {
        let written = study.initial_measure();
        if written <= 0.0 {
            return Err(src.error(
                v.span(),
                "initial_measure scales initial_errors, but they are all zero: give the direction of each robot's error in initial_errors",
            ));
        }
        let scale = (v.get_ref().get() / written).sqrt();
        for e in study.initial_errors_m.iter_mut().flatten() {
            *e *= scale;
        }
    }
    Ok(study)
}

/// `distance_changes = [[from_s, until_s, to_m], …]`: the desired distance commanded to vary
/// along the maneuver (Sec. 4.3.3's hardware test, Fig. 4.16).
fn distance_changes(
    src: &Source,
    raw: Option<&S<Vec<S<Numbers<3>>>>>,
) -> Result<DistanceChanges, ScenarioError> {
    let Some(list) = raw else {
        return Ok(DistanceChanges::NONE);
    };
    if list.get_ref().len() > MAX_DISTANCE_CHANGES {
        return Err(src.error(
            list.span(),
            format!(
                "distance_changes has {} rows: at most {MAX_DISTANCE_CHANGES}",
                list.get_ref().len()
            ),
        ));
    }
    let mut changes: Vec<DistanceChange> = Vec::new();
    for (k, row) in list.get_ref().iter().enumerate() {
        let [from_s, until_s, to_m] = row.get_ref().get();
        let why = if from_s >= until_s {
            Some(format!(
                "starts at s = {from_s} but ends at s = {until_s}: expected [from_s, until_s, to_m] with from_s < until_s"
            ))
        } else if to_m <= 0.0 {
            Some(format!(
                "commands a distance of {to_m} m: expected to_m > 0"
            ))
        } else {
            changes.last().filter(|p| from_s < p.until_s).map(|prev| {
                format!(
                    "starts at s = {from_s}, before change {k} ends at s = {}: list the changes in order, not overlapping",
                    prev.until_s
                )
            })
        };
        if let Some(why) = why {
            return Err(src.error(row.span(), format!("distance change {} {why}", k + 1)));
        }
        changes.push(DistanceChange {
            from_s,
            until_s,
            to_m,
        });
    }
    // Invariant: the checks above are those of `DistanceChanges::new`.
    DistanceChanges::new(&changes)
        .ok_or_else(|| src.error(list.span(), "distance_changes are not valid"))
}

/// A class-𝒦 function: `"square"` (V²), `"identity"` (V) or a power `p > 0` (V^p); default
/// `"square"`, the text's choice.
fn class_k(
    src: &Source,
    v: Option<&S<NameOrNumber>>,
    key: &str,
    what: &str,
) -> Result<ClassK, ScenarioError> {
    let Some(v) = v else {
        return Ok(ClassK::Square);
    };
    match v.get_ref() {
        NumberOr::Other(n) if n == "square" => Ok(ClassK::Square),
        NumberOr::Other(n) if n == "identity" => Ok(ClassK::Identity),
        NumberOr::Number(p) => Ok(ClassK::Power(p.get())),
        NumberOr::Other(n) => Err(src.error(
            v.span(),
            format!("{key} = {n:?} is not a class-𝒦 function: expected \"square\" (V²), \"identity\" (V) or a power p > 0 (V^p), for {what}"),
        )),
    }
}
