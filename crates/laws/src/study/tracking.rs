//! What the tracking studies (Sec. 5.2.4, 5.3) share: the sampled velocity-commanded loop with
//! sensor noise and input uncertainty, the per-case trace and its numbers, the sweeps, the
//! summary block and the figures of one group of cases.
//!
//! Telemetry per case (one agent each) and update: `xi = []`; `state = [x, y, θ, v, ω]` (the
//! true pose and the vehicle's actual speed and turn rate); `desired = [x_r, y_r, θ_r, v_r, ω_r]`;
//! `controls = [v^c, ω^c]` for the UAV, `[v^c, ω^c, F, τ]` for the robot (`F = τ = 0` on the
//! kinematic robot; under backstepping `v^c, ω^c` is the velocity law `φ` and `F, τ` the law's
//! output before clipping); `tracking_error = ‖(x_r − x, y_r − y)‖`; `goal_error = |θ_e|`
//! (the heading error of (5.6)); `sync_error = 0`.

use control::disturbance::{InputUncertainty, NoiseKey, PoseNoise, perturb_command};
use control::robot::{ActuatorLimits, ForceTorque, WheelLoop};
use control::trajectory::{Pose, ReferenceSample, Trajectory};
use control::uav::{
    AutopilotState, LoopTiming, TrackingError, VelocityCommand, VelocityLimits, VelocityPlant,
    VelocityTracker, step_autopilot, step_kinematics,
};
use rundata::figure::{BLACK, Line, Marker, Panel, Rgb, Shape, color};
use rundata::{Claim, Figure, Sample};
use serde::Serialize;
use wire::{AgentId, VehicleSample};

use super::{FigureNote, TextNumber};

/// The telemetry columns of a tracking case with `controls` control values.
pub(crate) fn columns(controls: usize) -> Vec<String> {
    let mut names: Vec<String> = (1..=5).map(|c| format!("state_{c}")).collect();
    names.extend((1..=5).map(|c| format!("desired_{c}")));
    names.extend((1..=controls).map(|c| format!("control_{c}")));
    names.extend(["tracking_error", "goal_error", "sync_error"].map(String::from));
    names
}

/// Whether a case commands velocities or forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CaseKind {
    /// `(v^c, ω^c)` to a kinematic vehicle or to autopilots.
    Velocity,
    /// `(F, τ)` from nonsmooth backstepping (5.61)/(5.62).
    Backstepping,
}

/// One vehicle at one controller update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseStep {
    /// Time (s).
    pub t_s: f64,
    /// True pose.
    pub pose: Pose,
    /// The vehicle's actual `(v, ω)` at the update.
    pub velocity: VelocityCommand,
    /// The reference.
    pub reference: ReferenceSample,
    /// The velocity law's `(v^c, ω^c)` (for backstepping, `φ(t, χ)`).
    pub command: VelocityCommand,
    /// The backstepping law's `(F, τ)` before actuator clipping.
    pub force_torque: Option<ForceTorque>,
    /// Whether the actuators clipped `(F, τ)`.
    pub clipped: bool,
    /// True error coordinates (5.6).
    pub error: TrackingError,
}

impl CaseStep {
    /// The telemetry row of this update for agent `agent` at tick `tick`; `with_forces` adds
    /// `F, τ` to the controls.
    pub(crate) fn sample(&self, agent: AgentId, tick: u64, with_forces: bool) -> Sample {
        let (p, r) = (&self.pose, &self.reference);
        let mut controls = vec![self.command.v, self.command.omega];
        if with_forces {
            let ft = self.force_torque.unwrap_or_default();
            controls.extend([ft.force_n, ft.torque_n_m]);
        }
        Sample {
            agent,
            tick,
            time: self.t_s,
            xi: Vec::new(),
            vehicle: Some(VehicleSample {
                state: vec![p.x, p.y, p.heading, self.velocity.v, self.velocity.omega],
                desired: vec![r.pose.x, r.pose.y, r.pose.heading, r.v, r.omega],
                controls,
                tracking_error: self.error.position_norm(),
                goal_error: self.error.heading_e.abs(),
                sync_error: 0.0,
            }),
        }
    }
}

