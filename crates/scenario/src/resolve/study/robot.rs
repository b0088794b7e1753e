//! `[study.robot]`: saturated tracking control of a mobile robot, Sec. 5.3.

use control::robot::{ActuatorLimits, RobotParams};
use control::uav::{ClfGains, ReferenceMargins, SaturationGains, VelocityLimits};

use super::{Rule, check_used, control_period, initial_pose, name, noise, number, reference};
use crate::error::{ScenarioError, Source};
use crate::model::Run;
use crate::raw::{
    RawNumOrList, RawRobot, RawRobotCase, RawRobotGains, RawRobotLaw, RawRobotLimits,
    RawRobotPlant, S,
};
use crate::study_model::{RobotCase, RobotLaw, RobotPlant, RobotStudy};

/// Number of cases the table gives (four by default: both laws, kinematic and backstepping).
pub(super) fn case_count(raw: &RawRobot) -> usize {
    if raw.cases.is_empty() {
        4
    } else {
        raw.cases.len()
    }
}

/// Resolves `[study.robot]`; defaults are Table 5.2 with ε_ω1 = ε_ω2 = 0.75 rad/s.
pub(super) fn resolve(
    raw: &S<RawRobot>,
    run: &Run,
    src: &Source,
) -> Result<RobotStudy, ScenarioError> {
    let r = raw.get_ref();
    let table = RobotParams::table_5_2();
    let (mass_kg, inertia_kg_m2) = match &r.vehicle {
        Some(v) => {
            let v = v.get_ref();
            (
                number(
                    src,
                    v.mass.as_ref(),
                    table.mass_kg,
                    "mass",
                    Rule::Positive,
                    "the robot's mass m in kg (5.44)",
                )?,
                number(
                    src,
                    v.inertia.as_ref(),
                    table.inertia_kg_m2,
                    "inertia",
                    Rule::Positive,
                    "the robot's moment of inertia J in kg·m² (5.44)",
                )?,
            )
        }
        None => (table.mass_kg, table.inertia_kg_m2),
    };
    let (limits, margins, actuators) = limits(src, r.limits.as_ref(), &table)?;
    let (clf, gains, backstepping_gain) = controller(src, r.controller.as_ref(), &table)?;
    let params = RobotParams {
        mass_kg,
        inertia_kg_m2,
        limits,
        margins,
        clf,
        gains,
        actuators,
        backstepping_gain,
    };
    let reference = reference(
        src,
        raw,
        r.reference.as_ref(),
        "study.robot",
        &params.envelope(),
    )?;
    let initial = initial_pose(src, r.initial.as_ref())?;
    let initial_raw = r.initial.as_ref().map(|i| i.get_ref());
    let initial_speed = number(
        src,
        initial_raw.and_then(|i| i.speed.as_ref()),
        0.0,
        "speed",
        Rule::Finite,
        "the dynamic robot's speed v(0) in m/s",
    )?;
    let initial_turn_rate = number(
        src,
        initial_raw.and_then(|i| i.turn_rate.as_ref()),
        0.0,
        "turn_rate",
        Rule::Finite,
        "the dynamic robot's turn rate ω(0) in rad/s",
    )?;
    let cases = if r.cases.is_empty() {
        default_cases()
    } else {
        let mut cases: Vec<RobotCase> = Vec::with_capacity(r.cases.len());
        for c in &r.cases {
            let seen: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
            cases.push(case(src, c, &seen)?);
        }
        cases
    };
    let users: Vec<(bool, std::ops::Range<usize>)> = r
        .cases
        .iter()
        .zip(&cases)
        .map(|(c, m)| {
            let span = c
                .get_ref()
                .noise
                .as_ref()
                .map_or_else(|| c.span(), |v| v.span());
            (m.noise, span)
        })
        .collect();
    check_used(
        src,
        r.noise.as_ref().map(|t| t.span()),
        &users,
        "noise",
        "study.robot.noise",
    )?;
    Ok(RobotStudy {
        params,
        control_period_secs: control_period(src, r.control_period.as_ref(), run)?,
        settle_tolerance_m: number(
            src,
            r.settle_tolerance.as_ref(),
            0.05,
            "settle_tolerance",
            Rule::Positive,
            "the position error in metres under which a case counts as settled",
        )?,
        reference,
        initial,
        initial_speed,
        initial_turn_rate,
        noise: noise(src, r.noise.as_ref())?,
        cases,
    })
}

