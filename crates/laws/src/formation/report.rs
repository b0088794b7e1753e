//! The `formation` block of `summary.json` (docs/RUN-FOLDER.md), its `[expect]` checks and its
//! lines of the terminal summary, all computed from the samples and events, so that a
//! launched run and the reference are summarised the same way.

use rundata::{EventKind, Sample};
use serde::Serialize;
use wire::AgentId;

use super::Resolved;
use super::series::{AgentPoint, Snapshot, agent_series, integral, snapshots};
use crate::{LawReport, RunView};

/// The `formation` block: the five numbers every formation summary has, and a spacecraft
/// formation's details beside them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FormationSummary {
    /// Formation patterns (maneuvers) in the run.
    pub patterns_total: usize,
    /// Patterns completed.
    pub patterns_completed: usize,
    /// Largest tracking error of any vehicle (m; for spacecraft `‖X_i − X_i^d‖`, whose
    /// position part in m dominates).
    pub max_tracking_error: f64,
    /// Largest tracking error at the end (same measure).
    pub final_tracking_error: f64,
    /// Largest disagreement between the vehicles' coordination-vector instances.
    pub max_coordination_error: f64,
    /// Spacecraft formations (Sec. 4.2): the numbers of Figs. 4.6–4.9, flattened into the block.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub details: Option<FormationDetails>,
}

/// The numbers of a spacecraft formation next to the five of every formation summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FormationDetails {
    /// The average coordination error `(1/N)Σ‖ξ_i − ξ̄‖` at the last instant.
    pub final_coordination_error: f64,
    /// Largest `‖r_i − r_i^d‖` of any live spacecraft (m).
    pub max_position_error_m: f64,
    /// Largest `‖r_i − r_i^d‖` at the end (m).
    pub final_position_error_m: f64,
    /// Largest `‖q_i − q_i^d‖` of any live spacecraft.
    pub max_attitude_error: f64,
    /// Largest `‖q_i − q_i^d‖` at the end.
    pub final_attitude_error: f64,
    /// Whether any actuator is limited.
    pub saturated: bool,
    /// Whether formation feedback is on (`K_F ≠ 0`).
    pub formation_feedback: bool,
    /// Each pattern that came into force, from the events.
    pub patterns: Vec<PatternSummary>,
    /// Each spacecraft (Fig. 4.7, Fig. 4.9).
    pub vehicles: Vec<VehicleSummary>,
    /// Fig. 4.8's relative errors, for formations of at least nine.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative: Option<RelativeSummary>,
}

/// One pattern of the sequence.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PatternSummary {
    /// 1-based.
    pub pattern: usize,
    /// Simulated time it came into force (s).
    pub started_at: f64,
    /// Simulated time the supervisor declared it complete (s).
    pub completed_at: Option<f64>,
}

/// One spacecraft over the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleSummary {
    /// The agent.
    pub agent: AgentId,
    /// Largest `‖r_i − r_i^d‖` (m).
    pub max_position_error_m: f64,
    /// `∫‖r_i − r_i^d‖ dt` (m s).
    pub integrated_position_error_m_s: f64,
    /// `‖r_i − r_i^d‖` at its last sample (m).
    pub final_position_error_m: f64,
    /// Largest `‖q_i − q_i^d‖`.
    pub max_attitude_error: f64,
    /// `‖q_i − q_i^d‖` at its last sample.
    pub final_attitude_error: f64,
    /// Largest `|f_x|, |f_y|, |f_z|` applied (N).
    pub max_force_n: [f64; 3],
    /// Largest `|τ_x|, |τ_y|, |τ_z|` applied (N m).
    pub max_torque_nm: [f64; 3],
    /// Seconds with some force component at its limit.
    pub force_saturated_s: f64,
    /// Seconds with some torque component at its limit.
    pub torque_saturated_s: f64,
}

/// Fig. 4.8: `|‖r1−r2‖ − ‖r1−r6‖|`, `|‖r3−r7‖ − ‖r5−r9‖|` (m), `‖q1−q4‖`, `‖q4−q7‖`, `‖q7−q1‖`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RelativeSummary {
    /// What each entry is.
    pub quantities: [&'static str; 5],
    /// Their largest values.
    pub max: [f64; 5],
    /// Their time integrals.
    pub integrated: [f64; 5],
    /// Their values at the end.
    pub r#final: [f64; 5],
}

