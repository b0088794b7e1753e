//! `[study]` and `[uavs]` in the file's structs, every default filled in.

use control::disturbance::PoseNoise;
use control::satisficing::ClassK;
use control::trajectory::TurnRadius;
use control::uav::UavParams;

use super::{finite_list, given, list, spanned};
use crate::raw::{
    AboveHalf, Finite, Fixed, Fraction, NameOrNumber, NonNegative, NumberOr, Numbers, OneOrList,
    OpenUnit, Positive, RawAutopilot, RawNoise, RawReference, RawRobot, RawRobotCase,
    RawRobotGains, RawRobotLaw, RawRobotLimits, RawRobotPlant, RawRobotVehicle, RawSatisficing,
    RawStudy, RawStudyInitial, RawSweep, RawUav, RawUavCase, RawUavController, RawUavGains,
    RawUavLimits, RawUavPlant, RawUavs, RawUncertainty, RawWheels, S, WholeNumber,
};
use crate::study_model::{
    InitialPose, KanayamaTuning, PathSpec, ReferencePath, RobotLaw, RobotPlant, RobotStudy,
    SatisficingStudy, Study, StudyKind, UavController, UavPlant, UavStudy,
};
use crate::uav_trail_model::UavTrail;

/// `[study]` and its example table.
pub(super) fn write(study: &Study) -> RawStudy {
    let mut raw = RawStudy {
        expect_claims: given(study.expect_claims),
        not_held: (!study.not_held.is_empty()).then(|| list(study.not_held.iter().cloned())),
        ..Default::default()
    };
    match &study.kind {
        StudyKind::Satisficing(s) => raw.satisficing = given(satisficing(s)),
        StudyKind::Uav(u) => raw.uav = given(uav(u)),
        StudyKind::Robot(r) => raw.robot = given(robot(r)),
    }
    raw
}

fn positive(x: f64) -> Option<S<Positive>> {
    given(Positive::resolved(x))
}

fn non_negative(x: f64) -> Option<S<NonNegative>> {
    given(NonNegative::resolved(x))
}

fn numbers<const N: usize>(xs: [f64; N]) -> Option<S<Numbers<N>>> {
    given(Numbers::of(xs))
}

fn satisficing(s: &SatisficingStudy) -> RawSatisficing {
    let class_k = |k: ClassK| -> Option<S<NameOrNumber>> {
        given(match k {
            ClassK::Square => NumberOr::Other("square".to_string()),
            ClassK::Identity => NumberOr::Other("identity".to_string()),
            ClassK::Power(p) => NumberOr::Number(Positive::resolved(p)),
        })
    };
    RawSatisficing {
        separation: positive(s.formation.separation_m),
        omega0: given(Finite::resolved(s.formation.omega0_rad)),
        s_range: numbers([s.law.s1, s.law.s2]),
        f_upper: positive(s.law.f_upper),
        sigma: class_k(s.law.sigma),
        cost: class_k(s.cost),
        beta: positive(s.beta),
        v0: positive(s.law.v0),
        delta: positive(s.law.delta),
        offset: positive(s.offset_m),
        kappa: positive(s.selection.kappa),
        nu_fraction: given(Fraction::resolved(s.selection.nu_fraction)),
        weight: given(Fixed::resolved(s.weight.map(Positive::resolved))),
        initial_errors: given(Fixed::resolved(s.initial_errors_m.map(Numbers::of))),
        initial_headings: numbers(s.initial_headings_rad),
        distance_changes: (!s.formation.changes.as_slice().is_empty()).then(|| {
            list(
                s.formation
                    .changes
                    .as_slice()
                    .iter()
                    .map(|c| Numbers::of([c.from_s, c.until_s, c.to_m])),
            )
        }),
        noise: s.noise.as_ref().map(noise),
        ..Default::default()
    }
}

