//! The spiral run in one process: one update per tick, ticks 0…K, the trace of every update,
//! its numbers and the text's claims.
//!
//! Telemetry per robot and tick: `xi = [s]`; `state = [x, y, φ, x_h, y_h]` (pose and off-axis
//! point, true); `desired = [x_h^d, y_h^d]`; `controls = [v, ω, u_x, u_y]`; `tracking_error =
//! ‖z_i − z_i^d(s)‖` (true); `goal_error = s₂ − s`; `sync_error = 0` (one `s`, shared exactly).

use control::disturbance::NoiseKey;
use control::trajectory::Pose;
use control::uav::VelocityCommand;
use control::unicycle::{SpiralFormation, SpiralStep, off_axis_point};
use rundata::{Claim, ClaimNumber, EventKind, Observer, Sample};
use serde::Serialize;
use wire::{AgentId, VehicleSample};

use super::SatisficingStudy;
use crate::study::{Recorder, run_alone};
use crate::{LawError, Scenario};

/// One robot at one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotRecord {
    /// Pose `(x, y, φ)` at the update.
    pub pose: Pose,
    /// The off-axis point `z_i`.
    pub z: [f64; 2],
    /// `z_i^d(s)`.
    pub desired: [f64; 2],
    /// `u_i` of (4.31).
    pub u: [f64; 2],
    /// `(v_i, ω_i)` from `(v, Lω) = R(−φ) u`.
    pub command: VelocityCommand,
    /// Whether `u_i` lies in the robust satisficing set `S_R` (checked independently).
    pub in_robust_set: bool,
}

impl RobotRecord {
    /// `‖z_i − z_i^d(s)‖`.
    pub fn tracking_error(&self) -> f64 {
        (self.z[0] - self.desired[0]).hypot(self.z[1] - self.desired[1])
    }
}

/// The formation at one update (the values at the update's start; controls held over `dt`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpiralRecord {
    /// Time (s).
    pub t_s: f64,
    /// `s`.
    pub s: f64,
    /// `ṡ` of (4.30).
    pub s_dot: f64,
    /// `F(x, s)` of (4.29) as the law computed it (from the measured poses).
    pub measure: f64,
    /// `F(x, s)` of the true poses (equal to `measure` without noise).
    pub true_measure: f64,
    /// The desired distance d(s) between the robots (m).
    pub desired_distance: f64,
    /// `∂F/∂x ẋ`.
    pub rate_x: f64,
    /// `∂F/∂s`.
    pub rate_s: f64,
    /// Robots 1 and 2.
    pub robots: [RobotRecord; 2],
}

impl SpiralRecord {
    /// `‖z₁ − z₂‖`, the distance between the robots' off-axis points (m).
    pub fn distance(&self) -> f64 {
        let [a, b] = &self.robots;
        (a.z[0] - b.z[0]).hypot(a.z[1] - b.z[1])
    }

    /// `|‖z₁ − z₂‖ − d(s)|`, the error in the distance between the robots.
    pub fn relative_error(&self) -> f64 {
        (self.distance() - self.desired_distance).abs()
    }
}

/// One robot's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RobotMetrics {
    /// Largest `‖z_i − z_i^d‖` (m).
    pub max_tracking_error_m: f64,
    /// `‖z_i − z_i^d‖` at the end (m).
    pub final_tracking_error_m: f64,
    /// `∫ ‖u_i‖² dt` (m²/s).
    pub control_effort: f64,
    /// Largest `|v_i|` (m/s).
    pub max_speed: f64,
    /// Largest `|ω_i|` (rad/s).
    pub max_turn_rate: f64,
    /// `Σ |v_i,k − v_i,k−1|` (m/s).
    pub speed_variation: f64,
    /// `Σ |ω_i,k − ω_i,k−1|` (rad/s).
    pub turn_rate_variation: f64,
}

