//! The scenario file, read by the registered laws: every valid fixture parses and round-trips,
//! every invalid one fails where and how it says; the resolved-TOML round trip (proptest); what
//! the resolved scenario holds; every shipped scenario and the chapter-3 data it carries; the
//! JSON Schema for editors, current and accepting every shipped file; the worked examples and
//! the UAV trail; the worked examples run from their shipped files (the UAV and robot tracking
//! studies, the satisficing spiral and their testbed emulations).

mod edits;
mod fixtures;
mod formation;
mod robot_testbed;
mod robot_tracking;
mod roundtrip;
mod satisficing_spiral;
mod satisficing_testbed;
mod schema;
mod semantics;
mod shipped;
mod studies;
mod uav_tracking;
mod uavs;

use std::path::{Path, PathBuf};

use laws::study::Study;
use laws::{AnyLaw, Scenario};

/// The repository's root folder.
fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `docs/scenario.schema.json`, the schema every shipped scenario names on its first line.
fn schema_path() -> PathBuf {
    repo_root().join("docs/scenario.schema.json")
}

/// Every shipped scenario: each `.toml` file under `scenarios/` and `experiments/`,
/// subfolders included (`scenarios/bench/` …), sorted.
fn shipped_files() -> Vec<PathBuf> {
    fn collect(dir: &Path, files: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                collect(&path, files);
            } else if path.extension().is_some_and(|x| x == "toml") {
                files.push(path);
            }
        }
    }
    let mut files = Vec::new();
    // The experiments' base scenarios (docs/EXPERIMENTS.md) are shipped scenarios too.
    for folder in ["scenarios", "experiments"] {
        collect(&repo_root().join(folder), &mut files);
    }
    files.sort();
    files
}

/// The shipped scenario `scenarios/<name>`, parsed and resolved.
fn shipped(name: &str) -> Scenario {
    let path = repo_root().join("scenarios").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Scenario::from_toml_str(&text, &format!("scenarios/{name}")).unwrap_or_else(|e| panic!("{e}"))
}

/// The `[study]` of `s`.
fn study(s: &Scenario) -> &Study {
    match &s.law {
        AnyLaw::Study(l) => &l.study,
        other => panic!("not a [study]: {other:?}"),
    }
}

/// The `[study]` of `s`, to change it.
fn study_mut(s: &mut Scenario) -> &mut Study {
    match &mut s.law {
        AnyLaw::Study(l) => &mut l.study,
        other => panic!("not a [study]: {other:?}"),
    }
}
