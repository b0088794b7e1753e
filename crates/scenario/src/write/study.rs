//! `[study]` written back in the file's schema, every default filled in.

use control::disturbance::PoseNoise;
use control::satisficing::ClassK;
use control::trajectory::TurnRadius;
use control::uav::UavParams;

use super::{line, list, num, string};
use crate::study_model::{
    InitialPose, KanayamaTuning, PathSpec, ReferencePath, RobotLaw, RobotPlant, RobotStudy,
    SatisficingStudy, Study, StudyKind, UavController, UavPlant, UavStudy,
};

/// Writes `[study]` and its example table.
pub(super) fn write(o: &mut String, study: &Study) {
    line(o, "\n[study]");
    line(o, &format!("expect_claims = {}", study.expect_claims));
    match &study.kind {
        StudyKind::Satisficing(s) => satisficing(o, s),
        StudyKind::Uav(u) => uav(o, u),
        StudyKind::Robot(r) => robot(o, r),
    }
}

fn satisficing(o: &mut String, s: &SatisficingStudy) {
    line(o, "\n[study.satisficing]");
    let keys = [
        ("separation", num(s.formation.separation_m)),
        ("omega0", num(s.formation.omega0_rad)),
        ("s_range", list(&[s.law.s1, s.law.s2])),
        ("f_upper", num(s.law.f_upper)),
        ("sigma", class_k(s.law.sigma)),
        ("cost", class_k(s.cost)),
        ("beta", num(s.beta)),
        ("v0", num(s.law.v0)),
        ("delta", num(s.law.delta)),
        ("offset", num(s.offset_m)),
        ("kappa", num(s.selection.kappa)),
        ("nu_fraction", num(s.selection.nu_fraction)),
        ("weight", list(&s.weight)),
        (
            "initial_errors",
            rows(s.initial_errors_m.iter().map(|r| r.as_slice())),
        ),
        ("initial_headings", list(&s.initial_headings_rad)),
    ];
    for (key, value) in keys {
        line(o, &format!("{key} = {value}"));
    }
    line(
        o,
        &format!("# F(x(t0), s(t0)) = {}", num(s.initial_measure())),
    );
}

fn uav(o: &mut String, u: &UavStudy) {
    line(o, "\n[study.uav]");
    let plant = match u.plant {
        UavPlant::Kinematic => "kinematic",
        UavPlant::Autopilot => "autopilot",
    };
    line(o, &format!("plant = \"{plant}\""));
    line(
        o,
        &format!("control_period = {}", num(u.control_period_secs)),
    );
    line(
        o,
        &format!("settle_tolerance = {}", num(u.settle_tolerance_m)),
    );
    uav_params(o, "study.uav", &u.params);
    reference(o, "study.uav", &u.reference);
    initial(o, "study.uav", &u.initial);
    if u.plant == UavPlant::Autopilot {
        line(o, &format!("speed = {}", num(u.initial_speed)));
    }
    if let Some(n) = &u.noise {
        noise(o, "study.uav", n);
    }
    if let Some(d) = &u.uncertainty {
        line(o, "\n[study.uav.uncertainty]");
        line(o, &format!("u0 = {}", num(d.bound_u0)));
        line(o, &format!("u1 = {}", num(d.bound_u1)));
    }
    for c in &u.cases {
        line(o, "\n[[study.uav.case]]");
        line(o, &format!("name = {}", string(&c.name)));
        match c.controller {
            UavController::Saturation => line(o, "controller = \"saturation\""),
            UavController::ClippedKanayama(t) => {
                line(o, "controller = \"clipped-kanayama\"");
                match t {
                    KanayamaTuning::CriticallyDamped {
                        natural_frequency_rad_s,
                        nominal_speed,
                    } => {
                        line(
                            o,
                            &format!("natural_frequency = {}", num(natural_frequency_rad_s)),
                        );
                        line(o, &format!("nominal_speed = {}", num(nominal_speed)));
                    }
                    KanayamaTuning::Gains(g) => {
                        line(
                            o,
                            &format!("gains = {}", list(&[g.k_x, g.k_y, g.k_heading])),
                        );
                    }
                }
            }
        }
        line(o, &format!("noise = {}", c.noise));
        line(o, &format!("uncertainty = {}", c.uncertainty));
    }
    for s in &u.sweeps {
        line(o, "\n[[study.uav.sweep]]");
        line(o, &format!("name = {}", string(&s.name)));
        line(o, &format!("count = {}", s.count));
        line(o, &format!("position = {}", num(s.position_m)));
        line(o, &format!("heading = {}", num(s.heading_rad)));
        line(o, &format!("claim = {}", s.claim));
    }
}

/// The limits, controller and autopilot tables of a UAV (Table 5.1's keys), under `[{table}.…]`.
pub(super) fn uav_params(o: &mut String, table: &str, p: &UavParams) {
    line(o, &format!("\n[{table}.limits]"));
    for (key, v) in [
        ("v_min", p.limits.v_min),
        ("v_max", p.limits.v_max),
        ("omega_max", p.limits.omega_max),
        ("eps_v", p.margins.eps_v_low),
        ("eps_omega", p.margins.eps_omega_low),
    ] {
        line(o, &format!("{key} = {}", num(v)));
    }
    line(o, &format!("\n[{table}.controller]"));
    for (key, v) in [
        ("m", p.clf.m),
        ("k1", p.clf.k1),
        ("gamma0", p.clf.gamma0),
        ("gamma1", p.clf.gamma1),
        ("gamma2", p.clf.gamma2),
        ("eta_omega", p.gains.eta_omega),
        ("eta_v", p.gains.eta_v),
    ] {
        line(o, &format!("{key} = {}", num(v)));
    }
    line(o, &format!("\n[{table}.autopilot]"));
    line(o, &format!("alpha_psi = {}", num(p.autopilot.alpha_psi)));
    line(o, &format!("alpha_v = {}", num(p.autopilot.alpha_v)));
}