/// The numbers of a spiral run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SatisficingMetrics {
    /// `F_U`.
    pub f_upper: f64,
    /// `F(x(t₀), s(t₀))`.
    pub initial_measure: f64,
    /// Largest `F` over the run.
    pub max_measure: f64,
    /// `F` at the end.
    pub final_measure: f64,
    /// First time with `F < F_U` (0 when it starts below).
    pub time_below_upper_s: Option<f64>,
    /// Largest `F` from `time_below_upper_s` on.
    pub max_measure_after_below: Option<f64>,
    /// Whether `F` decreased at every update while `F ≥ F_U` (proof of Theorem 4.3.2).
    pub decreasing_while_above: bool,
    /// Mean `F / F_U` over the middle half of `[s₁, s₂]` (Fig. 4.11: "F ≈ F_U when the system is
    /// far away from its final goal").
    pub mean_measure_ratio_while_moving: f64,
    /// First time with `s = s₂` (the text: "about 261 seconds").
    pub completion_time_s: Option<f64>,
    /// `F` at completion.
    pub measure_at_completion: Option<f64>,
    /// Whether `F` never increased after completion.
    pub non_increasing_after_completion: bool,
    /// `s` at the end.
    pub final_s: f64,
    /// Mean `‖dx₀/dt‖ = ṡ ‖∂x₀/∂s‖` before completion (m/s); Lemma 4.3.1 gives ≈ v₀ only for
    /// `F ≪ F_U`.
    pub mean_formation_speed: f64,
    /// `v₀`.
    pub nominal_speed: f64,
    /// `β` of (4.29).
    pub beta: f64,
    /// Largest `|‖z₁ − z₂‖ − d(s)|` (m).
    pub max_relative_error_m: f64,
    /// `|‖z₁ − z₂‖ − d(s)|` at the end (m).
    pub final_relative_error_m: f64,
    /// Largest `|‖z₁ − z₂‖ − d(s)|` from `time_below_upper_s` on (m).
    pub max_relative_error_after_below_m: Option<f64>,
    /// Largest true `F` from `time_below_upper_s` on (with noise the law sees another `F`).
    pub max_true_measure_after_below: Option<f64>,
    /// Whether the law saw noisy poses.
    pub noisy: bool,
    /// Updates at which some `u_i ∉ S_R`.
    pub robust_set_violations: usize,
    /// Number of updates.
    pub updates: usize,
    /// Robots 1 and 2.
    pub robots: [RobotMetrics; 2],
}

/// The outcome of a spiral run.
#[derive(Debug, Clone, PartialEq)]
pub struct SatisficingOutcome {
    /// Every update, ticks 0…K.
    pub records: Vec<SpiralRecord>,
    /// The numbers.
    pub metrics: SatisficingMetrics,
    /// The text's claims, checked.
    pub claims: Vec<Claim>,
}

impl SatisficingOutcome {
    /// The outcome of `records` (ticks 0…K at step `dt`): its numbers and claims.
    pub(crate) fn of(study: &SatisficingStudy, records: Vec<SpiralRecord>, dt: f64) -> Self {
        let metrics = metrics(study, &records, dt);
        let claims = claims(&metrics);
        Self {
            records,
            metrics,
            claims,
        }
    }
}

impl SatisficingStudy {
    /// Runs the spiral over `scenario.run` (one update per tick, ticks 0…K), its samples and
    /// events to `observer`.
    ///
    /// ```
    /// let text = "name = \"s\"\n[run]\ndt = 0.05\nduration = 2.0\n[study.satisficing]\n";
    /// let scenario = laws::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// let laws::AnyLaw::Study(law) = &scenario.law else { panic!("a study") };
    /// let study = law.study.satisficing.as_ref().unwrap();
    /// let mut out = rundata::Collect::default();
    /// let s = study.simulate(&scenario, &mut out).unwrap();
    /// assert!((s.metrics.initial_measure - 0.1).abs() < 1e-12);
    /// assert!(s.metrics.max_measure <= 0.2); // Lemma 4.3.1
    /// assert_eq!(out.samples.len(), 2 * 41); // two robots, ticks 0…40
    /// ```
    pub fn simulate(
        &self,
        scenario: &Scenario,
        observer: &mut dyn Observer,
    ) -> Result<SatisficingOutcome, LawError> {
        run_alone(scenario, 2, observer, |recorder| {
            self.run(scenario, recorder)
        })
    }