/// The names of the relative errors, in [`Snapshot::relative_errors`] order.
pub const RELATIVE_QUANTITIES: [&str; 5] = [
    "|r1-r2|-|r1-r6|",
    "|r3-r7|-|r5-r9|",
    "q1-q4",
    "q4-q7",
    "q7-q1",
];

/// The formation block of `run`, with its checks and lines, into `report`.
pub(crate) fn report(run: &RunView<'_>, formation: &Resolved, report: &mut LawReport) {
    let summary = summary(run, formation);
    let e = &run.scenario.expect;
    report.check(
        "patterns_completed",
        e.patterns_completed().map(|k| k as f64),
        Some(summary.patterns_completed as f64),
        |v, l| v >= l,
    );
    report.check(
        "coordination_within",
        e.coordination_within(),
        summary.details.as_ref().map(|d| d.final_coordination_error),
        |v, l| v <= l,
    );
    report.check(
        "tracking_within",
        e.tracking_within(),
        Some(summary.final_tracking_error),
        |v, l| v <= l,
    );
    report.lines.extend(lines(&summary));
    report.block("formation", &summary);
    measures(run, &summary, report);
}

/// The measures a sweep tabulates of a formation run: `patterns_completed` of
/// `patterns_total`, `completion_time_s` (when the last pattern was declared complete, null
/// unless every pattern was), the largest and the final tracking error, and the largest and
/// (spacecraft) the final coordination error.
fn measures(run: &RunView<'_>, summary: &FormationSummary, report: &mut LawReport) {
    let all_completed = summary.patterns_total > 0
        && summary.patterns_completed >= summary.patterns_total;
    let completion = run
        .events
        .iter()
        .rev()
        .find(|e| matches!(e.kind, EventKind::PatternComplete { .. }))
        .map(|e| e.time)
        .filter(|_| all_completed);
    report.measure("patterns_completed", summary.patterns_completed);
    report.measure("patterns_total", summary.patterns_total);
    report.measure("completion_time_s", completion);
    report.measure("max_tracking_error", summary.max_tracking_error);
    report.measure("final_tracking_error", summary.final_tracking_error);
    report.measure("max_coordination_error", summary.max_coordination_error);
    if let Some(details) = &summary.details {
        report.measure("final_coordination_error", details.final_coordination_error);
    }
}

/// The formation block of `run`.
pub fn summary(run: &RunView<'_>, formation: &Resolved) -> FormationSummary {
    let live: Vec<Sample> = run
        .samples
        .iter()
        .filter(|s| s.vehicle.is_some())
        .cloned()
        .collect();
    let snaps = snapshots(&live, run.scenario);
    let coordination: Vec<f64> = snaps.iter().map(Snapshot::coordination_error).collect();
    let mut patterns: Vec<PatternSummary> = Vec::new();
    for e in run.events {
        match e.kind {
            EventKind::PatternStart { index } => patterns.push(PatternSummary {
                pattern: index,
                started_at: e.time,
                completed_at: None,
            }),
            EventKind::PatternComplete { index } => {
                if let Some(p) = patterns.iter_mut().rev().find(|p| p.pattern == index) {
                    p.completed_at.get_or_insert(e.time);
                }
            }
            _ => {}
        }
    }
    let completed = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::PatternComplete { .. }))
        .count();
    let n = formation.agents();
    let vehicles: Vec<VehicleSummary> = (0..n)
        .map(|i| vehicle_summary(run.samples, formation, i))
        .collect();
    let final_points: Vec<AgentPoint> = (0..n)
        .filter(|&i| run.alive.get(i).copied().unwrap_or(false))
        .filter_map(|i| agent_series(&live, i).last().map(|p| p.1))
        .collect();
    let all_points = snaps.iter().flat_map(|s| s.agents.iter());
    FormationSummary {
        patterns_total: formation.patterns.len(),
        patterns_completed: completed,
        max_tracking_error: all_points.clone().map(|a| a.tracking).fold(0.0, f64::max),
        final_tracking_error: final_points.iter().map(|a| a.tracking).fold(0.0, f64::max),
        max_coordination_error: coordination.iter().copied().fold(0.0, f64::max),
        details: Some(FormationDetails {
            final_coordination_error: coordination.last().copied().unwrap_or(0.0),
            max_position_error_m: all_points
                .clone()
                .map(AgentPoint::position_error)
                .fold(0.0, f64::max),
            final_position_error_m: final_points
                .iter()
                .map(AgentPoint::position_error)
                .fold(0.0, f64::max),
            max_attitude_error: all_points
                .map(AgentPoint::attitude_error)
                .fold(0.0, f64::max),
            final_attitude_error: final_points
                .iter()
                .map(AgentPoint::attitude_error)
                .fold(0.0, f64::max),
            saturated: formation.is_saturated(),
            formation_feedback: formation.has_formation_feedback(),
            patterns,
            vehicles,
            relative: relative_summary(&snaps),
        }),
    }
}