fn uav(u: &UavStudy) -> RawUav {
    let (limits, controller, autopilot) = uav_params(&u.params);
    let mut initial = initial(&u.initial);
    // The kinematic plant (5.3) flies the command exactly: it has no airspeed state.
    if u.plant == UavPlant::Autopilot {
        initial.speed = given(Finite::resolved(u.initial_speed));
    }
    let cases = u.cases.iter().map(|c| {
        let (controller, tuning) = match c.controller {
            UavController::Saturation => (RawUavController::Saturation, None),
            UavController::ClippedKanayama(t) => (RawUavController::ClippedKanayama, Some(t)),
        };
        let (natural_frequency, nominal_speed, gains) = match tuning {
            None => (None, None, None),
            Some(KanayamaTuning::CriticallyDamped {
                natural_frequency_rad_s,
                nominal_speed,
            }) => (
                positive(natural_frequency_rad_s),
                positive(nominal_speed),
                None,
            ),
            Some(KanayamaTuning::Gains(g)) => {
                let gains = [g.k_x, g.k_y, g.k_heading].map(Positive::resolved);
                (None, None, given(Fixed::resolved(gains)))
            }
        };
        spanned(RawUavCase {
            name: spanned(c.name.clone()),
            controller: spanned(controller),
            natural_frequency,
            nominal_speed,
            gains,
            noise: given(c.noise),
            uncertainty: given(c.uncertainty),
        })
    });
    let sweeps = u.sweeps.iter().map(|s| {
        spanned(RawSweep {
            name: spanned(s.name.clone()),
            count: spanned(WholeNumber::resolved(s.count)),
            position: spanned(NonNegative::resolved(s.position_m)),
            heading: spanned(NonNegative::resolved(s.heading_rad)),
            claim: given(s.claim),
        })
    });
    RawUav {
        plant: given(plant(u.plant)),
        control_period: positive(u.control_period_secs),
        settle_tolerance: positive(u.settle_tolerance_m),
        limits: given(limits),
        controller: given(controller),
        autopilot: given(autopilot),
        reference: given(reference(&u.reference)),
        initial: given(initial),
        noise: u.noise.as_ref().map(noise),
        uncertainty: u.uncertainty.as_ref().map(|d| {
            spanned(RawUncertainty {
                u0: non_negative(d.bound_u0),
                u1: non_negative(d.bound_u1),
            })
        }),
        cases: cases.collect(),
        sweeps: sweeps.collect(),
    }
}

fn plant(p: UavPlant) -> RawUavPlant {
    match p {
        UavPlant::Kinematic => RawUavPlant::Kinematic,
        UavPlant::Autopilot => RawUavPlant::Autopilot,
    }
}

/// The limits, controller and autopilot tables of a UAV (Table 5.1's keys).
fn uav_params(p: &UavParams) -> (RawUavLimits, RawUavGains, RawAutopilot) {
    let limits = RawUavLimits {
        v_min: positive(p.limits.v_min),
        v_max: given(Finite::resolved(p.limits.v_max)),
        omega_max: positive(p.limits.omega_max),
        eps_v: positive(p.margins.eps_v_low),
        eps_omega: positive(p.margins.eps_omega_low),
    };
    let controller = RawUavGains {
        m: positive(p.clf.m),
        k1: given(AboveHalf::resolved(p.clf.k1)),
        gamma0: positive(p.clf.gamma0),
        gamma1: given(OpenUnit::resolved(p.clf.gamma1)),
        gamma2: given(OpenUnit::resolved(p.clf.gamma2)),
        eta_omega: positive(p.gains.eta_omega),
        eta_v: positive(p.gains.eta_v),
    };
    let autopilot = RawAutopilot {
        alpha_psi: positive(p.autopilot.alpha_psi),
        alpha_v: positive(p.autopilot.alpha_v),
    };
    (limits, controller, autopilot)
}

