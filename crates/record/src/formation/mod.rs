//! The run folder of a spacecraft formation (Sec. 4.2): the `formation` block of `summary.json`
//! with its `[expect]` checks, named telemetry columns, and the plots of Figs. 4.6–4.9 plus the
//! trajectories seen from above.
//!
//! Everything is computed from the samples and events, so a distributed run and the reference
//! are summarised the same way.

mod plots;

pub use reference::formation_series::{AgentPoint, Snapshot, agent_series, integral, snapshots};

use control::spacecraft::STATE_COMPONENT_NAMES;
use control::virtual_structure::XI_COMPONENT_NAMES;
use rundata::{EventKind, Sample};
use scenario::{Formation, Scenario};
use serde::Serialize;
use wire::AgentId;

use crate::summary::{Check, FormationSummary, RunData};

/// The extra numbers of the formation block (next to the five keys every formation summary has, docs/RUN-FOLDER.md).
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

/// The formation block of `summary.json` for `run`, with `alive` the agents alive at the end.
pub(crate) fn summary(
    run: &RunData<'_>,
    formation: &Formation,
    alive: &[bool],
) -> FormationSummary {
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
    let vehicles: Vec<VehicleSummary> = (0..formation.agents())
        .map(|i| vehicle_summary(run, formation, i))
        .collect();
    let final_points: Vec<AgentPoint> = (0..formation.agents())
        .filter(|&i| alive.get(i).copied().unwrap_or(false))
        .filter_map(|i| agent_series(&live, i).last().map(|p| p.1))
        .collect();
    let all_points = snaps.iter().flat_map(|s| s.agents.iter());
    let relative = relative_summary(&snaps);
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
            relative,
        }),
    }
}

