//! `[study.uav]`: Sec. 5.2.4 — a UAV under the velocity and heading-rate constraints 𝒰₁ (5.4)
//! tracks a reference with piecewise-continuous `v_r`, `ω_r` (5.5), one UAV per case: the
//! saturation controller of Lemma 5.2.3 (5.34)/(5.35), and Kanayama's law clipped to 𝒰₁ as the
//! baseline (the text compares with a saturated SDRE design), also over seeded sweeps of
//! starting poses. Table 5.1 by default; the UAV's tables ([`params`]) are those of `[uavs]`.

pub mod params;

pub use params::{Autopilot, UavGains, UavLimits, UavPlant, UavTables};

use std::ops::Range;

use control::disturbance::InputUncertainty;
use control::trajectory::Pose;
use control::uav::{
    ClippedKanayama, KanayamaGains, LoopTiming, SaturationController, UavParams, VelocityTracker,
};
use rand::RngExt;
use rundata::{Claim, Observer};
use scenario::{At, Fixed, NonNegative, Positive, Run, ScenarioError, Source, WholeNumber, check};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use super::path::{self, Initial, Noise, Reference};
use super::tracking::{
    self, CaseKind, CaseMetrics, CaseOutcome, CaseStep, Disturbances, Drive, Figures, Group,
    SweepCase, SweepOutcome, TrackingOutcome, TrackingSummary,
};
use super::{Recorder, Study, TextNumber, run_alone};
use crate::{LawReport, Scenario};

/// The study's name as summaries write it.
pub const KIND: &str = "uav-tracking";

/// The baseline's default natural frequency (rad/s) when none is given.
pub const DEFAULT_NATURAL_FREQUENCY: f64 = 0.5;

/// Streams of the sweeps' starting poses (apart from the cases' noise streams).
const SWEEP_STREAM: u64 = 1 << 32;

/// `[study.uav]`: Table 5.1, a reference, one UAV per case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UavStudy {
    /// The plant: "kinematic", (5.3), or "autopilot", the first-order holds of (5.1).
    #[serde(default)]
    pub plant: UavPlant,
    /// The controller period in seconds, a whole number of ticks. Default: dt, the plant's
    /// step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_period: Option<At<Positive>>,
    /// The position error in metres under which a case counts as settled.
    #[serde(default = "one_metre")]
    pub settle_tolerance: Positive,
    /// 𝒰₁ (5.4) and the margins of (5.5).
    #[serde(default)]
    pub limits: At<UavLimits>,
    /// The CLF constants of Theorem 5.2.2 and the gains of Lemma 5.2.3.
    #[serde(default)]
    pub controller: UavGains,
    /// The autopilot constants of (5.1).
    #[serde(default)]
    pub autopilot: Autopilot,
    /// The reference as waypoints = [[x, y], …] with speeds, or start = [x, y, heading] with
    /// pieces = [[v, ω, duration], …].
    pub reference: At<Reference>,
    /// The UAV at t = 0, the same for every case.
    #[serde(default)]
    pub initial: Initial,
    /// Sensor noise, for the cases with noise = true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<At<Noise>>,
    /// The input uncertainty Δu of Lemma 5.2.5, for the cases with uncertainty = true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<At<Uncertainty>>,
    /// One controller flown on the common reference. Default: the saturation controller and
    /// the clipped-Kanayama baseline.
    #[serde(rename = "case", default, skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<At<UavCase>>,
    /// Seeded starting poses around the reference's start, on which the cases are compared.
    #[serde(rename = "sweep", default, skip_serializing_if = "Vec::is_empty")]
    pub sweeps: Vec<At<Sweep>>,
}

fn one_metre() -> Positive {
    Positive::known(1.0)
}

/// `[study.uav.uncertainty]`: the input uncertainty `Δu` of Lemma 5.2.5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    /// The bound on |Δu₀| in rad/s (Lemma 5.2.5).
    #[serde(default)]
    pub u0: NonNegative,
    /// The bound on |Δu₁| in m/s (Lemma 5.2.5).
    #[serde(default)]
    pub u1: NonNegative,
}

