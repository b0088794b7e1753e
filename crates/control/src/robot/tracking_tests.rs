//! Closed-loop tests of Sec. 5.3 on a waypoint reference in a 5 m × 5 m field.

use super::*;
use crate::trajectory::{Pose, Trajectory, TurnRadius, WaypointPlan};
use crate::uav::{LoopTiming, TrackingMetrics, VelocityPlant, simulate_velocity_tracking};

/// Five waypoints in the 5 m field of Sec. 5.3.1, leg speeds in [0.15, 0.19] m/s, turns at
/// |ω_r| = 1.25 rad/s (ε_ω = 0.75 rad/s, as in Figs. 5.12–5.18).
fn reference(p: &RobotParams) -> Trajectory {
    let plan = WaypointPlan {
        waypoints: vec![
            [0.5, 0.5],
            [4.0, 0.8],
            [4.3, 4.2],
            [1.0, 4.5],
            [0.8, 1.6],
            [2.5, 2.5],
        ],
        leg_speeds: vec![0.17, 0.19, 0.15, 0.18, 0.16],
        turn_radius: TurnRadius::FromLimits,
    };
    Trajectory::from_waypoints(&plan, &p.envelope()).expect("the plan fits Table 5.2's envelope")
}

const INITIAL: Pose = Pose::new(0.3, 0.8, -0.4);

fn timing() -> LoopTiming {
    LoopTiming {
        plant_dt_s: 0.01,
        control_period_steps: 1,
        duration_s: 80.0,
    }
}

fn tail_error(run: &[crate::uav::TrackingStep], after_s: f64) -> f64 {
    TrackingMetrics::max_position_error_after(run, after_s)
}

#[test]
fn both_velocity_controllers_track_and_the_discontinuous_one_switches_far_more() {
    let p = RobotParams::table_5_2();
    let traj = reference(&p);
    let sat = SaturationVelocityController::new(&p);
    let dis = DiscontinuousVelocityController::new(&p);
    let run_sat = simulate_velocity_tracking(
        &sat,
        &traj,
        INITIAL,
        VelocityPlant::Kinematic,
        timing(),
        |_, s| *s,
    );
    let run_dis = simulate_velocity_tracking(
        &dis,
        &traj,
        INITIAL,
        VelocityPlant::Kinematic,
        timing(),
        |_, s| *s,
    );
    for run in [&run_sat, &run_dis] {
        assert!(
            run.iter().all(|s| p.limits.contains(s.command)),
            "a command left (5.45)"
        );
    }
    let (m_sat, m_dis) = (TrackingMetrics::of(&run_sat), TrackingMetrics::of(&run_dis));
    println!(
        "saturation: tail error {:.5} m, TV(v^c) {:.3}, TV(ω^c) {:.2}; discontinuous: tail error {:.5} m, TV(v^c) {:.1}, TV(ω^c) {:.0}",
        tail_error(&run_sat, 30.0),
        m_sat.speed_command_variation,
        m_sat.turn_rate_command_variation,
        tail_error(&run_dis, 30.0),
        m_dis.speed_command_variation,
        m_dis.turn_rate_command_variation
    );
    // Both track (the initial error is 0.36 m): after 30 s the error stays at the millimetre
    // level, through the ω_r jumps of the fillets.
    assert!(tail_error(&run_sat, 30.0) < 0.002 && m_sat.final_position_error_m < 1e-3);
    assert!(tail_error(&run_dis, 30.0) < 0.01 && m_dis.final_position_error_m < 0.01);
    // Fig. 5.14: "the velocities of the discontinuous controller switch frequently in time".
    assert!(m_dis.turn_rate_command_variation > 100.0 * m_sat.turn_rate_command_variation);
    assert!(m_dis.speed_command_variation > 100.0 * m_sat.speed_command_variation);
}

#[test]
fn reduced_heading_authority_still_tracks() {
    // Figs. 5.19–5.21: |ω^c| ≤ 1.45 rad/s (ε_ω = 0.2), same reference turn rates.
    let p = RobotParams::table_5_2_reduced_authority();
    let traj = reference(&p);
    let sat = SaturationVelocityController::new(&p);
    let run = simulate_velocity_tracking(
        &sat,
        &traj,
        INITIAL,
        VelocityPlant::Kinematic,
        timing(),
        |_, s| *s,
    );
    assert!(run.iter().all(|s| s.command.omega.abs() <= 1.45));
    assert!(
        run.iter().any(|s| s.command.omega.abs() == 1.45),
        "the authority limit was never reached"
    );
    assert!(tail_error(&run, 30.0) < 0.005, "{}", tail_error(&run, 30.0));
}