/// One case's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CaseMetrics {
    /// `∫ ‖(x_r − x, y_r − y)‖ dt` (m·s), the comparison metric.
    pub integrated_position_error_m_s: f64,
    /// Largest position error (m).
    pub max_position_error_m: f64,
    /// Position error at the last update (m).
    pub final_position_error_m: f64,
    /// `|ψ_e|` at the last update (rad).
    pub final_heading_error_rad: f64,
    /// Largest position error over the second half of the run (m).
    pub tail_max_position_error_m: f64,
    /// From when on the position error stays within the study's `settle_tolerance` (s); none
    /// if it is outside at the end.
    pub settle_time_s: Option<f64>,
    /// `Σ |v^c_k − v^c_{k−1}|` (m/s).
    pub speed_command_variation: f64,
    /// `Σ |ω^c_k − ω^c_{k−1}|` (rad/s).
    pub turn_rate_command_variation: f64,
    /// Updates where `v^c` jumps by more than half of `v_max − v_min`.
    pub speed_command_switches: usize,
    /// Updates where `ω^c` jumps by more than `ω_max`.
    pub turn_rate_command_switches: usize,
    /// Smallest `v^c` (m/s).
    pub min_speed_command: f64,
    /// Largest `v^c` (m/s).
    pub max_speed_command: f64,
    /// Largest `|ω^c|` (rad/s).
    pub max_abs_turn_rate_command: f64,
    /// Updates with `(v^c, ω^c)` outside 𝒰₁ (5.4)/(5.45).
    pub updates_outside_limits: usize,
    /// Largest actual speed `v` (m/s): under backstepping the constraints bind `φ`, not the
    /// dynamic robot's `v`, which may overshoot them.
    pub max_actual_speed: f64,
    /// Largest actual `|ω|` (rad/s).
    pub max_abs_actual_turn_rate: f64,
    /// `∫ ((v^c − v_r)² + (ω^c − ω_r)²) dt`, the feedback part of the commands.
    pub feedback_effort: f64,
    /// Largest `|F|` of the law (N), backstepping only.
    pub max_abs_force_n: Option<f64>,
    /// Largest `|τ|` of the law (N·m), backstepping only.
    pub max_abs_torque_n_m: Option<f64>,
    /// `Σ |F_k − F_{k−1}|` (N), backstepping only.
    pub force_variation: Option<f64>,
    /// `Σ |τ_k − τ_{k−1}|` (N·m), backstepping only.
    pub torque_variation: Option<f64>,
    /// Updates where `(F, τ)` exceeded the actuator limits, backstepping only.
    pub updates_beyond_actuators: Option<usize>,
    /// `Σ |ω_k − ω_{k−1}|` of the actual turn rate (rad/s), backstepping only.
    pub turn_rate_variation: Option<f64>,
}

