//! The grid of a sweep: each `--set KEY=V1,V2,…` is an [`Axis`] (a dotted scenario key and the
//! values it takes, each a TOML value), `--seeds N` adds `run.seed` = 1…N, and the points are
//! the product of the axes, the first `--set` outermost and the seed innermost.
//!
//! Values are TOML values: numbers (`0.2`, `3`, `1e-3`), booleans (`true`), strings (`"ring"`,
//! or a bare word such as `ring`), arrays (`[0.2,0.5]`) and inline tables (`{min=0.1,max=0.3}`).
//! They are separated by the commas outside brackets, braces and quotes, so
//! `topology.switching.dwell=[0.2],[0.2,1.0]` has two values.

use std::fmt;

use crate::SweepError;

/// A dotted key of the scenario file (`links.dropout`, `topology.switching.dwell`): bare TOML
/// keys joined by dots.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key(Vec<String>);

impl Key {
    /// The key that `--seeds` varies.
    pub const SEED: &'static str = "run.seed";

    /// Parses `links.dropout`: one or more bare keys (letters, digits, `_`, `-`) joined by dots.
    ///
    /// ```
    /// let key = sweep::Key::parse("links.dropout").unwrap();
    /// assert_eq!(key.segments(), ["links", "dropout"]);
    /// assert!(sweep::Key::parse("links..dropout").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bare = |s: &str| {
            !s.is_empty()
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        };
        let segments: Vec<String> = text.split('.').map(str::to_string).collect();
        if segments.iter().all(|s| bare(s)) {
            Ok(Self(segments))
        } else {
            Err(SweepError::BadKey {
                key: text.to_string(),
            })
        }
    }

    /// Its parts, outermost first.
    pub fn segments(&self) -> &[String] {
        &self.0
    }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0.join("."))
    }
}

/// One `--set KEY=V1,V2,…`.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The key.
    pub key: Key,
    /// Its values, in the order given.
    pub values: Vec<toml::Value>,
}

impl Axis {
    /// Parses `KEY=V1,V2,…` (module doc). A key given twice, an empty value or one that is
    /// not a TOML value is refused, naming it.
    ///
    /// ```
    /// let axis = sweep::Axis::parse("topology.switching.dwell=[0.2],[0.5,1.0]").unwrap();
    /// assert_eq!(axis.values.len(), 2);
    /// assert_eq!(axis.values[1], toml::Value::Array(vec![0.5.into(), 1.0.into()]));
    /// ```
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let Some((key, values)) = text.split_once('=') else {
            return Err(SweepError::NoValues {
                set: text.to_string(),
            });
        };
        let key = Key::parse(key.trim())?;
        let mut parsed = Vec::new();
        for piece in split_values(values) {
            let value = value(piece.trim()).ok_or_else(|| SweepError::BadValue {
                key: key.to_string(),
                value: piece.trim().to_string(),
            })?;
            if parsed.contains(&value) {
                return Err(SweepError::RepeatedValue {
                    key: key.to_string(),
                    value: cell_text(&value),
                });
            }
            parsed.push(value);
        }
        Ok(Self {
            key,
            values: parsed,
        })
    }
}

/// The pieces of `V1,V2,…` between the commas outside brackets, braces and quotes.
fn split_values(text: &str) -> Vec<&str> {
    let mut pieces = Vec::new();
    let (mut depth, mut quote, mut escaped, mut start) = (0i32, None, false, 0);
    for (i, c) in text.char_indices() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None => match c {
                '"' | '\'' => quote = Some(c),
                '[' | '{' => depth += 1,
                ']' | '}' => depth -= 1,
                ',' if depth == 0 => {
                    pieces.push(&text[start..i]);
                    start = i + 1;
                }
                _ => {}
            },
        }
    }
    pieces.push(&text[start..]);
    pieces
}

/// A TOML value, or a bare word (letters, digits, `_`, `-`, `.`, `/`, `+`, `:`) as a string;
/// `None` for anything else.
fn value(text: &str) -> Option<toml::Value> {
    if text.is_empty() {
        return None;
    }
    if let Ok(mut table) = toml::from_str::<toml::Table>(&format!("v = {text}"))
        && let Some(v) = table.remove("v")
    {
        return Some(v);
    }
    let bare = text
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "_-./+:".contains(c));
    bare.then(|| toml::Value::String(text.to_string()))
}

