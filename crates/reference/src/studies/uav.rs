//! Sec. 5.2.4: a UAV under the velocity and heading-rate constraints 𝒰₁ (5.4) tracks a reference
//! with piecewise-continuous `v_r`, `ω_r` (5.5), one UAV per case — the saturation controller of
//! Lemma 5.2.3 (5.34)/(5.35), and Kanayama's law clipped to 𝒰₁ as the baseline (the text
//! compares with a saturated SDRE design) — and over seeded sweeps of starting poses.

use control::trajectory::Pose;
use control::uav::{
    ClippedKanayama, LoopTiming, SaturationController, VelocityPlant, VelocityTracker,
};
use rand::RngExt;
use scenario::{Scenario, Sweep, UavCase, UavController, UavPlant, UavStudy};
use wire::AgentId;

use super::tracking::{Disturbances, Drive, run_velocity};
use super::{
    CaseKind, CaseMetrics, CaseOutcome, Claim, Recorder, SweepCase, SweepOutcome, TrackingOutcome,
};

/// Streams of the sweeps' starting poses (apart from the cases' noise streams).
const SWEEP_STREAM: u64 = 1 << 32;

/// Runs every case on the common reference, then every sweep.
pub(crate) fn run(
    study: &UavStudy,
    scenario: &Scenario,
    recorder: &mut Recorder<'_>,
) -> TrackingOutcome {
    let trajectory = &study.reference.trajectory;
    let initial = study.initial.pose(&trajectory.sample(0.0).pose);
    let timing = timing(study, scenario);
    let per_update = timing.control_period_steps as u64;
    let mut cases = Vec::with_capacity(study.cases.len());
    for (index, case) in study.cases.iter().enumerate() {
        let steps = fly(study, case, index, initial, timing, scenario.run.seed);
        let last = steps.len().saturating_sub(1);
        for (k, step) in steps.iter().enumerate() {
            let tick = k as u64 * per_update;
            recorder.sample(tick, k == last, || {
                step.sample(AgentId::from_index(index), tick, false)
            });
            if index == 0 {
                recorder.progress(tick);
            }
        }
        let metrics = CaseMetrics::of(&steps, &study.params.limits, study.settle_tolerance_m, None);
        cases.push(CaseOutcome {
            name: case.name.clone(),
            label: label(case),
            kind: CaseKind::Velocity,
            noise: case.noise,
            steps,
            metrics,
        });
    }
    let sweeps: Vec<SweepOutcome> = study
        .sweeps
        .iter()
        .enumerate()
        .map(|(i, s)| sweep(study, s, i, timing, scenario.run.seed))
        .collect();
    let claims = claims(study, &cases, &sweeps);
    TrackingOutcome {
        cases,
        sweeps,
        claims,
    }
}

fn timing(study: &UavStudy, scenario: &Scenario) -> LoopTiming {
    LoopTiming {
        plant_dt_s: scenario.run.dt,
        control_period_steps: ((study.control_period_secs / scenario.run.dt).round() as usize)
            .max(1),
        duration_s: scenario.run.duration,
    }
}

/// What the case runs, with its equations.
fn label(case: &UavCase) -> String {
    let base = match case.controller {
        UavController::Saturation => "saturation controller (5.34)/(5.35)".to_string(),
        UavController::ClippedKanayama(t) => {
            let g = t.gains();
            format!(
                "Kanayama clipped to 𝒰₁ (K_x = {:.3}, K_y = {:.5}, K_ψ = {:.4})",
                g.k_x, g.k_y, g.k_heading
            )
        }
    };
    match (case.noise, case.uncertainty) {
        (false, false) => base,
        (true, false) => format!("{base}, sensor noise"),
        (false, true) => format!("{base}, input uncertainty"),
        (true, true) => format!("{base}, sensor noise and input uncertainty"),
    }
}

/// One case from one starting pose; `stream` keeps its noise apart from the other cases'.
fn fly(
    study: &UavStudy,
    case: &UavCase,
    stream: usize,
    initial: Pose,
    timing: LoopTiming,
    seed: u64,
) -> Vec<super::CaseStep> {
    let plant = match study.plant {
        UavPlant::Kinematic => VelocityPlant::Kinematic,
        UavPlant::Autopilot => VelocityPlant::Autopilot {
            constants: study.params.autopilot,
            initial_v: study.initial_speed,
        },
    };
    let disturbances = Disturbances {
        noise: study.noise.filter(|_| case.noise),
        uncertainty: study.uncertainty.filter(|_| case.uncertainty),
        seed,
        stream: stream as u64,
    };
    let saturation = SaturationController::new(&study.params);
    let tracker: Box<dyn VelocityTracker> = match case.controller {
        UavController::Saturation => Box::new(saturation),
        UavController::ClippedKanayama(t) => Box::new(ClippedKanayama {
            gains: t.gains(),
            limits: study.params.limits,
        }),
    };
    run_velocity(
        tracker.as_ref(),
        &study.reference.trajectory,
        initial,
        Drive::Plant(plant),
        timing,
        disturbances,
    )
}

