//! `plots/` of a sweep, as data (`rundata::Figure`, drawn by `record`): each measure against
//! each swept key. At each value of the key the runs that differ only in their seed make a
//! band (their smallest to largest value) around a line (their median; for a true/false
//! measure the share that is true, without a band), one line per combination of the other keys; a measure
//! `X_predicted` beside `X` or `X_measured` is drawn as a dashed line on that measure's plot
//! (`rate_predicted` on `rate_measured`'s, `converged_predicted` on `converged`'s).

use laws::information::median;
use rundata::Figure;
use rundata::figure::{Band, Line, Marker, Shape, color};

use crate::grid::{Axis, cell_text};
use crate::row::{Cell, Row, columns};

/// The columns that are not measures: the run's identity and outcome.
const NOT_MEASURES: [&str; 3] = ["seed", "exit", "run"];

/// The suffix of a prediction's column.
const PREDICTED: &str = "_predicted";

/// The y range of a true/false measure's plot: the share true, 0…1, with a margin.
const SHARE_RANGE: (f64, f64) = (-0.05, 1.05);

/// A measure's values spanning more than this ratio (all positive) get a logarithmic axis.
const LOG_RATIO: f64 = 1e3;

/// The figures of a sweep over `axes` whose rows are `rows`.
pub fn figures(axes: &[Axis], rows: &[Row]) -> Vec<Figure> {
    let keys: Vec<String> = axes.iter().map(|a| a.key.to_string()).collect();
    let columns = columns(rows);
    let measures: Vec<&String> = columns
        .iter()
        .filter(|c| !keys.contains(c) && !NOT_MEASURES.contains(&c.as_str()))
        .filter(|c| !is_prediction(c, &columns))
        .filter(|c| {
            rows.iter()
                .any(|r| r.get(c).and_then(Cell::as_f64).is_some())
        })
        .collect();
    let mut out = Vec::new();
    for k in 0..axes.len() {
        for measure in &measures {
            let prediction = prediction_of(measure, &columns);
            out.push(figure(axes, k, rows, measure, prediction.as_deref()));
        }
    }
    out
}

/// Whether `column` is the prediction of another column.
fn is_prediction(column: &str, columns: &[String]) -> bool {
    column.strip_suffix(PREDICTED).is_some_and(|base| {
        columns
            .iter()
            .any(|c| c == base || *c == format!("{base}_measured"))
    })
}

/// The column predicting `measure`, if any.
fn prediction_of(measure: &str, columns: &[String]) -> Option<String> {
    let base = measure.strip_suffix("_measured").unwrap_or(measure);
    let name = format!("{base}{PREDICTED}");
    columns.contains(&name).then_some(name)
}

/// Where each value of an axis goes on the x axis, and the tick labels when they are
/// categories: numbers (and one-number arrays, `[0.5]`) at their value, booleans at 0 and 1,
/// anything else at 1, 2, … with its text as the label.
fn axis_positions(axis: &Axis) -> (Vec<f64>, Vec<(f64, String)>) {
    let numeric = |v: &toml::Value| match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(x) => Some(*x),
        toml::Value::Boolean(b) => Some(f64::from(u8::from(*b))),
        toml::Value::Array(items) if items.len() == 1 => match &items[0] {
            toml::Value::Integer(i) => Some(*i as f64),
            toml::Value::Float(x) => Some(*x),
            _ => None,
        },
        _ => None,
    };
    let xs: Option<Vec<f64>> = axis.values.iter().map(numeric).collect();
    match xs {
        Some(xs) => (xs, Vec::new()),
        None => {
            let xs: Vec<f64> = (1..=axis.values.len()).map(|i| i as f64).collect();
            let labels = xs
                .iter()
                .zip(&axis.values)
                .map(|(x, v)| (*x, cell_label(&Cell::Text(cell_text(v)))))
                .collect();
            (xs, labels)
        }
    }
}