/// A value as a cell of `points.csv` shows it: numbers in their shortest form, strings
/// without quotes, booleans `true`/`false`, arrays and tables as compact TOML.
///
/// ```
/// use toml::Value;
/// assert_eq!(sweep::grid::cell_text(&Value::Float(0.2)), "0.2");
/// assert_eq!(sweep::grid::cell_text(&Value::String("ring".into())), "ring");
/// assert_eq!(sweep::grid::cell_text(&Value::Array(vec![0.5.into(), 1.into()])), "[0.5, 1]");
/// ```
pub fn cell_text(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(x) => crate::table::number(*x),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::Datetime(d) => d.to_string(),
        toml::Value::Array(items) => {
            let items: Vec<String> = items.iter().map(inline).collect();
            format!("[{}]", items.join(", "))
        }
        toml::Value::Table(_) => inline(value),
    }
}

/// A value inside an array or table, as TOML writes it inline.
fn inline(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => toml::Value::String(s.clone()).to_string(),
        toml::Value::Table(t) => {
            let entries: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{k} = {}", inline(v)))
                .collect();
            format!("{{ {} }}", entries.join(", "))
        }
        other => cell_text(other),
    }
}

/// The most points a grid may have: each is a run folder.
pub const MAX_POINTS: usize = 100_000;

/// The grid: the axes and the seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// One per `--set`, in order.
    pub axes: Vec<Axis>,
    /// `--seeds N`: `run.seed` takes 1…N.
    pub seeds: Option<u64>,
}

/// One point of the grid: a value for every axis, and its seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Each axis's key and its value here, in axis order.
    pub settings: Vec<(Key, toml::Value)>,
    /// `run.seed` here, when `--seeds` is given.
    pub seed: Option<u64>,
}

impl Grid {
    /// The grid of `axes` and `seeds`: refused when it has nothing to vary, when a key is
    /// given twice, when `run.seed` is both set and varied by `--seeds`, or when it has more
    /// than [`MAX_POINTS`] points.
    pub fn new(axes: Vec<Axis>, seeds: Option<u64>) -> Result<Self, SweepError> {
        if axes.is_empty() && seeds.is_none() {
            return Err(SweepError::NothingToVary);
        }
        if seeds == Some(0) {
            return Err(SweepError::NoSeeds);
        }
        for (i, axis) in axes.iter().enumerate() {
            if axis.values.is_empty() {
                return Err(SweepError::NoValues {
                    set: axis.key.to_string(),
                });
            }
            if axes[..i].iter().any(|a| a.key == axis.key) {
                return Err(SweepError::RepeatedKey {
                    key: axis.key.to_string(),
                });
            }
            if seeds.is_some() && axis.key.to_string() == Key::SEED {
                return Err(SweepError::SeedTwice);
            }
        }
        let points = axes
            .iter()
            .map(|a| a.values.len() as u64)
            .chain(seeds)
            .try_fold(1u64, u64::checked_mul)
            .filter(|&n| n <= MAX_POINTS as u64);
        if points.is_none() {
            return Err(SweepError::TooManyPoints);
        }
        Ok(Self { axes, seeds })
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product::<usize>() * self.seed_count()
    }

