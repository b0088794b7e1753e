//! The plots of the tracking studies, for one group of cases on a common reference:
//! trajectories (Figs. 5.3, 5.12, 5.15, 5.19), tracking errors (5.4, 5.13, 5.16, 5.20),
//! reference and commanded velocities (5.5, 5.14, 5.21), actual velocities (5.17), forces and
//! torques (5.18).

use std::path::Path;

use control::robot::ActuatorLimits;
use control::uav::VelocityLimits;
use plotters::style::{BLACK, RGBColor};
use reference::studies::{CaseOutcome, CaseStep};
use scenario::ReferencePath;

use super::Drawn;
use super::plot_kit::{Line, Marker, Panel, PlotResult, Shape, color, plane, time_panels};

const THREAT: RGBColor = RGBColor(90, 90, 90);

/// The figure numbers a group's plots reproduce: trajectories, errors, commands, and for
/// backstepping the actual velocities and the forces.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Figures {
    pub trajectories: &'static str,
    pub errors: &'static str,
    pub commands: &'static str,
    pub velocities: &'static str,
    pub forces: &'static str,
}

/// What one group is drawn against.
pub(crate) struct Group<'a> {
    /// File-name prefix, e.g. `"velocity-"` (empty for the UAV).
    pub prefix: &'a str,
    /// Title prefix, e.g. `"UAV"`.
    pub what: &'a str,
    pub cases: Vec<(usize, &'a CaseOutcome)>,
    pub reference: &'a ReferencePath,
    pub limits: &'a VelocityLimits,
    /// Present for a backstepping group.
    pub actuators: Option<&'a ActuatorLimits>,
    pub figures: Figures,
}

/// Draws the group's plots into `dir`.
pub(crate) fn draw(dir: &Path, g: &Group<'_>) -> Vec<Drawn> {
    if g.cases.is_empty() {
        return Vec::new();
    }
    let file = |name: &str| format!("{}{name}", g.prefix);
    let names: Vec<&str> = g.cases.iter().map(|(_, c)| c.name.as_str()).collect();
    let names = names.join(", ");
    let mut drawn = vec![
        Drawn::new(
            g.figures.trajectories,
            &file("trajectories.png"),
            &format!("reference and actual trajectories ({names})"),
            trajectories(&dir.join(file("trajectories.png")), g),
        ),
        Drawn::new(
            g.figures.errors,
            &file("tracking-errors.png"),
            &format!("tracking errors x_e, y_e, ψ_e (5.6) ({names})"),
            errors(&dir.join(file("tracking-errors.png")), g),
        ),
    ];
    match g.actuators {
        None => drawn.push(Drawn::new(
            g.figures.commands,
            &file("commands.png"),
            &format!("reference and commanded v, ω with the limits ({names})"),
            velocities(
                &dir.join(file("commands.png")),
                g,
                |s| (s.command.v, s.command.omega),
                "commanded",
            ),
        )),
        Some(a) => {
            drawn.push(Drawn::new(
                g.figures.velocities,
                &file("velocities.png"),
                &format!("reference and actual v, ω ({names})"),
                velocities(
                    &dir.join(file("velocities.png")),
                    g,
                    |s| (s.velocity.v, s.velocity.omega),
                    "actual",
                ),
            ));
            drawn.push(Drawn::new(
                g.figures.forces,
                &file("forces.png"),
                &format!("forces F and torques τ of (5.62) ({names})"),
                forces(&dir.join(file("forces.png")), g, a),
            ));
        }
    }
    drawn
}

fn series(c: &CaseOutcome, f: impl Fn(&CaseStep) -> f64) -> Vec<(f64, f64)> {
    c.steps.iter().map(|s| (s.t_s, f(s))).collect()
}

fn trajectories(path: &Path, g: &Group<'_>) -> PlotResult {
    let Some((_, first)) = g.cases.first() else {
        return Ok(());
    };
    let t_end = first.steps.last().map_or(0.0, |s| s.t_s);
    let mut lines = vec![Line::dashed(
        "reference",
        BLACK,
        first
            .steps
            .iter()
            .map(|s| (s.reference.pose.x, s.reference.pose.y))
            .collect(),
    )];
    let mut markers: Vec<Marker> = g
        .reference
        .threats
        .iter()
        .map(|t| Marker {
            at: (t[0], t[1]),
            shape: Shape::Diamond,
            color: THREAT,
        })
        .collect();
    // The text's markers: a circle at t = 0, a square at the end, a plus at each fifth between.
    let marks = |steps: &[CaseStep],
                 pos: &dyn Fn(&CaseStep) -> (f64, f64),
                 c: RGBColor,
                 m: &mut Vec<Marker>| {
        for k in 1..5 {
            let t = t_end * k as f64 / 5.0;
            if let Some(s) = steps.iter().find(|s| s.t_s >= t) {
                m.push(Marker {
                    at: pos(s),
                    shape: Shape::Plus,
                    color: c,
                });
            }
        }
        if let (Some(a), Some(b)) = (steps.first(), steps.last()) {
            m.push(Marker {
                at: pos(a),
                shape: Shape::Circle,
                color: c,
            });
            m.push(Marker {
                at: pos(b),
                shape: Shape::Square,
                color: c,
            });
        }
    };
    marks(
        &first.steps,
        &|s| (s.reference.pose.x, s.reference.pose.y),
        BLACK,
        &mut markers,
    );
    for (i, c) in &g.cases {
        lines.push(Line::solid(
            c.name.clone(),
            color(*i),
            c.steps.iter().map(|s| (s.pose.x, s.pose.y)).collect(),
        ));
        marks(&c.steps, &|s| (s.pose.x, s.pose.y), color(*i), &mut markers);
    }
    let title = format!(
        "Fig. {}: {}, trajectories (○ 0 s, + every {:.0} s, □ {:.0} s, ◆ threats)",
        g.figures.trajectories,
        g.what,
        t_end / 5.0,
        t_end
    );
    plane(path, &title, ("x [m]", "y [m]"), &lines, &markers)
}

