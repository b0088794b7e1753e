//! `[study.robot]`: Sec. 5.3 — a mobile robot under the UAV-like constraints (5.45) tracks a
//! reference inside (5.47), one robot per case: the saturation (5.58)/(5.59) and discontinuous
//! (5.56)/(5.57) velocity laws on the kinematic robot (5.43), through the testbed's PID wheel
//! loop (Fig. 5.11, `control::robot::WheelLoop`), and both under nonsmooth backstepping
//! (5.61)/(5.62) on the dynamic robot (5.44) with `|F| ≤ F_max`, `|τ| ≤ τ_max`. Table 5.2 with
//! ε_ω1 = ε_ω2 = 0.75 rad/s by default.

use std::ops::Range;

use control::disturbance::{NoiseKey, PoseNoise};
use control::robot::{
    ActuatorLimits, BacksteppingController, DiscontinuousVelocityController, RobotParams,
    RobotState, SaturationVelocityController, VelocityLaw, WheelLoop, simulate_dynamic_tracking,
};
use control::trajectory::{Pose, Trajectory};
use control::uav::{
    ClfGains, LoopTiming, ReferenceMargins, SaturationGains, TrackingError, VelocityCommand,
    VelocityLimits, VelocityPlant,
};
use rundata::{Claim, Observer};
use scenario::{
    AboveHalf, At, Finite, NonNegative, OneOrList, OpenUnit, Positive, Run, ScenarioError, Source,
    check,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use super::path::{self, Initial, Noise, Reference};
use super::tracking::{
    self, CaseKind, CaseMetrics, CaseOutcome, CaseStep, Disturbances, Drive, Figures, Group,
    TrackingOutcome, TrackingSummary,
};
use super::{Recorder, Study, TextNumber, run_alone};
use crate::{LawReport, Scenario};

/// The study's name as summaries write it.
pub const KIND: &str = "robot-tracking";

/// "Far more" switching: the discontinuous law's commands jump at least this many times as
/// often as the saturation law's, and vary at least this many times as much.
const SWITCHING_FACTOR: f64 = 5.0;

/// The wheel loop of Fig. 5.11 used when `[study.robot.wheels]` leaves a key out. The text
/// gives no number: a 0.3 m track, 20 V per m/s of rim speed, a 50 ms motor, PI gains placing
/// both closed-loop poles of each wheel at 20 rad/s (k_p = 1, k_i = 20 /s; τ_m s² + (1 + k_p)s
/// + k_i), a small k_d = 0.001 s, and a 12 V supply — all the project's choice.
pub const DEFAULT_WHEELS: WheelLoop = WheelLoop {
    track_width_m: 0.3,
    volts_per_mps: 20.0,
    time_constant_s: 0.05,
    kp: 1.0,
    ki: 20.0,
    kd: 0.001,
    voltage_limit_v: 12.0,
};

/// `[study.robot]`: Table 5.2, a reference, one robot per case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotStudy {
    /// The controller period in seconds, a whole number of ticks. Default: dt, the plant's
    /// step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_period: Option<At<Positive>>,
    /// The position error in metres under which a case counts as settled.
    #[serde(default = "five_cm")]
    pub settle_tolerance: Positive,
    /// The robot's mass and inertia (5.44).
    #[serde(default)]
    pub vehicle: RobotVehicle,
    /// The constraints (5.45), the margins of (5.47) and the actuator limits.
    #[serde(default)]
    pub limits: At<RobotLimits>,
    /// λ of (5.53), k of (5.55), the gains of (5.58)/(5.59) and K of (5.61).
    #[serde(default)]
    pub controller: RobotGains,
    /// The reference as waypoints = [[x, y], …] with speeds, or start = [x, y, heading] with
    /// pieces = [[v, ω, duration], …].
    pub reference: At<Reference>,
    /// The robot at t = 0, the same for every case.
    #[serde(default)]
    pub initial: Initial,
    /// Vision noise, for the cases with noise = true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<At<Noise>>,
    /// The PID wheel-velocity loop of Fig. 5.11, for the cases with plant = "wheels".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheels: Option<At<Wheels>>,
    /// One velocity law on one plant. Default: both laws on the kinematic robot and under
    /// nonsmooth backstepping.
    #[serde(rename = "case", default, skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<At<RobotCase>>,
}

