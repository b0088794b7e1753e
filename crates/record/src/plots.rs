//! `plots/*.png`: the pictures a researcher would draw of a consensus run — the information
//! states over time, one panel per component (Figs. 3.6–3.8, 3.11, 3.12), the disagreement on a
//! log scale with the predicted asymptotic rate beside it, and the active graph of a switching
//! run.

use std::collections::BTreeMap;
use std::path::Path;
use wire::AgentId;

use plotters::coord::Shift;
use plotters::prelude::*;
use rundata::{Event, EventKind, Sample};

use crate::fonts::FAMILY;
use crate::series::Disagreement;

/// At most this many agents get a line of their own in state plots.
pub const MAX_AGENT_LINES: usize = 12;

type PlotResult = Result<(), String>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Information states over time, one panel per component (at most four).
pub fn information_states(path: &Path, samples: &[Sample], title: &str) -> PlotResult {
    let p = samples.first().map_or(0, |s| s.xi.len()).min(4);
    if p == 0 {
        return Ok(());
    }
    let mut lines: BTreeMap<usize, Vec<(f64, &[f64])>> = BTreeMap::new();
    for s in samples.iter().filter(|s| s.agent.index() < MAX_AGENT_LINES) {
        lines
            .entry(s.agent.index())
            .or_default()
            .push((s.time, &s.xi));
    }
    for line in lines.values_mut() {
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let t_end = samples.iter().map(|s| s.time).fold(0.0, f64::max).max(1e-9);
    let root = BitMapBackend::new(path, (1000, 320 * p as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FAMILY, 22)).map_err(err)?;
    for (c, area) in root.split_evenly((p, 1)).iter().enumerate() {
        let values = lines.values().flatten().map(|(_, x)| x[c]);
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
        let pad = ((hi - lo) * 0.05).max(1e-9);
        let label = format!("ξ component {}", c + 1);
        component_panel(area, &lines, c, (0.0, t_end), (lo - pad, hi + pad), &label)?;
    }
    root.present().map_err(err)
}

fn component_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    lines: &BTreeMap<usize, Vec<(f64, &[f64])>>,
    c: usize,
    (t0, t1): (f64, f64),
    (lo, hi): (f64, f64),
    label: &str,
) -> PlotResult {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(t0..t1, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(label)
        .label_style((FAMILY, 14))
        .draw()
        .map_err(err)?;
    for (agent, points) in lines {
        let color = Palette99::pick(*agent).to_rgba();
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|(t, x)| (*t, x[c])),
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(format!("agent {}", AgentId::from_index(*agent)))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .draw()
        .map_err(err)
}

/// The disagreement on a log scale, with the predicted rate drawn as a line through the first
/// point of the asymptotic stretch.
pub fn disagreement(path: &Path, series: &Disagreement, predicted_rate: Option<f64>) -> PlotResult {
    let floor = 1e-16;
    let points: Vec<(f64, f64)> = series
        .points
        .iter()
        .map(|(t, d)| (*t, d.max(floor)))
        .collect();
    let Some(&(_, d0)) = points.first() else {
        return Ok(());
    };
    let t_end = points.last().map_or(1.0, |p| p.0).max(1e-9);
    let lo = points.iter().map(|p| p.1).fold(d0, f64::min).max(floor);
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Disagreement max‖ξᵢ − ξⱼ‖ (log scale)", (FAMILY, 22))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..t_end, (lo * 0.5..d0 * 2.0).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc("disagreement")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style((FAMILY, 14))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            points.iter().copied(),
            BLUE.stroke_width(2),
        ))
        .map_err(err)?
        .label("measured")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE.stroke_width(2)));
    if let (Some(rate), Some(&(ta, da))) = (predicted_rate, points.iter().find(|p| p.1 <= 0.1 * d0))
    {
        let line = (0..=200).map(|k| {
            let t = ta + (t_end - ta) * k as f64 / 200.0;
            (t, (da * (-rate * (t - ta)).exp()).max(lo * 0.5))
        });
        chart
            .draw_series(DashedLineSeries::new(line, 8, 6, RED.stroke_width(2)))
            .map_err(err)?
            .label(format!("predicted rate {rate:.4} 1/s"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// The active graph (1-based index) over time, from the run's switch events.
pub fn switching(path: &Path, events: &[Event], graphs: usize, t_end: f64) -> PlotResult {
    let mut steps = vec![(0.0, 1.0)];
    for e in events {
        if let EventKind::Switch { graph } = e.kind {
            let last = steps.last().map_or(1.0, |s| s.1);
            steps.push((e.time, last));
            steps.push((e.time, graph as f64));
        }
    }
    steps.push((t_end, steps.last().map_or(1.0, |s| s.1)));
    let root = BitMapBackend::new(path, (1000, 300)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Active interaction graph", (FAMILY, 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_end.max(1e-9), 0.5..graphs as f64 + 0.5)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc("graph")
        .y_labels(graphs.max(1))
        .y_label_formatter(&|v| format!("G{}", v.round()))
        .label_style((FAMILY, 14))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(steps, BLACK.stroke_width(2)))
        .map_err(err)?;
    root.present().map_err(err)
}