    fn run(
        &self,
        scenario: &Scenario,
        recorder: &mut Recorder<'_>,
    ) -> Result<SatisficingOutcome, LawError> {
        let mut sim = self.closed_loop();
        let dt = scenario.run.dt();
        let ticks = scenario.run.ticks();
        let noise = self.noise();
        let formation = self.formation();
        let s2 = self.law().s2;
        let mut records = Vec::with_capacity(ticks as usize + 1);
        let mut completed = false;
        recorder.event(0.0, 0, EventKind::PatternStart { index: 1 });
        for k in 0..=ticks {
            let poses = sim.poses;
            let t_s = sim.t_s;
            let true_measure = sim.measure();
            let seen: [Pose; 2] = std::array::from_fn(|i| match &noise {
                Some(n) => n.corrupt_at(
                    &poses[i],
                    NoiseKey {
                        seed: scenario.run.seed,
                        stream: i as u64,
                        step: k,
                    },
                ),
                None => poses[i],
            });
            let step = if k < ticks {
                sim.step_seen(seen, dt)
            } else {
                sim.evaluate_seen(&seen)
            }
            .map_err(|e| {
                LawError::Study(format!(
                    "the satisficing control failed at t = {t_s} s: {e}"
                ))
            })?;
            let mut record = record(&step, poses, &formation, self.offset_m());
            record.true_measure = true_measure;
            record.t_s = k as f64 * dt; // the tick's time, without the loop's accumulated rounding
            for (i, robot) in record.robots.iter().enumerate() {
                recorder.sample(k, k == ticks, || {
                    sample(AgentId::from_index(i), k, &record, robot, s2)
                });
            }
            records.push(record);
            if !completed && sim.s >= s2 && k < ticks {
                completed = true;
                recorder.event(
                    (k + 1) as f64 * dt,
                    k + 1,
                    EventKind::PatternComplete { index: 1 },
                );
            }
            recorder.progress(k);
        }
        Ok(SatisficingOutcome::of(self, records, dt))
    }
}

/// The record of `step`, taken at the true `poses` (the law may have seen others): the off-axis
/// points are the true ones, `true_measure` is the law's `F` until the caller sets it.
pub(super) fn record(
    step: &SpiralStep,
    poses: [Pose; 2],
    formation: &SpiralFormation,
    offset_m: f64,
) -> SpiralRecord {
    let robot = |i: usize| {
        let r = &step.robots[i];
        let z = off_axis_point(&poses[i], offset_m);
        RobotRecord {
            pose: poses[i],
            z: [z.x, z.y],
            desired: [r.z.x - r.error.x, r.z.y - r.error.y],
            u: [r.u.x, r.u.y],
            command: r.command,
            in_robust_set: step.robust[i],
        }
    };
    SpiralRecord {
        t_s: step.t_s,
        s: step.s,
        s_dot: step.s_dot,
        measure: step.terms.measure,
        true_measure: step.terms.measure,
        desired_distance: formation.distance(step.s),
        rate_x: step.terms.rate_x,
        rate_s: step.terms.rate_s,
        robots: [robot(0), robot(1)],
    }
}

fn sample(
    agent: AgentId,
    tick: u64,
    record: &SpiralRecord,
    robot: &RobotRecord,
    s2: f64,
) -> Sample {
    let p = &robot.pose;
    Sample {
        agent,
        tick,
        time: record.t_s,
        xi: vec![record.s],
        vehicle: Some(VehicleSample {
            state: vec![p.x, p.y, p.heading, robot.z[0], robot.z[1]],
            desired: robot.desired.to_vec(),
            controls: vec![robot.command.v, robot.command.omega, robot.u[0], robot.u[1]],
            tracking_error: robot.tracking_error(),
            goal_error: s2 - record.s,
            sync_error: 0.0,
        }),
    }
}

