//! The two kinds of picture the studies draw: stacked time panels (errors, commands, F and s
//! over time) and a plane view with equal axes (trajectories seen from above, with markers).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::fonts::FAMILY;

pub(crate) type PlotResult = Result<(), String>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Colours of the cases / robots, in order; the reference is drawn in black and limits in
/// red, so red is not among them.
pub(crate) const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
];

/// The colour of case `i`.
pub(crate) fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// One polyline.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
}

impl Line {
    /// A solid line.
    pub(crate) fn solid(
        label: impl Into<String>,
        color: RGBColor,
        points: Vec<(f64, f64)>,
    ) -> Self {
        Self {
            label: label.into(),
            color,
            points: decimate(points, MAX_POINTS),
            dashed: false,
        }
    }

    /// A dashed line, in a lighter shade of `color` (so that its legend entry differs from a
    /// solid line of the same colour).
    pub(crate) fn dashed(
        label: impl Into<String>,
        color: RGBColor,
        points: Vec<(f64, f64)>,
    ) -> Self {
        let light = |c: u8| c + ((255 - c) as f64 * 0.45) as u8;
        let shade = if color == BLACK {
            BLACK
        } else {
            RGBColor(light(color.0), light(color.1), light(color.2))
        };
        Self {
            dashed: true,
            ..Self::solid(label, shade, points)
        }
    }
}

/// One panel of a stacked time plot: lines, and dashed red horizontal limits.
#[derive(Debug, Clone, Default)]
pub(crate) struct Panel {
    pub y_label: String,
    pub lines: Vec<Line>,
    /// `(value, label)`; the label goes in the legend once per panel.
    pub limits: Vec<(f64, String)>,
    /// Vertical markers `(time, label)`, drawn grey.
    pub marks: Vec<(f64, String)>,
}

/// A marker shape of the plane view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shape {
    /// Start (the text's circles).
    Circle,
    /// End (the text's squares).
    Square,
    /// Intermediate times (the text's plus signs).
    Plus,
    /// Threats (the text's diamonds).
    Diamond,
}

/// One marker of the plane view.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Marker {
    pub at: (f64, f64),
    pub shape: Shape,
    pub color: RGBColor,
}

/// Lines are thinned to at most this many points (plots only; numbers use every update).
const MAX_POINTS: usize = 4000;

/// Every k-th point so that at most `max` remain (the last one always kept).
pub(crate) fn decimate(points: Vec<(f64, f64)>, max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max {
        return points;
    }
    let k = points.len().div_ceil(max);
    let last = points.len() - 1;
    points
        .into_iter()
        .enumerate()
        .filter(|(i, _)| i.is_multiple_of(k) || *i == last)
        .map(|(_, p)| p)
        .collect()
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
pub(crate) fn time_panels(path: &Path, title: &str, panels: &[Panel]) -> PlotResult {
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
        let style = line.color.stroke_width(width);
        let color = line.color;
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
pub(crate) fn plane(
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
        let style = m.color.stroke_width(2);
        let e = EmptyElement::at(m.at);
        match m.shape {
            Shape::Circle => chart.draw_series([e + Circle::new((0, 0), 6, style)]),
            Shape::Square => chart.draw_series([e + Rectangle::new([(-6, -6), (6, 6)], style)]),
            Shape::Plus => chart.draw_series([e
                + PathElement::new(vec![(-7, 0), (7, 0)], style)
                + PathElement::new(vec![(0, -7), (0, 7)], style)]),
            Shape::Diamond => chart.draw_series([e + Polygon::new(
                vec![(0, -8), (8, 0), (0, 8), (-8, 0)],
                m.color.mix(0.6).filled(),
            )]),
        }
        .map_err(err)?;
    }
    legend(&mut chart)?;
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_ends_and_bounds_the_count() {
        let points: Vec<(f64, f64)> = (0..10_001).map(|k| (k as f64, 0.0)).collect();
        let d = decimate(points, 4000);
        assert!(d.len() <= 4001);
        assert_eq!(d.first().unwrap().0, 0.0);
        assert_eq!(d.last().unwrap().0, 10_000.0);
        let short = vec![(0.0, 1.0), (1.0, 2.0)];
        assert_eq!(decimate(short.clone(), 4000), short);
    }
}
