//! What a plot shows, as data: a law describes its figures with these, and the recorder draws
//! them (`record`, with plotters), so that a law's module holds its plots without drawing.

use serde::Serialize;

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Rgb(pub u8, pub u8, pub u8);

/// Black, for references.
pub const BLACK: Rgb = Rgb(0, 0, 0);
/// Red, for limits and predictions.
pub const RED: Rgb = Rgb(214, 39, 40);

/// Colours of the agents, cases or robots, in order; the reference is drawn in black and
/// limits in red, so red is not among them.
pub const COLORS: [Rgb; 6] = [
    Rgb(31, 119, 180),
    Rgb(44, 160, 44),
    Rgb(148, 103, 189),
    Rgb(255, 127, 14),
    Rgb(23, 190, 207),
    Rgb(140, 86, 75),
];

/// The colour of series `i`.
pub fn color(i: usize) -> Rgb {
    COLORS[i % COLORS.len()]
}

/// One figure, written as `plots/<file>`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Figure {
    /// Stacked panels sharing the time axis.
    TimePanels {
        /// The file name, e.g. `tracking-errors.png`.
        file: String,
        /// The title above the panels.
        title: String,
        /// The panels, top to bottom.
        panels: Vec<Panel>,
    },
    /// A plane view with equal axes: lines, then markers on top.
    Plane {
        /// The file name.
        file: String,
        /// The title.
        title: String,
        /// The axis labels (x, y).
        axes: (String, String),
        /// The lines.
        lines: Vec<Line>,
        /// The markers.
        markers: Vec<Marker>,
    },
    /// A measure against a parameter (a sweep's): shaded bands, then lines, then markers, on
    /// a numeric x axis whose ticks are named where the parameter's values are categories.
    Chart {
        /// The file name.
        file: String,
        /// The title.
        title: String,
        /// The axis labels (x, y).
        axes: (String, String),
        /// The bands, drawn first.
        bands: Vec<Band>,
        /// The lines.
        lines: Vec<Line>,
        /// The markers, drawn last.
        markers: Vec<Marker>,
        /// Names of the x positions `(x, name)` when the parameter's values are not numbers;
        /// empty otherwise.
        categories: Vec<(f64, String)>,
        /// A logarithmic y axis.
        log_y: bool,
        /// The y axis's range, when fixed (a share: 0…1); from the values otherwise.
        y_range: Option<(f64, f64)>,
    },
}

impl Figure {
    /// The file the figure is written to.
    pub fn file(&self) -> &str {
        match self {
            Figure::TimePanels { file, .. }
            | Figure::Plane { file, .. }
            | Figure::Chart { file, .. } => file,
        }
    }
}

/// One polyline.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Line {
    /// Its legend entry (none if empty).
    pub label: String,
    /// Its colour.
    pub color: Rgb,
    /// Its points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Dashed rather than solid.
    pub dashed: bool,
}

/// A shaded band between a low and a high value at each x (a spread, e.g. over seeds).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Band {
    /// Its legend entry (none if empty).
    pub label: String,
    /// Its colour (drawn translucent).
    pub color: Rgb,
    /// `(x, low, high)`, in x order.
    pub points: Vec<(f64, f64, f64)>,
}

/// Lines are thinned to at most this many points (plots only; numbers use every update).
pub const MAX_POINTS: usize = 4000;

impl Line {
    /// A solid line, thinned to [`MAX_POINTS`].
    pub fn solid(label: impl Into<String>, color: Rgb, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            color,
            points: decimate(points, MAX_POINTS),
            dashed: false,
        }
    }

    /// A dashed line, in a lighter shade of `color` (so that its legend entry differs from a
    /// solid line of the same colour).
    pub fn dashed(label: impl Into<String>, color: Rgb, points: Vec<(f64, f64)>) -> Self {
        let light = |c: u8| c + ((255 - c) as f64 * 0.45) as u8;
        let shade = if color == BLACK {
            BLACK
        } else {
            Rgb(light(color.0), light(color.1), light(color.2))
        };
        Self {
            dashed: true,
            ..Self::solid(label, shade, points)
        }
    }
}

/// One panel of a stacked time plot: lines, dashed red horizontal limits, grey vertical
/// marks.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Panel {
    /// The y axis's label.
    pub y_label: String,
    /// The lines.
    pub lines: Vec<Line>,
    /// `(value, label)`; the label goes in the legend once per panel.
    pub limits: Vec<(f64, String)>,
    /// Vertical markers `(time, label)`.
    pub marks: Vec<(f64, String)>,
    /// A logarithmic y axis (values ≤ 0 are drawn at the axis's floor).
    pub log_scale: bool,
}

/// A marker shape of the plane view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Shape {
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Marker {
    /// Where.
    pub at: (f64, f64),
    /// Its shape.
    pub shape: Shape,
    /// Its colour.
    pub color: Rgb,
}

/// Every k-th point so that at most `max` remain (the last one always kept).
///
/// ```
/// let points: Vec<(f64, f64)> = (0..10_001).map(|k| (k as f64, 0.0)).collect();
/// let d = rundata::decimate(points, 4000);
/// assert!(d.len() <= 4001 && d[0].0 == 0.0 && d[d.len() - 1].0 == 10_000.0);
/// ```
pub fn decimate(points: Vec<(f64, f64)>, max: usize) -> Vec<(f64, f64)> {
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