/// The plot of `measure` against axis `k`.
fn figure(
    axes: &[Axis],
    k: usize,
    rows: &[Row],
    measure: &str,
    prediction: Option<&str>,
) -> Figure {
    let axis = &axes[k];
    let key = axis.key.to_string();
    let (xs, categories) = axis_positions(axis);
    let others: Vec<String> = axes
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != k)
        .map(|(_, a)| a.key.to_string())
        .collect();
    // One series per combination of the other keys' values, in the order rows give them.
    let mut series: Vec<(Vec<Cell>, Vec<&Row>)> = Vec::new();
    for row in rows {
        let id: Vec<Cell> = others
            .iter()
            .map(|o| row.get(o).cloned().unwrap_or(Cell::Empty))
            .collect();
        match series.iter_mut().find(|(i, _)| *i == id) {
            Some((_, members)) => members.push(row),
            None => series.push((id, vec![row])),
        }
    }
    let boolean = rows
        .iter()
        .any(|r| matches!(r.get(measure), Some(Cell::Bool(_))));
    let mut bands = Vec::new();
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    for (s, (id, members)) in series.iter().enumerate() {
        let colour = color(s);
        let label = others
            .iter()
            .zip(id)
            .map(|(o, v)| format!("{o} = {}", cell_label(v)))
            .collect::<Vec<_>>()
            .join(", ");
        let mut band = Vec::new();
        let mut centre = Vec::new();
        let mut predicted = Vec::new();
        for (value, &x) in axis.values.iter().zip(&xs) {
            let here = Cell::of_toml(value);
            let at: Vec<&&Row> = members
                .iter()
                .filter(|r| r.get(&key) == Some(&here))
                .collect();
            let values_of = |column: &str| -> Vec<f64> {
                at.iter()
                    .filter_map(|r| r.get(column).and_then(Cell::as_f64))
                    .filter(|y| y.is_finite())
                    .collect()
            };
            // The line through the runs at one value: the share true, or the median.
            let centre_of = |values: Vec<f64>| {
                if boolean {
                    values.iter().sum::<f64>() / values.len() as f64
                } else {
                    median(values)
                }
            };
            let ys = values_of(measure);
            markers.extend(ys.iter().map(|&y| Marker {
                at: (x, y),
                shape: Shape::Plus,
                color: colour,
            }));
            if !ys.is_empty() {
                let lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                band.push((x, lo, hi));
                centre.push((x, centre_of(ys)));
            }
            if let Some(p) = prediction {
                let ps = values_of(p);
                if !ps.is_empty() {
                    predicted.push((x, centre_of(ps)));
                }
            }
        }
        let centre_name = if boolean { "share true" } else { "median" };
        let named = |what: &str| {
            if label.is_empty() {
                what.to_string()
            } else {
                format!("{label}: {what}")
            }
        };
        // The spread of a true/false measure over seeds is 0…1 wherever they differ: its
        // share says it, a band would only hide the lines.
        if !boolean {
            bands.push(Band {
                label: String::new(),
                color: colour,
                points: band,
            });
        }
        lines.push(Line::solid(named(centre_name), colour, centre));
        if !predicted.is_empty() {
            lines.push(Line::dashed(
                named(prediction.unwrap_or_default()),
                colour,
                predicted,
            ));
        }
    }
    let values: Vec<f64> = markers
        .iter()
        .map(|m| m.at.1)
        .chain(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)))
        .collect();
    let positive = values.iter().all(|v| *v > 0.0);
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
    let seeds = rows
        .iter()
        .filter_map(|r| r.get("seed"))
        .collect::<Vec<_>>();
    let mut distinct: Vec<&Cell> = Vec::new();
    for s in seeds {
        if !distinct.contains(&s) {
            distinct.push(s);
        }
    }
    let spread = if distinct.len() > 1 {
        format!(" (band: smallest to largest of {} seeds)", distinct.len())
    } else {
        String::new()
    };
    Figure::Chart {
        file: format!("{}-vs-{}.png", file_part(measure), file_part(&key)),
        title: format!("{measure} against {key}{spread}"),
        axes: (key, measure.to_string()),
        bands,
        lines,
        markers,
        categories,
        log_y: !boolean && positive && !values.is_empty() && hi > LOG_RATIO * lo,
        y_range: boolean.then_some(SHARE_RANGE),
    }
}

/// A cell in a legend: a text longer than [`LEGEND_TEXT`] characters is cut there, with `…`
/// (a graph set's TOML would fill the plot).
fn cell_label(cell: &Cell) -> String {
    match cell {
        Cell::Empty => "—".into(),
        Cell::Bool(b) => b.to_string(),
        Cell::Integer(i) => i.to_string(),
        Cell::Number(x) => crate::table::number(*x),
        Cell::Text(s) if s.chars().count() > LEGEND_TEXT => {
            let cut: String = s.chars().take(LEGEND_TEXT).collect();
            format!("{cut}…")
        }
        Cell::Text(s) => s.clone(),
    }
}

/// The most characters of a text setting a legend shows.
const LEGEND_TEXT: usize = 26;

