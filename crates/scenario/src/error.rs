//! Scenario errors that point at a place in the file: `file:line:column: message`.

use std::ops::Range;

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
#[derive(Debug, Clone, Copy)]
pub(crate) struct Source<'a> {
    file: &'a str,
    text: &'a str,
}

impl<'a> Source<'a> {
    /// A source named `file` with contents `text`.
    pub(crate) fn new(file: &'a str, text: &'a str) -> Self {
        Self { file, text }
    }

    /// The 1-based (line, column) of byte offset `offset`, clamped to the text.
    pub(crate) fn line_column(&self, offset: usize) -> (usize, usize) {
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
    pub(crate) fn error(&self, span: Range<usize>, message: impl Into<String>) -> ScenarioError {
        let (line, column) = self.line_column(span.start);
        ScenarioError {
            file: self.file.to_string(),
            line,
            column,
            message: message.into(),
        }
    }

    /// The error for a TOML syntax or schema error reported by the `toml` crate, with its
    /// message reworded for people who write scenario files.
    pub(crate) fn toml_error(&self, e: &toml::de::Error) -> ScenarioError {
        let span = e.span().unwrap_or(0..0);
        self.error(span, reword(e.message()))
    }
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

    #[test]
    fn offsets_map_to_one_based_lines_and_character_columns() {
        let text = "a = 1\nσ = 2.5\n\nlast";
        let s = Source::new("f.toml", text);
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
        let s = Source::new("dir/x.toml", "[links]\ndropout = 1.5\n");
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