fn robot(r: &RobotStudy) -> RawRobot {
    let p = &r.params;
    let mut initial = initial(&r.initial);
    initial.speed = given(Finite::resolved(r.initial_speed));
    initial.turn_rate = given(Finite::resolved(r.initial_turn_rate));
    let k = &p.backstepping_gain;
    let cases = r.cases.iter().map(|c| {
        spanned(RawRobotCase {
            name: spanned(c.name.clone()),
            law: spanned(match c.law {
                RobotLaw::Saturation => RawRobotLaw::Saturation,
                RobotLaw::Discontinuous => RawRobotLaw::Discontinuous,
            }),
            plant: given(match c.plant {
                RobotPlant::Kinematic => RawRobotPlant::Kinematic,
                RobotPlant::Wheels => RawRobotPlant::Wheels,
                RobotPlant::Backstepping => RawRobotPlant::Backstepping,
            }),
            noise: given(c.noise),
        })
    });
    RawRobot {
        control_period: positive(r.control_period_secs),
        settle_tolerance: positive(r.settle_tolerance_m),
        vehicle: given(RawRobotVehicle {
            mass: positive(p.mass_kg),
            inertia: positive(p.inertia_kg_m2),
        }),
        limits: given(RawRobotLimits {
            v_min: positive(p.limits.v_min),
            v_max: given(Finite::resolved(p.limits.v_max)),
            omega_max: positive(p.limits.omega_max),
            eps_v1: positive(p.margins.eps_v_low),
            eps_v2: positive(p.margins.eps_v_high),
            eps_omega1: positive(p.margins.eps_omega_low),
            eps_omega2: positive(p.margins.eps_omega_high),
            force_max: positive(p.actuators.force_n),
            torque_max: positive(p.actuators.torque_n_m),
        }),
        controller: given(RawRobotGains {
            lambda: positive(p.clf.m),
            k: given(AboveHalf::resolved(p.clf.k1)),
            gamma0: positive(p.clf.gamma0),
            gamma1: given(OpenUnit::resolved(p.clf.gamma1)),
            gamma2: given(OpenUnit::resolved(p.clf.gamma2)),
            eta_omega: positive(p.gains.eta_omega),
            eta_v: positive(p.gains.eta_v),
            backstepping_gain: given(OneOrList::List(
                list([k[0][0], k[1][1]].map(Positive::resolved)).into_inner(),
            )),
        }),
        reference: given(reference(&r.reference)),
        initial: given(initial),
        noise: r.noise.as_ref().map(noise),
        wheels: r.wheels.map(|w| {
            spanned(RawWheels {
                track_width: positive(w.track_width_m),
                volts_per_speed: positive(w.volts_per_mps),
                time_constant: positive(w.time_constant_s),
                kp: non_negative(w.kp),
                ki: non_negative(w.ki),
                kd: non_negative(w.kd),
                voltage_limit: positive(w.voltage_limit_v),
            })
        }),
        cases: cases.collect(),
    }
}

/// A reference in the form it was written (waypoints or pieces), with its threats.
fn reference(r: &ReferencePath) -> RawReference {
    let rows2 = |points: &[[f64; 2]]| list(points.iter().map(|&p| Numbers::of(p)));
    let mut raw = RawReference {
        threats: (!r.threats.is_empty()).then(|| rows2(&r.threats)),
        ..Default::default()
    };
    match &r.spec {
        PathSpec::Waypoints(plan) => {
            raw.waypoints = Some(rows2(&plan.waypoints));
            raw.speeds = given(OneOrList::List(finite_list(&plan.leg_speeds).into_inner()));
            raw.turn_radius = given(match plan.turn_radius {
                TurnRadius::FromLimits => NumberOr::Other("tightest".to_string()),
                TurnRadius::Fixed { radius_m } => NumberOr::Number(Positive::resolved(radius_m)),
            });
        }
        PathSpec::Pieces { start, pieces } => {
            raw.start = numbers([start.x, start.y, start.heading]);
            raw.pieces = Some(list(pieces.iter().map(|&p| Numbers::of(p))));
        }
    }
    raw
}

/// The pose or error at t = 0 (the speed keys are the caller's).
fn initial(i: &InitialPose) -> RawStudyInitial {
    let (pose, error) = match i {
        InitialPose::Pose(p) => (numbers([p.x, p.y, p.heading]), None),
        InitialPose::Error(e) => (None, numbers([e.x_e, e.y_e, e.heading_e])),
    };
    RawStudyInitial {
        pose,
        error,
        ..Default::default()
    }
}

fn noise(n: &PoseNoise) -> S<RawNoise> {
    spanned(RawNoise {
        position: non_negative(n.position_std_m),
        heading: non_negative(n.heading_std_rad),
    })
}

/// `[uavs]` and its limits, controller, autopilot and reference tables.
pub(super) fn uavs(u: &UavTrail) -> RawUavs {
    let (limits, controller, autopilot) = uav_params(&u.params);
    let errors = u.initial_errors.iter();
    RawUavs {
        plant: given(plant(u.plant)),
        spacing: non_negative(u.spacing_secs),
        initial_errors: Some(list(
            errors.map(|e| Numbers::of([e.x_e, e.y_e, e.heading_e])),
        )),
        // The kinematic plant (5.3) flies the command exactly: it has no airspeed state.
        initial_speed: (u.plant == UavPlant::Autopilot)
            .then(|| spanned(Positive::resolved(u.initial_speed))),
        limits: given(limits),
        controller: given(controller),
        autopilot: given(autopilot),
        reference: given(reference(&u.reference)),
    }
}
