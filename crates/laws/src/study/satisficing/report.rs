//! The spiral's part of the run folder: the `study` block (its numbers, the text's beside
//! them, its claims, its figures), the `formation` block, the terminal's lines, and the plots
//! of Sec. 4.3.3 — Fig. 4.10 (desired and actual trajectories of both robots), Figs. 4.11/4.13
//! (F(x, s) with F_U, and s), Figs. 4.12/4.14 (tracking errors), and the inter-robot distance
//! (as Fig. 4.16 shows for the hardware).

use rundata::figure::{BLACK, Line, Marker, Panel, Rgb, Shape, color};
use rundata::{Check, Claim, Figure, Sample};
use serde::Serialize;
use wire::AgentId;

use super::run::{SatisficingMetrics, SatisficingOutcome, SpiralRecord};
use super::{KIND, SatisficingStudy, rebuild};
use crate::study::{FigureNote, Study, TextNumber};
use crate::{LawReport, Scenario};

const GREY: Rgb = Rgb(120, 120, 120);

/// The `study` block of a spiral run (Sec. 4.3.3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SatisficingSummary {
    /// `"satisficing-spiral"`.
    pub kind: &'static str,
    /// Where in the dissertation.
    pub section: &'static str,
    /// The numbers of the run.
    #[serde(flatten)]
    pub metrics: SatisficingMetrics,
    /// The text's numbers beside the run's.
    pub dissertation: Vec<TextNumber>,
    /// The text's claims, checked.
    pub claims: Vec<Claim>,
    /// The plots, by figure.
    pub figures: Vec<FigureNote>,
}

/// The `formation` block of a spiral run: its one pattern (s from s₁ to s₂).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FormationBlock {
    /// Formation patterns (maneuvers) in the run: one.
    pub patterns_total: usize,
    /// Patterns completed.
    pub patterns_completed: usize,
    /// Largest `‖z_i − z_i^d‖` of either robot (m).
    pub max_tracking_error: f64,
    /// Largest `‖z_i − z_i^d‖` at the end (m).
    pub final_tracking_error: f64,
    /// Largest disagreement between the robots' `s`: 0, the rebuilt and simulated runs share
    /// one `s` exactly.
    pub max_coordination_error: f64,
}

impl SatisficingStudy {
    /// The run folder's part of a run with outcome `out`.
    pub(crate) fn report(&self, study: &Study, out: &SatisficingOutcome) -> LawReport {
        let m = &out.metrics;
        let law = self.law();
        let figures = self.figures(out);
        let block = SatisficingSummary {
            kind: KIND,
            section: "Sec. 4.3.3",
            metrics: *m,
            dissertation: vec![
                TextNumber::new("F_U", "0.2", Some(law.f_upper)),
                TextNumber::new(
                    "F(x(t₀), s(t₀))",
                    "0.1 (Fig. 4.11) or 0.43 (Fig. 4.13)",
                    Some(m.initial_measure),
                ),
                TextNumber::new(
                    "completion time of s to s₂ (s)",
                    "about 261 s (for s ∈ [0, 5])",
                    m.completion_time_s,
                ),
                TextNumber::new(
                    "largest F (below-F_U start: bounded by F_U)",
                    "F ≤ F_U, F ≈ F_U while moving",
                    Some(m.max_measure),
                ),
            ],
            claims: out.claims.clone(),
            figures: figures.iter().map(|(note, _)| note.clone()).collect(),
        };
        let max = |f: fn(&super::RobotMetrics) -> f64| m.robots.iter().map(f).fold(0.0, f64::max);
        let formation = FormationBlock {
            patterns_total: 1,
            patterns_completed: usize::from(m.completion_time_s.is_some()),
            max_tracking_error: max(|r| r.max_tracking_error_m),
            final_tracking_error: max(|r| r.final_tracking_error_m),
            max_coordination_error: 0.0,
        };
        let mut report = LawReport {
            lines: lines(m),
            ..LawReport::default()
        };
        report.block("formation", &formation);
        report.block("study", &block);
        report.figures = figures.into_iter().map(|(_, f)| f).collect();
        study.claims_into(&out.claims, &mut report);
        report
    }

