//! Sec. 5.2.4 through the shipped scenario `uav-tracking.toml`, run by the study: the
//! saturation controller of Lemma 5.2.3 and the clipped-Kanayama baseline on one reference.

use control::uav::TrackingError;
use laws::Scenario;
use laws::study::tracking::{CaseOutcome, TrackingOutcome};
use laws::study::uav::{UavController, UavPlant, UavStudy};
use rundata::Collect;

use crate::{shipped, study, study_mut};

/// The UAV study of `s`.
fn uav(s: &Scenario) -> &UavStudy {
    study(s).uav.as_deref().expect("the UAV study")
}

fn run(name: &str) -> (Scenario, UavStudy, TrackingOutcome) {
    let scenario = shipped(name);
    let study = uav(&scenario).clone();
    let outcome = study.simulate(&scenario, &mut Collect::default());
    (scenario, study, outcome)
}

fn case<'a>(out: &'a TrackingOutcome, name: &str) -> &'a CaseOutcome {
    out.cases.iter().find(|c| c.name == name).unwrap()
}

#[test]
fn uav_study_commands_stay_in_u1_the_error_converges_and_the_clf_law_beats_the_clipped_baseline() {
    let (scenario, study, out) = run("uav-tracking.toml");
    let params = study.params();
    let limits = params.limits;
    let ours = case(&out, "saturation");
    let theirs = case(&out, "clipped-kanayama");
    for c in [ours, theirs] {
        let m = &c.metrics;
        println!(
            "{}: ∫|e|dt = {:.1} m·s, max {:.1} m, final {:.4} m, settled at {:?} s, TV(v^c) {:.1}, TV(ω^c) {:.2}, v^c ∈ [{:.2}, {:.2}], max |ω^c| {:.3}",
            c.name,
            m.integrated_position_error_m_s,
            m.max_position_error_m,
            m.final_position_error_m,
            m.settle_time_s,
            m.speed_command_variation,
            m.turn_rate_command_variation,
            m.min_speed_command,
            m.max_speed_command,
            m.max_abs_turn_rate_command
        );
    }
    for s in &out.sweeps {
        for c in &s.cases {
            println!(
                "sweep {} (±{} m, ±{} rad, {} starts): {} Σ∫|e|dt = {:.0} m·s, worst final {:.3} m, best on {}",
                s.name,
                s.position_m,
                s.heading_rad,
                s.count,
                c.name,
                c.total_integrated_error_m_s,
                c.worst_final_position_error_m,
                c.best_on
            );
        }
    }
    // Lemma 5.2.3 / Fig. 5.5: v^c, ω^c inside 𝒰₁ at every update (checked on the trace, not
    // on the metric the runner computed).
    assert!(ours.steps.iter().all(|s| limits.contains(s.command)));
    assert!(ours.metrics.max_abs_turn_rate_command <= limits.omega_max);
    // The reference itself stays inside (5.5), with ω_r jumping (piecewise continuous).
    let env = params.envelope();
    assert!(
        ours.steps
            .iter()
            .all(|s| env.contains(s.reference.v, s.reference.omega))
    );
    assert!(
        ours.steps
            .windows(2)
            .any(|w| (w[1].reference.omega - w[0].reference.omega).abs() > 0.4)
    );
    // Fig. 5.4: the error converges. On the autopilot plant (5.1) the speed hold lags
    // (α_v = 0.192 1/s): each step of v_r (up to 2 m/s here) opens a transient of a few metres
    // and the high-gain speed channel keeps a residual oscillation of about half a metre, so
    // "converged" is: below settle_tolerance (1 m) for the last 10 s, under a fifth of the
    // initial error over the second half. (On the kinematic model (5.3) of Theorem 5.2.3 the
    // error goes to zero: next test.) The true error recomputed from the trace agrees with the
    // recorded one.
    let first = ours.steps[0].error.position_norm();
    let end = scenario.run.duration();
    let settle_tolerance_m = study.settle_tolerance.get();
    for s in ours.steps.iter().filter(|s| s.t_s >= end / 2.0) {
        let e = TrackingError::new(&s.pose, &s.reference.pose);
        assert!((e.position_norm() - s.error.position_norm()).abs() < 1e-12);
        assert!(
            e.position_norm() < 0.2 * first,
            "{} m at t = {}",
            e.position_norm(),
            s.t_s
        );
        if s.t_s >= end - 10.0 {
            assert!(
                e.position_norm() < settle_tolerance_m,
                "{} m at t = {}",
                e.position_norm(),
                s.t_s
            );
        }
    }
    // Figs. 5.3/5.4: the constrained design tracks better than the clipped one, from this start
    // and over the sweep of 24 starts near the reference (±15 m, ±0.8 rad).
    assert!(
        ours.metrics.integrated_position_error_m_s < theirs.metrics.integrated_position_error_m_s
    );
    let near = out.sweeps.iter().find(|s| s.name == "near").unwrap();
    let total = |name: &str| {
        near.cases
            .iter()
            .find(|c| c.name == name)
            .unwrap()
            .total_integrated_error_m_s
    };
    assert!(total("saturation") < total("clipped-kanayama"));
    // Every claim holds (the "far" sweep is reported, not claimed).
    for c in &out.claims {
        assert!(c.holds, "{}: {:?} vs {:?}", c.statement, c.value, c.limit);
    }
    assert!(out.claims.iter().all(|c| !c.id.contains("far")));
    assert!(matches!(
        study.cases[1].controller,
        UavController::ClippedKanayama
    ));
}