/// The starting poses of sweep `index`: uniform in the box around the reference's start.
pub fn sweep_starts(study: &UavStudy, sweep: &Sweep, index: usize, seed: u64) -> Vec<Pose> {
    let start = study.reference.trajectory.sample(0.0).pose;
    let mut rng = control::disturbance::rng_at(control::disturbance::NoiseKey {
        seed,
        stream: SWEEP_STREAM + index as u64,
        step: 0,
    });
    let mut draw = |half: f64| {
        if half > 0.0 {
            rng.random_range(-half..=half)
        } else {
            0.0
        }
    };
    (0..sweep.count)
        .map(|_| {
            let dx = draw(sweep.position_m);
            let dy = draw(sweep.position_m);
            let dh = draw(sweep.heading_rad);
            Pose::new(start.x + dx, start.y + dy, start.heading + dh)
        })
        .collect()
}

fn sweep(study: &UavStudy, s: &Sweep, index: usize, timing: LoopTiming, seed: u64) -> SweepOutcome {
    let starts = sweep_starts(study, s, index, seed);
    // errors[case][start] = (∫‖e‖dt, final error)
    let errors: Vec<Vec<(f64, f64)>> = study
        .cases
        .iter()
        .enumerate()
        .map(|(c, case)| {
            starts
                .iter()
                .map(|p| {
                    let steps = fly(study, case, c, *p, timing, seed);
                    let m = CaseMetrics::of(
                        &steps,
                        &study.params.limits,
                        study.settle_tolerance_m,
                        None,
                    );
                    (m.integrated_position_error_m_s, m.final_position_error_m)
                })
                .collect()
        })
        .collect();
    let best: Vec<usize> = (0..starts.len())
        .map(|k| {
            (0..errors.len())
                .min_by(|&a, &b| errors[a][k].0.total_cmp(&errors[b][k].0))
                .unwrap_or(0)
        })
        .collect();
    SweepOutcome {
        name: s.name.clone(),
        count: s.count,
        position_m: s.position_m,
        heading_rad: s.heading_rad,
        cases: study
            .cases
            .iter()
            .zip(&errors)
            .enumerate()
            .map(|(c, (case, e))| SweepCase {
                name: case.name.clone(),
                total_integrated_error_m_s: e.iter().map(|x| x.0).sum(),
                worst_final_position_error_m: e.iter().map(|x| x.1).fold(0.0, f64::max),
                best_on: best.iter().filter(|b| **b == c).count(),
            })
            .collect(),
    }
}

fn claims(study: &UavStudy, cases: &[CaseOutcome], sweeps: &[SweepOutcome]) -> Vec<Claim> {
    let mut claims = Vec::new();
    let tol = study.settle_tolerance_m;
    for (case, out) in study.cases.iter().zip(cases) {
        if case.controller != UavController::Saturation {
            continue;
        }
        let m = &out.metrics;
        claims.push(Claim::new(
            format!("{}-commands-inside-limits", case.name),
            format!("{}: v^c and ω^c satisfy their constraints 𝒰₁ (5.4) at every update (Lemma 5.2.3, Fig. 5.5); updates outside", case.name),
            m.updates_outside_limits == 0,
            Some(m.updates_outside_limits as f64),
            Some(0.0),
        ));
        let what = if case.noise || case.uncertainty {
            "the tracking error stays bounded under noise/uncertainty (Lemmas 5.2.4/5.2.5, Fig. 5.7)"
        } else {
            "the tracking error converges (Theorem 5.2.3, Fig. 5.4)"
        };
        claims.push(Claim::new(
            format!("{}-tracks", case.name),
            format!("{}: {what}: the position error stays within settle_tolerance = {tol} m until the end, from t (s) =", case.name),
            m.settle_time_s.is_some(),
            m.settle_time_s,
            None,
        ));
        for (other, theirs) in study.cases.iter().zip(cases) {
            let comparable = matches!(other.controller, UavController::ClippedKanayama(_))
                && other.noise == case.noise
                && other.uncertainty == case.uncertainty;
            if !comparable {
                continue;
            }
            let (a, b) = (
                m.integrated_position_error_m_s,
                theirs.metrics.integrated_position_error_m_s,
            );
            claims.push(Claim::new(
                format!("{}-beats-{}", case.name, other.name),
                format!("{} tracks better than {} (the clipped design does not account for the constraints, Figs. 5.3/5.4): ∫‖p_r − p‖dt (m·s), ours vs the baseline's", case.name, other.name),
                a < b,
                Some(a),
                Some(b),
            ));
            for (s, out) in study.sweeps.iter().zip(sweeps).filter(|(s, _)| s.claim) {
                let total = |name: &str| {
                    out.cases
                        .iter()
                        .find(|c| c.name == name)
                        .map_or(f64::NAN, |c| c.total_integrated_error_m_s)
                };
                let (a, b) = (total(&case.name), total(&other.name));
                claims.push(Claim::new(
                    format!("{}-beats-{}-on-{}", case.name, other.name, s.name),
                    format!("{} tracks better than {} over sweep {:?} ({} starts within ±{} m, ±{} rad): Σ∫‖p_r − p‖dt (m·s), ours vs the baseline's", case.name, other.name, s.name, s.count, s.position_m, s.heading_rad),
                    a < b,
                    Some(a),
                    Some(b),
                ));
            }
        }
    }
    claims
}
