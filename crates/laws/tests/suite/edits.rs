//! Property: whatever random edits do to a shipped scenario or a fixture (a key deleted, a value
//! replaced by one of another type, a table duplicated, a number made huge, negative or NaN, the
//! text cut at a random byte), `Scenario::from_toml_str` never panics: it returns a scenario or
//! an error that points into the text (line and column ≥ 1, the line within the text) with a
//! message. Only the public API is used.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use laws::Scenario;
use proptest::prelude::*;

/// The files edited, as (label, text): the shipped scenarios and the valid fixtures, and the
/// invalid fixtures, in two lists (edits of valid files reach deeper into validation).
fn corpus() -> &'static [Vec<(String, String)>; 2] {
    static CORPUS: OnceLock<[Vec<(String, String)>; 2]> = OnceLock::new();
    CORPUS.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let read = |dirs: &[PathBuf]| {
            let mut files = Vec::new();
            for dir in dirs {
                collect_toml(dir, &mut files);
            }
            files.sort();
            files
                .iter()
                .map(|p| {
                    let text =
                        fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                    (p.display().to_string(), text)
                })
                .collect::<Vec<_>>()
        };
        let valid = read(&[
            root.join("../../scenarios"),
            root.join("tests/fixtures/valid"),
        ]);
        let invalid = read(&[root.join("tests/fixtures/invalid")]);
        assert!(
            valid.len() >= 40 && invalid.len() >= 100,
            "too few files to edit"
        );
        [valid, invalid]
    })
}

fn collect_toml(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            collect_toml(&path, out);
        } else if path.extension().is_some_and(|x| x == "toml") {
            out.push(path);
        }
    }
}

/// Values of every TOML type, and numbers at and past the edges of what a scenario accepts.
const VALUES: &[&str] = &[
    "\"text\"",
    "''",
    "true",
    "[]",
    "[1, \"a\", [true]]",
    "[[0.5], [0.5, 0.5]]",
    "{}",
    "{ a = 1, b = [2] }",
    "1979-05-27T07:32:00Z",
    "07:32:00",
    "0",
    "-1",
    "1",
    "10001",
    "4294967295",
    "9223372036854775807",
    "-9223372036854775808",
    "1e308",
    "-1e308",
    "5e-324",
    "-0.0",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "0.1",
    "1e30",
];

/// Numbers only, for replacing a number in place.
const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "10001",
    "4294967295",
    "9223372036854775807",
    "-9223372036854775808",
    "1e308",
    "-1e308",
    "5e-324",
    "nan",
    "inf",
    "-inf",
    "1e30",
];

/// One random edit: which kind, and two numbers that pick where and what.
#[derive(Debug, Clone, Copy)]
enum Edit {
    DeleteKey(usize),
    ReplaceValue(usize, usize),
    DuplicateTable(usize),
    ReplaceNumber(usize, usize),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::DeleteKey),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::ReplaceValue(a, b)),
        any::<usize>().prop_map(Edit::DuplicateTable),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::ReplaceNumber(a, b)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

/// The lines that assign a key (`key = value`, not comments or headers).
fn key_lines(lines: &[&str]) -> Vec<usize> {
    (0..lines.len())
        .filter(|&i| {
            let l = lines[i].trim_start();
            !l.starts_with('#') && !l.starts_with('[') && l.contains('=')
        })
        .collect()
}

/// Byte ranges of the numbers in `text` outside comments (a digit run with its sign, point,
/// exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut found = Vec::new();
    let mut i = 0;
    let mut in_comment = false;
    while i < bytes.len() {
        match bytes[i] {
            b'\n' => in_comment = false,
            b'#' => in_comment = true,
            b'0'..=b'9' if !in_comment && (i == 0 || !bytes[i - 1].is_ascii_alphanumeric()) => {
                let start = if i > 0 && bytes[i - 1] == b'-' {
                    i - 1
                } else {
                    i
                };
                let mut end = i;
                while end < bytes.len()
                    && (bytes[end].is_ascii_digit() || b".eE_+-".contains(&bytes[end]))
                {
                    end += 1;
                }
                found.push((start, end));
                i = end;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    found
}

fn apply(text: &str, edit: Edit) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let rejoin = |lines: Vec<String>| lines.join("\n") + "\n";
    match edit {
        Edit::DeleteKey(at) => {
            let keys = key_lines(&lines);
            if keys.is_empty() {
                return text.to_owned();
            }
            let gone = keys[at % keys.len()];
            rejoin(
                (0..lines.len())
                    .filter(|&i| i != gone)
                    .map(|i| lines[i].to_owned())
                    .collect(),
            )
        }
        Edit::ReplaceValue(at, value) => {
            let keys = key_lines(&lines);
            if keys.is_empty() {
                return text.to_owned();
            }
            let line = keys[at % keys.len()];
            let mut out: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            if let Some((key, _)) = lines[line].split_once('=') {
                out[line] = format!("{key}= {}", VALUES[value % VALUES.len()]);
            }
            rejoin(out)
        }
        Edit::DuplicateTable(at) => {
            let headers: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].trim_start().starts_with('['))
                .collect();
            if headers.is_empty() {
                return text.to_owned();
            }
            let k = at % headers.len();
            let (start, end) = (
                headers[k],
                headers.get(k + 1).copied().unwrap_or(lines.len()),
            );
            let mut out: Vec<String> = lines[..end].iter().map(|l| (*l).to_owned()).collect();
            out.extend(lines[start..end].iter().map(|l| (*l).to_owned()));
            out.extend(lines[end..].iter().map(|l| (*l).to_owned()));
            rejoin(out)
        }
        Edit::ReplaceNumber(at, value) => {
            let found = numbers(text);
            if found.is_empty() {
                return text.to_owned();
            }
            let (start, end) = found[at % found.len()];
            format!(
                "{}{}{}",
                &text[..start],
                NUMBERS[value % NUMBERS.len()],
                &text[end..]
            )
        }
        Edit::Truncate(at) => {
            let mut cut = at % (text.len() + 1);
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_owned()
        }
    }
}

proptest! {
    // Under a second in a debug build; shrinking keeps a failure's edits few.
    #![proptest_config(ProptestConfig { cases: 4096, ..ProptestConfig::default() })]

    #[test]
    fn random_edits_give_a_scenario_or_an_error_that_points_into_the_text(
        valid in prop::bool::weighted(0.75),
        file in any::<usize>(),
        edits in proptest::collection::vec(edit(), 1..=3),
    ) {
        let files = &corpus()[usize::from(!valid)];
        let (label, original) = &files[file % files.len()];
        let mut text = original.clone();
        for e in &edits {
            text = apply(&text, *e);
        }
        match Scenario::from_toml_str(&text, label) {
            Ok(s) => prop_assert!((1..=scenario::MAX_AGENTS).contains(&s.topology.agents())),
            Err(e) => {
                prop_assert!(e.line >= 1 && e.column >= 1, "{e}");
                prop_assert!(e.line <= text.lines().count() + 1, "line {} of {} lines: {e}", e.line, text.lines().count());
                prop_assert!(!e.message.trim().is_empty(), "{e:?}");
                prop_assert_eq!(&e.file, label);
            }
        }
    }
}