fn five_cm() -> Positive {
    Positive::known(0.05)
}

/// `[study.robot.vehicle]`: mass and inertia of (5.44).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RobotVehicle {
    /// The robot's mass m in kg (5.44).
    pub mass: Positive,
    /// The robot's moment of inertia J in kg·m² (5.44).
    pub inertia: Positive,
}

fn table() -> RobotParams {
    RobotParams::table_5_2()
}

impl Default for RobotVehicle {
    fn default() -> Self {
        Self {
            mass: Positive::known(table().mass_kg),
            inertia: Positive::known(table().inertia_kg_m2),
        }
    }
}

/// `[study.robot.limits]`: (5.45), the margins of (5.47) and the actuator limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RobotLimits {
    /// The smallest speed v_min > 0 in m/s (5.45).
    pub v_min: Positive,
    /// The largest speed v_max > v_min in m/s (5.45).
    pub v_max: At<Finite>,
    /// The largest turn rate in rad/s (5.45).
    pub omega_max: Positive,
    /// ε_v1 of (5.47) in m/s, with v_r ≥ v_min + ε_v1.
    pub eps_v1: Positive,
    /// ε_v2 of (5.47) in m/s, with v_r ≤ v_max − ε_v2.
    pub eps_v2: Positive,
    /// ε_ω1 of (5.47) in rad/s, with ω_r ≥ −ω_max + ε_ω1.
    pub eps_omega1: Positive,
    /// ε_ω2 of (5.47) in rad/s, with ω_r ≤ ω_max − ε_ω2.
    pub eps_omega2: Positive,
    /// The largest force |F| in N.
    pub force_max: Positive,
    /// The largest torque |τ| in N·m.
    pub torque_max: Positive,
}

impl Default for RobotLimits {
    fn default() -> Self {
        Self {
            v_min: Positive::known(table().limits.v_min),
            v_max: At::unwritten(Finite::known(table().limits.v_max)),
            omega_max: Positive::known(table().limits.omega_max),
            eps_v1: Positive::known(table().margins.eps_v_low),
            eps_v2: Positive::known(table().margins.eps_v_high),
            eps_omega1: Positive::known(table().margins.eps_omega_low),
            eps_omega2: Positive::known(table().margins.eps_omega_high),
            force_max: Positive::known(table().actuators.force_n),
            torque_max: Positive::known(table().actuators.torque_n_m),
        }
    }
}

/// `[study.robot.controller]`: λ of (5.53), k of (5.55), the gains of (5.58)/(5.59) and K of
/// (5.61).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RobotGains {
    /// λ > 0 of x̄₀ = λ x₀ + x₁/√(x₁² + x₂² + 1) (5.53).
    pub lambda: Positive,
    /// k > 1/2 of the CLF V₀ (5.55).
    pub k: AboveHalf,
    /// γ₀ > 0 of W (5.14).
    pub gamma0: Positive,
    /// γ₁ ∈ (0, 1) of W (5.14).
    pub gamma1: OpenUnit,
    /// γ₂ ∈ (0, 1) of W (5.14).
    pub gamma2: OpenUnit,
    /// The turn-rate gain η_ω of (5.59).
    pub eta_omega: Positive,
    /// The speed gain η_v of (5.58).
    pub eta_v: Positive,
    /// A number k (K = kI) or the diagonal [k_v, k_ω] of K in (5.61), each > 0.
    pub backstepping_gain: At<OneOrList<Positive>>,
}

