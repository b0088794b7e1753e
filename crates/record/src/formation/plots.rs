//! The pictures of a formation run: Fig. 4.6 (average coordination error), Fig. 4.7 (absolute
//! position and attitude tracking errors of #1, #4, #7), Fig. 4.8 (relative errors), Fig. 4.9
//! (control effort of #1), and the trajectories seen from above. Drawn with the stacked-panel and
//! plane views of `studies::plot_kit`.

use std::path::Path;
use wire::AgentId;

use plotters::style::RGBColor;
use rundata::EventKind;
use scenario::Formation;

use super::RELATIVE_QUANTITIES;
use crate::studies::plot_kit::{Line, Marker, Panel, PlotResult, Shape, color, plane, time_panels};
use crate::summary::RunData;
use reference::formation_series::{Snapshot, agent_series, snapshots};

/// Draws every plot; returns `plots/<file>` or why one failed.
pub(super) fn draw(dir: &Path, run: &RunData<'_>, formation: &Formation) -> Vec<String> {
    let snaps = snapshots(run.samples, run.scenario);
    let marks: Vec<(f64, String)> = run
        .events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::PatternStart { index } if e.tick > 0 => {
                Some((e.time, format!("pattern {index}")))
            }
            _ => None,
        })
        .collect();
    let name = &run.scenario.name;
    let n = formation.agents();
    let mut notes = Vec::new();
    let mut attempt = |file: &str, result: PlotResult| match result {
        Ok(()) => notes.push(format!("plots/{file}")),
        Err(e) => notes.push(format!("plots/{file} failed: {e}")),
    };
    attempt(
        "coordination-error.png",
        coordination(&dir.join("coordination-error.png"), name, &snaps, &marks),
    );
    let shown = fig_4_7_agents(n);
    attempt(
        "tracking-errors.png",
        tracking(&dir.join("tracking-errors.png"), name, run, &shown, &marks),
    );
    if n >= 9 {
        attempt(
            "relative-errors.png",
            relative(&dir.join("relative-errors.png"), name, &snaps, &marks),
        );
    }
    attempt(
        "control-effort.png",
        control_effort(
            &dir.join("control-effort.png"),
            name,
            run,
            formation,
            &marks,
        ),
    );
    attempt(
        "trajectories.png",
        trajectories(&dir.join("trajectories.png"), name, run, n),
    );
    notes
}

/// The spacecraft of Fig. 4.7: #1, #4, #7 (0-based 0, 3, 6), or as many as there are.
fn fig_4_7_agents(n: usize) -> Vec<usize> {
    [0, 3, 6].into_iter().filter(|&i| i < n).collect()
}

fn coordination(
    path: &Path,
    name: &str,
    snaps: &[Snapshot],
    marks: &[(f64, String)],
) -> PlotResult {
    let points: Vec<(f64, f64)> = snaps
        .iter()
        .map(|s| (s.time, s.coordination_error()))
        .collect();
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.1 > 0.0)
        .map(|(t, e)| (*t, e.log10()))
        .collect();
    let blue = color(0);
    time_panels(
        path,
        &format!("{name} — Fig. 4.6: average coordination error (1/N) Σ‖ξᵢ − ξ̄‖"),
        &[
            Panel {
                y_label: "(1/N) Σ‖ξᵢ − ξ̄‖".into(),
                lines: vec![Line::solid("coordination error", blue, points)],
                marks: marks.to_vec(),
                ..Panel::default()
            },
            Panel {
                y_label: "log₁₀ of it".into(),
                lines: vec![Line::solid("log₁₀ coordination error", blue, logs)],
                marks: marks.to_vec(),
                ..Panel::default()
            },
        ],
    )
}

