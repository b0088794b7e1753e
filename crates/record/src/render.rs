//! Drawing a law's figures ([`rundata::Figure`]): stacked time panels sharing the time axis
//! (a logarithmic y axis where a panel asks), and a plane view with equal axes (trajectories
//! seen from above, with markers).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use rundata::Figure;
use rundata::figure::{Line, Marker, Panel, Rgb, Shape};

use crate::fonts::FAMILY;

/// Draws `figure` into `path` (a PNG).
pub(crate) fn draw(path: &Path, figure: &Figure) -> PlotResult {
    match figure {
        Figure::TimePanels { title, panels, .. } => time_panels(path, title, panels),
        Figure::Plane {
            title,
            axes,
            lines,
            markers,
            ..
        } => plane(path, title, (&axes.0, &axes.1), lines, markers),
    }
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

pub(crate) type PlotResult = Result<(), String>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06).max(1e-9 * lo.abs().max(1.0)).max(1e-12);
    (lo - pad, hi + pad)
}

/// Stacked panels sharing the time axis.
fn time_panels(path: &Path, title: &str, panels: &[Panel]) -> PlotResult {
    let n = panels.len().max(1);
    let root = BitMapBackend::new(path, (1100, 300 * n as u32 + 50)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FAMILY, 22)).map_err(err)?;
    let t_end = panels
        .iter()
        .flat_map(|p| p.lines.iter().flat_map(|l| l.points.iter().map(|q| q.0)))
        .fold(0.0, f64::max)
        .max(1e-9);
    for (panel, area) in panels.iter().zip(root.split_evenly((n, 1)).iter()) {
        draw_panel(area, panel, t_end)?;
    }
    root.present().map_err(err)
}

fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    panel: &Panel,
    t_end: f64,
) -> PlotResult {
    if panel.log_scale {
        return draw_log_panel(area, panel, t_end);
    }
    let values = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .chain(panel.limits.iter().map(|l| l.0));
    let (lo, hi) = bounds(values);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_right(36)
        .x_label_area_size(34)
        .y_label_area_size(78)
        .build_cartesian_2d(0.0..t_end, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(panel.y_label.as_str())
        .label_style((FAMILY, 14))
        .draw()
        .map_err(err)?;
    for (t, _) in &panel.marks {
        chart
            .draw_series(LineSeries::new(
                [(*t, lo), (*t, hi)],
                BLACK.mix(0.35).stroke_width(1),
            ))
            .map_err(err)?;
    }
    let mut labelled = false;
    for (y, label) in &panel.limits {
        let series = chart
            .draw_series(DashedLineSeries::new(
                [(0.0, *y), (t_end, *y)],
                8,
                6,
                RED.mix(0.8).stroke_width(2),
            ))
            .map_err(err)?;
        if !labelled {
            labelled = true;
            series
                .label(label.clone())
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
        }
    }
    draw_lines(&mut chart, &panel.lines, 1)?;
    legend(&mut chart)
}

/// The smallest value a logarithmic panel shows; values at or below it are drawn on it.
const LOG_FLOOR: f64 = 1e-16;

/// A panel with a logarithmic y axis (the disagreement's decay).
fn draw_log_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    panel: &Panel,
    t_end: f64,
) -> PlotResult {
    let values: Vec<f64> = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1.max(LOG_FLOOR)))
        .collect();
    let hi = values.iter().copied().fold(LOG_FLOOR, f64::max);
    let lo = values.iter().copied().fold(hi, f64::min);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_right(36)
        .x_label_area_size(34)
        .y_label_area_size(78)
        .build_cartesian_2d(0.0..t_end, (lo * 0.5..hi * 2.0).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(panel.y_label.as_str())
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style((FAMILY, 14))
        .draw()
        .map_err(err)?;
    for line in &panel.lines {
        let color = rgb(line.color);
        let points = line.points.iter().map(|(t, y)| (*t, y.max(lo * 0.5)));
        let series = if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(points, 8, 6, color.stroke_width(2)))
                .map_err(err)?
        } else {
            chart
                .draw_series(LineSeries::new(points, color.stroke_width(2)))
                .map_err(err)?
        };
        if !line.label.is_empty() {
            series.label(line.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)
}

type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draws `lines` `width` pixels wide. Time panels use 1: plotters joins wide segments with
/// unbounded mitres, which throw spikes across the picture where a signal reverses sharply
/// (a switching command does at every update).
fn draw_lines(chart: &mut Chart<'_, '_>, lines: &[Line], width: u32) -> PlotResult {
    for line in lines {
        let color = rgb(line.color);
        let style = color.stroke_width(width);
        let series = if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    line.points.iter().copied(),
                    10,
                    6,
                    style,
                ))
                .map_err(err)?
        } else {
            chart
                .draw_series(LineSeries::new(line.points.iter().copied(), style))
                .map_err(err)?
        };
        if !line.label.is_empty() {
            series.label(line.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        }
    }
    Ok(())
}

fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>) -> PlotResult {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FAMILY, 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)
}

/// A plane view with equal axes: lines, then markers on top.
fn plane(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    lines: &[Line],
    markers: &[Marker],
) -> PlotResult {
    let xs = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.0))
        .chain(markers.iter().map(|m| m.at.0));
    let ys = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .chain(markers.iter().map(|m| m.at.1));
    let (x0, x1) = bounds(xs);
    let (y0, y1) = bounds(ys);
    // Equal scales: the drawing area is square, so give both axes the same span.
    let span = (x1 - x0).max(y1 - y0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let root = BitMapBackend::new(path, (960, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FAMILY, 20))
        .margin(14)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(
            cx - 0.5 * span..cx + 0.5 * span,
            cy - 0.5 * span..cy + 0.5 * span,
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FAMILY, 14))
        .draw()
        .map_err(err)?;
    draw_lines(&mut chart, lines, 2)?;
    for m in markers {
        let color = rgb(m.color);
        let style = color.stroke_width(2);
        let e = EmptyElement::at(m.at);
        match m.shape {
            Shape::Circle => chart.draw_series([e + Circle::new((0, 0), 6, style)]),
            Shape::Square => chart.draw_series([e + Rectangle::new([(-6, -6), (6, 6)], style)]),
            Shape::Plus => chart.draw_series([e
                + PathElement::new(vec![(-7, 0), (7, 0)], style)
                + PathElement::new(vec![(0, -7), (0, 7)], style)]),
            Shape::Diamond => chart.draw_series([e + Polygon::new(
                vec![(0, -8), (8, 0), (0, 8), (-8, 0)],
                color.mix(0.6).filled(),
            )]),
        }
        .map_err(err)?;
    }
    legend(&mut chart)?;
    root.present().map_err(err)
}
