//! `[study.uav]`: UAV trajectory tracking with velocity and heading-rate constraints, Sec. 5.2.4.

use control::disturbance::InputUncertainty;
use control::uav::{
    AutopilotConstants, ClfGains, KanayamaGains, ReferenceMargins, SaturationGains, UavParams,
    VelocityLimits,
};

use super::{check, check_used, control_period, initial_pose, name, noise, reference};
use crate::error::{ScenarioError, Source};
use crate::model::Run;
use crate::raw::{
    Positive, RawAutopilot, RawSweep, RawUav, RawUavCase, RawUavController, RawUavGains,
    RawUavLimits, RawUavPlant, S,
};
use crate::study_model::{KanayamaTuning, Sweep, UavCase, UavController, UavPlant, UavStudy};
use crate::value::Given;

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
    let initial_raw = u.initial.as_ref().map(|i| i.get_ref());
    if let Some(t) = initial_raw.and_then(|i| i.turn_rate.as_ref()) {
        return Err(src.error(
            t.span(),
            "`turn_rate` is the dynamic robot's ω(0); the UAV's heading rate is its command ω^c — remove it",
        ));
    }
    let initial_speed = match initial_raw.and_then(|i| i.speed.as_ref()) {
        Some(s) if plant == UavPlant::Kinematic => {
            return Err(src.error(
                s.span(),
                "`speed` is the autopilot plant's airspeed at t = 0; the kinematic plant (5.3) flies v^c exactly — remove it or set plant = \"autopilot\"",
            ));
        }
        Some(s) => check::rule::<Positive>(src, s)?.get(),
        None => reference.trajectory.sample(0.0).v,
    };
    let uncertainty = u.uncertainty.as_ref().map(|t| InputUncertainty {
        bound_u0: t.get_ref().u0.value_or(0.0),
        bound_u1: t.get_ref().u1.value_or(0.0),
    });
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
        settle_tolerance_m: u.settle_tolerance.value_or(1.0),
        reference,
        initial,
        initial_speed,
        noise: noise(u.noise.as_ref()),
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
    let (clf, gains) = gains(controller, &table);
    let autopilot = autopilot(autopilot_raw, &table.autopilot);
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
    let v_min = l.v_min.value_or(t.v_min);
    let v_max = match &l.v_max {
        Some(v) => check::above(src, v, "v_min", v_min)?,
        None => t.v_max,
    };
    let omega_max = l.omega_max.value_or(t.omega_max);
    let eps_v = l.eps_v.value_or(table.margins.eps_v_low);
    let eps_omega = l.eps_omega.value_or(table.margins.eps_omega_low);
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

fn gains(raw: Option<&S<RawUavGains>>, table: &UavParams) -> (ClfGains, SaturationGains) {
    let Some(raw) = raw else {
        return (table.clf, table.gains);
    };
    let g = raw.get_ref();
    let (c, s) = (&table.clf, &table.gains);
    (
        ClfGains {
            m: g.m.value_or(c.m),
            k1: g.k1.value_or(c.k1),
            gamma0: g.gamma0.value_or(c.gamma0),
            gamma1: g.gamma1.value_or(c.gamma1),
            gamma2: g.gamma2.value_or(c.gamma2),
        },
        SaturationGains {
            eta_omega: g.eta_omega.value_or(s.eta_omega),
            eta_v: g.eta_v.value_or(s.eta_v),
        },
    )
}

fn autopilot(raw: Option<&S<RawAutopilot>>, table: &AutopilotConstants) -> AutopilotConstants {
    let Some(raw) = raw else { return *table };
    let a = raw.get_ref();
    AutopilotConstants {
        alpha_psi: a.alpha_psi.value_or(table.alpha_psi),
        alpha_v: a.alpha_v.value_or(table.alpha_v),
    }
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
                let [k_x, k_y, k_heading] = g.get_ref().items().map(Positive::get);
                KanayamaTuning::Gains(KanayamaGains {
                    k_x,
                    k_y,
                    k_heading,
                })
            }
            None => KanayamaTuning::CriticallyDamped {
                natural_frequency_rad_s: c.natural_frequency.value_or(DEFAULT_NATURAL_FREQUENCY),
                nominal_speed: c.nominal_speed.value_or(nominal_speed),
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
    let heading_rad = s.heading.get_ref().get();
    if heading_rad > std::f64::consts::PI {
        return Err(src.error(
            s.heading.span(),
            format!("heading = {heading_rad} rad is more than π: expected a half-width in [0, π]"),
        ));
    }
    Ok(Sweep {
        name: name(src, &s.name, seen, "sweep")?,
        count: s.count.get_ref().get() as usize,
        position_m: s.position.get_ref().get(),
        heading_rad,
        claim: s.claim.as_ref().is_none_or(|v| *v.get_ref()),
    })
}