impl CaseMetrics {
    /// The numbers of `steps` (equally spaced updates) against `limits`, settling within
    /// `settle_tolerance_m`; `backstepping` adds the force and torque numbers.
    pub fn of(
        steps: &[CaseStep],
        limits: &VelocityLimits,
        settle_tolerance_m: f64,
        backstepping: Option<&ActuatorLimits>,
    ) -> Self {
        let dt = if steps.len() > 1 {
            steps[1].t_s - steps[0].t_s
        } else {
            0.0
        };
        let err = |s: &CaseStep| s.error.position_norm();
        let t_end = steps.last().map_or(0.0, |s| s.t_s);
        let max = |it: &mut dyn Iterator<Item = f64>| it.fold(0.0, f64::max);
        let variation = |f: &dyn Fn(&CaseStep) -> f64| -> f64 {
            steps.windows(2).map(|w| (f(&w[1]) - f(&w[0])).abs()).sum()
        };
        let jumps = |f: &dyn Fn(&CaseStep) -> f64, size: f64| -> usize {
            steps
                .windows(2)
                .filter(|w| (f(&w[1]) - f(&w[0])).abs() > size)
                .count()
        };
        let last_outside = steps.iter().rposition(|s| err(s) > settle_tolerance_m);
        let settle_time_s = match last_outside {
            None => steps.first().map(|s| s.t_s),
            Some(k) => steps.get(k + 1).map(|s| s.t_s),
        };
        let force = |s: &CaseStep| s.force_torque.unwrap_or_default().force_n;
        let torque = |s: &CaseStep| s.force_torque.unwrap_or_default().torque_n_m;
        let bs = |v: f64| backstepping.map(|_| v);
        Self {
            integrated_position_error_m_s: steps.iter().map(err).sum::<f64>() * dt,
            max_position_error_m: max(&mut steps.iter().map(err)),
            final_position_error_m: steps.last().map_or(0.0, err),
            final_heading_error_rad: steps.last().map_or(0.0, |s| s.error.heading_e.abs()),
            tail_max_position_error_m: max(&mut steps
                .iter()
                .filter(|s| s.t_s >= 0.5 * t_end)
                .map(err)),
            settle_time_s,
            speed_command_variation: variation(&|s| s.command.v),
            turn_rate_command_variation: variation(&|s| s.command.omega),
            speed_command_switches: jumps(&|s| s.command.v, 0.5 * (limits.v_max - limits.v_min)),
            turn_rate_command_switches: jumps(&|s| s.command.omega, limits.omega_max),
            min_speed_command: steps
                .iter()
                .map(|s| s.command.v)
                .fold(f64::INFINITY, f64::min),
            max_speed_command: steps
                .iter()
                .map(|s| s.command.v)
                .fold(f64::NEG_INFINITY, f64::max),
            max_abs_turn_rate_command: max(&mut steps.iter().map(|s| s.command.omega.abs())),
            updates_outside_limits: steps.iter().filter(|s| !limits.contains(s.command)).count(),
            max_actual_speed: steps
                .iter()
                .map(|s| s.velocity.v)
                .fold(f64::NEG_INFINITY, f64::max),
            max_abs_actual_turn_rate: max(&mut steps.iter().map(|s| s.velocity.omega.abs())),
            feedback_effort: steps
                .iter()
                .map(|s| {
                    (s.command.v - s.reference.v).powi(2)
                        + (s.command.omega - s.reference.omega).powi(2)
                })
                .sum::<f64>()
                * dt,
            max_abs_force_n: bs(max(&mut steps.iter().map(|s| force(s).abs()))),
            max_abs_torque_n_m: bs(max(&mut steps.iter().map(|s| torque(s).abs()))),
            force_variation: bs(variation(&force)),
            torque_variation: bs(variation(&torque)),
            updates_beyond_actuators: backstepping.map(|a| {
                steps
                    .iter()
                    .filter(|s| !a.contains(s.force_torque.unwrap_or_default()))
                    .count()
            }),
            turn_rate_variation: bs(variation(&|s| s.velocity.omega)),
        }
    }
}

/// One case of a tracking study.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseOutcome {
    /// The case's name in the scenario.
    pub name: String,
    /// What it runs, with its equations.
    pub label: String,
    /// Velocity-commanded or backstepping.
    pub kind: CaseKind,
    /// Whether it saw sensor noise.
    pub noise: bool,
    /// Every controller update.
    pub steps: Vec<CaseStep>,
    /// Its numbers.
    pub metrics: CaseMetrics,
}

/// One case's totals over a sweep of starting poses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepCase {
    /// The case.
    pub name: String,
    /// `Σ` over the starts of `∫ ‖p_r − p‖ dt` (m·s).
    pub total_integrated_error_m_s: f64,
    /// The largest final position error over the starts (m).
    pub worst_final_position_error_m: f64,
    /// Starts on which this case had the smallest integrated error.
    pub best_on: usize,
}

/// A sweep: the cases flown from `count` seeded starting poses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepOutcome {
    /// The sweep's name.
    pub name: String,
    /// Number of starts.
    pub count: usize,
    /// Half-width of the position box (m).
    pub position_m: f64,
    /// Half-width of the heading interval (rad).
    pub heading_rad: f64,
    /// Per case.
    pub cases: Vec<SweepCase>,
}

/// The outcome of a tracking study (the UAV's or the robot's).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingOutcome {
    /// The cases, in the scenario's order.
    pub cases: Vec<CaseOutcome>,
    /// The sweeps, in the scenario's order (the UAV's; none for the robot).
    pub sweeps: Vec<SweepOutcome>,
    /// The text's claims, checked.
    pub claims: Vec<Claim>,
}

