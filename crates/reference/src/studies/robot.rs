//! Sec. 5.3: a mobile robot under the UAV-like constraints (5.45) tracks a reference inside
//! (5.47), one robot per case — the saturation (5.58)/(5.59) and discontinuous (5.56)/(5.57)
//! velocity laws on the kinematic robot (5.43), and both under nonsmooth backstepping
//! (5.61)/(5.62) on the dynamic robot (5.44) with `|F| ≤ F_max`, `|τ| ≤ τ_max`, and the velocity
//! laws through the testbed's PID wheel loop (Fig. 5.11, `control::robot::WheelLoop`).

use control::disturbance::{NoiseKey, PoseNoise};
use control::robot::{
    BacksteppingController, DiscontinuousVelocityController, RobotParams, RobotState,
    SaturationVelocityController, VelocityLaw, simulate_dynamic_tracking,
};
use control::trajectory::{Pose, Trajectory};
use control::uav::{LoopTiming, TrackingError, VelocityCommand, VelocityPlant};
use scenario::{RobotCase, RobotLaw, RobotPlant, RobotStudy, Scenario};
use wire::AgentId;

use super::tracking::{Disturbances, Drive, run_velocity};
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
            RobotPlant::Kinematic | RobotPlant::Wheels => {
                // Invariant: resolve gives `wheels` whenever a case has plant = "wheels".
                let drive = match (case.plant, study.wheels) {
                    (RobotPlant::Wheels, Some(w)) => Drive::Wheels(
                        w,
                        VelocityCommand {
                            v: study.initial_speed,
                            omega: study.initial_turn_rate,
                        },
                    ),
                    _ => Drive::Plant(VelocityPlant::Kinematic),
                };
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
                        drive,
                        timing,
                        disturbances,
                    ),
                    RobotLaw::Discontinuous => run_velocity(
                        &DiscontinuousVelocityController::new(p),
                        trajectory,
                        initial,
                        drive,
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
            recorder.sample(tick, k == last, || {
                step.sample(AgentId::from_index(index), tick, true)
            });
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
                RobotPlant::Kinematic | RobotPlant::Wheels => CaseKind::Velocity,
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
        RobotPlant::Wheels => {
            "through the PID wheel loop (Fig. 5.11) on the kinematic robot (5.43)"
        }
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
            RobotPlant::Kinematic | RobotPlant::Wheels => claims.push(Claim::new(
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
                && dis.plant != RobotPlant::Backstepping
                && dis.plant == sat.plant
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
    claims.extend(backstepping_switching(study, cases));
    claims
}

/// Figs. 5.17/5.18, Sec. 5.3.3: "compared to the case using nonsmooth backstepping for the
/// saturation velocity controller, switching phenomena for actual linear and angular velocities
/// and control forces and torques are more severe than in the case of using nonsmooth
/// backstepping for the discontinuous controller". The sentence compares the two cases without
/// saying cleanly which is worse; read with Fig. 5.14 (the discontinuous law "switch[es]
/// frequently") and the text's "however", it says the discontinuous law under backstepping
/// switches more — the project's reading, stated in the claim. Measured as the total variation
/// of actual v, actual ω, F and τ over the run, for each pair of backstepping cases with the
/// same noise: held when the discontinuous case's is larger in all four.
fn backstepping_switching(study: &RobotStudy, cases: &[CaseOutcome]) -> Vec<Claim> {
    let variation = |out: &CaseOutcome, f: &dyn Fn(&super::CaseStep) -> f64| -> f64 {
        out.steps
            .windows(2)
            .map(|w| (f(&w[1]) - f(&w[0])).abs())
            .sum()
    };
    let four = |out: &CaseOutcome| -> [f64; 4] {
        let ft = |s: &super::CaseStep| s.force_torque.unwrap_or_default();
        [
            variation(out, &|s| s.velocity.v),
            variation(out, &|s| s.velocity.omega),
            variation(out, &|s| ft(s).force_n),
            variation(out, &|s| ft(s).torque_n_m),
        ]
    };
    let mut claims = Vec::new();
    for (dis, d) in study.cases.iter().zip(cases) {
        for (sat, s) in study.cases.iter().zip(cases) {
            let pair = dis.law == RobotLaw::Discontinuous
                && sat.law == RobotLaw::Saturation
                && dis.plant == RobotPlant::Backstepping
                && sat.plant == RobotPlant::Backstepping
                && dis.noise == sat.noise;
            if !pair {
                continue;
            }
            let (dv, sv) = (four(d), four(s));
            let names = ["actual v (m/s)", "actual ω (rad/s)", "F (N)", "τ (N·m)"];
            let mut numbers = Vec::new();
            for (k, name) in names.iter().enumerate() {
                numbers.push((format!("{}: total variation of {name}", dis.name), dv[k]));
                numbers.push((format!("{}: total variation of {name}", sat.name), sv[k]));
            }
            let claim = Claim::new(
                format!("{}-switches-more-than-{}", dis.name, sat.name),
                format!(
                    "Figs. 5.17/5.18: under nonsmooth backstepping, switching of the actual linear and angular velocities and of the forces and torques is more severe with the discontinuous law ({}) than with the saturation law ({}) — the project's reading of the text's sentence; total variation of actual v, actual ω, F and τ larger in all four",
                    dis.name, sat.name
                ),
                dv.iter().zip(&sv).all(|(a, b)| a > b),
                None,
                None,
            );
            claims.push(claim.with_numbers(numbers.iter().map(|(n, v)| (n.as_str(), *v))));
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
