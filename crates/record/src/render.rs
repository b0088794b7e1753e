//! Drawing a law's figures ([`rundata::Figure`]): stacked time panels sharing the time axis
//! (a logarithmic y axis where a panel asks), a plane view with equal axes (trajectories
//! seen from above, with markers), and a chart of a measure against a parameter (a sweep's:
//! bands, lines, markers).

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use rundata::Figure;
use rundata::figure::{Band, Line, Marker, Panel, Rgb, Shape};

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
        Figure::Chart {
            title,
            axes,
            bands,
            lines,
            markers,
            categories,
            log_y,
            y_range,
            ..
        } => chart(
            path,
            title,
            (&axes.0, &axes.1),
            Layers {
                bands,
                lines,
                markers,
            },
            categories,
            (*log_y, *y_range),
        ),
    }
}

/// Draws `figure` into `path` (a PNG), once a font for its labels is found: for figures
/// outside a run folder (a sweep's plots).
pub fn draw_figure(path: &Path, figure: &Figure) -> Result<(), String> {
    crate::fonts::ensure_font()?;
    draw(path, figure)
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

/// What a chart draws, bottom to top.
struct Layers<'a> {
    bands: &'a [Band],
    lines: &'a [Line],
    markers: &'a [Marker],
}

/// A measure against a parameter: translucent bands, lines and markers, on a linear or
/// logarithmic y axis (or a linear one over a fixed range); the x ticks named by `categories`
/// when there are any.
fn chart(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    layers: Layers<'_>,
    categories: &[(f64, String)],
    (log_y, y_range): (bool, Option<(f64, f64)>),
) -> PlotResult {
    let xs = layers
        .bands
        .iter()
        .flat_map(|b| b.points.iter().map(|p| p.0))
        .chain(
            layers
                .lines
                .iter()
                .flat_map(|l| l.points.iter().map(|p| p.0)),
        )
        .chain(layers.markers.iter().map(|m| m.at.0))
        .chain(categories.iter().map(|c| c.0));
    let ys: Vec<f64> = layers
        .bands
        .iter()
        .flat_map(|b| b.points.iter().flat_map(|p| [p.1, p.2]))
        .chain(
            layers
                .lines
                .iter()
                .flat_map(|l| l.points.iter().map(|p| p.1)),
        )
        .chain(layers.markers.iter().map(|m| m.at.1))
        .collect();
    let (x0, x1) = bounds(xs);
    let root = BitMapBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, (FAMILY, 18))
        .margin(14)
        .margin_right(30)
        .x_label_area_size(42)
        .y_label_area_size(78);
    let axes = Axes {
        labels: (x_label, y_label),
        categories,
    };
    if log_y {
        let hi = ys.iter().copied().fold(LOG_FLOOR, f64::max);
        let lo = ys.iter().copied().filter(|v| *v > 0.0).fold(hi, f64::min);
        let mut chart = builder
            .build_cartesian_2d(x0..x1, (lo * 0.5..hi * 2.0).log_scale())
            .map_err(err)?;
        axes.draw(&mut chart, &|v| format!("{v:.0e}"))?;
        on_chart(&mut chart, &layers, lo * 0.5)?;
    } else {
        let (y0, y1) = y_range.unwrap_or_else(|| spread_out(bounds(ys.into_iter())));
        let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?;
        axes.draw(&mut chart, &|v| format!("{}", (v * 1e6).round() / 1e6))?;
        on_chart(&mut chart, &layers, f64::NEG_INFINITY)?;
    }
    root.present().map_err(err)
}

/// `(lo, hi)`, or a range a tenth of its magnitude (at least 0.1) either side when the values
/// are all but equal (a measure that does not change over the sweep).
fn spread_out((lo, hi): (f64, f64)) -> (f64, f64) {
    let mid = 0.5 * (lo + hi);
    if hi - lo > 1e-6 * mid.abs() {
        return (lo, hi);
    }
    let pad = (0.1 * mid.abs()).max(0.1);
    (mid - pad, mid + pad)
}

/// A chart's axes: their labels and the names of category positions.
struct Axes<'a> {
    labels: (&'a str, &'a str),
    categories: &'a [(f64, String)],
}

impl Axes<'_> {
    /// The mesh, the axis labels and the ticks (the categories' names where there are any).
    fn draw<Y>(
        &self,
        chart: &mut ChartContext<'_, BitMapBackend<'_>, Cartesian2d<RangedCoordf64, Y>>,
        y_ticks: &dyn Fn(&f64) -> String,
    ) -> PlotResult
    where
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let x_ticks = |x: &f64| {
            if self.categories.is_empty() {
                format!("{}", (x * 1e6).round() / 1e6)
            } else {
                self.categories
                    .iter()
                    .find(|c| (c.0 - x).abs() < 1e-9)
                    .map_or_else(String::new, |c| c.1.clone())
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(self.labels.0)
            .y_desc(self.labels.1)
            .x_label_formatter(&x_ticks)
            .y_label_formatter(&y_ticks)
            .label_style((FAMILY, 14));
        if !self.categories.is_empty() {
            // Ticks at every half step, so that each category's position has one.
            mesh.x_labels(self.categories.len() * 2 + 1);
        }
        mesh.draw().map_err(err)
    }
}

/// Draws a chart's bands, lines and markers, and its legend; values below `floor` (a
/// logarithmic axis's bottom) are drawn on it.
fn on_chart<'a, 'b: 'a, Y>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, Y>>,
    layers: &Layers<'_>,
    floor: f64,
) -> PlotResult
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    for band in layers.bands {
        let outline: Vec<(f64, f64)> = band
            .points
            .iter()
            .map(|p| (p.0, p.2.max(floor)))
            .chain(band.points.iter().rev().map(|p| (p.0, p.1.max(floor))))
            .collect();
        chart
            .draw_series([Polygon::new(outline, rgb(band.color).mix(0.18).filled())])
            .map_err(err)?;
    }
    for line in layers.lines {
        let color = rgb(line.color);
        let points = line.points.iter().map(|(x, y)| (*x, y.max(floor)));
        let series = if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(points, 10, 6, color.stroke_width(2)))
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
    for m in layers.markers {
        let style = rgb(m.color).mix(0.7).stroke_width(1);
        chart
            .draw_series([EmptyElement::at((m.at.0, m.at.1.max(floor)))
                + PathElement::new(vec![(-4, 0), (4, 0)], style)
                + PathElement::new(vec![(0, -4), (0, 4)], style)])
            .map_err(err)?;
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