#[test]
fn vision_noise_leaves_a_bounded_steady_error() {
    // Sec. 5.3.3: with vision noise the hardware settles at ≈ 0.05 m. Here the measured pose
    // has 1 cm / 0.02 rad white noise at 100 Hz (seeded): the error stays bounded (ISS), at
    // the centimetre level, with both controllers.
    use crate::disturbance::{NoiseKey, PoseNoise};
    let p = RobotParams::table_5_2();
    let traj = reference(&p);
    let noise = PoseNoise {
        position_std_m: 0.01,
        heading_std_rad: 0.02,
    };
    let measure = |k: usize, s: &Pose| {
        noise.corrupt_at(
            s,
            NoiseKey {
                seed: 1,
                stream: 1,
                step: k as u64,
            },
        )
    };
    let sat = SaturationVelocityController::new(&p);
    let dis = DiscontinuousVelocityController::new(&p);
    let run_sat = simulate_velocity_tracking(
        &sat,
        &traj,
        INITIAL,
        VelocityPlant::Kinematic,
        timing(),
        measure,
    );
    let run_dis = simulate_velocity_tracking(
        &dis,
        &traj,
        INITIAL,
        VelocityPlant::Kinematic,
        timing(),
        measure,
    );
    let (e_sat, e_dis) = (tail_error(&run_sat, 30.0), tail_error(&run_dis, 30.0));
    println!(
        "with vision noise: max error after 30 s: saturation {e_sat:.4} m, discontinuous {e_dis:.4} m"
    );
    assert!(e_sat < 0.03 && e_dis < 0.03);
    // The same seed gives the same run.
    let again = simulate_velocity_tracking(
        &sat,
        &traj,
        INITIAL,
        VelocityPlant::Kinematic,
        timing(),
        measure,
    );
    assert!(again == run_sat);
}

#[test]
fn nonsmooth_backstepping_tracks_within_the_force_and_torque_limits() {
    // Sec. 5.3.3 (Figs. 5.15–5.18): both velocity laws under (5.61)/(5.62), the robot
    // starting at rest 0.36 m off the reference. The law's own (F, τ) — before any clipping —
    // stays within |F| ≤ 30 N, |τ| ≤ 230 N·m at every update.
    let p = RobotParams::table_5_2();
    let traj = reference(&p);
    let initial = RobotState {
        pose: INITIAL,
        v: 0.0,
        omega: 0.0,
    };
    let sat = BacksteppingController::new(SaturationVelocityController::new(&p), &p);
    let dis = BacksteppingController::new(DiscontinuousVelocityController::new(&p), &p);
    let run_sat = simulate_dynamic_tracking(&sat, &traj, initial, &p, timing(), |_, s| *s);
    let run_dis = simulate_dynamic_tracking(&dis, &traj, initial, &p, timing(), |_, s| *s);
    for (name, run) in [("saturation", &run_sat), ("discontinuous", &run_dis)] {
        let f_max = run
            .iter()
            .map(|s| s.output.force_torque.force_n.abs())
            .fold(0.0, f64::max);
        let t_max = run
            .iter()
            .map(|s| s.output.force_torque.torque_n_m.abs())
            .fold(0.0, f64::max);
        let tail = run
            .iter()
            .filter(|s| s.t_s >= 40.0)
            .map(|s| s.output.error.position_norm())
            .fold(0.0, f64::max);
        let variation: f64 = run
            .windows(2)
            .map(|w| (w[1].output.force_torque.force_n - w[0].output.force_torque.force_n).abs())
            .sum();
        println!(
            "backstepping/{name}: max |F| {f_max:.2} N, max |τ| {t_max:.3} N·m, error after 40 s ≤ {tail:.4} m, TV(F) {variation:.0} N"
        );
        assert!(
            run.iter()
                .all(|s| p.actuators.contains(s.output.force_torque) && !s.clipped)
        );
        let bound = if name == "saturation" { 0.015 } else { 0.05 };
        assert!(tail < bound, "{name}: {tail}");
    }
    // Fig. 5.18: forces and torques switch far more on the discontinuous law.
    let tv = |run: &[DynamicStep]| -> f64 {
        run.windows(2)
            .map(|w| {
                (w[1].output.force_torque.torque_n_m - w[0].output.force_torque.torque_n_m).abs()
            })
            .sum()
    };
    assert!(
        tv(&run_dis) > 10.0 * tv(&run_sat),
        "{} vs {}",
        tv(&run_dis),
        tv(&run_sat)
    );
}
