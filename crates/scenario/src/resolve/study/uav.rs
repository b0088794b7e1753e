//! `[study.uav]`: UAV trajectory tracking with velocity and heading-rate constraints, Sec. 5.2.4.

use control::disturbance::InputUncertainty;
use control::uav::{
    AutopilotConstants, ClfGains, KanayamaGains, ReferenceMargins, SaturationGains, UavParams,
    VelocityLimits,
};

use super::{
    Rule, check_used, control_period, fixed_list, initial_pose, name, noise, number, reference,
    required,
};
use crate::error::{ScenarioError, Source};
use crate::model::Run;
use crate::raw::{
    RawAutopilot, RawSweep, RawUav, RawUavCase, RawUavController, RawUavGains, RawUavLimits,
    RawUavPlant, S,
};
use crate::study_model::{KanayamaTuning, Sweep, UavCase, UavController, UavPlant, UavStudy};

/// The baseline's default natural frequency (rad/s) when none is given.
const DEFAULT_NATURAL_FREQUENCY: f64 = 0.5;

/// Number of cases the table gives (two by default: the saturation controller and the baseline).
pub(super) fn case_count(raw: &RawUav) -> usize {
    if raw.cases.is_empty() {
        2
    } else {
        raw.cases.len()
    }
}

/// Resolves `[study.uav]`; defaults are Table 5.1.
pub(super) fn resolve(raw: &S<RawUav>, run: &Run, src: &Source) -> Result<UavStudy, ScenarioError> {
    let u = raw.get_ref();
    let params = params(
        src,
        u.limits.as_ref(),
        u.controller.as_ref(),
        u.autopilot.as_ref(),
    )?;
    let envelope = params.envelope();
    let plant = match u.plant.as_ref().map(|p| *p.get_ref()) {
        None | Some(RawUavPlant::Autopilot) => UavPlant::Autopilot,
        Some(RawUavPlant::Kinematic) => UavPlant::Kinematic,
    };
    let reference = reference(src, raw, u.reference.as_ref(), "study.uav", &envelope)?;
    let initial = initial_pose(src, u.initial.as_ref())?;
    let start_speed = reference.trajectory.sample(0.0).v;
    let initial_speed = match u.initial.as_ref().map(|i| i.get_ref()) {
        Some(i) => {
            if let Some(t) = &i.turn_rate {
                return Err(src.error(
                    t.span(),
                    "`turn_rate` is the dynamic robot's ω(0); the UAV's heading rate is its command ω^c — remove it",
                ));
            }
            number(
                src,
                i.speed.as_ref(),
                start_speed,
                "speed",
                Rule::Positive,
                "the airspeed at t = 0 in m/s (autopilot plant)",
            )?
        }
        None => start_speed,
    };
    if let (UavPlant::Kinematic, Some(s)) = (
        plant,
        u.initial.as_ref().and_then(|i| i.get_ref().speed.as_ref()),
    ) {
        return Err(src.error(
            s.span(),
            "`speed` is the autopilot plant's airspeed at t = 0; the kinematic plant (5.3) flies v^c exactly — remove it or set plant = \"autopilot\"",
        ));
    }
    let noise = noise(src, u.noise.as_ref())?;
    let uncertainty = match &u.uncertainty {
        Some(t) => {
            let r = t.get_ref();
            Some(InputUncertainty {
                bound_u0: number(
                    src,
                    r.u0.as_ref(),
                    0.0,
                    "u0",
                    Rule::NonNegative,
                    "the bound on |Δu₀| in rad/s (Lemma 5.2.5)",
                )?,
                bound_u1: number(
                    src,
                    r.u1.as_ref(),
                    0.0,
                    "u1",
                    Rule::NonNegative,
                    "the bound on |Δu₁| in m/s (Lemma 5.2.5)",
                )?,
            })
        }
        None => None,
    };
    let nominal_speed = 0.5 * (envelope.v_low + envelope.v_high);
    let cases = if u.cases.is_empty() {
        default_cases(nominal_speed)
    } else {
        let mut cases: Vec<UavCase> = Vec::with_capacity(u.cases.len());
        for c in &u.cases {
            let seen: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
            cases.push(case(src, c, &seen, nominal_speed)?);
        }
        cases
    };
    let flag_span = |c: &S<RawUavCase>, f: fn(&RawUavCase) -> Option<&S<bool>>| {
        f(c.get_ref()).map_or_else(|| c.span(), |v| v.span())
    };
    let users: Vec<(bool, std::ops::Range<usize>)> = u
        .cases
        .iter()
        .zip(&cases)
        .map(|(c, m)| (m.noise, flag_span(c, |r| r.noise.as_ref())))
        .collect();
    check_used(
        src,
        u.noise.as_ref().map(|t| t.span()),
        &users,
        "noise",
        "study.uav.noise",
    )?;
    let users: Vec<(bool, std::ops::Range<usize>)> = u
        .cases
        .iter()
        .zip(&cases)
        .map(|(c, m)| (m.uncertainty, flag_span(c, |r| r.uncertainty.as_ref())))
        .collect();
    check_used(
        src,
        u.uncertainty.as_ref().map(|t| t.span()),
        &users,
        "uncertainty",
        "study.uav.uncertainty",
    )?;
    let mut sweeps: Vec<Sweep> = Vec::with_capacity(u.sweeps.len());
    for s in &u.sweeps {
        let seen: Vec<String> = sweeps.iter().map(|s| s.name.clone()).collect();
        sweeps.push(sweep(src, s, &seen)?);
    }
    Ok(UavStudy {
        params,
        plant,
        control_period_secs: control_period(src, u.control_period.as_ref(), run)?,
        settle_tolerance_m: number(
            src,
            u.settle_tolerance.as_ref(),
            1.0,
            "settle_tolerance",
            Rule::Positive,
            "the position error in metres under which a case counts as settled",
        )?,
        reference,
        initial,
        initial_speed,
        noise,
        uncertainty,
        cases,
        sweeps,
    })
}

