//! Sec. 5.3 through the shipped scenarios `robot-tracking.toml` (both velocity laws, with vision
//! noise, and both under nonsmooth backstepping) and `robot-tracking-reduced.toml`
//! (|ω^c| ≤ 1.45 rad/s), run by the study.

use laws::study::robot::RobotStudy;
use laws::study::tracking::{CaseKind, CaseOutcome, CaseStep, TrackingOutcome};
use rundata::Collect;

use crate::{shipped, study};

fn run(name: &str) -> (RobotStudy, TrackingOutcome, Collect) {
    let scenario = shipped(name);
    let Some(robot) = study(&scenario).robot.as_deref() else {
        panic!("{name} is not the robot study")
    };
    let mut collect = Collect::default();
    let outcome = robot.simulate(&scenario, &mut collect);
    ((**robot).clone(), outcome, collect)
}

fn case<'a>(out: &'a TrackingOutcome, name: &str) -> &'a CaseOutcome {
    out.cases.iter().find(|c| c.name == name).unwrap()
}

/// Total variation of a series.
fn variation(xs: impl Iterator<Item = f64>) -> f64 {
    let xs: Vec<f64> = xs.collect();
    xs.windows(2).map(|w| (w[1] - w[0]).abs()).sum()
}

/// Largest true position error from `t_s` on.
fn error_after(c: &CaseOutcome, t_s: f64) -> f64 {
    c.steps
        .iter()
        .filter(|s| s.t_s >= t_s)
        .map(|s| s.error.position_norm())
        .fold(0.0, f64::max)
}

#[test]
fn both_velocity_laws_track_and_the_discontinuous_one_switches_far_more() {
    let (study, out, collect) = run("robot-tracking.toml");
    let limits = study.params().limits;
    let sat = case(&out, "saturation");
    let dis = case(&out, "discontinuous");
    for c in [sat, dis] {
        let m = &c.metrics;
        println!(
            "{}: error after 30 s ≤ {:.4} m, final {:.4} m, settled at {:?} s, TV(v^c) {:.1}, TV(ω^c) {:.0}, switches v {} ω {}",
            c.name,
            error_after(c, 30.0),
            m.final_position_error_m,
            m.settle_time_s,
            m.speed_command_variation,
            m.turn_rate_command_variation,
            m.speed_command_switches,
            m.turn_rate_command_switches
        );
        assert!(
            c.noise,
            "the velocity-law cases emulate the hardware runs, with vision noise"
        );
        // (5.45) at every update.
        assert!(c.steps.iter().all(|s| limits.contains(s.command)));
        // Both track: the initial 0.36 m error shrinks to the noise level (Fig. 5.13: "a
        // steady-state tracking error" from vision noise) and stays there through the turns.
        assert!(
            error_after(c, 30.0) < 0.03,
            "{}: {}",
            c.name,
            error_after(c, 30.0)
        );
    }
    // Fig. 5.14: "the velocities of the discontinuous controller switch frequently in time"
    // while the saturation controller's motion is smooth — on the same noisy measurements.
    let tv = |c: &CaseOutcome, f: fn(&CaseStep) -> f64| variation(c.steps.iter().map(f));
    let (tv_w_sat, tv_w_dis) = (tv(sat, |s| s.command.omega), tv(dis, |s| s.command.omega));
    let (tv_v_sat, tv_v_dis) = (tv(sat, |s| s.command.v), tv(dis, |s| s.command.v));
    assert!(tv_w_dis > 5.0 * tv_w_sat, "{tv_w_dis} vs {tv_w_sat}");
    assert!(tv_v_dis > tv_v_sat, "{tv_v_dis} vs {tv_v_sat}");
    // Jumps across more than half the command range: the discontinuous law's way of acting.
    // The saturation law's come from the noise alone (1 cm through η_v = 3), and only in v^c.
    let jumps =
        |c: &CaseOutcome| c.metrics.speed_command_switches + c.metrics.turn_rate_command_switches;
    assert!(
        jumps(dis) > 10 * jumps(sat).max(1),
        "{} vs {}",
        jumps(dis),
        jumps(sat)
    );
    assert_eq!(sat.metrics.turn_rate_command_switches, 0);
    assert!((tv_w_sat - sat.metrics.turn_rate_command_variation).abs() < 1e-9);
    // One telemetry row per case per update, four cases.
    assert_eq!(collect.samples.len(), 4 * sat.steps.len());
}

#[test]
fn nonsmooth_backstepping_tracks_within_the_force_and_torque_limits() {
    let (study, out, _) = run("robot-tracking.toml");
    let actuators = study.params().actuators;
    for name in ["backstepping-saturation", "backstepping-discontinuous"] {
        let c = case(&out, name);
        assert_eq!(c.kind, CaseKind::Backstepping);
        let m = &c.metrics;
        println!(
            "{name}: max |F| {:.2} N, max |τ| {:.3} N·m, TV(F) {:.0} N, TV(τ) {:.1} N·m, TV(ω) {:.1} rad/s, error after 40 s ≤ {:.4} m, settled at {:?} s",
            m.max_abs_force_n.unwrap(),
            m.max_abs_torque_n_m.unwrap(),
            m.force_variation.unwrap(),
            m.torque_variation.unwrap(),
            m.turn_rate_variation.unwrap(),
            error_after(c, 40.0),
            m.settle_time_s
        );
        // Sec. 5.3.3: |F| ≤ 30 N, |τ| ≤ 230 N·m, for the law's own output (never clipped).
        for s in &c.steps {
            let ft = s.force_torque.unwrap();
            assert!(
                ft.force_n.abs() <= actuators.force_n
                    && ft.torque_n_m.abs() <= actuators.torque_n_m
            );
            assert!(!s.clipped);
        }
        // The robot starts at rest 0.36 m off the reference and tracks (Figs. 5.15/5.16).
        assert_eq!(c.steps[0].velocity.v, 0.0);
        assert!(
            error_after(c, 40.0) < 0.05,
            "{name}: {}",
            error_after(c, 40.0)
        );
    }
    // Fig. 5.17/5.18: the discontinuous law's torques switch more.
    let tv = |name| case(&out, name).metrics.torque_variation.unwrap();
    assert!(tv("backstepping-discontinuous") > 5.0 * tv("backstepping-saturation"));
    for c in &out.claims {
        assert!(c.holds, "{}: {:?} vs {:?}", c.statement, c.value, c.limit);
    }
}

#[test]
fn with_reduced_heading_authority_the_saturation_law_still_tracks() {
    let (study, out, _) = run("robot-tracking-reduced.toml");
    assert_eq!(study.params().limits.omega_max, 1.45);
    let sat = case(&out, "saturation");
    println!(
        "reduced authority: max |ω^c| {:.3} rad/s, error after 30 s ≤ {:.4} m, settled at {:?} s",
        sat.metrics.max_abs_turn_rate_command,
        error_after(sat, 30.0),
        sat.metrics.settle_time_s
    );
    // Fig. 5.21: ω^c within [−1.45, 1.45], and the limit is used.
    assert!(sat.steps.iter().all(|s| s.command.omega.abs() <= 1.45));
    assert!(sat.steps.iter().any(|s| s.command.omega.abs() == 1.45));
    // "Similar performances are still achieved with much smaller control authority."
    assert!(error_after(sat, 30.0) < 0.03, "{}", error_after(sat, 30.0));
    assert!(out.claims.iter().all(|c| c.holds), "{:?}", out.claims);
}
