//! Scenario errors that point at a place in the file: `file:line:column: message`.
//!
//! A value that breaks a rule is an [`Invalid`]: what is wrong with it, without its key. The
//! [`Source`] names the key from the value's place in the document and adds what the key
//! means (the first sentence of its doc comment, from the scenario's JSON Schema,
//! [`crate::schema`]), so every such message reads `key = value problem: expected …`.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};

/// Why a scenario file was rejected, and where.
///
/// Displays as `path.toml:12:11: dropout = 1.5 is outside [0, 1]: expected a probability`.
/// `line` and `column` are 1-based; the column counts characters, not bytes.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{column}: {message}")]
pub struct ScenarioError {
    /// The file name given to [`crate::Scenario::from_toml_str`].
    pub file: String,
    /// 1-based line of the offending key or value.
    pub line: usize,
    /// 1-based column (in characters) of the offending key or value.
    pub column: usize,
    /// What was wrong and what was expected.
    pub message: String,
}

/// The text being parsed and its name: turns byte spans into [`ScenarioError`]s.
#[derive(Clone, Copy)]
pub struct Source<'a> {
    file: &'a str,
    /// The folder that relative paths in the file are relative to (the file's own).
    dir: &'a Path,
    text: &'a str,
    /// The JSON Schema of the file's keys, where their meanings are read from.
    schema: fn() -> serde_json::Value,
}

impl std::fmt::Debug for Source<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Source")
            .field("file", &self.file)
            .finish_non_exhaustive()
    }
}

impl<'a> Source<'a> {
    /// A source named `file` with contents `text`, whose keys `schema` describes; relative
    /// paths in it are relative to `file`'s folder.
    pub(crate) fn new(file: &'a str, text: &'a str, schema: fn() -> serde_json::Value) -> Self {
        let dir = Path::new(file).parent().unwrap_or(Path::new(""));
        Self {
            file,
            dir,
            text,
            schema,
        }
    }

    /// The same source, with relative paths relative to `dir`.
    pub(crate) fn in_dir(self, dir: &'a Path) -> Self {
        Self { dir, ..self }
    }

    /// `path` as written in the file, read against the file's folder (an absolute path stays
    /// as it is): a pure join, nothing is looked up.
    pub fn path(&self, path: &str) -> PathBuf {
        self.dir.join(path)
    }

    /// What the key at the dotted `path` means, phrased to follow "expected".
    fn meaning(&self, path: &str) -> Option<String> {
        crate::meaning::meaning(&(self.schema)(), path)
    }

    /// The 1-based (line, column) of byte offset `offset`, clamped to the text.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |k| k + 1);
        let column = before[line_start..].chars().count() + 1;
        (line, column)
    }

    /// An error at the start of `span`.
    pub fn error(&self, span: Range<usize>, message: impl Into<String>) -> ScenarioError {
        let (line, column) = self.line_column(span.start);
        ScenarioError {
            file: self.file.to_string(),
            line,
            column,
            message: message.into(),
        }
    }

    /// The error for a TOML syntax or schema error reported by the `toml` crate, with its
    /// message reworded for people who write scenario files; a value refused by its type
    /// ([`crate::value`]) is completed like [`Source::invalid`].
    pub fn toml_error(&self, e: &toml::de::Error) -> ScenarioError {
        let span = e.span().unwrap_or(0..0);
        if let Some(invalid) = Invalid::decode(e.message()) {
            return self.invalid(span, &invalid);
        }
        if let Some(key) = missing_key(e.message()) {
            return self.missing(span, key);
        }
        self.error(span, reword(e.message()))
    }

    /// The error for a required `key` missing from the table at `span`: `missing key `k` in
    /// [table]: give …` (or `missing table [table.k]` when it is a table), with what it means.
    fn missing(&self, span: Range<usize>, key: &str) -> ScenarioError {
        let place = Place::of(self.text, &span);
        let table = place.keys();
        let path = if table.is_empty() {
            key.to_string()
        } else {
            format!("{table}.{key}")
        };
        let schema = (self.schema)();
        let mut m = if crate::meaning::is_table(&schema, &path) {
            format!("missing table [{path}]")
        } else if table.is_empty() {
            format!("missing key `{key}`")
        } else {
            format!("missing key `{key}` in [{table}]")
        };
        if let Some(meaning) = crate::meaning::meaning(&schema, &path) {
            m.push_str(&format!(": give {meaning}"));
        }
        self.error(span, m)
    }

    /// The error for the value at `span`: `key = value problem: expected …`, the key found
    /// from where the value is in the document.
    pub fn invalid(&self, span: Range<usize>, invalid: &Invalid) -> ScenarioError {
        let place = Place::of(self.text, &span);
        let mut m = invalid.name.clone().unwrap_or_else(|| place.label());
        if let Some(shown) = &invalid.shown {
            m.push_str(" = ");
            m.push_str(shown);
        }
        if !invalid.problem.is_empty() {
            m.push(' ');
            m.push_str(&invalid.problem);
        }
        let meaning = self.meaning(&place.keys());
        match (&invalid.expected, meaning.as_deref()) {
            (Expected::Nothing, _) => {}
            (Expected::Meaning(_), Some(meaning)) => m.push_str(&format!(": expected {meaning}")),
            (Expected::Meaning(fallback), None) if !fallback.is_empty() => {
                m.push_str(&format!(": expected {fallback}"));
            }
            (Expected::Meaning(_), None) => {}
            (Expected::Count(n), Some(meaning)) => {
                m.push_str(&format!(": expected {n}, {meaning}"))
            }
            (Expected::Count(n), None) => m.push_str(&format!(": expected {n}")),
        }
        self.error(span, m)
    }
}

