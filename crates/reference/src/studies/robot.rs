//! Sec. 5.3: a mobile robot under the UAV-like constraints (5.45) tracks a reference inside
//! (5.47), one robot per case — the saturation (5.58)/(5.59) and discontinuous (5.56)/(5.57)
//! velocity laws on the kinematic robot (5.43), and both under nonsmooth backstepping
//! (5.61)/(5.62) on the dynamic robot (5.44) with `|F| ≤ F_max`, `|τ| ≤ τ_max`.

use control::disturbance::{NoiseKey, PoseNoise};
use control::robot::{
    BacksteppingController, DiscontinuousVelocityController, RobotParams, RobotState,
    SaturationVelocityController, VelocityLaw, simulate_dynamic_tracking,
};
use control::trajectory::{Pose, Trajectory};
use control::uav::{LoopTiming, TrackingError, VelocityCommand, VelocityPlant};
use scenario::{RobotCase, RobotLaw, RobotPlant, RobotStudy, Scenario};

use super::tracking::{Disturbances, run_velocity};
use super::{CaseKind, CaseMetrics, CaseOutcome, CaseStep, Claim, Recorder, TrackingOutcome};

/// "Far more" switching: the discontinuous law's commands jump at least this many times as
/// often as the saturation law's, and vary at least this many times as much.
const SWITCHING_FACTOR: f64 = 5.0;

/// Runs every case on the common reference.
pub(crate) fn run(
    study: &RobotStudy,
    scenario: &Scenario,
    recorder: &mut Recorder<'_>,
) -> TrackingOutcome {
    let trajectory = &study.reference.trajectory;
    let initial = study.initial.pose(&trajectory.sample(0.0).pose);
    let timing = LoopTiming {
        plant_dt_s: scenario.run.dt,
        control_period_steps: ((study.control_period_secs / scenario.run.dt).round() as usize)
            .max(1),
        duration_s: scenario.run.duration,
    };
    let per_update = timing.control_period_steps as u64;
    let seed = scenario.run.seed;
    let mut cases = Vec::with_capacity(study.cases.len());
    for (index, case) in study.cases.iter().enumerate() {
        let noise = study.noise.filter(|_| case.noise);
        let steps = match case.plant {
            RobotPlant::Kinematic => {
                let disturbances = Disturbances {
                    noise,
                    uncertainty: None,
                    seed,
                    stream: index as u64,
                };
                let p = &study.params;
                match case.law {
                    RobotLaw::Saturation => run_velocity(
                        &SaturationVelocityController::new(p),
                        trajectory,
                        initial,
                        VelocityPlant::Kinematic,
                        timing,
                        disturbances,
                    ),
                    RobotLaw::Discontinuous => run_velocity(
                        &DiscontinuousVelocityController::new(p),
                        trajectory,
                        initial,
                        VelocityPlant::Kinematic,
                        timing,
                        disturbances,
                    ),
                }
            }
            RobotPlant::Backstepping => {
                let start = RobotState {
                    pose: initial,
                    v: study.initial_speed,
                    omega: study.initial_turn_rate,
                };
                let p = &study.params;
                let key = (seed, 2 * index as u64);
                match case.law {
                    RobotLaw::Saturation => backstepping(
                        SaturationVelocityController::new(p),
                        p,
                        trajectory,
                        start,
                        timing,
                        noise,
                        key,
                    ),
                    RobotLaw::Discontinuous => backstepping(
                        DiscontinuousVelocityController::new(p),
                        p,
                        trajectory,
                        start,
                        timing,
                        noise,
                        key,
                    ),
                }
            }
        };
        let last = steps.len().saturating_sub(1);
        for (k, step) in steps.iter().enumerate() {
            let tick = k as u64 * per_update;
            recorder.sample(k as u64, k == last, || step.sample(index, tick, true));
            if index == 0 {
                recorder.progress(tick);
            }
        }
        let actuators = (case.plant == RobotPlant::Backstepping).then_some(&study.params.actuators);
        let metrics = CaseMetrics::of(
            &steps,
            &study.params.limits,
            study.settle_tolerance_m,
            actuators,
        );
        cases.push(CaseOutcome {
            name: case.name.clone(),
            label: label(case),
            kind: match case.plant {
                RobotPlant::Kinematic => CaseKind::Velocity,
                RobotPlant::Backstepping => CaseKind::Backstepping,
            },
            noise: case.noise,
            steps,
            metrics,
        });
    }
    let claims = claims(study, &cases);
    TrackingOutcome {
        cases,
        sweeps: Vec::new(),
        claims,
    }
}

fn label(case: &RobotCase) -> String {
    let law = match case.law {
        RobotLaw::Saturation => "saturation law (5.58)/(5.59)",
        RobotLaw::Discontinuous => "discontinuous law (5.56)/(5.57)",
    };
    let plant = match case.plant {
        RobotPlant::Kinematic => "on the kinematic robot (5.43)",
        RobotPlant::Backstepping => "under nonsmooth backstepping (5.61)/(5.62)",
    };
    let noise = if case.noise { ", vision noise" } else { "" };
    format!("{law} {plant}{noise}")
}