/// Table 5.1 with the keys of the limits, controller and autopilot tables written over it
/// (`[study.uav.*]` and `[uavs.*]`): 𝒰₁ (5.4), the margins of (5.5), the CLF constants of
/// Theorem 5.2.2, the gains of Lemma 5.2.3 and the autopilot constants of (5.1).
pub(crate) fn params(
    src: &Source,
    limits_raw: Option<&S<RawUavLimits>>,
    controller: Option<&S<RawUavGains>>,
    autopilot_raw: Option<&S<RawAutopilot>>,
) -> Result<UavParams, ScenarioError> {
    let table = UavParams::table_5_1();
    let (limits, margins) = limits(src, limits_raw, &table)?;
    let (clf, gains) = gains(src, controller, &table)?;
    let autopilot = autopilot(src, autopilot_raw, &table.autopilot)?;
    Ok(UavParams {
        limits,
        margins,
        clf,
        gains,
        autopilot,
    })
}

/// The saturation controller and the clipped-Kanayama baseline.
fn default_cases(nominal_speed: f64) -> Vec<UavCase> {
    vec![
        UavCase {
            name: "saturation".to_string(),
            controller: UavController::Saturation,
            noise: false,
            uncertainty: false,
        },
        UavCase {
            name: "clipped-kanayama".to_string(),
            controller: UavController::ClippedKanayama(KanayamaTuning::CriticallyDamped {
                natural_frequency_rad_s: DEFAULT_NATURAL_FREQUENCY,
                nominal_speed,
            }),
            noise: false,
            uncertainty: false,
        },
    ]
}