/// Sensor noise and input uncertainty of one case, drawn from `(seed, stream)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Disturbances {
    /// Noise on the measured pose.
    pub noise: Option<PoseNoise>,
    /// Uncertainty `Δu` on the applied command.
    pub uncertainty: Option<InputUncertainty>,
    /// The run's seed.
    pub seed: u64,
    /// This case's stream (noise uses `2·stream`, uncertainty `2·stream + 1`).
    pub stream: u64,
}

/// What a velocity-commanded case drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Drive {
    /// A plant of `control::uav` (the kinematic model, or the UAV's autopilots).
    Plant(VelocityPlant),
    /// The kinematic robot (5.43) through the PID wheel loop of Fig. 5.11, its wheels turning at
    /// the given `(v, ω)` at t = 0. The loop steps at the plant step; the robot moves over a
    /// step with the actual `(v^a, ω^a)` at its start.
    Wheels(WheelLoop, VelocityCommand),
}

/// The sampled loop of `control::uav::simulate_velocity_tracking`, recording what the studies
/// need: the tracker runs every `control_period_steps` plant steps on the measured pose, the
/// applied command (the tracker's, perturbed by `Δu`) is held while the plant integrates.
pub(crate) fn run_velocity(
    tracker: &dyn VelocityTracker,
    trajectory: &Trajectory,
    initial: Pose,
    drive: Drive,
    timing: LoopTiming,
    disturbances: Disturbances,
) -> Vec<CaseStep> {
    let per_update = timing.control_period_steps.max(1);
    let update_dt = timing.plant_dt_s * per_update as f64;
    let updates = (timing.duration_s / update_dt).round() as usize;
    let (plant, mut wheels) = match drive {
        Drive::Plant(plant) => (plant, None),
        Drive::Wheels(wheels, at) => (
            VelocityPlant::Kinematic,
            Some((wheels, wheels.state_at(at))),
        ),
    };
    let mut state = AutopilotState {
        pose: initial,
        v: match plant {
            VelocityPlant::Autopilot { initial_v, .. } => initial_v,
            VelocityPlant::Kinematic => 0.0,
        },
    };
    let key = |stream: u64, k: usize| NoiseKey {
        seed: disturbances.seed,
        stream,
        step: k as u64,
    };
    let mut out = Vec::with_capacity(updates);
    for k in 0..updates {
        let t_s = k as f64 * update_dt;
        let reference = trajectory.sample(t_s);
        let measured = match &disturbances.noise {
            Some(n) => n.corrupt_at(&state.pose, key(2 * disturbances.stream, k)),
            None => state.pose,
        };
        let command = tracker.velocity_command(&measured, &reference);
        let applied = match &disturbances.uncertainty {
            Some(u) => perturb_command(command, u.sample_at(key(2 * disturbances.stream + 1, k))),
            None => command,
        };
        let velocity = match (&wheels, plant) {
            (Some((w, s)), _) => w.body_velocity(s.actual_v),
            (None, VelocityPlant::Kinematic) => applied,
            (None, VelocityPlant::Autopilot { .. }) => VelocityCommand {
                v: state.v,
                omega: applied.omega,
            },
        };
        out.push(CaseStep {
            t_s,
            pose: state.pose,
            velocity,
            reference,
            command,
            force_torque: None,
            clipped: false,
            error: TrackingError::new(&state.pose, &reference.pose),
        });
        for _ in 0..per_update {
            if let Some((w, s)) = &mut wheels {
                let actual = w.body_velocity(s.actual_v);
                state = AutopilotState {
                    pose: step_kinematics(&state.pose, actual, timing.plant_dt_s),
                    v: actual.v,
                };
                w.step(s, applied, timing.plant_dt_s);
                continue;
            }
            state = match plant {
                VelocityPlant::Kinematic => AutopilotState {
                    pose: step_kinematics(&state.pose, applied, timing.plant_dt_s),
                    v: applied.v,
                },
                VelocityPlant::Autopilot { constants, .. } => {
                    step_autopilot(&state, applied, &constants, timing.plant_dt_s)
                }
            };
        }
    }
    out
}

