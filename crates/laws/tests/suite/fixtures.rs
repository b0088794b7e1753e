//! Table-driven tests over `tests/fixtures/{valid,invalid}/*.toml`.
//!
//! Every valid fixture must parse and survive the resolved-TOML round trip. Every invalid
//! fixture starts with `# expect-error: LINE[:COLUMN]: fragment`; parsing must fail at that
//! line (and column) with a message containing the fragment.

use std::fs;
use std::path::{Path, PathBuf};

use laws::Scenario;

/// The fixtures of `kind` (`valid` or `invalid`), sorted.
pub(crate) fn fixtures(kind: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(kind);
    let mut files: Vec<PathBuf> = fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

fn label(path: &Path) -> String {
    format!("fixtures/{}", path.file_name().unwrap().to_string_lossy())
}

/// The expectation on the first line: (line, column, fragment).
fn expectation(path: &Path, text: &str) -> (usize, Option<usize>, String) {
    let first = text.lines().next().unwrap_or_default();
    let rest = first.strip_prefix("# expect-error: ").unwrap_or_else(|| {
        panic!(
            "{}: first line must be `# expect-error: LINE: …`",
            path.display()
        )
    });
    let (place, fragment) = rest
        .split_once(": ")
        .unwrap_or_else(|| panic!("{}: expected `LINE[:COLUMN]: fragment`", path.display()));
    let mut numbers = place
        .split(':')
        .map(|n| n.parse::<usize>().expect("line and column are numbers"));
    let line = numbers.next().expect("a line number");
    (line, numbers.next(), fragment.to_string())
}

#[test]
fn every_valid_fixture_parses_and_round_trips() {
    let files = fixtures("valid");
    assert!(files.len() >= 8, "only {} valid fixtures", files.len());
    for path in files {
        let text = fs::read_to_string(&path).unwrap();
        let name = label(&path);
        let s = Scenario::from_toml_str(&text, &name).unwrap_or_else(|e| panic!("{e}"));
        let resolved = s.to_resolved_toml();
        let again = Scenario::from_toml_str(&resolved, "resolved.toml").unwrap_or_else(|e| {
            panic!("{name}: the resolved TOML does not parse: {e}\n{resolved}")
        });
        assert_eq!(
            again, s,
            "{name}: round trip changed the scenario\n{resolved}"
        );
        assert_eq!(
            again.to_resolved_toml(),
            resolved,
            "{name}: resolving twice differs"
        );
    }
}

#[test]
fn every_invalid_fixture_fails_where_and_how_it_says() {
    let files = fixtures("invalid");
    assert!(files.len() >= 20, "only {} invalid fixtures", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let text = fs::read_to_string(path).unwrap();
        let name = label(path);
        let (line, column, fragment) = expectation(path, &text);
        match Scenario::from_toml_str(&text, &name) {
            Ok(_) => failures.push(format!("{name}: parsed, expected an error at line {line}")),
            Err(e) => {
                let place_ok = e.line == line && column.is_none_or(|c| e.column == c);
                let shown = e.to_string();
                let prefix = format!("{name}:{}:{}: ", e.line, e.column);
                if !place_ok
                    || !e.message.contains(&fragment)
                    || !shown.starts_with(&prefix)
                    || e.file != name
                {
                    failures.push(format!(
                        "{name}: expected {line}:{}: …{fragment}…\n    got {shown}",
                        column.map_or("*".to_string(), |c| c.to_string())
                    ));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} invalid fixtures failed:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}
