//! `[study.robot]`: saturated tracking control of a mobile robot, Sec. 5.3.

use control::robot::{ActuatorLimits, RobotParams, WheelLoop};
use control::uav::{ClfGains, ReferenceMargins, SaturationGains, VelocityLimits};

use super::{check, check_used, control_period, initial_pose, name, noise, reference};
use crate::error::{ScenarioError, Source};
use crate::model::Run;
use crate::raw::{
    OneOrList, RawRobot, RawRobotCase, RawRobotGains, RawRobotLaw, RawRobotLimits, RawRobotPlant,
    RawWheels, S,
};
use crate::study_model::{RobotCase, RobotLaw, RobotPlant, RobotStudy};
use crate::value::Given;

/// Number of cases the table gives (four by default: both laws, kinematic and backstepping).
pub(super) fn case_count(raw: &RawRobot) -> usize {
    if raw.cases.is_empty() {
        4
    } else {
        raw.cases.len()
    }
}

/// Per case: whether its resolved form uses a study-wide table, and where to point — the
/// case's own key (`key`), else the case.
fn case_users(
    raw: &[S<RawRobotCase>],
    resolved: &[RobotCase],
    key: impl Fn(&RawRobotCase) -> Option<std::ops::Range<usize>>,
    uses: impl Fn(&RobotCase) -> bool,
) -> Vec<(bool, std::ops::Range<usize>)> {
    raw.iter()
        .zip(resolved)
        .map(|(c, m)| (uses(m), key(c.get_ref()).unwrap_or_else(|| c.span())))
        .collect()
}

/// Resolves `[study.robot]`; defaults are Table 5.2 with ε_ω1 = ε_ω2 = 0.75 rad/s.
pub(super) fn resolve(
    raw: &S<RawRobot>,
    run: &Run,
    src: &Source,
) -> Result<RobotStudy, ScenarioError> {
    let r = raw.get_ref();
    let table = RobotParams::table_5_2();
    let vehicle = r.vehicle.as_ref().map(|v| v.get_ref());
    let mass_kg = vehicle
        .and_then(|v| v.mass.value())
        .unwrap_or(table.mass_kg);
    let inertia_kg_m2 = vehicle
        .and_then(|v| v.inertia.value())
        .unwrap_or(table.inertia_kg_m2);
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
    let initial_speed = initial_raw.and_then(|i| i.speed.value()).unwrap_or(0.0);
    let initial_turn_rate = initial_raw.and_then(|i| i.turn_rate.value()).unwrap_or(0.0);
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
    let users = case_users(
        &r.cases,
        &cases,
        |c| c.noise.as_ref().map(S::span),
        |m| m.noise,
    );
    check_used(
        src,
        r.noise.as_ref().map(|t| t.span()),
        &users,
        "noise",
        "study.robot.noise",
    )?;
    let wheel_users = case_users(
        &r.cases,
        &cases,
        |c| c.plant.as_ref().map(S::span),
        |m| m.plant == RobotPlant::Wheels,
    );
    if let (Some(table), false) = (&r.wheels, wheel_users.iter().any(|(used, _)| *used)) {
        return Err(src.error(
            table.span(),
            "[study.robot.wheels] is given but no case uses it: set plant = \"wheels\" on the cases that should drive their robot through the wheel loop, or remove the table",
        ));
    }
    let wheels = wheel_users
        .iter()
        .any(|(used, _)| *used)
        .then(|| wheel_loop(r.wheels.as_ref()));
    Ok(RobotStudy {
        params,
        control_period_secs: control_period(src, r.control_period.as_ref(), run)?,
        settle_tolerance_m: r.settle_tolerance.value_or(0.05),
        reference,
        initial,
        initial_speed,
        initial_turn_rate,
        noise: noise(r.noise.as_ref()),
        wheels,
        cases,
    })
}

/// The wheel loop of Fig. 5.11 used when `[study.robot.wheels]` leaves a key out. The text
/// gives no number: a 0.3 m track, 20 V per m/s of rim speed, a 50 ms motor, PI gains placing
/// both closed-loop poles of each wheel at 20 rad/s (k_p = 1, k_i = 20 /s; τ_m s² + (1 + k_p)s
/// + k_i), a small k_d = 0.001 s, and a 12 V supply — all the project's choice.
pub const DEFAULT_WHEELS: WheelLoop = WheelLoop {
    track_width_m: 0.3,
    volts_per_mps: 20.0,
    time_constant_s: 0.05,
    kp: 1.0,
    ki: 20.0,
    kd: 0.001,
    voltage_limit_v: 12.0,
};

fn wheel_loop(raw: Option<&S<RawWheels>>) -> WheelLoop {
    let d = DEFAULT_WHEELS;
    let Some(w) = raw.map(|w| w.get_ref()) else {
        return d;
    };
    WheelLoop {
        track_width_m: w.track_width.value_or(d.track_width_m),
        volts_per_mps: w.volts_per_speed.value_or(d.volts_per_mps),
        time_constant_s: w.time_constant.value_or(d.time_constant_s),
        kp: w.kp.value_or(d.kp),
        ki: w.ki.value_or(d.ki),
        kd: w.kd.value_or(d.kd),
        voltage_limit_v: w.voltage_limit.value_or(d.voltage_limit_v),
    }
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
    let v_min = l.v_min.value_or(t.v_min);
    let v_max = match &l.v_max {
        Some(v) => check::above(src, v, "v_min", v_min)?,
        None => t.v_max,
    };
    let omega_max = l.omega_max.value_or(t.omega_max);
    let margins = ReferenceMargins {
        eps_v_low: l.eps_v1.value_or(m.eps_v_low),
        eps_v_high: l.eps_v2.value_or(m.eps_v_high),
        eps_omega_low: l.eps_omega1.value_or(m.eps_omega_low),
        eps_omega_high: l.eps_omega2.value_or(m.eps_omega_high),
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
        force_n: l.force_max.value_or(a.force_n),
        torque_n_m: l.torque_max.value_or(a.torque_n_m),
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
        m: g.lambda.value_or(c.m),
        k1: g.k.value_or(c.k1),
        gamma0: g.gamma0.value_or(c.gamma0),
        gamma1: g.gamma1.value_or(c.gamma1),
        gamma2: g.gamma2.value_or(c.gamma2),
    };
    let gains = SaturationGains {
        eta_omega: g.eta_omega.value_or(s.eta_omega),
        eta_v: g.eta_v.value_or(s.eta_v),
    };
    let k = match &g.backstepping_gain {
        None => table.backstepping_gain,
        Some(v) => {
            let [k_v, k_omega] = match v.get_ref() {
                OneOrList::One(k) => [k.get(), k.get()],
                OneOrList::List(ks) if ks.len() == 2 => {
                    [ks[0].get_ref().get(), ks[1].get_ref().get()]
                }
                OneOrList::List(ks) => {
                    return Err(src.error(
                        v.span(),
                        format!("backstepping_gain has {} entries: expected a number k (K = kI) or the diagonal [k_v, k_ω] of K in (5.61)", ks.len()),
                    ));
                }
            };
            [[k_v, 0.0], [0.0, k_omega]]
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
            Some(RawRobotPlant::Wheels) => RobotPlant::Wheels,
            Some(RawRobotPlant::Backstepping) => RobotPlant::Backstepping,
        },
        noise: c.noise.as_ref().is_some_and(|v| *v.get_ref()),
    })
}