/// A value that breaks a rule: what is wrong with it, to be completed with its key by
/// [`Source::invalid`]. Travels through serde (whose errors are text) as its `Display`.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    /// A name that replaces the key (`edge weight` for the third entry of an edge).
    name: Option<String>,
    /// The value as it reads in the message, after `key = `; none for a problem of shape.
    shown: Option<String>,
    /// What is wrong: `must be > 0`, `has 2 entries`.
    problem: String,
    /// What follows `: expected`.
    expected: Expected,
}

/// What an [`Invalid`]'s message says was expected.
#[derive(Debug, Clone, PartialEq)]
enum Expected {
    /// Nothing: the problem says it all.
    Nothing,
    /// What the key means, or else this text (if not empty).
    Meaning(String),
    /// This many entries, then what the key means.
    Count(usize),
}

/// Starts an [`Invalid`] in its `Display` form, and separates its parts.
const MARK: char = '\u{1e}';
const SEPARATOR: char = '\u{1f}';

impl Invalid {
    /// `key = {shown} {problem}`.
    pub fn value(shown: impl fmt::Display, problem: impl Into<String>) -> Self {
        Self {
            name: None,
            shown: Some(shown.to_string()),
            problem: problem.into(),
            expected: Expected::Nothing,
        }
    }

    /// `key {problem}`: the value has the wrong shape.
    pub fn shape(problem: impl Into<String>) -> Self {
        Self {
            shown: None,
            ..Self::value("", problem)
        }
    }

    /// Followed by `: expected` what the key means, or else `fallback`.
    pub fn expecting(self, fallback: &str) -> Self {
        Self {
            expected: Expected::Meaning(fallback.to_string()),
            ..self
        }
    }

    /// Followed by `: expected {n}` and what the key means.
    pub fn counting(self, n: usize) -> Self {
        Self {
            expected: Expected::Count(n),
            ..self
        }
    }

    /// Named `name` instead of by its key.
    pub fn named(self, name: &'static str) -> Self {
        Self {
            name: Some(name.to_string()),
            ..self
        }
    }

    /// The [`Invalid`] whose `Display` is `message`, if it is one.
    fn decode(message: &str) -> Option<Invalid> {
        let rest = message.strip_prefix(MARK)?;
        let parts: Vec<&str> = rest.split(SEPARATOR).collect();
        let [name, shown, problem, expected] = parts.as_slice() else {
            return None;
        };
        let name = (!name.is_empty()).then(|| name.to_string());
        let expected = match expected.split_at_checked(1)? {
            ("N", _) => Expected::Nothing,
            ("M", text) => Expected::Meaning(text.to_string()),
            ("C", n) => Expected::Count(n.parse().ok()?),
            _ => return None,
        };
        Some(Invalid {
            name,
            shown: shown.strip_prefix('=').map(str::to_string),
            problem: problem.to_string(),
            expected,
        })
    }
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let shown = self
            .shown
            .as_ref()
            .map_or(String::new(), |s| format!("={s}"));
        let expected = match &self.expected {
            Expected::Nothing => "N".to_string(),
            Expected::Meaning(text) => format!("M{text}"),
            Expected::Count(n) => format!("C{n}"),
        };
        let name = self.name.as_deref().unwrap_or_default();
        let problem = &self.problem;
        write!(
            f,
            "{MARK}{name}{SEPARATOR}{shown}{SEPARATOR}{problem}{SEPARATOR}{expected}"
        )
    }
}

