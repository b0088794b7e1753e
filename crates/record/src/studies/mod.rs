//! The run folder of a `[study]` scenario: the common files (scenario, events, telemetry,
//! `summary.json`) plus the `"study"` block of the summary, the `"formation"` block for the
//! two-robot formation, the study's claims as `[expect]` checks, and the plots that reproduce
//! the dissertation's figures:
//!
//! | study | plots | figures |
//! |---|---|---|
//! | satisficing spiral | `trajectories`, `formation-measure`, `tracking-errors`, `distance` | 4.10, 4.11/4.13, 4.12/4.14, (4.16) |
//! | UAV | `trajectories`, `tracking-errors`, `commands` | 5.3, 5.4, 5.5 (5.6, 5.7 with noise) |
//! | robot | `velocity-{trajectories, tracking-errors, commands}`, `backstepping-{trajectories, tracking-errors, velocities, forces}` | 5.12–5.14 (5.19–5.21), 5.15–5.18 |

pub(crate) mod plot_kit;
mod satisficing_plots;
mod summary;
mod tracking_plots;

use std::path::Path;

use reference::studies::{CaseKind, CaseOutcome, StudyOutcome, TrackingOutcome};
use scenario::{Scenario, StudyKind};

pub use summary::{
    CaseSummary, Figure, SatisficingSummary, StudySummary, TextNumber, TrackingSummary,
    study_summary,
};

use crate::folder::{RecordError, RunFolder};
use crate::summary::{Check, FormationSummary, RunData, Summary};
use tracking_plots::{Figures, Group};

/// One plot drawn (or not), with the figure it reproduces.
pub(crate) struct Drawn {
    figure: String,
    file: String,
    shows: String,
    result: Result<(), String>,
}

impl Drawn {
    fn new(figure: &str, file: &str, shows: &str, result: Result<(), String>) -> Self {
        Self {
            figure: figure.to_string(),
            file: file.to_string(),
            shows: shows.to_string(),
            result,
        }
    }
}

/// Writes the run folder of a study run: everything [`crate::write_run_folder`] writes, plus
/// the study's summary block, claims and plots. Returns the summary written.
pub fn write_study_run_folder(
    dir: &Path,
    run: &RunData<'_>,
    outcome: &StudyOutcome,
) -> Result<Summary, RecordError> {
    let folder = RunFolder::create(dir)?;
    folder.write_extended(run, |summary, plots| {
        extend(summary, plots, run.scenario, outcome)
    })
}

/// [`write_study_run_folder`] into a folder already created (a launch creates it first, for
/// the children's logs and the resolved scenario).
pub fn write_study(
    folder: &RunFolder,
    run: &RunData<'_>,
    outcome: &StudyOutcome,
) -> Result<Summary, RecordError> {
    folder.write_extended(run, |summary, plots| {
        extend(summary, plots, run.scenario, outcome)
    })
}

/// Fills the study's parts of `summary` and draws its plots into `plots`.
fn extend(summary: &mut Summary, plots: &Path, scenario: &Scenario, outcome: &StudyOutcome) {
    let Some(study) = scenario.agents.study() else {
        return;
    };
    let mut block = study_summary(study, outcome);
    if crate::fonts::ensure_font().is_ok() {
        for d in draw(plots, &study.kind, outcome) {
            match d.result {
                Ok(()) => {
                    let file = format!("plots/{}", d.file);
                    summary.plots.push(file.clone());
                    block.figures_mut().push(Figure {
                        figure: d.figure,
                        file,
                        shows: d.shows,
                    });
                }
                Err(e) => summary.plots.push(format!("plots/{} failed: {e}", d.file)),
            }
        }
    }
    if let StudyOutcome::Satisficing(o) = outcome {
        let m = &o.metrics;
        summary.formation = Some(FormationSummary {
            patterns_total: 1,
            patterns_completed: usize::from(m.completion_time_s.is_some()),
            max_tracking_error: m
                .robots
                .iter()
                .map(|r| r.max_tracking_error_m)
                .fold(0.0, f64::max),
            final_tracking_error: m
                .robots
                .iter()
                .map(|r| r.final_tracking_error_m)
                .fold(0.0, f64::max),
            // One s, shared exactly by both robots in the centralized run.
            max_coordination_error: 0.0,
            details: None,
        });
    }
    // The study's claims join the run's one list; with `expect_claims` each is expected to hold,
    // unless the file lists it in `not_held`.
    let claims: Vec<_> = block
        .claims()
        .iter()
        .map(|c| c.clone().expecting(study.expected(&c.id)))
        .collect();
    if study.expect_claims {
        for c in &claims {
            summary.expect.checks.push(Check {
                name: format!("claim:{}", c.id),
                limit: c.limit.unwrap_or(f64::NAN),
                value: c.value,
                passed: c.as_expected(),
            });
        }
        // A claim the file says is not held must be one the study checks.
        for id in &study.not_held {
            if !claims.iter().any(|c| &c.id == id) {
                summary.expect.checks.push(Check {
                    name: format!(
                        "claim:{id} (listed in not_held, but the study has no such claim)"
                    ),
                    limit: f64::NAN,
                    value: None,
                    passed: false,
                });
            }
        }
        summary.expect.passed = summary.expect.checks.iter().all(|c| c.passed);
    }
    summary.claims.extend(claims);
    summary.study = Some(block);
}