/// One case in the `study` block.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseSummary {
    /// Its name.
    pub name: String,
    /// What it runs.
    pub label: String,
    /// Velocity-commanded or backstepping.
    pub kind: CaseKind,
    /// Whether it saw sensor noise.
    pub noise: bool,
    /// Its numbers.
    #[serde(flatten)]
    pub metrics: CaseMetrics,
}

/// The `study` block of a tracking study (Sec. 5.2.4 or 5.3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackingSummary {
    /// `"uav-tracking"` or `"robot-tracking"`.
    pub kind: &'static str,
    /// Where in the dissertation.
    pub section: &'static str,
    /// The cases.
    pub cases: Vec<CaseSummary>,
    /// The sweeps of starting poses (UAV only).
    pub sweeps: Vec<SweepOutcome>,
    /// The text's numbers beside the run's.
    pub dissertation: Vec<TextNumber>,
    /// The text's claims, checked.
    pub claims: Vec<Claim>,
    /// The plots, by figure.
    pub figures: Vec<FigureNote>,
}

impl TrackingSummary {
    /// The block of `o` (its figures listed by the caller).
    pub(crate) fn of(
        o: &TrackingOutcome,
        kind: &'static str,
        section: &'static str,
        dissertation: Vec<TextNumber>,
    ) -> Self {
        Self {
            kind,
            section,
            cases: o
                .cases
                .iter()
                .map(|c| CaseSummary {
                    name: c.name.clone(),
                    label: c.label.clone(),
                    kind: c.kind,
                    noise: c.noise,
                    metrics: c.metrics,
                })
                .collect(),
            sweeps: o.sweeps.clone(),
            dissertation,
            claims: o.claims.clone(),
            figures: Vec::new(),
        }
    }

    /// The terminal's lines: each case's key numbers, and each sweep.
    pub(crate) fn lines(&self) -> Vec<String> {
        let mut lines = Vec::new();
        for c in &self.cases {
            let m = &c.metrics;
            let mut line = format!(
                "  {}: ∫|e|dt = {:.2} m·s, final error {:.4} m, settled at {}, TV(v^c) {:.2}, TV(ω^c) {:.2}, outside limits {}",
                c.name,
                m.integrated_position_error_m_s,
                m.final_position_error_m,
                m.settle_time_s
                    .map_or("—".to_string(), |x| format!("{x:.1} s")),
                m.speed_command_variation,
                m.turn_rate_command_variation,
                m.updates_outside_limits
            );
            if let (Some(f), Some(tau)) = (m.max_abs_force_n, m.max_abs_torque_n_m) {
                line.push_str(&format!(
                    ", max |F| {f:.2} N, max |τ| {tau:.3} N·m, actual v ≤ {:.3} m/s, |ω| ≤ {:.3} rad/s",
                    m.max_actual_speed, m.max_abs_actual_turn_rate
                ));
            }
            lines.push(line);
        }
        for s in &self.sweeps {
            let parts: Vec<String> = s
                .cases
                .iter()
                .map(|c| {
                    format!(
                        "{} {:.0} m·s (best on {})",
                        c.name, c.total_integrated_error_m_s, c.best_on
                    )
                })
                .collect();
            lines.push(format!(
                "  sweep {} ({} starts, ±{} m, ±{} rad): {}",
                s.name,
                s.count,
                s.position_m,
                s.heading_rad,
                parts.join(", ")
            ));
        }
        lines
    }
}

const THREAT: Rgb = Rgb(90, 90, 90);

/// The figure numbers a group's plots reproduce: trajectories, errors, commands, and for
/// backstepping the actual velocities and the forces.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Figures {
    pub trajectories: &'static str,
    pub errors: &'static str,
    pub commands: &'static str,
    pub velocities: &'static str,
    pub forces: &'static str,
}

/// One group of cases on a common reference, for its plots.
pub(crate) struct Group<'a> {
    /// File-name prefix, e.g. `"velocity-"` (empty for the UAV).
    pub prefix: &'a str,
    /// Title prefix, e.g. `"UAV"`.
    pub what: &'a str,
    /// The cases with their indices (which pick their colours).
    pub cases: Vec<(usize, &'a CaseOutcome)>,
    /// The threats to mark.
    pub threats: Vec<[f64; 2]>,
    /// 𝒰₁ (5.4)/(5.45).
    pub limits: &'a VelocityLimits,
    /// Present for a backstepping group.
    pub actuators: Option<&'a ActuatorLimits>,
    /// The figures the plots reproduce.
    pub figures: Figures,
}