    /// The run folder's part of a launched spiral: the study rebuilt from the robots'
    /// telemetry of every tick ([`rebuild()`]); a run that cannot be rebuilt (interrupted, or
    /// not the law's) says why, as a failed check.
    pub(crate) fn launched_report(
        &self,
        study: &Study,
        scenario: &Scenario,
        samples: &[Sample],
    ) -> LawReport {
        match rebuild(self, scenario, samples) {
            Ok(outcome) => self.report(study, &outcome),
            Err(e) => LawReport {
                lines: vec![format!(
                    "  the spiral could not be rebuilt from its telemetry: {e}"
                )],
                checks: vec![Check {
                    name: "study:rebuilt-from-telemetry".into(),
                    limit: f64::NAN,
                    value: None,
                    passed: false,
                }],
                ..LawReport::default()
            },
        }
    }

    /// The four plots, each with its note.
    fn figures(&self, out: &SatisficingOutcome) -> Vec<(FigureNote, Figure)> {
        let f_upper = self.law().f_upper;
        let below = out.metrics.initial_measure <= f_upper;
        let (f_fig, e_fig) = if below {
            ("4.11", "4.12")
        } else {
            ("4.13", "4.14")
        };
        let f0 = out.metrics.initial_measure;
        vec![
            (
                FigureNote::new(
                    "4.10",
                    "trajectories.png",
                    "desired (dashed) and actual (solid) off-axis points of robots 1 and 2",
                ),
                self.trajectories(out),
            ),
            (
                FigureNote::new(
                    f_fig,
                    "formation-measure.png",
                    &format!("F(x, s) with F_U and s over time, F(x(t₀), s(t₀)) = {f0:.3}"),
                ),
                self.measure(out),
            ),
            (
                FigureNote::new(
                    e_fig,
                    "tracking-errors.png",
                    &format!(
                        "tracking errors z_i − z_i^d of robots 1 and 2, F(x(t₀), s(t₀)) = {f0:.3}"
                    ),
                ),
                errors(out),
            ),
            (
                FigureNote::new(
                    "4.16",
                    "distance.png",
                    "desired and actual distance between the robots (the text's Fig. 4.16 is the hardware run)",
                ),
                self.distance(out),
            ),
        ]
    }

    fn trajectories(&self, out: &SatisficingOutcome) -> Figure {
        let mut lines = vec![Line::dashed(
            "virtual centre (0, s)",
            GREY,
            out.records.iter().map(|r| (0.0, r.s)).collect(),
        )];
        let mut markers = Vec::new();
        for i in 0..2 {
            let c = color(i);
            lines.push(Line::dashed(
                format!("robot {} desired z^d(s)", AgentId::from_index(i)),
                c,
                out.records
                    .iter()
                    .map(|r| (r.robots[i].desired[0], r.robots[i].desired[1]))
                    .collect(),
            ));
            lines.push(Line::solid(
                format!("robot {} actual z", AgentId::from_index(i)),
                c,
                out.records
                    .iter()
                    .map(|r| (r.robots[i].z[0], r.robots[i].z[1]))
                    .collect(),
            ));
            if let (Some(first), Some(last)) = (out.records.first(), out.records.last()) {
                let z = |r: &SpiralRecord| (r.robots[i].z[0], r.robots[i].z[1]);
                markers.push(Marker {
                    at: z(first),
                    shape: Shape::Circle,
                    color: c,
                });
                markers.push(Marker {
                    at: z(last),
                    shape: Shape::Square,
                    color: c,
                });
            }
        }
        let law = self.law();
        Figure::Plane {
            file: "trajectories.png".into(),
            title: format!(
                "Fig. 4.10: spiral formation, s ∈ [{}, {}], ω₀ = {} rad per unit s",
                law.s1,
                law.s2,
                self.omega0.get()
            ),
            axes: ("x [m]".into(), "y [m]".into()),
            lines,
            markers,
        }
    }

