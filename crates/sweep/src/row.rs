//! One row of `points.csv`: a point's settings, its seed, its exit code and the measures of
//! its run, all read from the run folder's `summary.json` — for a point that ran just now and
//! for one that ran before alike, so the two can never disagree.

use serde_json::Value;

use crate::grid::Point;

/// One typed cell of `points.csv`.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Nothing measured: an empty cell (`null` in `sweep.json`).
    Empty,
    /// `true` or `false`.
    Bool(bool),
    /// A whole number.
    Integer(i64),
    /// A number.
    Number(f64),
    /// Text (a setting that is a string, an array or a table).
    Text(String),
}

impl Cell {
    /// The cell of a TOML value (a setting).
    pub fn of_toml(value: &toml::Value) -> Self {
        match value {
            toml::Value::Integer(i) => Cell::Integer(*i),
            toml::Value::Float(x) => Cell::Number(*x),
            toml::Value::Boolean(b) => Cell::Bool(*b),
            other => Cell::Text(crate::grid::cell_text(other)),
        }
    }

    /// The cell of a JSON value (a measure): null is empty, numbers keep whether they are
    /// whole.
    pub fn of_json(value: &Value) -> Self {
        match value {
            Value::Null => Cell::Empty,
            Value::Bool(b) => Cell::Bool(*b),
            Value::Number(n) => match n.as_i64() {
                Some(i) => Cell::Integer(i),
                None => n.as_f64().map_or(Cell::Empty, Cell::Number),
            },
            Value::String(s) => Cell::Text(s.clone()),
            other => Cell::Text(other.to_string()),
        }
    }

    /// The cell as a number, for plots: booleans are 0 or 1.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Cell::Bool(b) => Some(f64::from(u8::from(*b))),
            Cell::Integer(i) => Some(*i as f64),
            Cell::Number(x) => Some(*x),
            Cell::Empty | Cell::Text(_) => None,
        }
    }

    /// The cell in JSON.
    pub fn to_json(&self) -> Value {
        match self {
            Cell::Empty => Value::Null,
            Cell::Bool(b) => Value::Bool(*b),
            Cell::Integer(i) => Value::from(*i),
            Cell::Number(x) => serde_json::Number::from_f64(*x).map_or(Value::Null, Value::Number),
            Cell::Text(s) => Value::String(s.clone()),
        }
    }
}

/// The exit code `flotilla simulate` or `launch` gives a run whose folder holds `summary`:
/// 3 when the run did not reach its end, 1 when an `[expect]` check failed, 0 otherwise.
pub fn exit_code(summary: &Value) -> i64 {
    if summary["complete"] == Value::Bool(false) {
        3
    } else if summary["expect"]["passed"] == Value::Bool(true) {
        0
    } else {
        1
    }
}

/// A row: named cells, in column order.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// `(column, cell)`.
    pub cells: Vec<(String, Cell)>,
}

impl Row {
    /// The row of `point` whose run folder is `run` (relative to the sweep's folder): its
    /// settings (one column per key, named by it), `seed`, `exit`, the law's measures (the
    /// summary's `measures` block, in its order), then `late_percent` (launched runs: the share
    /// of updates late or missed, in %), `messages_dropped` and `run`. `summary` is `None`
    /// when the point's run left no summary (it failed before writing one, with `exit`).
    pub fn new(point: &Point, seed: u64, summary: Option<&Value>, exit: i64, run: &str) -> Self {
        let mut cells: Vec<(String, Cell)> = point
            .settings
            .iter()
            .map(|(k, v)| (k.to_string(), Cell::of_toml(v)))
            .collect();
        cells.push(("seed".into(), Cell::Integer(seed as i64)));
        let exit = summary.map_or(exit, exit_code);
        cells.push(("exit".into(), Cell::Integer(exit)));
        if let Some(Value::Object(measures)) = summary.map(|s| &s[laws::MEASURES_BLOCK]) {
            cells.extend(
                measures
                    .iter()
                    .map(|(name, v)| (name.clone(), Cell::of_json(v))),
            );
        }
        let late = summary
            .and_then(|s| s["timing"]["late_or_missed_share"].as_f64())
            .map_or(Cell::Empty, |share| Cell::Number(100.0 * share));
        cells.push(("late_percent".into(), late));
        let dropped = summary.map_or(Cell::Empty, |s| Cell::of_json(&s["messages"]["dropped"]));
        cells.push(("messages_dropped".into(), dropped));
        cells.push(("run".into(), Cell::Text(run.to_string())));
        Self { cells }
    }

    /// The cell of `column`, if the row has it.
    pub fn get(&self, column: &str) -> Option<&Cell> {
        self.cells.iter().find(|(c, _)| c == column).map(|(_, v)| v)
    }
}

/// The columns of `rows`: every column of any row, in the order they first appear (rows of
/// one sweep share them, but a point that left no summary has no measures).
pub fn columns(rows: &[Row]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    // Measures are inserted before the run-level columns that every row ends with.
    for row in rows {
        let mut at = 0;
        for (name, _) in &row.cells {
            match out.iter().position(|c| c == name) {
                Some(k) => at = k + 1,
                None => {
                    out.insert(at, name.clone());
                    at += 1;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Axis, Grid};

    fn point() -> Point {
        let axis = Axis::parse("links.dropout=0.2").unwrap();
        Grid::new(vec![axis], Some(1)).unwrap().points().remove(0)
    }

    #[test]
    fn a_row_reads_the_measures_block_and_the_run_level_numbers() {
        let summary = serde_json::json!({
            "complete": true,
            "expect": { "passed": false },
            "measures": { "converged": true, "time_to_1e-3": null, "rate_measured": 0.25, "patterns_completed": 2 },
            "timing": { "late_or_missed_share": 0.015 },
            "messages": { "dropped": 17 },
        });
        let row = Row::new(&point(), 1, Some(&summary), 0, "runs/x");
        let names: Vec<&str> = row.cells.iter().map(|(c, _)| c.as_str()).collect();
        assert_eq!(
            names,
            [
                "links.dropout",
                "seed",
                "exit",
                "converged",
                "time_to_1e-3",
                "rate_measured",
                "patterns_completed",
                "late_percent",
                "messages_dropped",
                "run"
            ]
        );
        assert_eq!(row.get("exit"), Some(&Cell::Integer(1)));
        assert_eq!(row.get("time_to_1e-3"), Some(&Cell::Empty));
        assert_eq!(row.get("patterns_completed"), Some(&Cell::Integer(2)));
        assert_eq!(row.get("late_percent"), Some(&Cell::Number(1.5)));
        assert_eq!(row.get("links.dropout"), Some(&Cell::Number(0.2)));
    }

    #[test]
    fn a_run_without_summary_keeps_its_exit_and_the_columns_of_the_others() {
        let summary = serde_json::json!({
            "complete": false, "expect": { "passed": true },
            "measures": { "converged": false }, "messages": { "dropped": 0 },
        });
        let ran = Row::new(&point(), 1, Some(&summary), 0, "runs/a");
        assert_eq!(ran.get("exit"), Some(&Cell::Integer(3)));
        let failed = Row::new(&point(), 1, None, 2, "runs/b");
        assert_eq!(failed.get("exit"), Some(&Cell::Integer(2)));
        assert_eq!(failed.get("converged"), None);
        let columns = columns(&[failed, ran]);
        assert_eq!(columns[3], "converged");
        assert_eq!(columns.last().map(String::as_str), Some("run"));
    }
}