/// The group's plots, each with the note the summary gives it.
pub(crate) fn figures(g: &Group<'_>) -> Vec<(FigureNote, Figure)> {
    if g.cases.is_empty() {
        return Vec::new();
    }
    let file = |name: &str| format!("{}{name}", g.prefix);
    let names: Vec<&str> = g.cases.iter().map(|(_, c)| c.name.as_str()).collect();
    let names = names.join(", ");
    let mut out = vec![
        (
            FigureNote::new(
                g.figures.trajectories,
                &file("trajectories.png"),
                &format!("reference and actual trajectories ({names})"),
            ),
            trajectories(&file("trajectories.png"), g),
        ),
        (
            FigureNote::new(
                g.figures.errors,
                &file("tracking-errors.png"),
                &format!("tracking errors x_e, y_e, ψ_e (5.6) ({names})"),
            ),
            errors(&file("tracking-errors.png"), g),
        ),
    ];
    match g.actuators {
        None => out.push((
            FigureNote::new(
                g.figures.commands,
                &file("commands.png"),
                &format!("reference and commanded v, ω with the limits ({names})"),
            ),
            velocities(
                &file("commands.png"),
                g,
                |s| (s.command.v, s.command.omega),
                "commanded",
            ),
        )),
        Some(a) => {
            out.push((
                FigureNote::new(
                    g.figures.velocities,
                    &file("velocities.png"),
                    &format!("reference and actual v, ω ({names})"),
                ),
                velocities(
                    &file("velocities.png"),
                    g,
                    |s| (s.velocity.v, s.velocity.omega),
                    "actual",
                ),
            ));
            out.push((
                FigureNote::new(
                    g.figures.forces,
                    &file("forces.png"),
                    &format!("forces F and torques τ of (5.62) ({names})"),
                ),
                forces(&file("forces.png"), g, a),
            ));
        }
    }
    out
}

fn series(c: &CaseOutcome, f: impl Fn(&CaseStep) -> f64) -> Vec<(f64, f64)> {
    c.steps.iter().map(|s| (s.t_s, f(s))).collect()
}

fn trajectories(file: &str, g: &Group<'_>) -> Figure {
    let first = g.cases.first().map(|(_, c)| *c);
    let steps: &[CaseStep] = first.map_or(&[], |c| &c.steps);
    let t_end = steps.last().map_or(0.0, |s| s.t_s);
    let mut lines = vec![Line::dashed(
        "reference",
        BLACK,
        steps
            .iter()
            .map(|s| (s.reference.pose.x, s.reference.pose.y))
            .collect(),
    )];
    let mut markers: Vec<Marker> = g
        .threats
        .iter()
        .map(|t| Marker {
            at: (t[0], t[1]),
            shape: Shape::Diamond,
            color: THREAT,
        })
        .collect();
    // The text's markers: a circle at t = 0, a square at the end, a plus at each fifth between.
    let marks =
        |steps: &[CaseStep], pos: &dyn Fn(&CaseStep) -> (f64, f64), c: Rgb, m: &mut Vec<Marker>| {
            for k in 1..5 {
                let t = t_end * k as f64 / 5.0;
                if let Some(s) = steps.iter().find(|s| s.t_s >= t) {
                    m.push(Marker {
                        at: pos(s),
                        shape: Shape::Plus,
                        color: c,
                    });
                }
            }
            if let (Some(a), Some(b)) = (steps.first(), steps.last()) {
                m.push(Marker {
                    at: pos(a),
                    shape: Shape::Circle,
                    color: c,
                });
                m.push(Marker {
                    at: pos(b),
                    shape: Shape::Square,
                    color: c,
                });
            }
        };
    marks(
        steps,
        &|s| (s.reference.pose.x, s.reference.pose.y),
        BLACK,
        &mut markers,
    );
    for (i, c) in &g.cases {
        lines.push(Line::solid(
            c.name.clone(),
            color(*i),
            c.steps.iter().map(|s| (s.pose.x, s.pose.y)).collect(),
        ));
        marks(&c.steps, &|s| (s.pose.x, s.pose.y), color(*i), &mut markers);
    }
    Figure::Plane {
        file: file.to_string(),
        title: format!(
            "Fig. {}: {}, trajectories (○ 0 s, + every {:.0} s, □ {:.0} s, ◆ threats)",
            g.figures.trajectories,
            g.what,
            t_end / 5.0,
            t_end
        ),
        axes: ("x [m]".into(), "y [m]".into()),
        lines,
        markers,
    }
}