    fn measure(&self, out: &SatisficingOutcome) -> Figure {
        let law = self.law();
        let f = Panel {
            y_label: "F(x, s)".to_string(),
            lines: vec![Line::solid(
                "F(x, s)",
                color(0),
                out.records.iter().map(|r| (r.t_s, r.measure)).collect(),
            )],
            limits: vec![(law.f_upper, format!("F_U = {}", law.f_upper))],
            marks: completion_mark(out),
            ..Panel::default()
        };
        let s = Panel {
            y_label: "s".to_string(),
            lines: vec![Line::solid(
                "s",
                BLACK,
                out.records.iter().map(|r| (r.t_s, r.s)).collect(),
            )],
            limits: vec![(law.s2, format!("s₂ = {}", law.s2))],
            marks: completion_mark(out),
            ..Panel::default()
        };
        Figure::TimePanels {
            file: "formation-measure.png".into(),
            title: format!(
                "Fig. {}: formation measure F(x, s), F(t₀) = {:.3}; completion at {}",
                if out.metrics.initial_measure <= law.f_upper {
                    "4.11"
                } else {
                    "4.13"
                },
                out.metrics.initial_measure,
                out.metrics
                    .completion_time_s
                    .map_or("— (s did not reach s₂)".to_string(), |t| format!(
                        "{t:.1} s"
                    ))
            ),
            panels: vec![f, s],
        }
    }

    fn distance(&self, out: &SatisficingOutcome) -> Figure {
        let actual = out.records.iter().map(|r| (r.t_s, r.distance())).collect();
        let formation = self.formation();
        let (lines, limits) = if formation.changes.as_slice().is_empty() {
            let d = formation.separation_m;
            (Vec::new(), vec![(d, format!("desired {d} m"))])
        } else {
            // Fig. 4.16: the commanded desired distance d(s(t)) beside the actual one.
            let desired = out
                .records
                .iter()
                .map(|r| (r.t_s, r.desired_distance))
                .collect();
            (
                vec![Line::solid("commanded d(s)", color(1), desired)],
                Vec::new(),
            )
        };
        let mut all = vec![Line::solid("actual ‖z₁ − z₂‖", color(0), actual)];
        all.extend(lines);
        Figure::TimePanels {
            file: "distance.png".into(),
            title: "Distance between the robots".into(),
            panels: vec![Panel {
                y_label: "distance [m]".to_string(),
                lines: all,
                limits,
                marks: completion_mark(out),
                ..Panel::default()
            }],
        }
    }
}

fn completion_mark(out: &SatisficingOutcome) -> Vec<(f64, String)> {
    out.metrics
        .completion_time_s
        .map(|t| vec![(t, format!("s = s₂ at {t:.1} s"))])
        .unwrap_or_default()
}

fn errors(out: &SatisficingOutcome) -> Figure {
    let panels: Vec<Panel> = (0..2)
        .map(|i| {
            let e = |k: usize| -> Vec<(f64, f64)> {
                out.records
                    .iter()
                    .map(|r| (r.t_s, r.robots[i].z[k] - r.robots[i].desired[k]))
                    .collect()
            };
            Panel {
                y_label: format!("robot {} error [m]", AgentId::from_index(i)),
                lines: vec![
                    Line::solid("x_h − x_h^d", color(0), e(0)),
                    Line::solid("y_h − y_h^d", color(1), e(1)),
                ],
                marks: completion_mark(out),
                ..Panel::default()
            }
        })
        .collect();
    Figure::TimePanels {
        file: "tracking-errors.png".into(),
        title: "Tracking errors of the off-axis points".into(),
        panels,
    }
}

/// The terminal's lines: the spiral's key numbers.
fn lines(m: &SatisficingMetrics) -> Vec<String> {
    let t = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.2} s"));
    vec![
        format!(
            "  Sec. 4.3.3: F(t₀) = {:.3}, F_U = {}, max F = {:.4}, F below F_U from {}, s = s₂ at {} (text: about 261 s for s₂ = 5), final F = {:.2e}",
            m.initial_measure,
            m.f_upper,
            m.max_measure,
            t(m.time_below_upper_s),
            t(m.completion_time_s),
            m.final_measure
        ),
        format!(
            "  max tracking error {:.3} / {:.3} m, max distance error {:.3} m, u ∉ S_R at {} of {} updates",
            m.robots[0].max_tracking_error_m,
            m.robots[1].max_tracking_error_m,
            m.max_relative_error_m,
            m.robust_set_violations,
            m.updates
        ),
    ]
}
