//! Closed-loop tests of Sec. 5.2: the saturation controller (Table 5.1) on a waypoint
//! reference with piecewise-continuous `v_r`, `ω_r`, against clipped Kanayama.

use super::*;
use crate::disturbance::{
    InputUncertainty, NoiseKey, PoseNoise, lemma_5_2_5_bound, perturb_command, w_asymptotic_infimum,
};
use crate::trajectory::{Pose, Trajectory, TurnRadius, WaypointPlan};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};

/// A reference through four corners with piecewise-constant speeds, turning at the tightest
/// rate (5.5) allows: `ω_r` jumps between 0 and ±0.471 rad/s, `v_r` between 9.5 and 11.5 m/s.
fn reference() -> Trajectory {
    let p = UavParams::table_5_1();
    let plan = WaypointPlan {
        waypoints: vec![
            [0.0, 0.0],
            [600.0, 0.0],
            [900.0, 400.0],
            [500.0, 800.0],
            [-200.0, 600.0],
            [-300.0, 0.0],
        ],
        leg_speeds: vec![10.0, 11.0, 9.5, 10.5, 11.5],
        turn_radius: TurnRadius::FromLimits,
    };
    Trajectory::from_waypoints(&plan, &p.envelope()).expect("the plan fits Table 5.1's envelope")
}

fn timing(plant_dt_s: f64, duration_s: f64) -> LoopTiming {
    LoopTiming {
        plant_dt_s,
        control_period_steps: 1,
        duration_s,
    }
}

fn autopilot() -> VelocityPlant {
    VelocityPlant::Autopilot {
        constants: UavParams::table_5_1().autopilot,
        initial_v: 10.0,
    }
}

/// Seeded initial poses around the reference's start (0, 0, 0).
fn starts(seed: u64, count: usize, position_m: f64, heading_rad: f64) -> Vec<Pose> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            Pose::new(
                rng.random_range(-position_m..position_m),
                rng.random_range(-position_m..position_m),
                rng.random_range(-heading_rad..heading_rad),
            )
        })
        .collect()
}

#[test]
fn saturation_controller_converges_from_large_errors_and_commands_stay_in_u1() {
    let p = UavParams::table_5_1();
    let traj = reference();
    let ctrl = SaturationController::new(&p);
    for plant in [VelocityPlant::Kinematic, autopilot()] {
        for initial in starts(11, 12, 200.0, std::f64::consts::PI) {
            let run = simulate_velocity_tracking(
                &ctrl,
                &traj,
                initial,
                plant,
                timing(0.02, 200.0),
                |_, p| *p,
            );
            assert!(
                run.iter().all(|s| p.limits.contains(s.command)),
                "command left 𝒰₁"
            );
            // Converged: the last 40 s include a turn (ω_r jumps) and a step of v_r.
            let tail: Vec<_> = run.iter().filter(|s| s.t_s >= 160.0).collect();
            let worst = tail
                .iter()
                .map(|s| s.error.position_norm())
                .fold(0.0, f64::max);
            let worst_heading = tail
                .iter()
                .map(|s| s.error.heading_e.abs())
                .fold(0.0, f64::max);
            let last = run.last().map_or(f64::NAN, |s| s.error.position_norm());
            // Kinematic plant: only the sampling at the ω_r jumps leaves a trace (< 2 cm).
            // Autopilots (5.1): the speed lag α_v = 0.192 1/s opens ≈ 0.9 m at the step of v_r
            // from 10.5 to 11.5 m/s, which then decays.
            let (tail_bound, last_bound) = match plant {
                VelocityPlant::Kinematic => (0.02, 1e-6),
                VelocityPlant::Autopilot { .. } => (1.5, 0.05),
            };
            assert!(
                worst < tail_bound && worst_heading < 0.01 && last < last_bound,
                "{plant:?} from {initial:?}: {worst} m, {worst_heading} rad, final {last} m"
            );
        }
    }
}

/// The comparison of Sec. 5.2.4 (there against a saturated SDRE design), here against
/// Kanayama's law clipped to 𝒰₁, on the same reference and the same 24 seeded starts near
/// it (±15 m, ±0.8 rad, as when the UAV is handed a freshly generated trajectory). Metric:
/// the sum over the starts of `∫₀¹⁵⁰ ‖p_r − p‖ dt`. Kanayama's gains are critically damped
/// with natural frequencies from 0.2 rad/s up to √(η_ω v_r) ≈ 10.2 rad/s, the value that
/// matches the saturation controller's own linearisation `s² + η_ω m s + η_ω v_r`.
#[test]
fn saturation_controller_tracks_better_than_clipped_kanayama_near_the_reference() {
    let p = UavParams::table_5_1();
    let traj = reference();
    let ctrl = SaturationController::new(&p);
    let initials = starts(3, 24, 15.0, 0.8);
    let total = |tracker: &dyn Fn(&Pose, VelocityPlant) -> f64, plant| {
        initials.iter().map(|i| tracker(i, plant)).sum::<f64>()
    };
    for plant in [VelocityPlant::Kinematic, autopilot()] {
        let ours = total(
            &|i, plant| {
                let run = simulate_velocity_tracking(
                    &ctrl,
                    &traj,
                    *i,
                    plant,
                    timing(0.02, 150.0),
                    |_, p| *p,
                );
                TrackingMetrics::of(&run).integrated_position_error_m_s
            },
            plant,
        );
        for natural_frequency in [0.2, 0.5, 1.0, (p.gains.eta_omega * 10.5f64).sqrt()] {
            let baseline = ClippedKanayama {
                gains: KanayamaGains::critically_damped(natural_frequency, 10.5),
                limits: p.limits,
            };
            let theirs = total(
                &|i, plant| {
                    let run = simulate_velocity_tracking(
                        &baseline,
                        &traj,
                        *i,
                        plant,
                        timing(0.02, 150.0),
                        |_, p| *p,
                    );
                    TrackingMetrics::of(&run).integrated_position_error_m_s
                },
                plant,
            );
            println!(
                "{plant:?}: saturation {ours:.0} m·s, Kanayama ω_n = {natural_frequency:.1}: {theirs:.0} m·s"
            );
            assert!(
                ours < theirs,
                "{plant:?} ω_n = {natural_frequency}: {ours} ≥ {theirs}"
            );
        }
    }
}