fn errors(path: &Path, g: &Group<'_>) -> PlotResult {
    let panel = |label: &str, f: fn(&CaseStep) -> f64| Panel {
        y_label: label.to_string(),
        lines: g
            .cases
            .iter()
            .map(|(i, c)| Line::solid(c.name.clone(), color(*i), series(c, f)))
            .collect(),
        limits: Vec::new(),
        marks: Vec::new(),
    };
    let panels = [
        panel("x_e [m]", |s| s.error.x_e),
        panel("y_e [m]", |s| s.error.y_e),
        panel("ψ_e [rad]", |s| s.error.heading_e),
    ];
    let title = format!(
        "Fig. {}: {}, tracking errors (5.6)",
        g.figures.errors, g.what
    );
    time_panels(path, &title, &panels)
}

/// One `v` and one `ω` panel per case (overlaid, a switching law would hide the others), each
/// with the reference and the limits.
fn velocities(
    path: &Path,
    g: &Group<'_>,
    f: fn(&CaseStep) -> (f64, f64),
    what: &str,
) -> PlotResult {
    let l = g.limits;
    let mut panels = Vec::with_capacity(2 * g.cases.len());
    for (i, c) in &g.cases {
        panels.push(Panel {
            y_label: format!("{}: v [m/s]", c.name),
            lines: vec![
                Line::solid(format!("{what} v"), color(*i), series(c, |s| f(s).0)),
                Line::dashed("v_r", BLACK, series(c, |s| s.reference.v)),
            ],
            limits: vec![
                (l.v_min, format!("limits [{}, {}]", l.v_min, l.v_max)),
                (l.v_max, String::new()),
            ],
            marks: Vec::new(),
        });
        panels.push(Panel {
            y_label: format!("{}: ω [rad/s]", c.name),
            lines: vec![
                Line::solid(format!("{what} ω"), color(*i), series(c, |s| f(s).1)),
                Line::dashed("ω_r", BLACK, series(c, |s| s.reference.omega)),
            ],
            limits: vec![
                (l.omega_max, format!("limits ±{}", l.omega_max)),
                (-l.omega_max, String::new()),
            ],
            marks: Vec::new(),
        });
    }
    let figure = if g.actuators.is_some() {
        g.figures.velocities
    } else {
        g.figures.commands
    };
    let title = format!("Fig. {figure}: {}, reference and {what} velocities", g.what);
    time_panels(path, &title, &panels)
}

/// One `F` and one `τ` panel per case.
fn forces(path: &Path, g: &Group<'_>, a: &ActuatorLimits) -> PlotResult {
    let force = |s: &CaseStep| s.force_torque.unwrap_or_default().force_n;
    let torque = |s: &CaseStep| s.force_torque.unwrap_or_default().torque_n_m;
    let largest = |f: &dyn Fn(&CaseStep) -> f64| {
        g.cases
            .iter()
            .flat_map(|(_, c)| c.steps.iter().map(|s| f(s).abs()))
            .fold(0.0, f64::max)
    };
    // A limit far above the signal would flatten it: draw it only when it is within 3× of the
    // largest value, and state it in the axis label either way.
    let limits = |limit: f64, largest: f64, unit: &str| {
        if limit <= 3.0 * largest {
            vec![
                (limit, format!("limits ±{limit} {unit}")),
                (-limit, String::new()),
            ]
        } else {
            Vec::new()
        }
    };
    let mut panels = Vec::with_capacity(2 * g.cases.len());
    for (i, c) in &g.cases {
        panels.push(Panel {
            y_label: format!("{}: F [N] (limit ±{})", c.name, a.force_n),
            lines: vec![Line::solid("F", color(*i), series(c, force))],
            limits: limits(a.force_n, largest(&force), "N"),
            marks: Vec::new(),
        });
        panels.push(Panel {
            y_label: format!("{}: τ [N·m] (limit ±{})", c.name, a.torque_n_m),
            lines: vec![Line::solid("τ", color(*i), series(c, torque))],
            limits: limits(a.torque_n_m, largest(&torque), "N·m"),
            marks: Vec::new(),
        });
    }
    let title = format!(
        "Fig. {}: {}, control forces and torques (5.62)",
        g.figures.forces, g.what
    );
    time_panels(path, &title, &panels)
}