/// `[[study.uav.case]]`: one controller flown on the common reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UavCase {
    /// The case's name: letters, digits, '-' and '_', unique in the study.
    pub name: At<String>,
    /// The tracker: "saturation", (5.34)/(5.35), or "clipped-kanayama", the baseline.
    pub controller: UavController,
    /// The natural frequency ω_n of the baseline's critically damped linearisation, in rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub natural_frequency: Option<At<Positive>>,
    /// The speed in m/s the baseline's gains are designed for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_speed: Option<At<Positive>>,
    /// [K_x (1/s), K_y (1/m²), K_ψ (1/m)] of Kanayama's law, each > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<At<Fixed<Positive, 3>>>,
    /// Whether the tracker sees the noisy pose of [study.uav.noise].
    #[serde(default)]
    pub noise: At<bool>,
    /// Whether the applied command carries the uncertainty of [study.uav.uncertainty].
    #[serde(default)]
    pub uncertainty: At<bool>,
}

/// `controller = "saturation" | "clipped-kanayama"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum UavController {
    /// The saturation controller of Lemma 5.2.3, (5.34)/(5.35).
    Saturation,
    /// Kanayama's law clipped to 𝒰₁ (the baseline).
    ClippedKanayama,
}

/// `[[study.uav.sweep]]`: `count` starting poses drawn uniformly (seeded by `run.seed`) from
/// the box ±position in x and y and ±heading around the reference's start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// The sweep's name: letters, digits, '-' and '_', unique in the study.
    pub name: At<String>,
    /// The number of starting poses, 1…10000.
    pub count: WholeNumber<1, 10_000>,
    /// The half-width of the position box in metres.
    pub position: NonNegative,
    /// The half-width of the heading interval in radians.
    pub heading: At<NonNegative>,
    /// Whether the comparison on this sweep is a claim (the saturation controller better than
    /// each baseline), or only reported.
    #[serde(default = "claimed")]
    pub claim: bool,
}

fn claimed() -> bool {
    true
}

impl UavCase {
    /// The baseline's gains (clipped-Kanayama cases; resolved cases have their tuning).
    pub fn kanayama_gains(&self) -> KanayamaGains {
        match &self.gains {
            Some(g) => {
                let [k_x, k_y, k_heading] = g.items().map(Positive::get);
                KanayamaGains {
                    k_x,
                    k_y,
                    k_heading,
                }
            }
            None => KanayamaGains::critically_damped(
                self.natural_frequency
                    .as_ref()
                    .map_or(DEFAULT_NATURAL_FREQUENCY, |v| v.get()),
                self.nominal_speed.as_ref().map_or(0.0, |v| v.get()),
            ),
        }
    }

    /// What the case runs, with its equations.
    fn label(&self) -> String {
        let base = match self.controller {
            UavController::Saturation => "saturation controller (5.34)/(5.35)".to_string(),
            UavController::ClippedKanayama => {
                let g = self.kanayama_gains();
                format!(
                    "Kanayama clipped to 𝒰₁ (K_x = {:.3}, K_y = {:.5}, K_ψ = {:.4})",
                    g.k_x, g.k_y, g.k_heading
                )
            }
        };
        match (*self.noise, *self.uncertainty) {
            (false, false) => base,
            (true, false) => format!("{base}, sensor noise"),
            (false, true) => format!("{base}, input uncertainty"),
            (true, true) => format!("{base}, sensor noise and input uncertainty"),
        }
    }
}

/// The saturation controller and the clipped-Kanayama baseline.
fn default_cases(nominal_speed: f64) -> Vec<At<UavCase>> {
    let case = |name: &str, controller, tuning: Option<(f64, f64)>| {
        At::unwritten(UavCase {
            name: At::unwritten(name.to_string()),
            controller,
            natural_frequency: tuning.map(|t| At::unwritten(Positive::known(t.0))),
            nominal_speed: tuning.map(|t| At::unwritten(Positive::known(t.1))),
            gains: None,
            noise: At::unwritten(false),
            uncertainty: At::unwritten(false),
        })
    };
    vec![
        case("saturation", UavController::Saturation, None),
        case(
            "clipped-kanayama",
            UavController::ClippedKanayama,
            Some((DEFAULT_NATURAL_FREQUENCY, nominal_speed)),
        ),
    ]
}