fn robot(o: &mut String, r: &RobotStudy) {
    line(o, "\n[study.robot]");
    line(
        o,
        &format!("control_period = {}", num(r.control_period_secs)),
    );
    line(
        o,
        &format!("settle_tolerance = {}", num(r.settle_tolerance_m)),
    );
    let p = &r.params;
    line(o, "\n[study.robot.vehicle]");
    line(o, &format!("mass = {}", num(p.mass_kg)));
    line(o, &format!("inertia = {}", num(p.inertia_kg_m2)));
    line(o, "\n[study.robot.limits]");
    for (key, v) in [
        ("v_min", p.limits.v_min),
        ("v_max", p.limits.v_max),
        ("omega_max", p.limits.omega_max),
        ("eps_v1", p.margins.eps_v_low),
        ("eps_v2", p.margins.eps_v_high),
        ("eps_omega1", p.margins.eps_omega_low),
        ("eps_omega2", p.margins.eps_omega_high),
        ("force_max", p.actuators.force_n),
        ("torque_max", p.actuators.torque_n_m),
    ] {
        line(o, &format!("{key} = {}", num(v)));
    }
    line(o, "\n[study.robot.controller]");
    for (key, v) in [
        ("lambda", p.clf.m),
        ("k", p.clf.k1),
        ("gamma0", p.clf.gamma0),
        ("gamma1", p.clf.gamma1),
        ("gamma2", p.clf.gamma2),
        ("eta_omega", p.gains.eta_omega),
        ("eta_v", p.gains.eta_v),
    ] {
        line(o, &format!("{key} = {}", num(v)));
    }
    let k = &p.backstepping_gain;
    line(
        o,
        &format!("backstepping_gain = {}", list(&[k[0][0], k[1][1]])),
    );
    reference(o, "study.robot", &r.reference);
    initial(o, "study.robot", &r.initial);
    line(o, &format!("speed = {}", num(r.initial_speed)));
    line(o, &format!("turn_rate = {}", num(r.initial_turn_rate)));
    if let Some(n) = &r.noise {
        noise(o, "study.robot", n);
    }
    for c in &r.cases {
        line(o, "\n[[study.robot.case]]");
        line(o, &format!("name = {}", string(&c.name)));
        let law = match c.law {
            RobotLaw::Saturation => "saturation",
            RobotLaw::Discontinuous => "discontinuous",
        };
        let plant = match c.plant {
            RobotPlant::Kinematic => "kinematic",
            RobotPlant::Backstepping => "backstepping",
        };
        line(
            o,
            &format!("law = \"{law}\"\nplant = \"{plant}\"\nnoise = {}", c.noise),
        );
    }
}

/// `[{table}.reference]` in the form it was written (waypoints or pieces), with its threats.
pub(super) fn reference(o: &mut String, table: &str, r: &ReferencePath) {
    line(o, &format!("\n[{table}.reference]"));
    match &r.spec {
        PathSpec::Waypoints(plan) => {
            line(
                o,
                &format!(
                    "waypoints = {}",
                    rows(plan.waypoints.iter().map(|w| w.as_slice()))
                ),
            );
            line(o, &format!("speeds = {}", list(&plan.leg_speeds)));
            match plan.turn_radius {
                TurnRadius::FromLimits => line(o, "turn_radius = \"tightest\""),
                TurnRadius::Fixed { radius_m } => {
                    line(o, &format!("turn_radius = {}", num(radius_m)));
                }
            }
        }
        PathSpec::Pieces { start, pieces } => {
            line(
                o,
                &format!("start = {}", list(&[start.x, start.y, start.heading])),
            );
            line(
                o,
                &format!("pieces = {}", rows(pieces.iter().map(|p| p.as_slice()))),
            );
        }
    }
    if !r.threats.is_empty() {
        line(
            o,
            &format!("threats = {}", rows(r.threats.iter().map(|t| t.as_slice()))),
        );
    }
}

fn initial(o: &mut String, table: &str, i: &InitialPose) {
    line(o, &format!("\n[{table}.initial]"));
    match i {
        InitialPose::Pose(p) => line(o, &format!("pose = {}", list(&[p.x, p.y, p.heading]))),
        InitialPose::Error(e) => {
            line(
                o,
                &format!("error = {}", list(&[e.x_e, e.y_e, e.heading_e])),
            );
        }
    }
}

fn noise(o: &mut String, table: &str, n: &PoseNoise) {
    line(o, &format!("\n[{table}.noise]"));
    line(o, &format!("position = {}", num(n.position_std_m)));
    line(o, &format!("heading = {}", num(n.heading_std_rad)));
}

fn class_k(k: ClassK) -> String {
    match k {
        ClassK::Square => "\"square\"".to_string(),
        ClassK::Identity => "\"identity\"".to_string(),
        ClassK::Power(p) => num(p),
    }
}

/// `[[a, b], [c, d], …]` on one line.
pub(super) fn rows<'a>(rows: impl Iterator<Item = &'a [f64]>) -> String {
    let parts: Vec<String> = rows.map(list).collect();
    format!("[{}]", parts.join(", "))
}