/// Both velocity laws on the kinematic robot, and both under nonsmooth backstepping.
fn default_cases() -> Vec<RobotCase> {
    let case = |name: &str, law, plant| RobotCase {
        name: name.to_string(),
        law,
        plant,
        noise: false,
    };
    vec![
        case("saturation", RobotLaw::Saturation, RobotPlant::Kinematic),
        case(
            "discontinuous",
            RobotLaw::Discontinuous,
            RobotPlant::Kinematic,
        ),
        case(
            "backstepping-saturation",
            RobotLaw::Saturation,
            RobotPlant::Backstepping,
        ),
        case(
            "backstepping-discontinuous",
            RobotLaw::Discontinuous,
            RobotPlant::Backstepping,
        ),
    ]
}

fn limits(
    src: &Source,
    raw: Option<&S<RawRobotLimits>>,
    table: &RobotParams,
) -> Result<(VelocityLimits, ReferenceMargins, ActuatorLimits), ScenarioError> {
    let Some(raw) = raw else {
        return Ok((table.limits, table.margins, table.actuators));
    };
    let l = raw.get_ref();
    let (t, m, a) = (&table.limits, &table.margins, &table.actuators);
    let v_min = number(
        src,
        l.v_min.as_ref(),
        t.v_min,
        "v_min",
        Rule::Positive,
        "the smallest speed v_min > 0 in m/s (5.45)",
    )?;
    let v_max = number(
        src,
        l.v_max.as_ref(),
        t.v_max,
        "v_max",
        Rule::Above(v_min),
        "the largest speed v_max > v_min in m/s (5.45)",
    )?;
    let omega_max = number(
        src,
        l.omega_max.as_ref(),
        t.omega_max,
        "omega_max",
        Rule::Positive,
        "the largest turn rate in rad/s (5.45)",
    )?;
    let margin =
        |v: Option<&S<f64>>, default, key, what| number(src, v, default, key, Rule::Positive, what);
    let margins = ReferenceMargins {
        eps_v_low: margin(
            l.eps_v1.as_ref(),
            m.eps_v_low,
            "eps_v1",
            "ε_v1 of (5.47): v_r ≥ v_min + ε_v1, in m/s",
        )?,
        eps_v_high: margin(
            l.eps_v2.as_ref(),
            m.eps_v_high,
            "eps_v2",
            "ε_v2 of (5.47): v_r ≤ v_max − ε_v2, in m/s",
        )?,
        eps_omega_low: margin(
            l.eps_omega1.as_ref(),
            m.eps_omega_low,
            "eps_omega1",
            "ε_ω1 of (5.47): ω_r ≥ −ω_max + ε_ω1, in rad/s",
        )?,
        eps_omega_high: margin(
            l.eps_omega2.as_ref(),
            m.eps_omega_high,
            "eps_omega2",
            "ε_ω2 of (5.47): ω_r ≤ ω_max − ε_ω2, in rad/s",
        )?,
    };
    if v_min + margins.eps_v_low > v_max - margins.eps_v_high {
        return Err(src.error(
            raw.span(),
            format!("the reference range (5.47) is empty: v_min + ε_v1 = {} > v_max − ε_v2 = {}; make the margins smaller", v_min + margins.eps_v_low, v_max - margins.eps_v_high),
        ));
    }
    if margins.eps_omega_low >= omega_max || margins.eps_omega_high >= omega_max {
        return Err(src.error(
            raw.span(),
            format!("the reference range (5.47) is empty: ε_ω1 = {} and ε_ω2 = {} must both be < ω_max = {omega_max}", margins.eps_omega_low, margins.eps_omega_high),
        ));
    }
    let actuators = ActuatorLimits {
        force_n: number(
            src,
            l.force_max.as_ref(),
            a.force_n,
            "force_max",
            Rule::Positive,
            "the largest force |F| in N",
        )?,
        torque_n_m: number(
            src,
            l.torque_max.as_ref(),
            a.torque_n_m,
            "torque_max",
            Rule::Positive,
            "the largest torque |τ| in N·m",
        )?,
    };
    Ok((
        VelocityLimits {
            v_min,
            v_max,
            omega_max,
        },
        margins,
        actuators,
    ))
}

