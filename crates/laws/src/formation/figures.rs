//! The figures of a formation run, as data: Fig. 4.6 (average coordination error), Fig. 4.7
//! (absolute position and attitude tracking errors of #1, #4, #7), Fig. 4.8 (relative errors,
//! formations of nine or more), Fig. 4.9 (control effort of #1), and the trajectories seen from
//! above. Pattern starts after the first are marked on every time axis.

use rundata::figure::{Line, Marker, Panel, Shape, color};
use rundata::{EventKind, Figure};
use wire::AgentId;

use super::Resolved;
use super::report::RELATIVE_QUANTITIES;
use super::series::{Snapshot, agent_series, snapshots};
use crate::RunView;

/// Every figure of `run`.
pub(crate) fn figures(run: &RunView<'_>, formation: &Resolved) -> Vec<Figure> {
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
    let mut out = vec![
        coordination(name, &snaps, &marks),
        tracking(name, run, &fig_4_7_agents(n), &marks),
    ];
    if n >= 9 {
        out.push(relative(name, &snaps, &marks));
    }
    out.push(control_effort(name, run, formation, &marks));
    out.push(trajectories(name, run, n));
    out
}

/// The spacecraft of Fig. 4.7: #1, #4, #7 (0-based 0, 3, 6), or as many as there are.
fn fig_4_7_agents(n: usize) -> Vec<usize> {
    [0, 3, 6].into_iter().filter(|&i| i < n).collect()
}

/// A panel of lines over time with the pattern marks.
fn panel(y_label: &str, lines: Vec<Line>, marks: &[(f64, String)]) -> Panel {
    Panel {
        y_label: y_label.into(),
        lines,
        marks: marks.to_vec(),
        ..Panel::default()
    }
}

fn coordination(name: &str, snaps: &[Snapshot], marks: &[(f64, String)]) -> Figure {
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
    Figure::TimePanels {
        file: "coordination-error.png".into(),
        title: format!("{name} — Fig. 4.6: average coordination error (1/N) Σ‖ξᵢ − ξ̄‖"),
        panels: vec![
            panel(
                "(1/N) Σ‖ξᵢ − ξ̄‖",
                vec![Line::solid("coordination error", blue, points)],
                marks,
            ),
            panel(
                "log₁₀ of it",
                vec![Line::solid("log₁₀ coordination error", blue, logs)],
                marks,
            ),
        ],
    }
}

fn tracking(name: &str, run: &RunView<'_>, agents: &[usize], marks: &[(f64, String)]) -> Figure {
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
    Figure::TimePanels {
        file: "tracking-errors.png".into(),
        title: format!("{name} — Fig. 4.7: absolute tracking errors"),
        panels: vec![
            panel("‖rᵢ − rᵢᵈ‖ [m]", position, marks),
            panel("‖qᵢ − qᵢᵈ‖", attitude, marks),
        ],
    }
}

fn relative(name: &str, snaps: &[Snapshot], marks: &[(f64, String)]) -> Figure {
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
    Figure::TimePanels {
        file: "relative-errors.png".into(),
        title: format!("{name} — Fig. 4.8: relative position and attitude errors"),
        panels: vec![
            panel(
                "(a) |‖rᵢ − rⱼ‖ − ‖rₖ − rₗ‖| [m]",
                vec![line(0, 0), line(1, 1)],
                marks,
            ),
            panel(
                "(b) ‖qᵢ − qⱼ‖",
                vec![line(2, 0), line(3, 1), line(4, 2)],
                marks,
            ),
        ],
    }
}

fn control_effort(
    name: &str,
    run: &RunView<'_>,
    formation: &Resolved,
    marks: &[(f64, String)],
) -> Figure {
    let series = agent_series(run.samples, 0);
    let params = formation.vehicles.first();
    let labels = [
        "f_x [N]",
        "f_y [N]",
        "f_z [N]",
        "τ_x [N m]",
        "τ_y [N m]",
        "τ_z [N m]",
    ];
    let panels = (0..6)
        .map(|k| {
            let limit = params.and_then(|p| {
                if k < 3 {
                    p.force_limit.map(|l| l[k])
                } else {
                    p.torque_limit.map(|l| l[k - 3])
                }
            });
            Panel {
                limits: limit
                    .map(|l| vec![(l, "limit".to_string()), (-l, "limit".to_string())])
                    .unwrap_or_default(),
                ..panel(
                    labels[k],
                    vec![Line::solid(
                        format!("#1 {}", labels[k]),
                        color(0),
                        series.iter().map(|(t, p)| (*t, p.controls[k])).collect(),
                    )],
                    marks,
                )
            }
        })
        .collect();
    Figure::TimePanels {
        file: "control-effort.png".into(),
        title: format!("{name} — Fig. 4.9: control effort of spacecraft #1"),
        panels,
    }
}

fn trajectories(name: &str, run: &RunView<'_>, n: usize) -> Figure {
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    for i in 0..n {
        let series = agent_series(run.samples, i);
        let c = color(i);
        let xy: Vec<(f64, f64)> = series
            .iter()
            .map(|(_, p)| (p.state.position.x, p.state.position.y))
            .collect();
        if let (Some(first), Some(last)) = (series.first(), series.last()) {
            let at = |v: &nalgebra::Vector3<f64>| (v.x, v.y);
            markers.push(Marker {
                at: at(&first.1.state.position),
                shape: Shape::Circle,
                color: c,
            });
            markers.push(Marker {
                at: at(&last.1.state.position),
                shape: Shape::Square,
                color: c,
            });
            markers.push(Marker {
                at: at(&last.1.desired.position),
                shape: Shape::Plus,
                color: c,
            });
        }
        lines.push(Line::solid(format!("#{}", AgentId::from_index(i)), c, xy));
    }
    Figure::Plane {
        file: "trajectories.png".into(),
        title: format!("{name}: trajectories seen from above (○ start, □ end, + last desired)"),
        axes: ("x [m]".into(), "y [m]".into()),
        lines,
        markers,
    }
}