/// The cases of `o` of one kind, with their indices (which pick their colours).
fn group(kind: CaseKind, o: &TrackingOutcome) -> Vec<(usize, &CaseOutcome)> {
    o.cases
        .iter()
        .enumerate()
        .filter(|(_, c)| c.kind == kind)
        .collect()
}

fn draw(dir: &Path, kind: &StudyKind, outcome: &StudyOutcome) -> Vec<Drawn> {
    match (kind, outcome) {
        (StudyKind::Satisficing(s), StudyOutcome::Satisficing(o)) => {
            satisficing_plots::draw(dir, s, o)
        }
        (StudyKind::Uav(u), StudyOutcome::Uav(o)) => {
            let noisy = o.cases.iter().all(|c| c.noise);
            let figures = Figures {
                trajectories: if noisy { "5.6" } else { "5.3" },
                errors: if noisy { "5.7" } else { "5.4" },
                commands: "5.5",
                velocities: "5.5",
                forces: "",
            };
            tracking_plots::draw(
                dir,
                &Group {
                    prefix: "",
                    what: "UAV",
                    cases: o.cases.iter().enumerate().collect(),
                    reference: &u.reference,
                    limits: &u.params.limits,
                    actuators: None,
                    figures,
                },
            )
        }
        (StudyKind::Robot(r), StudyOutcome::Robot(o)) => {
            let reduced = r.params.limits.omega_max < 2.0;
            let velocity = Figures {
                trajectories: if reduced { "5.19" } else { "5.12" },
                errors: if reduced { "5.20" } else { "5.13" },
                commands: if reduced { "5.21" } else { "5.14" },
                velocities: "",
                forces: "",
            };
            let backstepping = Figures {
                trajectories: "5.15",
                errors: "5.16",
                commands: "",
                velocities: "5.17",
                forces: "5.18",
            };
            let mut drawn = tracking_plots::draw(
                dir,
                &Group {
                    prefix: "velocity-",
                    what: "robot (velocity laws)",
                    cases: group(CaseKind::Velocity, o),
                    reference: &r.reference,
                    limits: &r.params.limits,
                    actuators: None,
                    figures: velocity,
                },
            );
            drawn.extend(tracking_plots::draw(
                dir,
                &Group {
                    prefix: "backstepping-",
                    what: "robot (backstepping)",
                    cases: group(CaseKind::Backstepping, o),
                    reference: &r.reference,
                    limits: &r.params.limits,
                    actuators: Some(&r.params.actuators),
                    figures: backstepping,
                },
            ));
            drawn
        }
        _ => Vec::new(),
    }
}