impl Default for RobotGains {
    fn default() -> Self {
        Self {
            lambda: Positive::known(table().clf.m),
            k: AboveHalf::known(table().clf.k1),
            gamma0: Positive::known(table().clf.gamma0),
            gamma1: OpenUnit::known(table().clf.gamma1),
            gamma2: OpenUnit::known(table().clf.gamma2),
            eta_omega: Positive::known(table().gains.eta_omega),
            eta_v: Positive::known(table().gains.eta_v),
            backstepping_gain: {
                let k = table().backstepping_gain;
                At::unwritten(OneOrList::List(
                    [k[0][0], k[1][1]]
                        .map(|x| At::unwritten(Positive::known(x)))
                        .to_vec(),
                ))
            },
        }
    }
}

/// `[study.robot.wheels]`: the PID wheel-velocity loop of Fig. 5.11 ([`DEFAULT_WHEELS`] where
/// a key is left out).
// A key's meaning in messages is its doc up to the first ". ": where it cites a figure, "Fig."
// ends the line, so that the meaning runs on to the figure's number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Wheels {
    /// The distance b between the wheels in m (Fig.
    /// 5.11).
    pub track_width: Positive,
    /// K_1 of Fig.
    /// 5.11, volts per m/s of wheel rim speed.
    pub volts_per_speed: Positive,
    /// The time constant of each wheel motor in s.
    pub time_constant: Positive,
    /// The proportional gain of the wheel PID loop (Fig.
    /// 5.11).
    pub kp: NonNegative,
    /// The integral gain of the wheel PID loop in 1/s (Fig.
    /// 5.11).
    pub ki: NonNegative,
    /// The derivative gain of the wheel PID loop in s (Fig.
    /// 5.11).
    pub kd: NonNegative,
    /// The largest motor voltage in V.
    pub voltage_limit: Positive,
}

impl Default for Wheels {
    fn default() -> Self {
        Self {
            track_width: Positive::known(DEFAULT_WHEELS.track_width_m),
            volts_per_speed: Positive::known(DEFAULT_WHEELS.volts_per_mps),
            time_constant: Positive::known(DEFAULT_WHEELS.time_constant_s),
            kp: NonNegative::known(DEFAULT_WHEELS.kp),
            ki: NonNegative::known(DEFAULT_WHEELS.ki),
            kd: NonNegative::known(DEFAULT_WHEELS.kd),
            voltage_limit: Positive::known(DEFAULT_WHEELS.voltage_limit_v),
        }
    }
}

impl Wheels {
    /// The wheel loop.
    pub fn model(&self) -> WheelLoop {
        WheelLoop {
            track_width_m: self.track_width.get(),
            volts_per_mps: self.volts_per_speed.get(),
            time_constant_s: self.time_constant.get(),
            kp: self.kp.get(),
            ki: self.ki.get(),
            kd: self.kd.get(),
            voltage_limit_v: self.voltage_limit.get(),
        }
    }
}

/// `[[study.robot.case]]`: one velocity law on one plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotCase {
    /// The case's name: letters, digits, '-' and '_', unique in the study.
    pub name: At<String>,
    /// The velocity law: "saturation", (5.58)/(5.59), or "discontinuous", (5.56)/(5.57).
    pub law: RobotLaw,
    /// What the law drives: "kinematic", (5.43); "wheels", (5.43) through the wheel loop of
    /// Fig. 5.11; or "backstepping", the dynamic robot (5.44) under (5.61)/(5.62).
    #[serde(default)]
    pub plant: At<RobotPlant>,
    /// Whether the controller sees the noisy pose of [study.robot.noise].
    #[serde(default)]
    pub noise: At<bool>,
}

/// The robot's velocity laws (Sec. 5.3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum RobotLaw {
    /// (5.58)/(5.59).
    Saturation,
    /// (5.56)/(5.57).
    Discontinuous,
}

