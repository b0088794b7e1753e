//! The run folder of a `[uavs]` trail formation (UAVs of Sec. 5.2 on a consensus clock): the
//! `uavs` block of `summary.json`, named telemetry columns, and the plots — the UAVs' paths
//! over the reference seen from above (the view of Fig. 5.3), and their position errors and
//! commands over time (Figs. 5.4/5.5), with the clocks' disagreement.
//!
//! Computed from the samples alone, so a launch and the reference are summarised the same way.

use std::path::Path;
use wire::AgentId;

use rundata::Sample;
use scenario::{Scenario, UavTrail};
use serde::Serialize;

use crate::studies::plot_kit::{self, Line, Marker, Panel, Shape};

/// Telemetry columns of a UAV run: the clock, then (5.3)'s state, the slot's reference, the
/// command, and the three errors.
pub const TELEMETRY_HEADER: [&str; 17] = [
    "time",
    "tick",
    "agent",
    "clock",
    "x",
    "y",
    "psi",
    "v",
    "x_r",
    "y_r",
    "psi_r",
    "v_r",
    "v_c",
    "omega_c",
    "tracking_error",
    "goal_error",
    "sync_error",
];

/// The `uavs` block of the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UavsSummary {
    /// Path time between consecutive UAVs (s).
    pub spacing_secs: f64,
    /// Largest `max_i ξᵢ − min_i ξᵢ` over the live agents at any recorded tick (s of clock).
    pub max_clock_disagreement_s: f64,
    /// The same at the last recorded tick.
    pub final_clock_disagreement_s: f64,
    /// Largest `‖p_r − p‖` of any UAV over the second half of the run (m).
    pub max_position_error_second_half_m: f64,
    /// Recorded commands outside 𝒰₁ (5.4), all UAVs (the controller keeps them inside).
    pub commands_outside_u1: usize,
    /// Each UAV.
    pub vehicles: Vec<UavSummary>,
}

/// One UAV over the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UavSummary {
    /// The agent.
    pub agent: AgentId,
    /// Largest `‖p_r − p‖` (m).
    pub max_position_error_m: f64,
    /// Largest `‖p_r − p‖` over the second half of the run (m).
    pub max_position_error_second_half_m: f64,
    /// `‖p_r − p‖` at its last sample (m).
    pub final_position_error_m: f64,
    /// Smallest and largest `v^c` (m/s).
    pub speed_command_range: [f64; 2],
    /// Largest `|ω^c|` (rad/s).
    pub max_turn_rate_command: f64,
}

/// One UAV record read back from a sample.
struct Point {
    t: f64,
    clock: f64,
    state: [f64; 4],
    reference: [f64; 4],
    command: [f64; 2],
    error: f64,
    sync: f64,
}

fn point(s: &Sample) -> Option<Point> {
    let v = s.vehicle.as_ref()?;
    let arr4 = |x: &[f64]| -> Option<[f64; 4]> { x.try_into().ok() };
    Some(Point {
        t: s.time,
        clock: *s.xi.first()?,
        state: arr4(&v.state)?,
        reference: arr4(&v.desired)?,
        command: v.controls.as_slice().try_into().ok()?,
        error: v.tracking_error,
        sync: v.sync_error,
    })
}

/// Each agent's points in time order.
fn per_agent(samples: &[Sample], n: usize) -> Vec<Vec<Point>> {
    let mut out: Vec<Vec<(u64, Point)>> = (0..n).map(|_| Vec::new()).collect();
    for s in samples {
        if let (Some(list), Some(p)) = (out.get_mut(s.agent.index()), point(s)) {
            list.push((s.tick, p));
        }
    }
    out.into_iter()
        .map(|mut l| {
            l.sort_by_key(|(tick, _)| *tick);
            l.into_iter().map(|(_, p)| p).collect()
        })
        .collect()
}

/// The `uavs` block; `alive[i]` says whether agent i is alive at the end.
pub fn summary(scenario: &Scenario, trail: &UavTrail, samples: &[Sample]) -> UavsSummary {
    let n = scenario.topology.agents;
    let half = scenario.run.duration / 2.0;
    let agents = per_agent(samples, n);
    let limits = trail.params.limits;
    let max = |xs: &mut dyn Iterator<Item = f64>| xs.fold(0.0, f64::max);
    let vehicles: Vec<UavSummary> = agents
        .iter()
        .enumerate()
        .map(|(i, points)| UavSummary {
            agent: AgentId::from_index(i),
            max_position_error_m: max(&mut points.iter().map(|p| p.error)),
            max_position_error_second_half_m: max(&mut points
                .iter()
                .filter(|p| p.t >= half)
                .map(|p| p.error)),
            final_position_error_m: points.last().map_or(0.0, |p| p.error),
            speed_command_range: [
                points
                    .iter()
                    .map(|p| p.command[0])
                    .fold(f64::INFINITY, f64::min),
                max(&mut points.iter().map(|p| p.command[0])),
            ],
            max_turn_rate_command: max(&mut points.iter().map(|p| p.command[1].abs())),
        })
        .collect();
    let outside = agents
        .iter()
        .flatten()
        .filter(|p| {
            !limits.contains(control::uav::VelocityCommand {
                v: p.command[0],
                omega: p.command[1],
            })
        })
        .count();
    // Clock disagreement per recorded tick, over the agents recorded at that tick.
    let mut by_tick: std::collections::BTreeMap<u64, (f64, f64)> = Default::default();
    for s in samples.iter().filter(|s| s.vehicle.is_some()) {
        if let Some(&c) = s.xi.first() {
            let e = by_tick.entry(s.tick).or_insert((c, c));
            *e = (e.0.min(c), e.1.max(c));
        }
    }
    let spread: Vec<f64> = by_tick.values().map(|(lo, hi)| hi - lo).collect();
    UavsSummary {
        spacing_secs: trail.spacing_secs,
        max_clock_disagreement_s: max(&mut spread.iter().copied()),
        final_clock_disagreement_s: spread.last().copied().unwrap_or(0.0),
        max_position_error_second_half_m: max(&mut vehicles
            .iter()
            .map(|v| v.max_position_error_second_half_m)),
        commands_outside_u1: outside,
        vehicles,
    }
}