fn vehicle_summary(samples: &[Sample], formation: &Resolved, i: usize) -> VehicleSummary {
    let series = agent_series(samples, i);
    let position: Vec<(f64, f64)> = series
        .iter()
        .map(|(t, p)| (*t, p.position_error()))
        .collect();
    let params = &formation.vehicles[i];
    let at_limit = |limit: Option<nalgebra::Vector3<f64>>, values: &[f64]| {
        limit.is_some_and(|l| (0..3).any(|k| l[k] > 0.0 && values[k].abs() >= l[k] * (1.0 - 1e-12)))
    };
    let mut force_saturated_s = 0.0;
    let mut torque_saturated_s = 0.0;
    for w in series.windows(2) {
        let (t0, p) = (w[0].0, &w[0].1);
        let held = w[1].0 - t0;
        if at_limit(params.force_limit, &p.controls[..3]) {
            force_saturated_s += held;
        }
        if at_limit(params.torque_limit, &p.controls[3..]) {
            torque_saturated_s += held;
        }
    }
    let max_abs = |k: usize| {
        series
            .iter()
            .map(|(_, p)| p.controls[k].abs())
            .fold(0.0, f64::max)
    };
    let last = series.last().map(|p| p.1);
    VehicleSummary {
        agent: AgentId::from_index(i),
        max_position_error_m: position.iter().map(|p| p.1).fold(0.0, f64::max),
        integrated_position_error_m_s: integral(&position),
        final_position_error_m: last.map_or(0.0, |p| p.position_error()),
        max_attitude_error: series
            .iter()
            .map(|(_, p)| p.attitude_error())
            .fold(0.0, f64::max),
        final_attitude_error: last.map_or(0.0, |p| p.attitude_error()),
        max_force_n: [max_abs(0), max_abs(1), max_abs(2)],
        max_torque_nm: [max_abs(3), max_abs(4), max_abs(5)],
        force_saturated_s,
        torque_saturated_s,
    }
}

fn relative_summary(snaps: &[Snapshot]) -> Option<RelativeSummary> {
    let series: Vec<(f64, [f64; 5])> = snaps
        .iter()
        .filter_map(|s| s.relative_errors().map(|r| (s.time, r)))
        .collect();
    let last = series.last()?.1;
    let component =
        |k: usize| -> Vec<(f64, f64)> { series.iter().map(|(t, r)| (*t, r[k])).collect() };
    Some(RelativeSummary {
        quantities: RELATIVE_QUANTITIES,
        max: std::array::from_fn(|k| series.iter().map(|r| r.1[k]).fold(0.0, f64::max)),
        integrated: std::array::from_fn(|k| integral(&component(k))),
        r#final: last,
    })
}

/// What the terminal summary says of the formation block.
fn lines(f: &FormationSummary) -> Vec<String> {
    let mut out = vec![format!(
        "  patterns completed: {} of {}; max coordination error {:.3e}; tracking error max {:.3}, final {:.3e}",
        f.patterns_completed,
        f.patterns_total,
        f.max_coordination_error,
        f.max_tracking_error,
        f.final_tracking_error
    )];
    if let Some(d) = &f.details {
        for p in &d.patterns {
            let done = p.completed_at.map_or("not completed".to_string(), |t| {
                format!("completed at {t:.1} s")
            });
            out.push(format!(
                "  pattern {}: from {:.1} s, {done}",
                p.pattern, p.started_at
            ));
        }
        out.push(format!(
            "  position error max {:.3} m, final {:.3e} m; attitude error max {:.4}, final {:.3e}",
            d.max_position_error_m,
            d.final_position_error_m,
            d.max_attitude_error,
            d.final_attitude_error
        ));
    }
    out
}