fn metrics(study: &SatisficingStudy, records: &[SpiralRecord], dt: f64) -> SatisficingMetrics {
    let law = study.law();
    let formation = study.formation();
    let f_upper = law.f_upper;
    let (s1, s2) = (law.s1, law.s2);
    let measures: Vec<f64> = records.iter().map(|r| r.measure).collect();
    let max = |xs: &mut dyn Iterator<Item = f64>| xs.fold(0.0, f64::max);
    let below = measures.iter().position(|f| *f < f_upper);
    let completion = records.iter().position(|r| r.s >= s2);
    let moving: Vec<f64> = records
        .iter()
        .filter(|r| r.s >= s1 + 0.25 * (s2 - s1) && r.s <= s1 + 0.75 * (s2 - s1))
        .map(|r| r.measure / f_upper)
        .collect();
    let before_completion = &records[..completion.unwrap_or(records.len())];
    let last = records.last();
    let robot = |i: usize| {
        let rs = || records.iter().map(move |r| &r.robots[i]);
        let variation = |f: fn(&RobotRecord) -> f64| -> f64 {
            records
                .windows(2)
                .map(|w| (f(&w[1].robots[i]) - f(&w[0].robots[i])).abs())
                .sum()
        };
        RobotMetrics {
            max_tracking_error_m: max(&mut rs().map(RobotRecord::tracking_error)),
            final_tracking_error_m: last.map_or(0.0, |r| r.robots[i].tracking_error()),
            control_effort: rs().map(|r| r.u[0] * r.u[0] + r.u[1] * r.u[1]).sum::<f64>() * dt,
            max_speed: max(&mut rs().map(|r| r.command.v.abs())),
            max_turn_rate: max(&mut rs().map(|r| r.command.omega.abs())),
            speed_variation: variation(|r| r.command.v),
            turn_rate_variation: variation(|r| r.command.omega),
        }
    };
    SatisficingMetrics {
        f_upper,
        initial_measure: measures.first().copied().unwrap_or(0.0),
        max_measure: max(&mut measures.iter().copied()),
        final_measure: measures.last().copied().unwrap_or(0.0),
        time_below_upper_s: below.map(|k| records[k].t_s),
        max_measure_after_below: below.map(|k| max(&mut measures[k..].iter().copied())),
        decreasing_while_above: measures[..below.unwrap_or(measures.len())]
            .windows(2)
            .all(|w| w[1] < w[0]),
        mean_measure_ratio_while_moving: mean(&moving),
        completion_time_s: completion.map(|k| records[k].t_s),
        measure_at_completion: completion.map(|k| measures[k]),
        non_increasing_after_completion: completion
            .is_some_and(|k| measures[k..].windows(2).all(|w| w[1] <= w[0])),
        final_s: last.map_or(s1, |r| r.s),
        mean_formation_speed: mean(
            &before_completion
                .iter()
                .map(|r| r.s_dot * formation.d_virtual_center_ds(r.s).norm())
                .collect::<Vec<_>>(),
        ),
        nominal_speed: law.v0,
        beta: study.beta(),
        max_relative_error_m: max(&mut records.iter().map(SpiralRecord::relative_error)),
        final_relative_error_m: last.map_or(0.0, SpiralRecord::relative_error),
        max_relative_error_after_below_m: below
            .map(|k| max(&mut records[k..].iter().map(SpiralRecord::relative_error))),
        max_true_measure_after_below: below
            .map(|k| max(&mut records[k..].iter().map(|r| r.true_measure))),
        noisy: study.noise.is_some(),
        robust_set_violations: records
            .iter()
            .filter(|r| !(r.robots[0].in_robust_set && r.robots[1].in_robust_set))
            .count(),
        updates: records.len(),
        robots: [robot(0), robot(1)],
    }
}

fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        0.0
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

/// `F` is "zero" at the end when it is below this fraction of `F_U`.
const SETTLED_FRACTION: f64 = 1e-3;

/// `F` is "≈ F_U" while the formation moves when its mean over the middle half of `[s₁, s₂]` is
/// at least this fraction of `F_U`.
const NEAR_UPPER_FRACTION: f64 = 0.9;