/// The lines `flotilla simulate` prints for a study: its key numbers and each claim.
pub fn report_lines(summary: &Summary) -> Vec<String> {
    let Some(block) = &summary.study else {
        return Vec::new();
    };
    let mut lines = Vec::new();
    match block {
        StudySummary::SatisficingSpiral(s) => {
            let m = &s.metrics;
            let t = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.2} s"));
            lines.push(format!(
                "  {}: F(t₀) = {:.3}, F_U = {}, max F = {:.4}, F below F_U from {}, s = s₂ at {} (text: about 261 s for s₂ = 5), final F = {:.2e}",
                s.section,
                m.initial_measure,
                m.f_upper,
                m.max_measure,
                t(m.time_below_upper_s),
                t(m.completion_time_s),
                m.final_measure
            ));
            lines.push(format!(
                "  max tracking error {:.3} / {:.3} m, max distance error {:.3} m, u ∉ S_R at {} of {} updates",
                m.robots[0].max_tracking_error_m,
                m.robots[1].max_tracking_error_m,
                m.max_relative_error_m,
                m.robust_set_violations,
                m.updates
            ));
        }
        StudySummary::UavTracking(t) | StudySummary::RobotTracking(t) => {
            for c in &t.cases {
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
            for s in &t.sweeps {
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
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use rundata::Collect;

    fn write(text: &str, name: &str) -> (serde_json::Value, std::path::PathBuf) {
        let scenario = Scenario::from_toml_str(text, "t.toml").unwrap();
        let mut collect = Collect::default();
        let study = scenario.agents.study().unwrap();
        let outcome = reference::studies::simulate_study(&scenario, study, &mut collect).unwrap();
        let run = RunData {
            scenario: &scenario,
            samples: &collect.samples,
            events: &collect.events,
            detections: &collect.detections,
            counters: wire::Counters::default(),
            wall_seconds: 0.0,
            timings: crate::Timings::Reference,
            reference: None,
            end: crate::RunEnd::Complete,
        };
        let dir =
            std::env::temp_dir().join(format!("flotilla-study-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let summary = write_study_run_folder(&dir, &run, &outcome).unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(json["expect"]["passed"], summary.expect.passed);
        (json, dir)
    }

    #[test]
    fn a_spiral_run_folder_has_the_study_and_formation_blocks_and_its_claims_as_checks() {
        let text = "name = \"s\"\n[run]\ndt = 0.05\nduration = 30.0\n[study.satisficing]\n[record]\nevery = 4\n";
        let (json, dir) = write(text, "spiral");
        let study = &json["study"];
        assert_eq!(study["kind"], "satisficing-spiral");
        assert!((study["initial_measure"].as_f64().unwrap() - 0.1).abs() < 1e-12);
        assert!(study["max_measure"].as_f64().unwrap() <= 0.2);
        // 30 s is far too short for s to reach s₂ = 5: that claim fails, and so does the run.
        assert!(study["completion_time_s"].is_null());
        assert_eq!(json["formation"]["patterns_completed"], 0);
        let checks = json["expect"]["checks"].as_array().unwrap();
        let failed: Vec<&str> = checks
            .iter()
            .filter(|c| c["passed"] == false)
            .map(|c| c["name"].as_str().unwrap())
            .collect();
        assert!(
            failed.contains(&"claim:finite-completion-time"),
            "{failed:?}"
        );
        assert_eq!(json["expect"]["passed"], false);
        let telemetry = std::fs::read_to_string(dir.join("telemetry.csv")).unwrap();
        assert!(telemetry.starts_with("time,tick,agent,xi_1,state_1,"));
        // Ticks 0, 4, …, 600 for two robots, and the header.
        assert_eq!(telemetry.lines().count(), 1 + 2 * 151);
        if crate::fonts::ensure_font().is_ok() {
            let figures = study["figures"].as_array().unwrap();
            assert_eq!(figures.len(), 4);
            for f in figures {
                assert!(dir.join(f["file"].as_str().unwrap()).exists());
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_tracking_run_folder_lists_cases_claims_and_figures() {
        let text = "name = \"r\"\n[run]\ndt = 0.02\nduration = 20.0\n[study]\nexpect_claims = false\n\
                    [study.robot]\n[study.robot.reference]\nwaypoints = [[0.5, 0.5], [4.0, 0.8], [4.3, 4.2]]\nspeeds = 0.17\n";
        let (json, dir) = write(text, "robot");
        let study = &json["study"];
        assert_eq!(study["kind"], "robot-tracking");
        let cases = study["cases"].as_array().unwrap();
        assert_eq!(cases.len(), 4);
        assert_eq!(cases[2]["kind"], "backstepping");
        assert!(cases[2]["max_abs_force_n"].as_f64().unwrap() <= 30.0);
        assert!(cases[0]["max_abs_force_n"].is_null());
        // expect_claims = false: the claims are reported, not checks.
        assert!(!study["claims"].as_array().unwrap().is_empty());
        assert!(json["expect"]["checks"].as_array().unwrap().is_empty());
        assert!(json.get("formation").is_none());
        if crate::fonts::ensure_font().is_ok() {
            let figures: Vec<&str> = study["figures"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f["figure"].as_str().unwrap())
                .collect();
            assert_eq!(
                figures,
                ["5.12", "5.13", "5.14", "5.15", "5.16", "5.17", "5.18"]
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