/// What the velocity law drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum RobotPlant {
    /// The kinematic robot (5.43), velocities commanded directly.
    #[default]
    Kinematic,
    /// The kinematic robot (5.43) driven through the testbed's PID wheel-velocity loop of
    /// Fig. 5.11: the text's hardware runs, emulated.
    Wheels,
    /// The dynamic robot (5.43)/(5.44) under nonsmooth backstepping (5.61)/(5.62).
    Backstepping,
}

/// Both velocity laws on the kinematic robot, and both under nonsmooth backstepping.
fn default_cases() -> Vec<At<RobotCase>> {
    let case = |name: &str, law, plant| {
        At::unwritten(RobotCase {
            name: At::unwritten(name.to_string()),
            law,
            plant: At::unwritten(plant),
            noise: At::unwritten(false),
        })
    };
    vec![
        case("saturation", RobotLaw::Saturation, RobotPlant::Kinematic),
        case(
            "discontinuous",
            RobotLaw::Discontinuous,
            RobotPlant::Kinematic,
        ),
        case(
            "backstepping-saturation",
            RobotLaw::Saturation,
            RobotPlant::Backstepping,
        ),
        case(
            "backstepping-discontinuous",
            RobotLaw::Discontinuous,
            RobotPlant::Backstepping,
        ),
    ]
}

impl RobotCase {
    fn label(&self) -> String {
        let law = match self.law {
            RobotLaw::Saturation => "saturation law (5.58)/(5.59)",
            RobotLaw::Discontinuous => "discontinuous law (5.56)/(5.57)",
        };
        let plant = match *self.plant {
            RobotPlant::Kinematic => "on the kinematic robot (5.43)",
            RobotPlant::Wheels => {
                "through the PID wheel loop (Fig. 5.11) on the kinematic robot (5.43)"
            }
            RobotPlant::Backstepping => "under nonsmooth backstepping (5.61)/(5.62)",
        };
        let noise = if *self.noise { ", vision noise" } else { "" };
        format!("{law} {plant}{noise}")
    }
}

impl RobotStudy {
    /// Number of cases (four by default: both laws, kinematic and backstepping).
    pub fn case_count(&self) -> usize {
        if self.cases.is_empty() {
            4
        } else {
            self.cases.len()
        }
    }

    /// Table 5.2 with the file's keys written over it.
    pub fn params(&self) -> RobotParams {
        let l = &*self.limits;
        let g = &self.controller;
        let [k_v, k_omega] = self.backstepping_diagonal();
        RobotParams {
            mass_kg: self.vehicle.mass.get(),
            inertia_kg_m2: self.vehicle.inertia.get(),
            limits: VelocityLimits {
                v_min: l.v_min.get(),
                v_max: l.v_max.get(),
                omega_max: l.omega_max.get(),
            },
            margins: ReferenceMargins {
                eps_v_low: l.eps_v1.get(),
                eps_v_high: l.eps_v2.get(),
                eps_omega_low: l.eps_omega1.get(),
                eps_omega_high: l.eps_omega2.get(),
            },
            clf: ClfGains {
                m: g.lambda.get(),
                k1: g.k.get(),
                gamma0: g.gamma0.get(),
                gamma1: g.gamma1.get(),
                gamma2: g.gamma2.get(),
            },
            gains: SaturationGains {
                eta_omega: g.eta_omega.get(),
                eta_v: g.eta_v.get(),
            },
            actuators: ActuatorLimits {
                force_n: l.force_max.get(),
                torque_n_m: l.torque_max.get(),
            },
            backstepping_gain: [[k_v, 0.0], [0.0, k_omega]],
        }
    }

    /// The diagonal `[k_v, k_ω]` of K (checked to have one or two entries).
    fn backstepping_diagonal(&self) -> [f64; 2] {
        match &*self.controller.backstepping_gain {
            OneOrList::One(k) => [k.get(), k.get()],
            OneOrList::List(ks) => {
                let k = |i: usize| ks.get(i).or(ks.first()).map_or(1.0, |k| k.get());
                [k(0), k(1)]
            }
        }
    }