impl UavStudy {
    /// The UAV's tables.
    pub fn tables(&self) -> UavTables<'_> {
        UavTables {
            limits: &self.limits,
            controller: &self.controller,
            autopilot: &self.autopilot,
        }
    }

    /// Table 5.1 with the file's keys written over it.
    pub fn params(&self) -> UavParams {
        self.tables().params()
    }

    /// Number of cases (two by default: the saturation controller and the baseline).
    pub fn case_count(&self) -> usize {
        if self.cases.is_empty() {
            2
        } else {
            self.cases.len()
        }
    }

    /// The airspeed at t = 0 (m/s), for the autopilot plant.
    pub fn initial_speed(&self) -> f64 {
        self.initial
            .speed
            .as_ref()
            .map_or_else(|| self.reference.trajectory().sample(0.0).v, |s| s.get())
    }

    /// The pose every case starts from.
    pub fn initial_pose(&self) -> Pose {
        self.initial
            .initial_pose()
            .pose(&self.reference.trajectory().sample(0.0).pose)
    }

    /// The controller period in seconds.
    pub fn control_period_secs(&self, run: &Run) -> f64 {
        self.control_period.as_ref().map_or(run.dt(), |p| p.get())
    }

    /// The section checked, with the defaults that depend on it filled in (the control period,
    /// the reference's, the initial airspeed, the cases and the baseline's design speed).
    pub(crate) fn resolve(&self, run: &Run, src: &Source) -> Result<Self, ScenarioError> {
        let mut out = self.clone();
        let params = self.tables().check(src)?;
        let envelope = params.envelope();
        out.reference = At::new(
            self.reference.span(),
            self.reference
                .resolve(self.reference.span(), &envelope, src)?,
        );
        out.initial = self.initial.resolve_pose(src)?;
        if let Some(t) = &self.initial.turn_rate {
            return Err(src.error(
                t.span(),
                "`turn_rate` is the dynamic robot's ω(0); the UAV's heading rate is its command ω^c — remove it",
            ));
        }
        match (&self.initial.speed, self.plant) {
            (Some(s), UavPlant::Kinematic) => {
                return Err(src.error(
                    s.span(),
                    "`speed` is the autopilot plant's airspeed at t = 0; the kinematic plant (5.3) flies v^c exactly — remove it or set plant = \"autopilot\"",
                ));
            }
            (Some(s), UavPlant::Autopilot) => {
                check::rule::<Positive>(src, s)?;
            }
            (None, UavPlant::Autopilot) => {
                let v = out.reference.trajectory().sample(0.0).v;
                out.initial.speed = Some(At::unwritten(scenario::Finite::known(v)));
            }
            (None, UavPlant::Kinematic) => {}
        }
        out.control_period = Some(path::control_period(
            src,
            self.control_period.as_ref(),
            run,
        )?);
        let nominal_speed = 0.5 * (envelope.v_low + envelope.v_high);
        if self.cases.is_empty() {
            out.cases = default_cases(nominal_speed);
        } else {
            for (k, c) in self.cases.iter().enumerate() {
                let seen: Vec<&str> = self.cases[..k].iter().map(|c| c.name.as_str()).collect();
                out.cases[k] = At::new(c.span(), case(src, c, &seen, nominal_speed)?);
            }
        }
        let flags = |f: fn(&UavCase) -> &At<bool>| -> Vec<(bool, Range<usize>)> {
            out.cases
                .iter()
                .map(|c| {
                    let flag = f(c);
                    (
                        **flag,
                        Some(flag.span())
                            .filter(|s| *s != (0..0))
                            .unwrap_or(c.span()),
                    )
                })
                .collect()
        };
        path::check_used(
            src,
            self.noise.as_ref().map(At::span),
            &flags(|c| &c.noise),
            "noise",
            "study.uav.noise",
        )?;
        path::check_used(
            src,
            self.uncertainty.as_ref().map(At::span),
            &flags(|c| &c.uncertainty),
            "uncertainty",
            "study.uav.uncertainty",
        )?;
        for (k, s) in self.sweeps.iter().enumerate() {
            let seen: Vec<&str> = self.sweeps[..k].iter().map(|s| s.name.as_str()).collect();
            path::name(src, &s.name, &seen, "sweep")?;
            let heading = s.heading.get();
            if heading > std::f64::consts::PI {
                return Err(src.error(
                    s.heading.span(),
                    format!(
                        "heading = {heading} rad is more than π: expected a half-width in [0, π]"
                    ),
                ));
            }
        }
        Ok(out)
    }

    fn timing(&self, scenario: &Scenario) -> LoopTiming {
        let dt = scenario.run.dt();
        LoopTiming {
            plant_dt_s: dt,
            control_period_steps: ((self.control_period_secs(&scenario.run) / dt).round() as usize)
                .max(1),
            duration_s: scenario.run.duration(),
        }
    }

    /// Runs every case on the common reference (its samples and events to `observer`), then
    /// every sweep.
    pub fn simulate(&self, scenario: &Scenario, observer: &mut dyn Observer) -> TrackingOutcome {
        run_alone(scenario, self.case_count(), observer, |recorder| {
            self.run(scenario, recorder)
        })
    }

    fn run(&self, scenario: &Scenario, recorder: &mut Recorder<'_>) -> TrackingOutcome {
        let initial = self.initial_pose();
        let timing = self.timing(scenario);
        let per_update = timing.control_period_steps as u64;
        let params = self.params();
        let settle = self.settle_tolerance.get();
        let mut cases = Vec::with_capacity(self.cases.len());
        for (index, case) in self.cases.iter().enumerate() {
            let steps = self.fly(case, index, initial, timing, scenario.run.seed);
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
            let metrics = CaseMetrics::of(&steps, &params.limits, settle, None);
            cases.push(CaseOutcome {
                name: case.name.to_string(),
                label: case.label(),
                kind: CaseKind::Velocity,
                noise: *case.noise,
                steps,
                metrics,
            });
        }
        let sweeps: Vec<SweepOutcome> = self
            .sweeps
            .iter()
            .enumerate()
            .map(|(i, s)| self.sweep(s, i, timing, scenario.run.seed))
            .collect();
        let claims = self.claims(&cases, &sweeps);
        TrackingOutcome {
            cases,
            sweeps,
            claims,
        }
    }

    /// One case from one starting pose; `stream` keeps its noise apart from the other cases'.
    fn fly(
        &self,
        case: &UavCase,
        stream: usize,
        initial: Pose,
        timing: LoopTiming,
        seed: u64,
    ) -> Vec<CaseStep> {
        let params = self.params();
        let disturbances = Disturbances {
            noise: self
                .noise
                .as_ref()
                .filter(|_| *case.noise)
                .map(|n| n.model()),
            uncertainty: self
                .uncertainty
                .as_ref()
                .filter(|_| *case.uncertainty)
                .map(|u| InputUncertainty {
                    bound_u0: u.u0.get(),
                    bound_u1: u.u1.get(),
                }),
            seed,
            stream: stream as u64,
        };
        let tracker: Box<dyn VelocityTracker> = match case.controller {
            UavController::Saturation => Box::new(SaturationController::new(&params)),
            UavController::ClippedKanayama => Box::new(ClippedKanayama {
                gains: case.kanayama_gains(),
                limits: params.limits,
            }),
        };
        tracking::run_velocity(
            tracker.as_ref(),
            self.reference.trajectory(),
            initial,
            Drive::Plant(self.plant.model(&params, self.initial_speed())),
            timing,
            disturbances,
        )
    }

    /// The starting poses of sweep `index`: uniform in the box around the reference's start.
    pub fn sweep_starts(&self, sweep: &Sweep, index: usize, seed: u64) -> Vec<Pose> {
        let start = self.reference.trajectory().sample(0.0).pose;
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
        (0..sweep.count.get())
            .map(|_| {
                let dx = draw(sweep.position.get());
                let dy = draw(sweep.position.get());
                let dh = draw(sweep.heading.get());
                Pose::new(start.x + dx, start.y + dy, start.heading + dh)
            })
            .collect()
    }

    fn sweep(&self, s: &Sweep, index: usize, timing: LoopTiming, seed: u64) -> SweepOutcome {
        let starts = self.sweep_starts(s, index, seed);
        let params = self.params();
        let settle = self.settle_tolerance.get();
        // errors[case][start] = (∫‖e‖dt, final error)
        let errors: Vec<Vec<(f64, f64)>> = self
            .cases
            .iter()
            .enumerate()
            .map(|(c, case)| {
                starts
                    .iter()
                    .map(|p| {
                        let steps = self.fly(case, c, *p, timing, seed);
                        let m = CaseMetrics::of(&steps, &params.limits, settle, None);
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
            name: s.name.to_string(),
            count: s.count.get() as usize,
            position_m: s.position.get(),
            heading_rad: s.heading.get(),
            cases: self
                .cases
                .iter()
                .zip(&errors)
                .enumerate()
                .map(|(c, (case, e))| SweepCase {
                    name: case.name.to_string(),
                    total_integrated_error_m_s: e.iter().map(|x| x.0).sum(),
                    worst_final_position_error_m: e.iter().map(|x| x.1).fold(0.0, f64::max),
                    best_on: best.iter().filter(|b| **b == c).count(),
                })
                .collect(),
        }
    }

    fn claims(&self, cases: &[CaseOutcome], sweeps: &[SweepOutcome]) -> Vec<Claim> {
        let mut claims = Vec::new();
        let tol = self.settle_tolerance.get();
        for (case, out) in self.cases.iter().zip(cases) {
            if case.controller != UavController::Saturation {
                continue;
            }
            let m = &out.metrics;
            let name = &*case.name;
            claims.push(Claim::new(
                format!("{name}-commands-inside-limits"),
                format!("{name}: v^c and ω^c satisfy their constraints 𝒰₁ (5.4) at every update (Lemma 5.2.3, Fig. 5.5); updates outside"),
                m.updates_outside_limits == 0,
                Some(m.updates_outside_limits as f64),
                Some(0.0),
            ));
            let what = if *case.noise || *case.uncertainty {
                "the tracking error stays bounded under noise/uncertainty (Lemmas 5.2.4/5.2.5, Fig. 5.7)"
            } else {
                "the tracking error converges (Theorem 5.2.3, Fig. 5.4)"
            };
            claims.push(Claim::new(
                format!("{name}-tracks"),
                format!("{name}: {what}: the position error stays within settle_tolerance = {tol} m until the end, from t (s) ="),
                m.settle_time_s.is_some(),
                m.settle_time_s,
                None,
            ));
            for (other, theirs) in self.cases.iter().zip(cases) {
                let comparable = other.controller == UavController::ClippedKanayama
                    && *other.noise == *case.noise
                    && *other.uncertainty == *case.uncertainty;
                if !comparable {
                    continue;
                }
                let other_name = &*other.name;
                let (a, b) = (
                    m.integrated_position_error_m_s,
                    theirs.metrics.integrated_position_error_m_s,
                );
                claims.push(Claim::new(
                    format!("{name}-beats-{other_name}"),
                    format!("{name} tracks better than {other_name} (the clipped design does not account for the constraints, Figs. 5.3/5.4): ∫‖p_r − p‖dt (m·s), ours vs the baseline's"),
                    a < b,
                    Some(a),
                    Some(b),
                ));
                for (s, out) in self.sweeps.iter().zip(sweeps).filter(|(s, _)| s.claim) {
                    let total = |n: &str| {
                        out.cases
                            .iter()
                            .find(|c| c.name == n)
                            .map_or(f64::NAN, |c| c.total_integrated_error_m_s)
                    };
                    let (a, b) = (total(name), total(other_name));
                    claims.push(Claim::new(
                        format!("{name}-beats-{other_name}-on-{}", &*s.name),
                        format!(
                            "{name} tracks better than {other_name} over sweep {:?} ({} starts within ±{} m, ±{} rad): Σ∫‖p_r − p‖dt (m·s), ours vs the baseline's",
                            &*s.name,
                            s.count.get(),
                            s.position.get(),
                            s.heading.get()
                        ),
                        a < b,
                        Some(a),
                        Some(b),
                    ));
                }
            }
        }
        claims
    }

    /// The run folder's part of a run with outcome `o`.
    pub(crate) fn report(&self, study: &Study, o: &TrackingOutcome) -> LawReport {
        let params = self.params();
        let l = &params.limits;
        let mut dissertation = vec![
            TextNumber::new("v_min, v_max (m/s)", "8.0, 13.0 (Table 5.1)", None),
            TextNumber::new("ω_max (rad/s)", "0.671 (Table 5.1)", Some(l.omega_max)),
        ];
        for c in &o.cases {
            dissertation.push(TextNumber::new(
                &format!("{}: largest |ω^c| (rad/s)", c.name),
                "inside 𝒰₁ for the saturation controller (Fig. 5.5)",
                Some(c.metrics.max_abs_turn_rate_command),
            ));
        }
        let noisy = o.cases.iter().all(|c| c.noise);
        let figures = tracking::figures(&Group {
            prefix: "",
            what: "UAV",
            cases: o.cases.iter().enumerate().collect(),
            threats: self.reference.threats(),
            limits: l,
            actuators: None,
            figures: Figures {
                trajectories: if noisy { "5.6" } else { "5.3" },
                errors: if noisy { "5.7" } else { "5.4" },
                commands: "5.5",
                velocities: "5.5",
                forces: "",
            },
        });
        let mut block = TrackingSummary::of(o, KIND, "Sec. 5.2.4", dissertation);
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

/// A case checked: its name, and the tuning keys of the baseline only on the baseline, with
/// its default design filled in.
fn case(
    src: &Source,
    c: &UavCase,
    seen: &[&str],
    nominal_speed: f64,
) -> Result<UavCase, ScenarioError> {
    path::name(src, &c.name, seen, "case")?;
    let tuning_keys = [
        (
            "natural_frequency",
            c.natural_frequency.as_ref().map(At::span),
        ),
        ("nominal_speed", c.nominal_speed.as_ref().map(At::span)),
        ("gains", c.gains.as_ref().map(At::span)),
    ];
    let mut out = c.clone();
    match c.controller {
        UavController::Saturation => {
            if let Some((key, Some(span))) = tuning_keys.iter().find(|(_, s)| s.is_some()) {
                return Err(src.error(
                    span.clone(),
                    format!("`{key}` tunes controller = \"clipped-kanayama\"; the saturation controller takes its gains from [study.uav.controller]"),
                ));
            }
        }
        UavController::ClippedKanayama => match &c.gains {
            Some(_) => {
                if let Some((key, Some(span))) = tuning_keys[..2].iter().find(|(_, s)| s.is_some())
                {
                    return Err(src.error(
                        span.clone(),
                        format!("`{key}` and `gains` both tune the baseline: give gains = [K_x, K_y, K_ψ], or natural_frequency (with nominal_speed)"),
                    ));
                }
            }
            None => {
                out.natural_frequency.get_or_insert_with(|| {
                    At::unwritten(Positive::known(DEFAULT_NATURAL_FREQUENCY))
                });
                out.nominal_speed
                    .get_or_insert_with(|| At::unwritten(Positive::known(nominal_speed)));
            }
        },
    }
    Ok(out)
}