fn limits(
    src: &Source,
    raw: Option<&S<RawUavLimits>>,
    table: &UavParams,
) -> Result<(VelocityLimits, ReferenceMargins), ScenarioError> {
    let Some(raw) = raw else {
        return Ok((table.limits, table.margins));
    };
    let l = raw.get_ref();
    let t = &table.limits;
    let v_min = number(
        src,
        l.v_min.as_ref(),
        t.v_min,
        "v_min",
        Rule::Positive,
        "the stall speed v_min > 0 in m/s (5.4)",
    )?;
    let v_max = number(
        src,
        l.v_max.as_ref(),
        t.v_max,
        "v_max",
        Rule::Above(v_min),
        "the largest speed v_max > v_min in m/s (5.4)",
    )?;
    let omega_max = number(
        src,
        l.omega_max.as_ref(),
        t.omega_max,
        "omega_max",
        Rule::Positive,
        "the largest heading rate in rad/s (5.4)",
    )?;
    let eps_v = number(
        src,
        l.eps_v.as_ref(),
        table.margins.eps_v_low,
        "eps_v",
        Rule::Positive,
        "the speed margin ε_v of (5.5) in m/s",
    )?;
    let eps_omega = number(
        src,
        l.eps_omega.as_ref(),
        table.margins.eps_omega_low,
        "eps_omega",
        Rule::Positive,
        "the heading-rate margin ε_ω of (5.5) in rad/s",
    )?;
    if v_min + eps_v > v_max - eps_v {
        return Err(src.error(
            raw.span(),
            format!("the reference range (5.5) is empty: v_min + ε_v = {} > v_max − ε_v = {}; make ε_v < (v_max − v_min)/2 = {}", v_min + eps_v, v_max - eps_v, (v_max - v_min) / 2.0),
        ));
    }
    if eps_omega >= omega_max {
        return Err(src.error(
            raw.span(),
            format!("the reference range (5.5) is empty: ε_ω = {eps_omega} ≥ ω_max = {omega_max}; make ε_ω < ω_max"),
        ));
    }
    Ok((
        VelocityLimits {
            v_min,
            v_max,
            omega_max,
        },
        ReferenceMargins::symmetric(eps_v, eps_omega),
    ))
}

fn gains(
    src: &Source,
    raw: Option<&S<RawUavGains>>,
    table: &UavParams,
) -> Result<(ClfGains, SaturationGains), ScenarioError> {
    let Some(raw) = raw else {
        return Ok((table.clf, table.gains));
    };
    let g = raw.get_ref();
    let (c, s) = (&table.clf, &table.gains);
    Ok((
        ClfGains {
            m: number(
                src,
                g.m.as_ref(),
                c.m,
                "m",
                Rule::Positive,
                "m > 0 of x̄₀ = m x₀ + x₁/π₁ (5.11)",
            )?,
            k1: number(
                src,
                g.k1.as_ref(),
                c.k1,
                "k1",
                Rule::Above(0.5),
                "k₁ > 1/2 of the CLF of Theorem 5.2.2",
            )?,
            gamma0: number(
                src,
                g.gamma0.as_ref(),
                c.gamma0,
                "gamma0",
                Rule::Positive,
                "γ₀ > 0 of W (5.14)",
            )?,
            gamma1: number(
                src,
                g.gamma1.as_ref(),
                c.gamma1,
                "gamma1",
                Rule::OpenUnit,
                "γ₁ ∈ (0, 1) of W (5.14)",
            )?,
            gamma2: number(
                src,
                g.gamma2.as_ref(),
                c.gamma2,
                "gamma2",
                Rule::OpenUnit,
                "γ₂ ∈ (0, 1) of W (5.14)",
            )?,
        },
        SaturationGains {
            eta_omega: number(
                src,
                g.eta_omega.as_ref(),
                s.eta_omega,
                "eta_omega",
                Rule::Positive,
                "the heading-channel gain η_ω (Table 5.1's η₀) of (5.34)",
            )?,
            eta_v: number(
                src,
                g.eta_v.as_ref(),
                s.eta_v,
                "eta_v",
                Rule::Positive,
                "the speed-channel gain η_v (Table 5.1's η₁) of (5.35)",
            )?,
        },
    ))
}

fn autopilot(
    src: &Source,
    raw: Option<&S<RawAutopilot>>,
    table: &AutopilotConstants,
) -> Result<AutopilotConstants, ScenarioError> {
    let Some(raw) = raw else { return Ok(*table) };
    let a = raw.get_ref();
    Ok(AutopilotConstants {
        alpha_psi: number(
            src,
            a.alpha_psi.as_ref(),
            table.alpha_psi,
            "alpha_psi",
            Rule::Positive,
            "the heading-hold constant α_ψ of (5.1) in 1/s",
        )?,
        alpha_v: number(
            src,
            a.alpha_v.as_ref(),
            table.alpha_v,
            "alpha_v",
            Rule::Positive,
            "the speed-hold constant α_v of (5.1) in 1/s",
        )?,
    })
}