fn vehicle_summary(run: &RunData<'_>, formation: &Formation, i: usize) -> VehicleSummary {
    let series = agent_series(run.samples, i);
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

/// The formation keys of `[expect]` as checks.
pub(crate) fn checks(scenario: &Scenario, summary: Option<&FormationSummary>) -> Vec<Check> {
    let Some(f) = scenario.agents.formation() else {
        return Vec::new();
    };
    let e = &f.expect;
    let mut out = Vec::new();
    let mut push =
        |name: &str, limit: Option<f64>, value: Option<f64>, ok: fn(f64, f64) -> bool| {
            if let Some(limit) = limit {
                out.push(Check {
                    name: name.to_string(),
                    limit,
                    value,
                    passed: value.is_some_and(|v| ok(v, limit)),
                });
            }
        };
    push(
        "patterns_completed",
        e.patterns_completed.map(|k| k as f64),
        summary.map(|s| s.patterns_completed as f64),
        |v, l| v >= l,
    );
    push(
        "coordination_within",
        e.coordination_within,
        summary.and_then(|s| s.details.as_ref().map(|d| d.final_coordination_error)),
        |v, l| v <= l,
    );
    push(
        "tracking_within",
        e.tracking_within,
        summary.map(|s| s.final_tracking_error),
        |v, l| v <= l,
    );
    out
}

/// Telemetry columns of a spacecraft run: `xi_r_F_x …`, `state_r_x …`, `desired_r_x …`,
/// `control_f_x … control_tau_z`, then the three errors.
pub(crate) fn telemetry_header() -> Vec<String> {
    let mut names: Vec<String> = ["time", "tick", "agent"].map(String::from).to_vec();
    let column = |prefix: &str, name: &str| format!("{prefix}_{}", name.replace('.', "_"));
    names.extend(XI_COMPONENT_NAMES.iter().map(|n| column("xi", n)));
    names.extend(STATE_COMPONENT_NAMES.iter().map(|n| column("state", n)));
    names.extend(STATE_COMPONENT_NAMES.iter().map(|n| column("desired", n)));
    names.extend(["f_x", "f_y", "f_z", "tau_x", "tau_y", "tau_z"].map(|n| format!("control_{n}")));
    names.extend(["tracking_error", "goal_error", "sync_error"].map(String::from));
    names
}

/// Draws the formation plots into `dir`; returns the notes for the summary.
pub(crate) fn draw(dir: &std::path::Path, run: &RunData<'_>, formation: &Formation) -> Vec<String> {
    plots::draw(dir, run, formation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rundata::Collect;

    /// A small formation that completes its two patterns: three spacecraft, a turn then an
    /// expansion, with its self-checks.
    const TEXT: &str = r#"
name = "trio"
[run]
dt = 0.1
duration = 120
[vehicle]
model = "spacecraft"
mass = 10
inertia = 2
[vehicle.tracking]
rise_time = 5
[formation]
places = [[0, 0, 10], [10, 0, 0], [-10, 0, 0]]
position_errors = [0.5, 0, 0]
[formation.gains]
rise_time = 10
sync_stiffness = 0.03
sync_damping = 0.1
[[pattern]]
attitude = { axis = [0, 0, 1], angle_deg = 20 }
[[pattern]]
expansion = 1.2
[sequencer]
check_every = 0.5
lookahead = 0.2
hold = 2
goal_within = 0.01
sync_within = 0.01
tracking_within = 0.05
[expect]
patterns_completed = 2
coordination_within = 1e-4
tracking_within = 1e-3
"#;

    #[test]
    fn a_formation_run_folder_has_the_formation_block_checks_columns_and_plots() {
        let scenario = Scenario::from_toml_str(TEXT, "trio.toml").unwrap();
        let mut collect = Collect::default();
        let end = reference::simulate_agents(&scenario, &mut collect).unwrap();
        let run = RunData {
            scenario: &scenario,
            samples: &collect.samples,
            events: &collect.events,
            detections: &collect.detections,
            counters: end.counters,
            wall_seconds: 0.0,
            timings: crate::Timings::Reference,
            reference: None,
            end: crate::RunEnd::Complete,
        };
        let dir = std::env::temp_dir().join(format!("flotilla-formation-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let summary = crate::write_run_folder(&dir, &run).unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        let f = &json["formation"];
        assert_eq!(f["patterns_total"], 2);
        assert_eq!(f["patterns_completed"], end.patterns_completed as u64);
        assert_eq!(end.patterns_completed, 2, "{:?}", end.patterns);
        let starts: Vec<f64> = f["patterns"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["started_at"].as_f64().unwrap())
            .collect();
        assert_eq!(starts[0], 0.0);
        let second = end.patterns[1].start_tick as f64 * 0.1;
        assert!((starts[1] - second).abs() < 1e-9);
        // the initial position error is the largest tracking error; it decays
        let max = f["max_position_error_m"].as_f64().unwrap();
        assert!((max - 0.5).abs() < 1e-9, "{max}");
        assert!(f["final_tracking_error"].as_f64().unwrap() < 1e-3);
        assert!(
            f["max_coordination_error"].as_f64().unwrap()
                >= f["final_coordination_error"].as_f64().unwrap()
        );
        assert_eq!(f["vehicles"].as_array().unwrap().len(), 3);
        assert!(
            f.get("relative").is_none(),
            "Fig. 4.8 needs nine spacecraft"
        );
        let names: Vec<&str> = summary
            .expect
            .checks
            .iter()
            .map(|c| c.name.as_str())
            .collect();
        assert_eq!(
            names,
            [
                "patterns_completed",
                "coordination_within",
                "tracking_within"
            ]
        );
        assert!(summary.expect.passed, "{:?}", summary.expect.checks);
        let telemetry = std::fs::read_to_string(dir.join("telemetry.csv")).unwrap();
        let header = telemetry.lines().next().unwrap();
        assert!(header.starts_with("time,tick,agent,xi_r_F_x,"), "{header}");
        assert!(header.contains(",state_q_w,") && header.contains(",control_tau_z,"));
        assert_eq!(header.split(',').count(), 3 + 19 + 13 + 13 + 6 + 3);
        let rows = telemetry.lines().nth(1).unwrap().split(',').count();
        assert_eq!(rows, header.split(',').count());
        if crate::ensure_font().is_ok() {
            for plot in [
                "coordination-error",
                "tracking-errors",
                "control-effort",
                "trajectories",
            ] {
                assert!(dir.join(format!("plots/{plot}.png")).exists(), "{plot}");
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_unfinished_sequence_fails_its_check() {
        let short = TEXT.replace("duration = 120", "duration = 20");
        let scenario = Scenario::from_toml_str(&short, "trio.toml").unwrap();
        let mut collect = Collect::default();
        let end = reference::simulate_agents(&scenario, &mut collect).unwrap();
        let run = RunData {
            scenario: &scenario,
            samples: &collect.samples,
            events: &collect.events,
            detections: &collect.detections,
            counters: end.counters,
            wall_seconds: 0.0,
            timings: crate::Timings::Reference,
            reference: None,
            end: crate::RunEnd::Complete,
        };
        let summary = crate::summarize(&run);
        let check = &summary.expect.checks[0];
        assert_eq!(
            (check.name.as_str(), check.passed),
            ("patterns_completed", false)
        );
        assert!(!summary.expect.passed);
    }
}