/// Draws `trajectories.png` and `tracking.png`; returns the notes for the summary.
pub fn draw(dir: &Path, scenario: &Scenario, trail: &UavTrail, samples: &[Sample]) -> Vec<String> {
    let agents = per_agent(samples, scenario.topology.agents);
    let mut notes = Vec::new();
    let mut attempt = |name: &str, result: plot_kit::PlotResult| match result {
        Ok(()) => notes.push(format!("plots/{name}")),
        Err(e) => notes.push(format!("plots/{name} failed: {e}")),
    };
    // The reference path over the whole span the slots cover.
    let trajectory = &trail.reference.trajectory;
    let span = trail.slot_time(0, scenario.run.duration);
    let steps = 2000;
    let path: Vec<(f64, f64)> = (0..=steps)
        .map(|k| {
            let p = trajectory.sample(span * k as f64 / steps as f64).pose;
            (p.x, p.y)
        })
        .collect();
    let mut lines = vec![Line::solid("reference", plotters::style::BLACK, path)];
    let mut markers: Vec<Marker> = trail
        .reference
        .threats
        .iter()
        .map(|t| Marker {
            at: (t[0], t[1]),
            shape: Shape::Diamond,
            color: plotters::style::RED,
        })
        .collect();
    for (i, points) in agents.iter().enumerate() {
        let color = plot_kit::color(i);
        lines.push(Line::solid(
            format!("UAV {}", AgentId::from_index(i)),
            color,
            points.iter().map(|p| (p.state[0], p.state[1])).collect(),
        ));
        for (p, shape) in [
            (points.first(), Shape::Circle),
            (points.last(), Shape::Square),
        ] {
            if let Some(p) = p {
                markers.push(Marker {
                    at: (p.state[0], p.state[1]),
                    shape,
                    color,
                });
            }
        }
        if let Some(p) = points.last() {
            markers.push(Marker {
                at: (p.reference[0], p.reference[1]),
                shape: Shape::Plus,
                color,
            });
        }
    }
    attempt(
        "trajectories.png",
        plot_kit::plane(
            &dir.join("trajectories.png"),
            &format!(
                "{}: UAV paths in trail (start ○, end □, slot at the end +)",
                scenario.name
            ),
            ("x (m)", "y (m)"),
            &lines,
            &markers,
        ),
    );
    let series = |f: fn(&Point) -> f64| -> Vec<Line> {
        agents
            .iter()
            .enumerate()
            .map(|(i, points)| {
                Line::solid(
                    format!("UAV {}", AgentId::from_index(i)),
                    plot_kit::color(i),
                    points.iter().map(|p| (p.t, f(p))).collect(),
                )
            })
            .collect()
    };
    let limits = trail.params.limits;
    let panels = [
        Panel {
            y_label: "‖p_r − p‖ (m)".into(),
            lines: series(|p| p.error),
            ..Panel::default()
        },
        Panel {
            y_label: "v^c (m/s)".into(),
            lines: series(|p| p.command[0]),
            limits: vec![
                (limits.v_min, "v_min, v_max".into()),
                (limits.v_max, String::new()),
            ],
            ..Panel::default()
        },
        Panel {
            y_label: "ω^c (rad/s)".into(),
            lines: series(|p| p.command[1]),
            limits: vec![
                (limits.omega_max, "±ω_max".into()),
                (-limits.omega_max, String::new()),
            ],
            ..Panel::default()
        },
        Panel {
            y_label: "clock sync error (s)".into(),
            lines: series(|p| p.sync),
            ..Panel::default()
        },
    ];
    attempt(
        "tracking.png",
        plot_kit::time_panels(
            &dir.join("tracking.png"),
            &format!(
                "{}: position errors, commands (inside U1) and clock agreement",
                scenario.name
            ),
            &panels,
        ),
    );
    let clocks = series(|p| p.clock - p.t);
    attempt(
        "clocks.png",
        plot_kit::time_panels(
            &dir.join("clocks.png"),
            &format!("{}: each UAV's clock ξᵢ(t) − t", scenario.name),
            &[Panel {
                y_label: "ξᵢ − t (s)".into(),
                lines: clocks,
                ..Panel::default()
            }],
        ),
    );
    notes
}