fn claims(m: &SatisficingMetrics) -> Vec<Claim> {
    let mut claims = Vec::new();
    let f_u = m.f_upper;
    if m.initial_measure <= f_u {
        claims.push(Claim::new(
            "stays-below-upper-bound",
            "F(x(t₀), s(t₀)) ≤ F_U implies F(x(t), s(t)) ≤ F_U for all t ≥ t₀ (Lemma 4.3.1, Fig. 4.11)",
            m.max_measure <= f_u,
            Some(m.max_measure),
            Some(f_u),
        ));
    } else {
        let after = m.max_measure_after_below;
        claims.push(Claim::new(
            "falls-below-upper-bound",
            "starting above F_U, F decreases until F < F_U (Theorem 4.3.2, Fig. 4.13)",
            m.time_below_upper_s.is_some() && m.decreasing_while_above,
            m.time_below_upper_s,
            None,
        ));
        claims.push(Claim::new(
            "then-stays-below-upper-bound",
            "once below F_U, F stays below it (proof of Theorem 4.3.2, Fig. 4.13)",
            after.is_some_and(|f| f <= f_u),
            after,
            Some(f_u),
        ));
    }
    // "Formation is preserved well during the maneuver" (Sec. 4.3.3, Fig. 4.16): once F < F_U,
    // F = β Σ ½‖e_i‖² bounds the distance error, |‖z₁ − z₂‖ − d(s)| ≤ ‖e₁ − e₂‖ ≤ 2√(F_U/β).
    let bound = 2.0 * (f_u / m.beta).sqrt();
    let after = m.max_relative_error_after_below_m;
    claims.push(
        Claim::new(
            "formation-preserved",
            format!("the formation is preserved during the maneuver (Sec. 4.3.3, Fig. 4.16): once F < F_U, the distance between the robots stays within 2√(F_U/β) = {bound:.4} m of the desired d(s), the bound F ≤ F_U gives; largest |‖z₁ − z₂‖ − d(s)| from then on (m)"),
            after.is_some_and(|e| e <= bound),
            after,
            Some(bound),
        )
        .with_numbers([
            ("largest |‖z₁ − z₂‖ − d(s)| over the run (m)", m.max_relative_error_m),
            ("|‖z₁ − z₂‖ − d(s)| at the end (m)", m.final_relative_error_m),
        ]),
    );
    if m.noisy {
        // With vision noise the law sees another F than the robots' true one; report both.
        let after_true = m.max_true_measure_after_below.unwrap_or(f64::NAN);
        if let Some(c) = claims
            .iter_mut()
            .find(|c| c.id.ends_with("stays-below-upper-bound"))
        {
            c.numbers.push(ClaimNumber {
                name: "largest true F (of the true poses) once the measured F < F_U".to_string(),
                value: after_true,
            });
        }
    }
    claims.push(Claim::new(
        "near-upper-bound-while-moving",
        "F ≈ F_U while the formation is far from its final goal (Figs. 4.11/4.13): mean F/F_U over the middle half of [s₁, s₂]",
        m.mean_measure_ratio_while_moving >= NEAR_UPPER_FRACTION,
        Some(m.mean_measure_ratio_while_moving),
        Some(NEAR_UPPER_FRACTION),
    ));
    claims.push(Claim::new(
        "finite-completion-time",
        "s reaches s₂ in finite time (Lemma 4.3.1; the text: about 261 s for s ∈ [0, 5])",
        m.completion_time_s.is_some(),
        m.completion_time_s,
        None,
    ));
    claims.push(Claim::new(
        "regulated-after-completion",
        "when s = s₂, F decreases to zero (Figs. 4.11/4.13): F never increases after completion and ends below 10⁻³ F_U",
        m.non_increasing_after_completion && m.final_measure <= SETTLED_FRACTION * f_u,
        Some(m.final_measure),
        Some(SETTLED_FRACTION * f_u),
    ));
    claims.push(Claim::new(
        "robustly-satisficing",
        "every u_i lies in the robust satisficing set S_R (4.31): updates with u_i ∉ S_R",
        m.robust_set_violations == 0,
        Some(m.robust_set_violations as f64),
        Some(0.0),
    ));
    claims
}
