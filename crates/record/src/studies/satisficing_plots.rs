//! The plots of Sec. 4.3.3: Fig. 4.10 (desired and actual trajectories of both robots),
//! Figs. 4.11/4.13 (F(x, s) with F_U, and s), Figs. 4.12/4.14 (tracking errors), and the
//! inter-robot distance (as Fig. 4.16 shows for the hardware).

use std::path::Path;
use wire::AgentId;

use plotters::style::{BLACK, RGBColor};
use reference::studies::SatisficingOutcome;
use scenario::SatisficingStudy;

use super::Drawn;
use super::plot_kit::{Line, Marker, Panel, PlotResult, Shape, color, plane, time_panels};

const GREY: RGBColor = RGBColor(120, 120, 120);

/// Draws the four plots into `dir`.
pub(crate) fn draw(dir: &Path, study: &SatisficingStudy, out: &SatisficingOutcome) -> Vec<Drawn> {
    let below = out.metrics.initial_measure <= study.law.f_upper;
    let (f_fig, e_fig) = if below {
        ("4.11", "4.12")
    } else {
        ("4.13", "4.14")
    };
    let f0 = out.metrics.initial_measure;
    vec![
        Drawn::new(
            "4.10",
            "trajectories.png",
            "desired (dashed) and actual (solid) off-axis points of robots 1 and 2",
            trajectories(&dir.join("trajectories.png"), study, out),
        ),
        Drawn::new(
            f_fig,
            "formation-measure.png",
            &format!("F(x, s) with F_U and s over time, F(x(t₀), s(t₀)) = {f0:.3}"),
            measure(&dir.join("formation-measure.png"), study, out),
        ),
        Drawn::new(
            e_fig,
            "tracking-errors.png",
            &format!("tracking errors z_i − z_i^d of robots 1 and 2, F(x(t₀), s(t₀)) = {f0:.3}"),
            errors(&dir.join("tracking-errors.png"), out),
        ),
        Drawn::new(
            "4.16",
            "distance.png",
            "desired and actual distance between the robots (the text's Fig. 4.16 is the hardware run)",
            distance(&dir.join("distance.png"), study, out),
        ),
    ]
}

fn trajectories(path: &Path, study: &SatisficingStudy, out: &SatisficingOutcome) -> PlotResult {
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
            let z = |r: &reference::studies::SpiralRecord| (r.robots[i].z[0], r.robots[i].z[1]);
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
    let title = format!(
        "Fig. 4.10: spiral formation, s ∈ [{}, {}], ω₀ = {} rad per unit s",
        study.law.s1, study.law.s2, study.formation.omega0_rad
    );
    plane(path, &title, ("x [m]", "y [m]"), &lines, &markers)
}

fn completion_mark(out: &SatisficingOutcome) -> Vec<(f64, String)> {
    out.metrics
        .completion_time_s
        .map(|t| vec![(t, format!("s = s₂ at {t:.1} s"))])
        .unwrap_or_default()
}

fn measure(path: &Path, study: &SatisficingStudy, out: &SatisficingOutcome) -> PlotResult {
    let f = Panel {
        y_label: "F(x, s)".to_string(),
        lines: vec![Line::solid(
            "F(x, s)",
            color(0),
            out.records.iter().map(|r| (r.t_s, r.measure)).collect(),
        )],
        limits: vec![(study.law.f_upper, format!("F_U = {}", study.law.f_upper))],
        marks: completion_mark(out),
    };
    let s = Panel {
        y_label: "s".to_string(),
        lines: vec![Line::solid(
            "s",
            BLACK,
            out.records.iter().map(|r| (r.t_s, r.s)).collect(),
        )],
        limits: vec![(study.law.s2, format!("s₂ = {}", study.law.s2))],
        marks: completion_mark(out),
    };
    let title = format!(
        "Fig. {}: formation measure F(x, s), F(t₀) = {:.3}; completion at {}",
        if out.metrics.initial_measure <= study.law.f_upper {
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
    );
    time_panels(path, &title, &[f, s])
}

fn errors(path: &Path, out: &SatisficingOutcome) -> PlotResult {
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
                limits: Vec::new(),
                marks: completion_mark(out),
            }
        })
        .collect();
    time_panels(path, "Tracking errors of the off-axis points", &panels)
}

fn distance(path: &Path, study: &SatisficingStudy, out: &SatisficingOutcome) -> PlotResult {
    let actual = out.records.iter().map(|r| (r.t_s, r.distance())).collect();
    let (lines, limits) = if study.formation.changes.as_slice().is_empty() {
        let d = study.formation.separation_m;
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
    let panel = Panel {
        y_label: "distance [m]".to_string(),
        lines: all,
        limits,
        marks: completion_mark(out),
    };
    time_panels(path, "Distance between the robots", &[panel])
}