    /// Whether the grid has no points (never, once built by [`Grid::new`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn seed_count(&self) -> usize {
        self.seeds.map_or(1, |n| n as usize)
    }

    /// Every point: the first axis outermost, the seed innermost.
    ///
    /// ```
    /// let a = sweep::Axis::parse("links.dropout=0,0.5").unwrap();
    /// let b = sweep::Axis::parse("consensus.gamma=1,2,3").unwrap();
    /// let grid = sweep::Grid::new(vec![a, b], Some(2)).unwrap();
    /// let points = grid.points();
    /// assert_eq!(points.len(), 12);
    /// assert_eq!((points[0].seed, points[1].seed), (Some(1), Some(2)));
    /// assert_eq!(points[2].settings[1].1, toml::Value::Integer(2));
    /// ```
    pub fn points(&self) -> Vec<Point> {
        let mut points = vec![Vec::new()];
        for axis in &self.axes {
            points = points
                .into_iter()
                .flat_map(|settings: Vec<(Key, toml::Value)>| {
                    axis.values.iter().map(move |v| {
                        let mut next = settings.clone();
                        next.push((axis.key.clone(), v.clone()));
                        next
                    })
                })
                .collect();
        }
        let seeds: Vec<Option<u64>> = match self.seeds {
            Some(n) => (1..=n).map(Some).collect(),
            None => vec![None],
        };
        points
            .into_iter()
            .flat_map(|settings| {
                seeds.iter().map(move |&seed| Point {
                    settings: settings.clone(),
                    seed,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use toml::Value;

    #[test]
    fn values_are_toml_values_or_bare_words() {
        let axis = Axis::parse("consensus.scheme=continuous,\"discrete\"").unwrap();
        assert_eq!(
            axis.values,
            [Value::from("continuous"), Value::from("discrete")]
        );
        let axis = Axis::parse("links.dropout= 0 , 0.25,1e-3").unwrap();
        assert_eq!(
            axis.values,
            [Value::Integer(0), Value::Float(0.25), Value::Float(1e-3)]
        );
        let axis = Axis::parse("run.states=true,false").unwrap();
        assert_eq!(axis.values, [Value::Boolean(true), Value::Boolean(false)]);
    }

    #[test]
    fn commas_inside_brackets_braces_and_quotes_do_not_split() {
        let axis =
            Axis::parse("links.delay={min=0.1,max=0.3},0.2,\"a,b\",'c,d',[[1,2],[3]]").unwrap();
        assert_eq!(axis.values.len(), 5);
        assert_eq!(axis.values[2], Value::from("a,b"));
        assert_eq!(axis.values[3], Value::from("c,d"));
        let Value::Table(t) = &axis.values[0] else {
            panic!("{:?}", axis.values[0])
        };
        assert_eq!(t["max"], Value::Float(0.3));
        assert_eq!(cell_text(&axis.values[0]), "{ min = 0.1, max = 0.3 }");
        assert_eq!(cell_text(&axis.values[4]), "[[1, 2], [3]]");
    }

    #[test]
    fn bad_sets_are_refused_naming_what_is_wrong() {
        for (text, part) in [
            ("links.dropout", "KEY=V1,V2"),
            ("links..dropout=1", "links..dropout"),
            ("links.dropout=0,,1", "links.dropout"),
            ("links.dropout=[0,1", "[0,1"),
            ("links.dropout=0,0", "0 twice"),
            ("links.dr$opout=1", "links.dr$opout"),
        ] {
            let message = Axis::parse(text).unwrap_err().to_string();
            assert!(message.contains(part), "{text}: {message}");
        }
    }

    #[test]
    fn the_grid_refuses_a_key_twice_and_the_seed_set_and_varied() {
        let a = || Axis::parse("links.dropout=0,1").unwrap();
        assert!(matches!(
            Grid::new(vec![a(), a()], None),
            Err(SweepError::RepeatedKey { .. })
        ));
        let seed = Axis::parse("run.seed=1,2").unwrap();
        assert!(matches!(
            Grid::new(vec![seed.clone()], Some(3)),
            Err(SweepError::SeedTwice)
        ));
        assert_eq!(Grid::new(vec![seed], None).unwrap().len(), 2);
        assert!(matches!(
            Grid::new(Vec::new(), None),
            Err(SweepError::NothingToVary)
        ));
        assert_eq!(Grid::new(Vec::new(), Some(4)).unwrap().points().len(), 4);
        assert!(matches!(
            Grid::new(vec![a()], Some(u64::MAX)),
            Err(SweepError::TooManyPoints)
        ));
        assert_eq!(
            Grid::new(vec![a()], Some(MAX_POINTS as u64 / 2))
                .unwrap()
                .len(),
            MAX_POINTS
        );
    }
}
