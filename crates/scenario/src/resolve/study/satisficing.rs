//! `[study.satisficing]`: the two-robot spiral of Sec. 4.3.3.

use control::satisficing::{ClassK, ParameterLaw, RobustSelection};
use control::unicycle::SpiralFormation;

use super::{Rule, fixed_list, number, required};
use crate::error::{ScenarioError, Source};
use crate::raw::{RawNameOrNumber, RawSatisficing, S};
use crate::study_model::SatisficingStudy;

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
    let separation_m = number(
        src,
        r.separation.as_ref(),
        10.0,
        "separation",
        Rule::Positive,
        "the desired distance between the two robots in metres",
    )?;
    let omega0_rad = number(
        src,
        r.omega0.as_ref(),
        defaults::OMEGA0,
        "omega0",
        Rule::Finite,
        "the rotation ω₀ of the formation per unit of s, in radians",
    )?;
    let (s1, s2) = match &r.s_range {
        Some(v) => {
            let [a, b] = fixed_list::<2>(src, v, "s_range", "[s₁, s₂]")?;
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
    let f_upper = number(
        src,
        r.f_upper.as_ref(),
        0.2,
        "f_upper",
        Rule::Positive,
        "the bound F_U on the formation measure F",
    )?;
    let sigma = class_k(
        src,
        r.sigma.as_ref(),
        "sigma",
        "σ of the parameter law (4.30)",
    )?;
    let cost = class_k(
        src,
        r.cost.as_ref(),
        "cost",
        "σ_i of the state cost l_i = σ_i(V_i)",
    )?;
    let beta = number(
        src,
        r.beta.as_ref(),
        2.0,
        "beta",
        Rule::Positive,
        "the weight β_i of each robot in F (4.29)",
    )?;
    let v0 = number(
        src,
        r.v0.as_ref(),
        defaults::V0,
        "v0",
        Rule::Positive,
        "the nominal formation speed v₀ of (4.30) in m/s",
    )?;
    let delta = number(
        src,
        r.delta.as_ref(),
        defaults::DELTA,
        "delta",
        Rule::Positive,
        "the small constant δ of (4.30)",
    )?;
    let offset_m = number(
        src,
        r.offset.as_ref(),
        defaults::OFFSET,
        "offset",
        Rule::Positive,
        "the distance L of the controlled point ahead of the wheel axis, in metres",
    )?;
    let kappa = number(
        src,
        r.kappa.as_ref(),
        defaults::KAPPA,
        "kappa",
        Rule::Positive,
        "κ in b_i = b̲_i + κ (4.31)",
    )?;
    let nu_fraction = number(
        src,
        r.nu_fraction.as_ref(),
        defaults::NU_FRACTION,
        "nu_fraction",
        Rule::Fraction,
        "the length ‖ν_i‖ < 1 of the robust direction in (4.31)",
    )?;
    let weight = match &r.weight {
        Some(v) => {
            let w = fixed_list::<2>(src, v, "weight", "the diagonal [r₁, r₂] of R_i")?;
            if w.iter().any(|x| *x <= 0.0) {
                return Err(src.error(
                    v.span(),
                    format!("weight = {w:?}: R_i = diag(r₁, r₂) must be positive definite, expected r₁ > 0 and r₂ > 0"),
                ));
            }
            w
        }
        None => [1.0, 1.0],
    };
    let mut initial_errors_m = match &r.initial_errors {
        Some(v) => {
            let rows = v.get_ref();
            if rows.len() != 2 {
                return Err(src.error(
                    v.span(),
                    format!(
                        "initial_errors has {} rows: expected 2, one [dx, dy] per robot (m)",
                        rows.len()
                    ),
                ));
            }
            let e0 = fixed_list::<2>(src, &rows[0], "initial_errors", "[dx, dy] of robot 1 (m)")?;
            let e1 = fixed_list::<2>(src, &rows[1], "initial_errors", "[dx, dy] of robot 2 (m)")?;
            [e0, e1]
        }
        None => defaults::INITIAL_ERRORS,
    };
    let initial_headings_rad = match &r.initial_headings {
        Some(v) => fixed_list::<2>(
            src,
            v,
            "initial_headings",
            "the headings φ₁, φ₂ at t₀ (rad)",
        )?,
        None => defaults::INITIAL_HEADINGS,
    };
    let law = ParameterLaw {
        s1,
        s2,
        v0,
        delta,
        f_upper,
        sigma,
    };
    let mut study = SatisficingStudy {
        formation: SpiralFormation {
            separation_m,
            omega0_rad,
        },
        law,
        offset_m,
        beta,
        cost,
        selection: RobustSelection { kappa, nu_fraction },
        weight,
        initial_errors_m,
        initial_headings_rad,
    };
    if let Some(v) = &r.initial_measure {
        let target = required(
            src,
            v,
            "initial_measure",
            Rule::Positive,
            "the formation measure F(x(t₀), s(t₀)) the initial errors are scaled to",
        )?;
        let written = study.initial_measure();
        if written <= 0.0 {
            return Err(src.error(
                v.span(),
                "initial_measure scales initial_errors, but they are all zero: give the direction of each robot's error in initial_errors",
            ));
        }
        let scale = (target / written).sqrt();
        for e in initial_errors_m.iter_mut().flatten() {
            *e *= scale;
        }
        study.initial_errors_m = initial_errors_m;
    }
    Ok(study)
}

/// A class-𝒦 function: `"square"` (V²), `"identity"` (V) or a power `p > 0` (V^p); default
/// `"square"`, the text's choice.
fn class_k(
    src: &Source,
    v: Option<&S<RawNameOrNumber>>,
    key: &str,
    what: &str,
) -> Result<ClassK, ScenarioError> {
    let Some(v) = v else {
        return Ok(ClassK::Square);
    };
    match v.get_ref() {
        RawNameOrNumber::Name(n) if n == "square" => Ok(ClassK::Square),
        RawNameOrNumber::Name(n) if n == "identity" => Ok(ClassK::Identity),
        RawNameOrNumber::Number(p) if p.is_finite() && *p > 0.0 => Ok(ClassK::Power(*p)),
        RawNameOrNumber::Name(n) => Err(src.error(
            v.span(),
            format!("{key} = {n:?} is not a class-𝒦 function: expected \"square\" (V²), \"identity\" (V) or a power p > 0 (V^p), for {what}"),
        )),
        RawNameOrNumber::Number(p) => Err(src.error(
            v.span(),
            format!("{key} = {p} is not a class-𝒦 power: expected p > 0 (V^p), or \"square\" / \"identity\", for {what}"),
        )),
    }
}