fn tracking(
    path: &Path,
    name: &str,
    run: &RunData<'_>,
    agents: &[usize],
    marks: &[(f64, String)],
) -> PlotResult {
    let mut position = Vec::new();
    let mut attitude = Vec::new();
    for (k, &i) in agents.iter().enumerate() {
        let series = agent_series(run.samples, i);
        let label = format!("#{}", AgentId::from_index(i));
        position.push(Line::solid(
            label.clone(),
            color(k),
            series
                .iter()
                .map(|(t, p)| (*t, p.position_error()))
                .collect(),
        ));
        attitude.push(Line::solid(
            label,
            color(k),
            series
                .iter()
                .map(|(t, p)| (*t, p.attitude_error()))
                .collect(),
        ));
    }
    time_panels(
        path,
        &format!("{name} — Fig. 4.7: absolute tracking errors"),
        &[
            Panel {
                y_label: "‖rᵢ − rᵢᵈ‖ [m]".into(),
                lines: position,
                marks: marks.to_vec(),
                ..Panel::default()
            },
            Panel {
                y_label: "‖qᵢ − qᵢᵈ‖".into(),
                lines: attitude,
                marks: marks.to_vec(),
                ..Panel::default()
            },
        ],
    )
}

fn relative(path: &Path, name: &str, snaps: &[Snapshot], marks: &[(f64, String)]) -> PlotResult {
    let series: Vec<(f64, [f64; 5])> = snaps
        .iter()
        .filter_map(|s| s.relative_errors().map(|r| (s.time, r)))
        .collect();
    let line = |k: usize, c: usize| {
        Line::solid(
            RELATIVE_QUANTITIES[k],
            color(c),
            series.iter().map(|(t, r)| (*t, r[k])).collect(),
        )
    };
    time_panels(
        path,
        &format!("{name} — Fig. 4.8: relative position and attitude errors"),
        &[
            Panel {
                y_label: "(a) |‖rᵢ − rⱼ‖ − ‖rₖ − rₗ‖| [m]".into(),
                lines: vec![line(0, 0), line(1, 1)],
                marks: marks.to_vec(),
                ..Panel::default()
            },
            Panel {
                y_label: "(b) ‖qᵢ − qⱼ‖".into(),
                lines: vec![line(2, 0), line(3, 1), line(4, 2)],
                marks: marks.to_vec(),
                ..Panel::default()
            },
        ],
    )
}

fn control_effort(
    path: &Path,
    name: &str,
    run: &RunData<'_>,
    formation: &Formation,
    marks: &[(f64, String)],
) -> PlotResult {
    let series = agent_series(run.samples, 0);
    let params = &formation.vehicles[0];
    let labels = [
        "f_x [N]",
        "f_y [N]",
        "f_z [N]",
        "τ_x [N m]",
        "τ_y [N m]",
        "τ_z [N m]",
    ];
    let panels: Vec<Panel> = (0..6)
        .map(|k| {
            let limit = if k < 3 {
                params.force_limit.map(|l| l[k])
            } else {
                params.torque_limit.map(|l| l[k - 3])
            };
            Panel {
                y_label: labels[k].into(),
                lines: vec![Line::solid(
                    format!("#1 {}", labels[k]),
                    color(0),
                    series.iter().map(|(t, p)| (*t, p.controls[k])).collect(),
                )],
                limits: limit
                    .map(|l| vec![(l, "limit".to_string()), (-l, "limit".to_string())])
                    .unwrap_or_default(),
                marks: marks.to_vec(),
            }
        })
        .collect();
    time_panels(
        path,
        &format!("{name} — Fig. 4.9: control effort of spacecraft #1"),
        &panels,
    )
}

fn trajectories(path: &Path, name: &str, run: &RunData<'_>, n: usize) -> PlotResult {
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    for i in 0..n {
        let series = agent_series(run.samples, i);
        let c: RGBColor = color(i);
        let xy: Vec<(f64, f64)> = series
            .iter()
            .map(|(_, p)| (p.state.position.x, p.state.position.y))
            .collect();
        if let (Some(first), Some(last)) = (series.first(), series.last()) {
            markers.push(Marker {
                at: (first.1.state.position.x, first.1.state.position.y),
                shape: Shape::Circle,
                color: c,
            });
            markers.push(Marker {
                at: (last.1.state.position.x, last.1.state.position.y),
                shape: Shape::Square,
                color: c,
            });
            markers.push(Marker {
                at: (last.1.desired.position.x, last.1.desired.position.y),
                shape: Shape::Plus,
                color: c,
            });
        }
        lines.push(Line::solid(format!("#{}", AgentId::from_index(i)), c, xy));
    }
    plane(
        path,
        &format!("{name}: trajectories seen from above (○ start, □ end, + last desired)"),
        ("x [m]", "y [m]"),
        &lines,
        &markers,
    )
}