/// Where a value is in the document: the keys and list positions (0-based) leading to it,
/// and whether the value is itself a list.
#[derive(Debug, Clone, Default, PartialEq)]
struct Place {
    steps: Vec<Step>,
    is_list: bool,
}

#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

impl Place {
    /// The place of the value whose span is `span` (empty when the text does not parse or no
    /// value has that span).
    fn of(text: &str, span: &Range<usize>) -> Place {
        let mut found = Place::default();
        match DeTable::parse(text) {
            Ok(root) if find_in_table(root.get_ref(), span, &mut found) => found,
            _ => Place::default(),
        }
    }

    /// The key as messages name it: the nearest key, with its 1-based list positions when
    /// the value sits in a list of lists (`adjacency[2][1]`, `initial_errors[2]`); an entry of
    /// a flat list is named by its key alone (the column points at it).
    fn label(&self) -> String {
        let Some(at) = self.steps.iter().rposition(|s| matches!(s, Step::Key(_))) else {
            return "the value".to_string();
        };
        let Step::Key(key) = &self.steps[at] else {
            return "the value".to_string();
        };
        let positions: Vec<usize> = self.steps[at + 1..]
            .iter()
            .filter_map(|s| match s {
                Step::Index(i) => Some(*i),
                Step::Key(_) => None,
            })
            .collect();
        if positions.len() >= 2 || (positions.len() == 1 && self.is_list) {
            let mut label = key.clone();
            for i in positions {
                label.push_str(&format!("[{}]", i + 1));
            }
            label
        } else {
            key.clone()
        }
    }

    /// The keys alone, dotted: `links.override.noise`.
    fn keys(&self) -> String {
        let keys: Vec<&str> = self
            .steps
            .iter()
            .filter_map(|s| match s {
                Step::Key(k) => Some(k.as_str()),
                Step::Index(_) => None,
            })
            .collect();
        keys.join(".")
    }
}

/// Depth-first search for the value with exactly `span`, recording the steps to it.
fn find_in_table(table: &DeTable, span: &Range<usize>, place: &mut Place) -> bool {
    for (key, value) in table.iter() {
        place.steps.push(Step::Key(key.get_ref().to_string()));
        if found(value, span, place) {
            return true;
        }
        place.steps.pop();
    }
    false
}

/// Whether `value` is the value at `span` or holds it.
fn found(value: &toml::Spanned<DeValue>, span: &Range<usize>, place: &mut Place) -> bool {
    if value.span() == *span {
        place.is_list = matches!(value.get_ref(), DeValue::Array(_));
        return true;
    }
    match value.get_ref() {
        DeValue::Table(t) => find_in_table(t, span, place),
        DeValue::Array(items) => items.iter().enumerate().any(|(i, item)| {
            place.steps.push(Step::Index(i));
            let here = found(item, span, place);
            if !here {
                place.steps.pop();
            }
            here
        }),
        _ => false,
    }
}

/// The key of serde's "missing field `key`" message.
fn missing_key(message: &str) -> Option<&str> {
    message.strip_prefix("missing field `")?.strip_suffix('`')
}