fn controller(
    src: &Source,
    raw: Option<&S<RawRobotGains>>,
    table: &RobotParams,
) -> Result<(ClfGains, SaturationGains, [[f64; 2]; 2]), ScenarioError> {
    let Some(raw) = raw else {
        return Ok((table.clf, table.gains, table.backstepping_gain));
    };
    let g = raw.get_ref();
    let (c, s) = (&table.clf, &table.gains);
    let clf = ClfGains {
        m: number(
            src,
            g.lambda.as_ref(),
            c.m,
            "lambda",
            Rule::Positive,
            "λ > 0 of x̄₀ = λ x₀ + x₁/√(x₁² + x₂² + 1) (5.53)",
        )?,
        k1: number(
            src,
            g.k.as_ref(),
            c.k1,
            "k",
            Rule::Above(0.5),
            "k > 1/2 of the CLF V₀ (5.55)",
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
    };
    let gains = SaturationGains {
        eta_omega: number(
            src,
            g.eta_omega.as_ref(),
            s.eta_omega,
            "eta_omega",
            Rule::Positive,
            "the turn-rate gain η_ω of (5.59)",
        )?,
        eta_v: number(
            src,
            g.eta_v.as_ref(),
            s.eta_v,
            "eta_v",
            Rule::Positive,
            "the speed gain η_v of (5.58)",
        )?,
    };
    let k = match &g.backstepping_gain {
        None => table.backstepping_gain,
        Some(v) => {
            let diagonal = match v.get_ref() {
                RawNumOrList::Num(x) => [*x, *x],
                RawNumOrList::List(xs) if xs.len() == 2 => [*xs[0].get_ref(), *xs[1].get_ref()],
                RawNumOrList::List(xs) => {
                    return Err(src.error(
                        v.span(),
                        format!("backstepping_gain has {} entries: expected a number k (K = kI) or the diagonal [k_v, k_ω] of K in (5.61)", xs.len()),
                    ));
                }
            };
            if diagonal.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(src.error(
                    v.span(),
                    format!("backstepping_gain = {diagonal:?}: K of (5.61) must be positive definite, expected entries > 0"),
                ));
            }
            [[diagonal[0], 0.0], [0.0, diagonal[1]]]
        }
    };
    Ok((clf, gains, k))
}

fn case(src: &Source, raw: &S<RawRobotCase>, seen: &[String]) -> Result<RobotCase, ScenarioError> {
    let c = raw.get_ref();
    Ok(RobotCase {
        name: name(src, &c.name, seen, "case")?,
        law: match *c.law.get_ref() {
            RawRobotLaw::Saturation => RobotLaw::Saturation,
            RawRobotLaw::Discontinuous => RobotLaw::Discontinuous,
        },
        plant: match c.plant.as_ref().map(|p| *p.get_ref()) {
            None | Some(RawRobotPlant::Kinematic) => RobotPlant::Kinematic,
            Some(RawRobotPlant::Backstepping) => RobotPlant::Backstepping,
        },
        noise: c.noise.as_ref().is_some_and(|v| *v.get_ref()),
    })
}