    /// The pose every case starts from.
    pub fn initial_pose(&self) -> Pose {
        self.initial
            .initial_pose()
            .pose(&self.reference.trajectory().sample(0.0).pose)
    }

    /// `v(0)` (m/s) of the dynamic robot (backstepping cases) and of the wheels.
    pub fn initial_speed(&self) -> f64 {
        self.initial.speed.as_ref().map_or(0.0, |v| v.get())
    }

    /// `ω(0)` (rad/s) of the dynamic robot and of the wheels.
    pub fn initial_turn_rate(&self) -> f64 {
        self.initial.turn_rate.as_ref().map_or(0.0, |v| v.get())
    }

    /// The wheel loop, when some case drives the wheels.
    pub fn wheel_loop(&self) -> Option<WheelLoop> {
        self.cases
            .iter()
            .any(|c| *c.plant == RobotPlant::Wheels)
            .then(|| self.wheels.as_ref().map_or(DEFAULT_WHEELS, |w| w.model()))
    }

    /// The section checked, with the defaults that depend on it filled in.
    pub(crate) fn resolve(&self, run: &Run, src: &Source) -> Result<Self, ScenarioError> {
        let mut out = self.clone();
        self.check_limits(src)?;
        if let OneOrList::List(ks) = &*self.controller.backstepping_gain
            && ks.len() != 2
        {
            return Err(src.error(
                self.controller.backstepping_gain.span(),
                format!("backstepping_gain has {} entries: expected a number k (K = kI) or the diagonal [k_v, k_ω] of K in (5.61)", ks.len()),
            ));
        }
        let envelope = self.params().envelope();
        out.reference = At::new(
            self.reference.span(),
            self.reference
                .resolve(self.reference.span(), &envelope, src)?,
        );
        out.initial = self.initial.resolve_pose(src)?;
        out.initial
            .speed
            .get_or_insert_with(|| At::unwritten(Finite::known(0.0)));
        out.initial
            .turn_rate
            .get_or_insert_with(|| At::unwritten(Finite::known(0.0)));
        out.control_period = Some(path::control_period(
            src,
            self.control_period.as_ref(),
            run,
        )?);
        if self.cases.is_empty() {
            out.cases = default_cases();
        } else {
            for (k, c) in self.cases.iter().enumerate() {
                let seen: Vec<&str> = self.cases[..k].iter().map(|c| c.name.as_str()).collect();
                path::name(src, &c.name, &seen, "case")?;
            }
        }
        let users = |uses: fn(&RobotCase) -> (bool, Range<usize>)| -> Vec<(bool, Range<usize>)> {
            out.cases
                .iter()
                .map(|c| {
                    let (used, span) = uses(c);
                    (
                        used,
                        Some(span).filter(|s| *s != (0..0)).unwrap_or(c.span()),
                    )
                })
                .collect()
        };
        path::check_used(
            src,
            self.noise.as_ref().map(At::span),
            &users(|c| (*c.noise, c.noise.span())),
            "noise",
            "study.robot.noise",
        )?;
        let wheel_users = users(|c| (*c.plant == RobotPlant::Wheels, c.plant.span()));
        let wheels_used = wheel_users.iter().any(|(used, _)| *used);
        if let (Some(table), false) = (&self.wheels, wheels_used) {
            return Err(src.error(
                table.span(),
                "[study.robot.wheels] is given but no case uses it: set plant = \"wheels\" on the cases that should drive their robot through the wheel loop, or remove the table",
            ));
        }
        if wheels_used {
            out.wheels
                .get_or_insert_with(|| At::unwritten(Wheels::default()));
        }
        Ok(out)
    }

