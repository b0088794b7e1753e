//! `bench.png` of `flotilla bench`: the stepped ring's round rate against the number of agents,
//! Flotilla beside the bare-Zenoh baseline, with the ratio printed at each point.

use std::path::Path;

use plotters::prelude::*;

use crate::fonts::FAMILY;

/// One ring size of the stepped comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchPoint {
    /// Agents on the ring.
    pub agents: u32,
    /// Flotilla's stepped ticks per wall second.
    pub flotilla_per_s: f64,
    /// The baseline's rounds per wall second.
    pub baseline_per_s: f64,
}

/// One line of the plot: its legend name, how to read it, its colour.
type Series = (&'static str, fn(&BenchPoint) -> f64, RGBColor);

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Draws `bench.png` (log-log: rounds per second against agents).
pub fn bench(path: &Path, points: &[BenchPoint], title: &str) -> Result<(), String> {
    crate::fonts::ensure_font()?;
    if points.is_empty() {
        return Err("no ring sizes were measured".into());
    }
    let rates = points
        .iter()
        .flat_map(|p| [p.flotilla_per_s, p.baseline_per_s]);
    let (low, high) = rates.fold((f64::INFINITY, 0.0f64), |(l, h), r| (l.min(r), h.max(r)));
    let agents_max = points.iter().map(|p| p.agents).max().unwrap_or(2) as f64;
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 20))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (1.5f64..agents_max * 1.5).log_scale(),
            (low.max(1e-3) / 2.0..high * 2.0).log_scale(),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("agents on the ring")
        .y_desc("stepped rounds per wall second")
        .label_style((FAMILY, 13))
        .draw()
        .map_err(err)?;
    let series: [Series; 2] = [
        ("Flotilla", |p| p.flotilla_per_s, BLUE),
        ("bare Zenoh baseline", |p| p.baseline_per_s, RED),
    ];
    for (name, rate, color) in series {
        let line: Vec<(f64, f64)> = points.iter().map(|p| (p.agents as f64, rate(p))).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
            .map_err(err)?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2)));
        chart
            .draw_series(line.iter().map(|&xy| Circle::new(xy, 4, color.filled())))
            .map_err(err)?;
    }
    chart
        .draw_series(points.iter().map(|p| {
            Text::new(
                format!("{:.2}×", p.flotilla_per_s / p.baseline_per_s),
                (p.agents as f64, p.flotilla_per_s),
                (FAMILY, 14),
            )
        }))
        .map_err(err)?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}
