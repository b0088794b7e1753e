//! The plot of the run itself rather than of its law: the active graph of a switching run
//! (a law's own figures are drawn by `crate::render`, the timing by `crate::timing_plot`).

use std::path::Path;

use plotters::prelude::*;
use rundata::{Event, EventKind};

use crate::fonts::FAMILY;

type PlotResult = Result<(), String>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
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