    /// v_max > v_min, and a reference range (5.47) that is not empty.
    fn check_limits(&self, src: &Source) -> Result<(), ScenarioError> {
        let l = &*self.limits;
        let v_min = l.v_min.get();
        // A v_max left out is Table 5.2's; the range check below covers it.
        if l.v_max.span() != (0..0) {
            check::above(src, &l.v_max, "v_min", v_min)?;
        }
        let v_max = l.v_max.get();
        let (e1, e2) = (l.eps_v1.get(), l.eps_v2.get());
        let (w1, w2, omega_max) = (l.eps_omega1.get(), l.eps_omega2.get(), l.omega_max.get());
        if v_min + e1 > v_max - e2 {
            return Err(src.error(
                self.limits.span(),
                format!(
                    "the reference range (5.47) is empty: v_min + ε_v1 = {} > v_max − ε_v2 = {}; make the margins smaller",
                    v_min + e1,
                    v_max - e2
                ),
            ));
        }
        if w1 >= omega_max || w2 >= omega_max {
            return Err(src.error(
                self.limits.span(),
                format!("the reference range (5.47) is empty: ε_ω1 = {w1} and ε_ω2 = {w2} must both be < ω_max = {omega_max}"),
            ));
        }
        Ok(())
    }

    /// Runs every case on the common reference, its samples and events to `observer`.
    pub fn simulate(&self, scenario: &Scenario, observer: &mut dyn Observer) -> TrackingOutcome {
        run_alone(scenario, self.case_count(), observer, |recorder| {
            self.run(scenario, recorder)
        })
    }

