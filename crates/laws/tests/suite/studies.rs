//! The worked examples' files: every `[study]` and `[uavs]` scenario shipped under
//! `scenarios/` and every such valid fixture parses, round-trips and resolves to itself.

use std::fs;
use std::path::{Path, PathBuf};

use laws::{AnyLaw, Scenario};

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// The files of `dir` whose text has a `[study…]` or `[uavs…]` table.
fn examples(dir: &Path) -> Vec<(String, String)> {
    files(dir)
        .into_iter()
        .map(|p| {
            let text = fs::read_to_string(&p).unwrap();
            (p.display().to_string(), text)
        })
        .filter(|(_, text)| {
            text.lines().any(|l| {
                l.starts_with("[study") || l.starts_with("[uavs") || l.starts_with("[[study")
            })
        })
        .collect()
}

#[test]
fn every_shipped_and_valid_example_round_trips() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut all = examples(&root.join("../../scenarios"));
    let shipped = all.len();
    all.extend(examples(&root.join("tests/fixtures/valid")));
    assert!(shipped >= 13, "only {shipped} shipped examples");
    assert!(all.len() >= shipped + 4, "only {} examples", all.len());
    for (name, text) in all {
        let s = Scenario::from_toml_str(&text, &name).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            matches!(s.law, AnyLaw::Study(_) | AnyLaw::UavTrail(_)),
            "{name}: {:?}",
            s.law
        );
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
fn a_resolved_study_writes_the_defaults_it_filled_in() {
    let text = "name = \"u\"\n[run]\ndt = 0.02\nduration = 10.0\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\nspeeds = 10.0\n";
    let s = Scenario::from_toml_str(text, "u.toml").unwrap();
    let resolved = s.to_resolved_toml();
    for key in [
        "control_period = 0.02",
        "turn_radius = \"tightest\"",
        "speed = 10.0",
        "name = \"clipped-kanayama\"",
        "nominal_speed = 10.5",
        "v_min = 8.0",
        "eta_v = 10.0",
    ] {
        assert!(resolved.contains(key), "{key} missing:\n{resolved}");
    }
}