fn errors(file: &str, g: &Group<'_>) -> Figure {
    let panel = |label: &str, f: fn(&CaseStep) -> f64| Panel {
        y_label: label.to_string(),
        lines: g
            .cases
            .iter()
            .map(|(i, c)| Line::solid(c.name.clone(), color(*i), series(c, f)))
            .collect(),
        ..Panel::default()
    };
    Figure::TimePanels {
        file: file.to_string(),
        title: format!(
            "Fig. {}: {}, tracking errors (5.6)",
            g.figures.errors, g.what
        ),
        panels: vec![
            panel("x_e [m]", |s| s.error.x_e),
            panel("y_e [m]", |s| s.error.y_e),
            panel("ψ_e [rad]", |s| s.error.heading_e),
        ],
    }
}

/// One `v` and one `ω` panel per case (overlaid, a switching law would hide the others), each
/// with the reference and the limits.
fn velocities(file: &str, g: &Group<'_>, f: fn(&CaseStep) -> (f64, f64), what: &str) -> Figure {
    let l = g.limits;
    let mut panels = Vec::with_capacity(2 * g.cases.len());
    for (i, c) in &g.cases {
        panels.push(Panel {
            y_label: format!("{}: v [m/s]", c.name),
            lines: vec![
                Line::solid(format!("{what} v"), color(*i), series(c, |s| f(s).0)),
                Line::dashed("v_r", BLACK, series(c, |s| s.reference.v)),
            ],
            limits: vec![
                (l.v_min, format!("limits [{}, {}]", l.v_min, l.v_max)),
                (l.v_max, String::new()),
            ],
            ..Panel::default()
        });
        panels.push(Panel {
            y_label: format!("{}: ω [rad/s]", c.name),
            lines: vec![
                Line::solid(format!("{what} ω"), color(*i), series(c, |s| f(s).1)),
                Line::dashed("ω_r", BLACK, series(c, |s| s.reference.omega)),
            ],
            limits: vec![
                (l.omega_max, format!("limits ±{}", l.omega_max)),
                (-l.omega_max, String::new()),
            ],
            ..Panel::default()
        });
    }
    let figure = if g.actuators.is_some() {
        g.figures.velocities
    } else {
        g.figures.commands
    };
    Figure::TimePanels {
        file: file.to_string(),
        title: format!("Fig. {figure}: {}, reference and {what} velocities", g.what),
        panels,
    }
}