/// Rewords serde's messages into the vocabulary of a TOML file (keys, numbers, lists).
fn reword(message: &str) -> String {
    let mut m = message.trim_end().to_string();
    if let Some(rest) = m.strip_prefix("unknown field ") {
        m = if let Some((key, allowed)) = rest.split_once(", expected one of ") {
            format!("unknown key {key}: the keys allowed here are {allowed}")
        } else if let Some((key, allowed)) = rest.split_once(", expected ") {
            if allowed.contains(" or ") {
                format!("unknown key {key}: the keys allowed here are {allowed}")
            } else {
                format!("unknown key {key}: the only key allowed here is {allowed}")
            }
        } else if let Some((key, _)) = rest.split_once(", there are no fields") {
            format!("unknown key {key}: no keys are allowed here")
        } else {
            format!("unknown key {rest}")
        };
    } else if let Some(rest) = m.strip_prefix("missing field ") {
        m = format!("missing key {rest}: it is required here");
    } else if let Some(rest) = m.strip_prefix("unknown variant ") {
        m = format!("unknown value {rest}");
    }
    for (from, to) in [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a whole number ≥ 0"),
        ("expected i64", "expected a whole number"),
        ("expected usize", "expected a whole number ≥ 0"),
        ("expected a string", "expected a quoted string"),
        ("expected a sequence", "expected a list [ … ]"),
        ("floating point", "number"),
        (
            "duplicate key",
            "this key is given twice; give each key once",
        ),
    ] {
        m = m.replace(from, to);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The meanings the tests look up, in the shape of a scenario's schema.
    fn schema() -> serde_json::Value {
        let doc = |d: &str| serde_json::json!({ "description": d });
        serde_json::json!({
            "properties": {
                "run": { "properties": { "dt": doc("The seconds of simulated time per tick.") } },
                "topology": { "properties": {
                    "adjacency": doc("A weight σ_ij (0 = no link): the adjacency matrix."),
                    "switching": { "properties": { "dwell": doc("A dwell time in seconds.") } }
                } },
                "uavs": { "properties": { "initial_errors": doc("The error coordinates (x_e, y_e, ψ_e) of each UAV at t = 0.") } }
            }
        })
    }

    #[test]
    fn offsets_map_to_one_based_lines_and_character_columns() {
        let text = "a = 1\nσ = 2.5\n\nlast";
        let s = Source::new("f.toml", text, schema);
        assert_eq!(s.line_column(0), (1, 1));
        assert_eq!(s.line_column(4), (1, 5));
        assert_eq!(s.line_column(6), (2, 1));
        // 'σ' is two bytes: the '=' after it is the third character of line 2.
        assert_eq!(s.line_column(9), (2, 3));
        assert_eq!(s.line_column(text.len()), (4, 5));
        assert_eq!(s.line_column(10_000), (4, 5));
    }

    #[test]
    fn errors_display_as_file_line_column_message() {
        let s = Source::new("dir/x.toml", "[links]\ndropout = 1.5\n", schema);
        let e = s.error(
            18..21,
            "dropout = 1.5 is outside [0, 1]: expected a probability",
        );
        assert_eq!(
            e.to_string(),
            "dir/x.toml:2:11: dropout = 1.5 is outside [0, 1]: expected a probability"
        );
    }

    #[test]
    fn an_invalid_value_survives_serde_and_is_named_by_its_place() {
        let invalid = Invalid::value(-2, "must be > 0").expecting("a number > 0");
        assert_eq!(Invalid::decode(&invalid.to_string()), Some(invalid.clone()));
        let shape = Invalid::shape("has 2 entries").counting(3).named("edge");
        assert_eq!(Invalid::decode(&shape.to_string()), Some(shape));
        assert_eq!(Invalid::decode("missing field `name`"), None);

        let text = "[run]\ndt = -2\n[topology]\nadjacency = [[0, 1], [-1, 0]]\n\
                    switching = { dwell = [1, 2] }\n[uavs]\ninitial_errors = [[1, 2, 3], [4, 5]]\n";
        let src = Source::new("f.toml", text, schema);
        let at = |needle: &str| {
            let start = text.find(needle).unwrap();
            start..start + needle.len()
        };
        // A key with a meaning gets it, else the fallback.
        assert_eq!(
            src.invalid(at("-2"), &invalid).message,
            "dt = -2 must be > 0: expected the seconds of simulated time per tick"
        );
        // An entry of a matrix is named by its row and column, one of a flat list by its key.
        let matrix_entry = Invalid::value(-1, "is negative").expecting("");
        assert_eq!(
            src.invalid(at("-1"), &matrix_entry).message,
            "adjacency[2][1] = -1 is negative: expected a weight σ_ij (0 = no link)"
        );
        let start = text.find("2] }").unwrap();
        let dwell = Invalid::value(2, "must be < 1").expecting("");
        assert_eq!(
            src.invalid(start..start + 1, &dwell).message,
            "dwell = 2 must be < 1: expected a dwell time in seconds"
        );

        // A row of a list of rows is named with its position.
        let row = Invalid::shape("has 2 entries").counting(3);
        assert!(
            src.invalid(at("[4, 5]"), &row)
                .message
                .starts_with("initial_errors[2] has 2 entries: expected 3, the error coordinates")
        );
    }

    #[test]
    fn serde_messages_are_reworded() {
        assert_eq!(
            reword("unknown field `bogus`, expected one of `dt`, `seed`"),
            "unknown key `bogus`: the keys allowed here are `dt`, `seed`"
        );
        assert_eq!(
            reword("unknown field `edgs`, expected `edges`"),
            "unknown key `edgs`: the only key allowed here is `edges`"
        );
        assert_eq!(
            reword("missing field `name`"),
            "missing key `name`: it is required here"
        );
        assert_eq!(
            reword("invalid type: string \"a\", expected f64"),
            "invalid type: string \"a\", expected a number"
        );
    }
}
