//! `points.csv` and `sweep.json`: the rows as typed text — numbers in the shortest form that
//! reads back to the same `f64`, `true`/`false`, an empty cell for nothing measured, no units
//! in cells (units are in the column names) — so that pandas and polars read the columns with
//! their types as they are.

use serde::Serialize;
use serde_json::Value;

use crate::row::{Cell, Row, columns};

/// A number as `points.csv` writes it: the shortest text that reads back to the same `f64`,
/// with an exponent for very small and very large magnitudes (`0.2`, `1.0`, `1e-7`); `inf`,
/// `-inf` and `NaN` as pandas and polars read them.
///
/// ```
/// assert_eq!(sweep::table::number(0.2), "0.2");
/// assert_eq!(sweep::table::number(2.0), "2.0");
/// assert_eq!(sweep::table::number(1.5e-9), "1.5e-9");
/// ```
pub fn number(x: f64) -> String {
    format!("{x:?}")
}

/// The text of one cell.
fn text(cell: &Cell) -> String {
    match cell {
        Cell::Empty => String::new(),
        Cell::Bool(b) => b.to_string(),
        Cell::Integer(i) => i.to_string(),
        Cell::Number(x) => number(*x),
        Cell::Text(s) => s.clone(),
    }
}

/// `points.csv`: a header of [`columns`], then one line per row (a row without a column has
/// an empty cell there).
pub fn csv(rows: &[Row]) -> Result<String, csv::Error> {
    let columns = columns(rows);
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(&columns)?;
    for row in rows {
        out.write_record(
            columns
                .iter()
                .map(|c| row.get(c).map_or(String::new(), text)),
        )?;
    }
    let bytes = out.into_inner().map_err(|e| e.into_error())?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// What `sweep.json` holds besides the rows.
#[derive(Debug, Clone, Serialize)]
pub struct About {
    /// The command line, one word per element.
    pub command: Vec<String>,
    /// The version of flotilla that ran the sweep.
    pub flotilla_version: String,
    /// The git commit it was built from, when the build knew it.
    pub git_commit: Option<String>,
    /// The base scenario file.
    pub scenario: String,
    /// "simulate" or "launch".
    pub mode: &'static str,
    /// The swept keys, in `--set` order.
    pub keys: Vec<String>,
    /// `--seeds N`, if given.
    pub seeds: Option<u64>,
}

/// `sweep.json`: [`About`], the columns and the rows as objects (null for an empty cell).
pub fn json(about: &About, rows: &[Row]) -> Value {
    let columns = columns(rows);
    let rows: Vec<Value> = rows
        .iter()
        .map(|row| {
            let object: serde_json::Map<String, Value> = columns
                .iter()
                .map(|c| (c.clone(), row.get(c).map_or(Value::Null, Cell::to_json)))
                .collect();
            Value::Object(object)
        })
        .collect();
    let mut value = serde_json::to_value(about).unwrap_or_else(|e| {
        // Invariant: `About` is strings, numbers and lists.
        unreachable!("sweep.json does not serialize: {e}")
    });
    if let Value::Object(object) = &mut value {
        object.insert(
            "columns".into(),
            Value::Array(columns.into_iter().map(Value::String).collect()),
        );
        object.insert("rows".into(), Value::Array(rows));
    }
    value
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn row(cells: Vec<(&str, Cell)>) -> Row {
        Row {
            cells: cells.into_iter().map(|(c, v)| (c.to_string(), v)).collect(),
        }
    }

    #[test]
    fn cells_are_typed_and_missing_ones_empty() {
        let rows = [
            row(vec![
                ("topology.switching.dwell", Cell::Text("[0.2, 1.0]".into())),
                ("seed", Cell::Integer(1)),
                ("converged", Cell::Bool(true)),
                ("time_to_1e-3", Cell::Empty),
                ("rate_measured", Cell::Number(2.5e-7)),
            ]),
            row(vec![
                ("topology.switching.dwell", Cell::Text("[5.0]".into())),
                ("seed", Cell::Integer(2)),
            ]),
        ];
        let text = csv(&rows).unwrap();
        assert_eq!(
            text,
            "topology.switching.dwell,seed,converged,time_to_1e-3,rate_measured\n\
             \"[0.2, 1.0]\",1,true,,2.5e-7\n\
             [5.0],2,,,\n"
        );
        let about = About {
            command: vec!["flotilla".into(), "sweep".into()],
            flotilla_version: "0.1.0".into(),
            git_commit: None,
            scenario: "s.toml".into(),
            mode: "simulate",
            keys: vec!["topology.switching.dwell".into()],
            seeds: Some(2),
        };
        let json = json(&about, &rows);
        assert_eq!(json["rows"][1]["converged"], Value::Null);
        assert_eq!(json["rows"][0]["converged"], Value::Bool(true));
        assert_eq!(json["columns"][3], "time_to_1e-3");
        assert_eq!(json["git_commit"], Value::Null);
    }

    proptest! {
        #[test]
        fn numbers_read_back_to_themselves(x in proptest::num::f64::ANY) {
            let back: f64 = number(x).parse().unwrap();
            prop_assert!(back == x || (back.is_nan() && x.is_nan()));
        }
    }
}