fn case(
    src: &Source,
    raw: &S<RawUavCase>,
    seen: &[String],
    nominal_speed: f64,
) -> Result<UavCase, ScenarioError> {
    let c = raw.get_ref();
    let name = name(src, &c.name, seen, "case")?;
    let tuning_keys = [
        (
            "natural_frequency",
            c.natural_frequency.as_ref().map(|v| v.span()),
        ),
        ("nominal_speed", c.nominal_speed.as_ref().map(|v| v.span())),
        ("gains", c.gains.as_ref().map(|v| v.span())),
    ];
    let controller = match *c.controller.get_ref() {
        RawUavController::Saturation => {
            if let Some((key, Some(span))) = tuning_keys.iter().find(|(_, s)| s.is_some()) {
                return Err(src.error(
                    span.clone(),
                    format!("`{key}` tunes controller = \"clipped-kanayama\"; the saturation controller takes its gains from [study.uav.controller]"),
                ));
            }
            UavController::Saturation
        }
        RawUavController::ClippedKanayama => UavController::ClippedKanayama(match &c.gains {
            Some(g) => {
                if let Some((key, Some(span))) = tuning_keys[..2].iter().find(|(_, s)| s.is_some())
                {
                    return Err(src.error(
                        span.clone(),
                        format!("`{key}` and `gains` both tune the baseline: give gains = [K_x, K_y, K_ψ], or natural_frequency (with nominal_speed)"),
                    ));
                }
                let [k_x, k_y, k_heading] = fixed_list::<3>(
                    src,
                    g,
                    "gains",
                    "[K_x (1/s), K_y (1/m²), K_ψ (1/m)] of Kanayama's law",
                )?;
                if k_x <= 0.0 || k_y <= 0.0 || k_heading <= 0.0 {
                    return Err(src.error(
                        g.span(),
                        format!("gains = [{k_x}, {k_y}, {k_heading}]: Kanayama's law needs positive gains, expected K_x, K_y, K_ψ > 0"),
                    ));
                }
                KanayamaTuning::Gains(KanayamaGains {
                    k_x,
                    k_y,
                    k_heading,
                })
            }
            None => KanayamaTuning::CriticallyDamped {
                natural_frequency_rad_s: number(
                    src,
                    c.natural_frequency.as_ref(),
                    DEFAULT_NATURAL_FREQUENCY,
                    "natural_frequency",
                    Rule::Positive,
                    "the natural frequency ω_n of the baseline's critically damped linearisation, in rad/s",
                )?,
                nominal_speed: number(
                    src,
                    c.nominal_speed.as_ref(),
                    nominal_speed,
                    "nominal_speed",
                    Rule::Positive,
                    "the speed in m/s the baseline's gains are designed for",
                )?,
            },
        }),
    };
    Ok(UavCase {
        name,
        controller,
        noise: c.noise.as_ref().is_some_and(|v| *v.get_ref()),
        uncertainty: c.uncertainty.as_ref().is_some_and(|v| *v.get_ref()),
    })
}

fn sweep(src: &Source, raw: &S<RawSweep>, seen: &[String]) -> Result<Sweep, ScenarioError> {
    let s = raw.get_ref();
    let name = name(src, &s.name, seen, "sweep")?;
    let count = *s.count.get_ref();
    if !(1..=10_000).contains(&count) {
        return Err(src.error(
            s.count.span(),
            format!("count = {count}: expected the number of starting poses, 1…10000"),
        ));
    }
    let heading_rad = required(
        src,
        &s.heading,
        "heading",
        Rule::NonNegative,
        "the half-width of the heading interval in radians",
    )?;
    if heading_rad > std::f64::consts::PI {
        return Err(src.error(
            s.heading.span(),
            format!("heading = {heading_rad} rad is more than π: expected a half-width in [0, π]"),
        ));
    }
    Ok(Sweep {
        name,
        count: count as usize,
        position_m: required(
            src,
            &s.position,
            "position",
            Rule::NonNegative,
            "the half-width of the position box in metres",
        )?,
        heading_rad,
        claim: s.claim.as_ref().is_none_or(|v| *v.get_ref()),
    })
}