/// `control::robot::simulate_dynamic_tracking` with the study's noise, as [`CaseStep`]s (the
/// error recorded is the true one, whatever the controller measured).
fn backstepping<L: VelocityLaw>(
    law: L,
    params: &RobotParams,
    trajectory: &Trajectory,
    start: RobotState,
    timing: LoopTiming,
    noise: Option<PoseNoise>,
    (seed, stream): (u64, u64),
) -> Vec<CaseStep> {
    let controller = BacksteppingController::new(law, params);
    let measure = |k: usize, s: &RobotState| match &noise {
        Some(n) => RobotState {
            pose: n.corrupt_at(
                &s.pose,
                NoiseKey {
                    seed,
                    stream,
                    step: k as u64,
                },
            ),
            ..*s
        },
        None => *s,
    };
    simulate_dynamic_tracking(&controller, trajectory, start, params, timing, measure)
        .into_iter()
        .map(|d| CaseStep {
            t_s: d.t_s,
            pose: d.state.pose,
            velocity: VelocityCommand {
                v: d.state.v,
                omega: d.state.omega,
            },
            reference: d.reference,
            command: d.output.phi,
            force_torque: Some(d.output.force_torque),
            clipped: d.clipped,
            error: TrackingError::new(&d.state.pose, &d.reference.pose),
        })
        .collect()
}

fn claims(study: &RobotStudy, cases: &[CaseOutcome]) -> Vec<Claim> {
    let mut claims = Vec::new();
    let tol = study.settle_tolerance_m;
    let limits = &study.params.limits;
    let actuators = &study.params.actuators;
    for (case, out) in study.cases.iter().zip(cases) {
        let m = &out.metrics;
        let n = &case.name;
        claims.push(Claim::new(
            format!("{n}-tracks"),
            format!("{n}: the robot tracks the reference (Figs. 5.13/5.16/5.20): the position error stays within settle_tolerance = {tol} m until the end, from t (s) ="),
            m.settle_time_s.is_some(),
            m.settle_time_s,
            None,
        ));
        match case.plant {
            RobotPlant::Kinematic => claims.push(Claim::new(
                format!("{n}-commands-inside-limits"),
                format!("{n}: v^c ∈ [{}, {}] m/s and |ω^c| ≤ {} rad/s (5.45) at every update (Figs. 5.14/5.21); updates outside", limits.v_min, limits.v_max, limits.omega_max),
                m.updates_outside_limits == 0,
                Some(m.updates_outside_limits as f64),
                Some(0.0),
            )),
            RobotPlant::Backstepping => {
                let f = m.max_abs_force_n.unwrap_or(f64::NAN);
                let t = m.max_abs_torque_n_m.unwrap_or(f64::NAN);
                claims.push(Claim::new(
                    format!("{n}-force-within-limit"),
                    format!("{n}: |F| ≤ {} N at every update, before any clipping (Sec. 5.3.3, Fig. 5.18); largest |F| (N)", actuators.force_n),
                    f <= actuators.force_n,
                    Some(f),
                    Some(actuators.force_n),
                ));
                claims.push(Claim::new(
                    format!("{n}-torque-within-limit"),
                    format!("{n}: |τ| ≤ {} N·m at every update, before any clipping (Sec. 5.3.3, Fig. 5.18); largest |τ| (N·m)", actuators.torque_n_m),
                    t <= actuators.torque_n_m,
                    Some(t),
                    Some(actuators.torque_n_m),
                ));
            }
        }
    }
    // Fig. 5.14: "the velocities of the discontinuous controller switch frequently in time",
    // for each pair of kinematic cases with the same noise.
    for (dis, d) in study.cases.iter().zip(cases) {
        for (sat, s) in study.cases.iter().zip(cases) {
            let pair = dis.law == RobotLaw::Discontinuous
                && sat.law == RobotLaw::Saturation
                && dis.plant == RobotPlant::Kinematic
                && sat.plant == RobotPlant::Kinematic
                && dis.noise == sat.noise;
            if !pair {
                continue;
            }
            let (dm, sm) = (&d.metrics, &s.metrics);
            let switches =
                |m: &CaseMetrics| (m.speed_command_switches + m.turn_rate_command_switches) as f64;
            claims.push(Claim::new(
                format!("{}-switches-more-than-{}", dis.name, sat.name),
                format!("{} switches far more than {} (Fig. 5.14): command jumps larger than half the range, at least {SWITCHING_FACTOR}× as many; counts", dis.name, sat.name),
                switches(dm) >= SWITCHING_FACTOR * switches(sm).max(1.0),
                Some(switches(dm)),
                Some(switches(sm)),
            ));
            claims.push(Claim::new(
                format!("{}-varies-more-than-{}", dis.name, sat.name),
                format!("{}'s turn-rate command varies far more than {}'s (Fig. 5.14): total variation of ω^c at least {SWITCHING_FACTOR}× (rad/s)", dis.name, sat.name),
                dm.turn_rate_command_variation >= SWITCHING_FACTOR * sm.turn_rate_command_variation,
                Some(dm.turn_rate_command_variation),
                Some(sm.turn_rate_command_variation),
            ));
        }
    }
    claims
}

/// The pose the dynamic and kinematic cases start from (for tests and plots).
pub fn initial_pose(study: &RobotStudy) -> Pose {
    study
        .initial
        .pose(&study.reference.trajectory.sample(0.0).pose)
}