/// `name` with everything but letters, digits, `.`, `-` and `_` replaced by `_`.
fn file_part(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;

    fn rows(grid: &Grid, measure: impl Fn(f64, u64) -> f64) -> Vec<Row> {
        grid.points()
            .iter()
            .map(|p| {
                let x = p.settings[0].1.as_float().unwrap_or(0.0);
                let seed = p.seed.unwrap_or(1);
                let mut cells: Vec<(String, Cell)> = p
                    .settings
                    .iter()
                    .map(|(k, v)| (k.to_string(), Cell::of_toml(v)))
                    .collect();
                cells.push(("seed".into(), Cell::Integer(seed as i64)));
                cells.push(("exit".into(), Cell::Integer(0)));
                cells.push(("rate_measured".into(), Cell::Number(measure(x, seed))));
                cells.push(("rate_predicted".into(), Cell::Number(1.0 - x)));
                cells.push(("converged".into(), Cell::Bool(seed != 2)));
                cells.push(("run".into(), Cell::Text("runs/x".into())));
                Row { cells }
            })
            .collect()
    }

    #[test]
    fn each_measure_against_each_key_with_its_band_and_prediction() {
        let axis = Axis::parse("links.dropout=0.0,0.5").unwrap();
        let grid = Grid::new(vec![axis], Some(3)).unwrap();
        let rows = rows(&grid, |x, seed| 1.0 - x + 0.01 * seed as f64);
        let figures = figures(&grid.axes, &rows);
        let files: Vec<&str> = figures.iter().map(Figure::file).collect();
        assert_eq!(
            files,
            [
                "rate_measured-vs-links.dropout.png",
                "converged-vs-links.dropout.png"
            ]
        );
        let Figure::Chart {
            bands,
            lines,
            markers,
            ..
        } = &figures[0]
        else {
            panic!("{:?}", figures[0])
        };
        assert_eq!(bands[0].points, [(0.0, 1.01, 1.03), (0.5, 0.51, 0.53)]);
        assert_eq!(lines[0].points, [(0.0, 1.02), (0.5, 0.52)]);
        assert_eq!(lines[1].points, [(0.0, 1.0), (0.5, 0.5)]);
        assert!(lines[1].dashed && lines[1].label == "rate_predicted");
        assert_eq!(markers.len(), 6);
        let Figure::Chart { lines, .. } = &figures[1] else {
            panic!()
        };
        // Two of three seeds converge at each value.
        assert!((lines[0].points[0].1 - 2.0 / 3.0).abs() < 1e-12);
        let Figure::Chart { bands, .. } = &figures[1] else {
            panic!()
        };
        assert!(bands.is_empty(), "a share has no band");
    }

    #[test]
    fn long_text_settings_are_cut_in_legends_and_ticks() {
        let a = Axis::parse("consensus.gamma=1.0,2.0").unwrap();
        let b = Axis::parse("topology.graphs=[{kind=\"ring\"},{kind=\"line\",bidirectional=true}],[{kind=\"complete\"}]").unwrap();
        let grid = Grid::new(vec![a, b], None).unwrap();
        let figures = figures(&grid.axes, &rows(&grid, |x, _| x));
        let Figure::Chart { lines, .. } = &figures[0] else {
            panic!()
        };
        assert_eq!(
            lines[0].label,
            "topology.graphs = [{ kind = \"ring\" }, { kind…: median"
        );
        let Figure::Chart { categories, .. } = figures
            .iter()
            .find(|f| f.file() == "rate_measured-vs-topology.graphs.png")
            .unwrap()
        else {
            panic!()
        };
        assert_eq!(categories[1].1, "[{ kind = \"complete\" }]");
    }

    #[test]
    fn other_keys_make_one_series_each_and_text_values_are_categories() {
        let a = Axis::parse("consensus.gamma=1.0,2.0").unwrap();
        let b = Axis::parse("topology.kind=ring,line").unwrap();
        let grid = Grid::new(vec![a, b], None).unwrap();
        let rows = rows(&grid, |x, _| x);
        let figures = figures(&grid.axes, &rows);
        let Figure::Chart {
            lines, categories, ..
        } = &figures[0]
        else {
            panic!()
        };
        assert!(categories.is_empty());
        assert_eq!(lines.len(), 4, "a median and a prediction per kind");
        assert!(
            lines[0].label.starts_with("topology.kind = ring"),
            "{}",
            lines[0].label
        );
        let against_kind = figures
            .iter()
            .find(|f| f.file() == "rate_measured-vs-topology.kind.png")
            .unwrap();
        let Figure::Chart { categories, .. } = against_kind else {
            panic!()
        };
        assert_eq!(
            categories,
            &[(1.0, "ring".to_string()), (2.0, "line".to_string())]
        );
    }
}