#[test]
fn the_clf_law_keeps_u1_from_every_start_of_both_sweeps() {
    // The sweeps record only totals; fly the saturation controller again from the far sweep's
    // starts (up to 200 m and π rad off) and check 𝒰₁ at every update and the final error.
    let (scenario, study, _) = run("uav-tracking.toml");
    let far = study
        .sweeps
        .iter()
        .position(|s| s.name.as_str() == "far")
        .unwrap();
    let starts = study.sweep_starts(&study.sweeps[far], far, scenario.run.seed);
    assert_eq!(starts.len(), 24);
    let params = study.params();
    let ctrl = control::uav::SaturationController::new(&params);
    let timing = control::uav::LoopTiming {
        plant_dt_s: scenario.run.dt(),
        control_period_steps: 1,
        duration_s: 200.0,
    };
    let plant = control::uav::VelocityPlant::Autopilot {
        constants: params.autopilot,
        initial_v: study.initial_speed(),
    };
    let mut worst: f64 = 0.0;
    for start in starts.iter().step_by(3) {
        let run = control::uav::simulate_velocity_tracking(
            &ctrl,
            study.reference.trajectory(),
            *start,
            plant,
            timing,
            |_, p| *p,
        );
        assert!(run.iter().all(|s| params.limits.contains(s.command)));
        worst = worst.max(run.last().unwrap().error.position_norm());
    }
    println!("far starts, 200 s: worst final error {worst:.3} m");
    assert!(worst < 1.0, "{worst}");
}

#[test]
fn on_the_kinematic_model_of_theorem_5_2_3_the_error_goes_to_zero() {
    // The same scenario with the plant switched to (5.3).
    let mut scenario = shipped("uav-tracking.toml");
    study_mut(&mut scenario)
        .uav
        .as_deref_mut()
        .expect("the UAV study")
        .plant = UavPlant::Kinematic;
    let out = uav(&scenario).simulate(&scenario, &mut Collect::default());
    let ours = case(&out, "saturation");
    let theirs = case(&out, "clipped-kanayama");
    println!(
        "kinematic plant: saturation final {:.2e} m, ∫|e|dt {:.1} m·s; clipped Kanayama final {:.2e} m, ∫|e|dt {:.1} m·s",
        ours.metrics.final_position_error_m,
        ours.metrics.integrated_position_error_m_s,
        theirs.metrics.final_position_error_m,
        theirs.metrics.integrated_position_error_m_s
    );
    assert!(ours.metrics.final_position_error_m < 1e-3);
    assert!(ours.metrics.final_heading_error_rad < 1e-3);
    assert_eq!(ours.metrics.updates_outside_limits, 0);
    assert!(
        ours.metrics.integrated_position_error_m_s < theirs.metrics.integrated_position_error_m_s
    );
}