/// One `F` and one `τ` panel per case.
fn forces(file: &str, g: &Group<'_>, a: &ActuatorLimits) -> Figure {
    let force = |s: &CaseStep| s.force_torque.unwrap_or_default().force_n;
    let torque = |s: &CaseStep| s.force_torque.unwrap_or_default().torque_n_m;
    let largest = |f: &dyn Fn(&CaseStep) -> f64| {
        g.cases
            .iter()
            .flat_map(|(_, c)| c.steps.iter().map(|s| f(s).abs()))
            .fold(0.0, f64::max)
    };
    // A limit far above the signal would flatten it: draw it only when it is within 3× of the
    // largest value, and state it in the axis label either way.
    let limits = |limit: f64, largest: f64, unit: &str| {
        if limit <= 3.0 * largest {
            vec![
                (limit, format!("limits ±{limit} {unit}")),
                (-limit, String::new()),
            ]
        } else {
            Vec::new()
        }
    };
    let mut panels = Vec::with_capacity(2 * g.cases.len());
    for (i, c) in &g.cases {
        panels.push(Panel {
            y_label: format!("{}: F [N] (limit ±{})", c.name, a.force_n),
            lines: vec![Line::solid("F", color(*i), series(c, force))],
            limits: limits(a.force_n, largest(&force), "N"),
            ..Panel::default()
        });
        panels.push(Panel {
            y_label: format!("{}: τ [N·m] (limit ±{})", c.name, a.torque_n_m),
            lines: vec![Line::solid("τ", color(*i), series(c, torque))],
            limits: limits(a.torque_n_m, largest(&torque), "N·m"),
            ..Panel::default()
        });
    }
    Figure::TimePanels {
        file: file.to_string(),
        title: format!(
            "Fig. {}: {}, control forces and torques (5.62)",
            g.figures.forces, g.what
        ),
        panels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use control::trajectory::{TurnRadius, WaypointPlan};
    use control::uav::{SaturationController, UavParams, simulate_velocity_tracking};

    #[test]
    fn without_disturbances_the_loop_is_the_control_crates_loop() {
        let p = UavParams::table_5_1();
        let plan = WaypointPlan {
            waypoints: vec![[0.0, 0.0], [300.0, 0.0], [300.0, 300.0]],
            leg_speeds: vec![10.0, 11.0],
            turn_radius: TurnRadius::FromLimits,
        };
        let traj = Trajectory::from_waypoints(&plan, &p.envelope()).unwrap();
        let ctrl = SaturationController::new(&p);
        let timing = LoopTiming {
            plant_dt_s: 0.02,
            control_period_steps: 2,
            duration_s: 40.0,
        };
        let initial = Pose::new(-20.0, 10.0, 0.4);
        for plant in [
            VelocityPlant::Kinematic,
            VelocityPlant::Autopilot {
                constants: p.autopilot,
                initial_v: 10.0,
            },
        ] {
            let theirs =
                simulate_velocity_tracking(&ctrl, &traj, initial, plant, timing, |_, p| *p);
            let ours = run_velocity(
                &ctrl,
                &traj,
                initial,
                Drive::Plant(plant),
                timing,
                Disturbances::default(),
            );
            assert_eq!(theirs.len(), ours.len());
            for (a, b) in theirs.iter().zip(&ours) {
                assert_eq!(
                    (a.t_s, a.pose, a.command, a.error),
                    (b.t_s, b.pose, b.command, b.error)
                );
            }
        }
    }

    #[test]
    fn metrics_by_hand() {
        let limits = VelocityLimits {
            v_min: 1.0,
            v_max: 3.0,
            omega_max: 1.0,
        };
        let step = |t_s: f64, x_e: f64, v: f64, omega: f64| CaseStep {
            t_s,
            pose: Pose::default(),
            velocity: VelocityCommand { v, omega },
            reference: ReferenceSample {
                v: 2.0,
                ..Default::default()
            },
            command: VelocityCommand { v, omega },
            force_torque: None,
            clipped: false,
            error: TrackingError {
                x_e,
                y_e: 0.0,
                heading_e: 0.0,
            },
        };
        let steps = [
            step(0.0, 3.0, 3.0, 1.0),
            step(1.0, 2.0, 1.0, -1.0),
            step(2.0, 0.5, 2.0, 0.0),
            step(3.0, 0.1, 2.0, 2.0),
        ];
        let m = CaseMetrics::of(&steps, &limits, 1.0, None);
        assert!((m.integrated_position_error_m_s - 5.6).abs() < 1e-12);
        assert_eq!(m.settle_time_s, Some(2.0));
        assert_eq!(
            (m.speed_command_variation, m.turn_rate_command_variation),
            (3.0, 5.0)
        );
        // Jumps larger than (3 − 1)/2 = 1 in v (only 3 → 1) and larger than 1 in ω (two).
        assert_eq!(
            (m.speed_command_switches, m.turn_rate_command_switches),
            (1, 2)
        );
        assert_eq!(m.updates_outside_limits, 1); // ω = 2 > ω_max
        // (v^c − v_r)² + (ω^c − ω_r)²: 1 + 1, 1 + 1, 0 + 0, 0 + 4.
        assert_eq!(m.feedback_effort, 8.0);
        assert_eq!(m.tail_max_position_error_m, 0.5);
        assert!(m.max_abs_force_n.is_none());
    }
}