    fn run(&self, scenario: &Scenario, recorder: &mut Recorder<'_>) -> TrackingOutcome {
        let trajectory = self.reference.trajectory();
        let initial = self.initial_pose();
        let dt = scenario.run.dt();
        let control_period = self.control_period.as_ref().map_or(dt, |p| p.get());
        let timing = LoopTiming {
            plant_dt_s: dt,
            control_period_steps: ((control_period / dt).round() as usize).max(1),
            duration_s: scenario.run.duration(),
        };
        let per_update = timing.control_period_steps as u64;
        let seed = scenario.run.seed;
        let p = self.params();
        let wheels = self.wheel_loop();
        let noise_model = self.noise.as_ref().map(|n| n.model());
        let mut cases = Vec::with_capacity(self.cases.len());
        for (index, case) in self.cases.iter().enumerate() {
            let noise = noise_model.filter(|_| *case.noise);
            let steps = match *case.plant {
                RobotPlant::Kinematic | RobotPlant::Wheels => {
                    // Invariant: resolve gives `wheels` whenever a case has plant = "wheels".
                    let drive = match (*case.plant, wheels) {
                        (RobotPlant::Wheels, Some(w)) => Drive::Wheels(
                            w,
                            VelocityCommand {
                                v: self.initial_speed(),
                                omega: self.initial_turn_rate(),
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
                    match case.law {
                        RobotLaw::Saturation => tracking::run_velocity(
                            &SaturationVelocityController::new(&p),
                            trajectory,
                            initial,
                            drive,
                            timing,
                            disturbances,
                        ),
                        RobotLaw::Discontinuous => tracking::run_velocity(
                            &DiscontinuousVelocityController::new(&p),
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
                        v: self.initial_speed(),
                        omega: self.initial_turn_rate(),
                    };
                    let key = (seed, 2 * index as u64);
                    match case.law {
                        RobotLaw::Saturation => backstepping(
                            SaturationVelocityController::new(&p),
                            &p,
                            trajectory,
                            start,
                            timing,
                            noise,
                            key,
                        ),
                        RobotLaw::Discontinuous => backstepping(
                            DiscontinuousVelocityController::new(&p),
                            &p,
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
            let actuators = (*case.plant == RobotPlant::Backstepping).then_some(&p.actuators);
            let metrics =
                CaseMetrics::of(&steps, &p.limits, self.settle_tolerance.get(), actuators);
            cases.push(CaseOutcome {
                name: case.name.to_string(),
                label: case.label(),
                kind: match *case.plant {
                    RobotPlant::Kinematic | RobotPlant::Wheels => CaseKind::Velocity,
                    RobotPlant::Backstepping => CaseKind::Backstepping,
                },
                noise: *case.noise,
                steps,
                metrics,
            });
        }
        let claims = self.claims(&cases);
        TrackingOutcome {
            cases,
            sweeps: Vec::new(),
            claims,
        }
    }

    fn claims(&self, cases: &[CaseOutcome]) -> Vec<Claim> {
        let mut claims = Vec::new();
        let tol = self.settle_tolerance.get();
        let p = self.params();
        let limits = &p.limits;
        let actuators = &p.actuators;
        for (case, out) in self.cases.iter().zip(cases) {
            let m = &out.metrics;
            let n = &*case.name;
            claims.push(Claim::new(
                format!("{n}-tracks"),
                format!("{n}: the robot tracks the reference (Figs. 5.13/5.16/5.20): the position error stays within settle_tolerance = {tol} m until the end, from t (s) ="),
                m.settle_time_s.is_some(),
                m.settle_time_s,
                None,
            ));
            match *case.plant {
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
        for (dis, d) in self.cases.iter().zip(cases) {
            for (sat, s) in self.cases.iter().zip(cases) {
                let pair = dis.law == RobotLaw::Discontinuous
                    && sat.law == RobotLaw::Saturation
                    && *dis.plant != RobotPlant::Backstepping
                    && *dis.plant == *sat.plant
                    && *dis.noise == *sat.noise;
                if !pair {
                    continue;
                }
                let (dm, sm) = (&d.metrics, &s.metrics);
                let switches = |m: &CaseMetrics| {
                    (m.speed_command_switches + m.turn_rate_command_switches) as f64
                };
                let (dn, sn) = (&*dis.name, &*sat.name);
                claims.push(Claim::new(
                    format!("{dn}-switches-more-than-{sn}"),
                    format!("{dn} switches far more than {sn} (Fig. 5.14): command jumps larger than half the range, at least {SWITCHING_FACTOR}× as many; counts"),
                    switches(dm) >= SWITCHING_FACTOR * switches(sm).max(1.0),
                    Some(switches(dm)),
                    Some(switches(sm)),
                ));
                claims.push(Claim::new(
                    format!("{dn}-varies-more-than-{sn}"),
                    format!("{dn}'s turn-rate command varies far more than {sn}'s (Fig. 5.14): total variation of ω^c at least {SWITCHING_FACTOR}× (rad/s)"),
                    dm.turn_rate_command_variation
                        >= SWITCHING_FACTOR * sm.turn_rate_command_variation,
                    Some(dm.turn_rate_command_variation),
                    Some(sm.turn_rate_command_variation),
                ));
            }
        }
        claims.extend(self.backstepping_switching(cases));
        claims
    }

    /// Figs. 5.17/5.18, Sec. 5.3.3: "compared to the case using nonsmooth backstepping for the
    /// saturation velocity controller, switching phenomena for actual linear and angular
    /// velocities and control forces and torques are more severe than in the case of using
    /// nonsmooth backstepping for the discontinuous controller". The sentence compares the two
    /// cases without saying cleanly which is worse; read with Fig. 5.14 (the discontinuous law
    /// "switch[es] frequently") and the text's "however", it says the discontinuous law under
    /// backstepping switches more — the project's reading, stated in the claim. Measured as the
    /// total variation of actual v, actual ω, F and τ over the run, for each pair of
    /// backstepping cases with the same noise: held when the discontinuous case's is larger in
    /// all four.
    fn backstepping_switching(&self, cases: &[CaseOutcome]) -> Vec<Claim> {
        let variation = |out: &CaseOutcome, f: &dyn Fn(&CaseStep) -> f64| -> f64 {
            out.steps
                .windows(2)
                .map(|w| (f(&w[1]) - f(&w[0])).abs())
                .sum()
        };
        let four = |out: &CaseOutcome| -> [f64; 4] {
            let ft = |s: &CaseStep| s.force_torque.unwrap_or_default();
            [
                variation(out, &|s| s.velocity.v),
                variation(out, &|s| s.velocity.omega),
                variation(out, &|s| ft(s).force_n),
                variation(out, &|s| ft(s).torque_n_m),
            ]
        };
        let mut claims = Vec::new();
        for (dis, d) in self.cases.iter().zip(cases) {
            for (sat, s) in self.cases.iter().zip(cases) {
                let pair = dis.law == RobotLaw::Discontinuous
                    && sat.law == RobotLaw::Saturation
                    && *dis.plant == RobotPlant::Backstepping
                    && *sat.plant == RobotPlant::Backstepping
                    && *dis.noise == *sat.noise;
                if !pair {
                    continue;
                }
                let (dn, sn) = (&*dis.name, &*sat.name);
                let (dv, sv) = (four(d), four(s));
                let names = ["actual v (m/s)", "actual ω (rad/s)", "F (N)", "τ (N·m)"];
                let mut numbers = Vec::new();
                for (k, name) in names.iter().enumerate() {
                    numbers.push((format!("{dn}: total variation of {name}"), dv[k]));
                    numbers.push((format!("{sn}: total variation of {name}"), sv[k]));
                }
                let claim = Claim::new(
                    format!("{dn}-switches-more-than-{sn}"),
                    format!(
                        "Figs. 5.17/5.18: under nonsmooth backstepping, switching of the actual linear and angular velocities and of the forces and torques is more severe with the discontinuous law ({dn}) than with the saturation law ({sn}) — the project's reading of the text's sentence; total variation of actual v, actual ω, F and τ larger in all four"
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

    /// The run folder's part of a run with outcome `o`.
    pub(crate) fn report(&self, study: &Study, o: &TrackingOutcome) -> LawReport {
        let p = self.params();
        let a = &p.actuators;
        let mut dissertation = vec![
            TextNumber::new("|F| limit (N)", "30 (Sec. 5.3.3)", Some(a.force_n)),
            TextNumber::new("|τ| limit (N·m)", "230 (Sec. 5.3.3)", Some(a.torque_n_m)),
        ];
        for c in &o.cases {
            dissertation.push(TextNumber::new(
                &format!("{}: position error over the second half (m)", c.name),
                "about 0.05 m steady-state error with vision noise (hardware, Fig. 5.13)",
                Some(c.metrics.tail_max_position_error_m),
            ));
        }
        let reduced = p.limits.omega_max < 2.0;
        let group = |kind: CaseKind| -> Vec<(usize, &CaseOutcome)> {
            o.cases
                .iter()
                .enumerate()
                .filter(|(_, c)| c.kind == kind)
                .collect()
        };
        let mut figures = tracking::figures(&Group {
            prefix: "velocity-",
            what: "robot (velocity laws)",
            cases: group(CaseKind::Velocity),
            threats: self.reference.threats(),
            limits: &p.limits,
            actuators: None,
            figures: Figures {
                trajectories: if reduced { "5.19" } else { "5.12" },
                errors: if reduced { "5.20" } else { "5.13" },
                commands: if reduced { "5.21" } else { "5.14" },
                velocities: "",
                forces: "",
            },
        });
        figures.extend(tracking::figures(&Group {
            prefix: "backstepping-",
            what: "robot (backstepping)",
            cases: group(CaseKind::Backstepping),
            threats: self.reference.threats(),
            limits: &p.limits,
            actuators: Some(&p.actuators),
            figures: Figures {
                trajectories: "5.15",
                errors: "5.16",
                commands: "",
                velocities: "5.17",
                forces: "5.18",
            },
        }));
        let mut block = TrackingSummary::of(o, KIND, "Sec. 5.3", dissertation);
        block.figures = figures.iter().map(|(note, _)| note.clone()).collect();
        let mut report = LawReport {
            lines: block.lines(),
            figures: figures.into_iter().map(|(_, f)| f).collect(),
            ..LawReport::default()
        };
        report.block("study", &block);
        study.claims_into(&o.claims, &mut report);
        report
    }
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