#[test]
fn sensor_noise_leaves_a_bounded_error_and_commands_stay_in_u1() {
    // Figs. 5.6/5.7: zero-mean white noise on every measurement (here GPS-like 0.5 m on x, y
    // and 0.02 rad on ψ at 50 Hz, seeded), autopilot plant (5.1). The error stays bounded.
    let p = UavParams::table_5_1();
    let traj = reference();
    let ctrl = SaturationController::new(&p);
    let noise = PoseNoise {
        position_std_m: 0.5,
        heading_std_rad: 0.02,
    };
    let measure = |k: usize, s: &Pose| {
        noise.corrupt_at(
            s,
            NoiseKey {
                seed: 2,
                stream: 0,
                step: k as u64,
            },
        )
    };
    let run = simulate_velocity_tracking(
        &ctrl,
        &traj,
        Pose::new(-20.0, 15.0, 0.5),
        autopilot(),
        timing(0.02, 200.0),
        measure,
    );
    let tail = TrackingMetrics::max_position_error_after(&run, 60.0);
    println!("sensor noise 0.5 m / 0.02 rad: max error after 60 s {tail:.2} m");
    assert!(run.iter().all(|s| p.limits.contains(s.command)));
    assert!(tail < 5.0, "{tail}");
}

/// Lemma 5.2.5: an input uncertainty with ‖Δu‖ below λμ/‖b₂‖ keeps the error ultimately
/// bounded, and a larger one leaves a larger error.
#[test]
fn input_uncertainty_within_lemma_5_2_5_keeps_the_error_small() {
    struct Perturbed<'a> {
        inner: &'a SaturationController,
        uncertainty: InputUncertainty,
        step: std::cell::Cell<u64>,
    }
    impl VelocityTracker for Perturbed<'_> {
        fn velocity_command(
            &self,
            measured: &Pose,
            reference: &crate::trajectory::ReferenceSample,
        ) -> VelocityCommand {
            let step = self.step.replace(self.step.get() + 1);
            let delta = self.uncertainty.sample_at(NoiseKey {
                seed: 3,
                stream: 0,
                step,
            });
            perturb_command(self.inner.velocity_command(measured, reference), delta)
        }
    }
    let p = UavParams::table_5_1();
    let traj = reference();
    let ctrl = SaturationController::new(&p);
    let mu = w_asymptotic_infimum(&p.clf, &p.limits, &p.margins);
    let bound = lemma_5_2_5_bound(mu, 0.9, p.clf.m, p.clf.k1);
    let tails: Vec<f64> = [1.0, 5.0, 20.0]
        .iter()
        .map(|scale| {
            let tracker = Perturbed {
                inner: &ctrl,
                uncertainty: InputUncertainty::with_norm(bound * scale, 1.0, 1.0),
                step: std::cell::Cell::new(0),
            };
            let run = simulate_velocity_tracking(
                &tracker,
                &traj,
                Pose::new(-20.0, 15.0, 0.5),
                VelocityPlant::Kinematic,
                timing(0.02, 200.0),
                |_, s| *s,
            );
            TrackingMetrics::max_position_error_after(&run, 60.0)
        })
        .collect();
    println!(
        "μ = {mu}, Lemma 5.2.5 bound (λ = 0.9) = {bound:.4}; max error after 60 s at 1×, 5×, 20× the bound: {tails:?}"
    );
    assert!(mu > 0.0);
    assert!(tails[0] < 0.05, "{tails:?}");
    assert!(tails.windows(2).all(|w| w[1] > w[0]), "{tails:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// From any initial error the commands stay in 𝒰₁ at every update and the error converges.
    #[test]
    fn commands_stay_in_u1_from_random_initial_errors(
        x_e in -200.0..200.0f64, y_e in -200.0..200.0f64, heading_e in -3.1..3.1f64,
    ) {
        let p = UavParams::table_5_1();
        let traj = reference();
        let start = traj.sample(0.0).pose;
        // Place the UAV so that its error coordinates (5.6) are (x_e, y_e, ψ_e): the reference
        // is `error.reference_pose(uav)`, so solve for the UAV pose.
        let heading = start.heading - heading_e;
        let (s, c) = heading.sin_cos();
        let initial = Pose::new(start.x - (c * x_e - s * y_e), start.y - (s * x_e + c * y_e), heading);
        let e0 = TrackingError::new(&initial, &start);
        prop_assert!((e0.x_e - x_e).abs() < 1e-9 && (e0.y_e - y_e).abs() < 1e-9);
        let ctrl = SaturationController::new(&p);
        let run = simulate_velocity_tracking(&ctrl, &traj, initial, VelocityPlant::Kinematic, timing(0.05, 200.0), |_, p| *p);
        for step in &run {
            prop_assert!(p.limits.contains(step.command), "{:?} at t = {}", step.command, step.t_s);
        }
        let last = run.last().unwrap();
        prop_assert!(last.error.position_norm() < 0.05, "final error {}", last.error.position_norm());
    }
}
