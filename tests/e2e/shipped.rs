//! Every shipped scenario that runs as agent processes on the stepped clock: `flotilla launch`
//! exits as `flotilla simulate` does and writes the same `telemetry.csv` and `events.jsonl`,
//! byte for byte — the product's central promise, checked on every file under `scenarios/`
//! (a new file is covered by being there).
//!
//! In the test suite each scenario runs for at most [`TICKS_IN_THE_SUITE`] ticks or a little past
//! its first fault (its duration cut, its faults after the cut dropped), which keeps the suite
//! short; the full-length sweep is
//! `shipped_stepped_scenarios_launch_as_they_simulate_at_full_length`, run by hand with
//! `cargo test --release --test e2e -- --ignored shipped`.

use std::path::{Path, PathBuf};

use laws::Scenario;
use scenario::Mode;

use crate::support::*;

/// The most ticks a shipped scenario runs in the suite, unless its first fault comes later.
const TICKS_IN_THE_SUITE: u64 = 600;

/// Ticks a cut scenario runs past its first fault, so that every scenario with faults meets one.
const TICKS_AFTER_THE_FIRST_FAULT: u64 = 200;

/// Every shipped scenario file, sorted.
fn shipped() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["scenarios", "scenarios/bench"] {
        for entry in std::fs::read_dir(repo(dir)).expect("scenarios folder") {
            let path = entry.expect("an entry").path();
            if path.extension().is_some_and(|x| x == "toml") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn parse(path: &Path) -> Scenario {
    let text = std::fs::read_to_string(path).expect("a scenario file");
    Scenario::from_toml_str(&text, &path.display().to_string()).expect("a valid scenario")
}

/// `scenario` cut to at most `ticks` ticks or [`TICKS_AFTER_THE_FIRST_FAULT`] past its first
/// fault, whichever is later; faults after the cut dropped.
fn cut(mut scenario: Scenario, ticks: u64) -> Scenario {
    let dt = scenario.run.dt();
    let first_fault = scenario.faults.iter().map(|f| f.at()).reduce(f64::min);
    let ticks = first_fault.map_or(ticks, |at| {
        ticks.max((at / dt).ceil() as u64 + TICKS_AFTER_THE_FIRST_FAULT)
    });
    if scenario.run.ticks() > ticks {
        let end = ticks as f64 * dt;
        scenario.run.duration = scenario::At::unwritten(scenario::Positive::known(end));
        scenario.faults.retain(|f| f.at() <= end);
    }
    scenario
}

/// Launches and simulates every shipped stepped scenario that runs as processes, cut to
/// `ticks` ticks; returns the files checked.
fn sweep(ticks: u64) -> Vec<String> {
    let mut checked = Vec::new();
    for path in shipped() {
        let original = parse(&path);
        let launchable = laws::state_len(&original).is_some();
        if original.run.mode != Mode::Stepped || !launchable {
            continue;
        }
        let name = path
            .file_name()
            .expect("a file name")
            .to_string_lossy()
            .to_string();
        let dir = fresh_dir(&format!("shipped-{name}"));
        let file = write_scenario(&dir, &name, &cut(original, ticks).to_resolved_toml());
        let simulated = dir.join("simulate");
        let reference = run(&[
            "simulate",
            file.to_str().expect("utf-8"),
            "--out",
            simulated.to_str().expect("utf-8"),
        ]);
        let code = reference.code();
        assert!(code <= 1, "simulate {name}: {}", reference.stderr);
        let launched = dir.join("launch");
        launch(&file, &launched, code);
        assert_same_run_files(&launched, &simulated);
        checked.push(name);
    }
    checked
}

#[test]
fn shipped_stepped_scenarios_launch_as_they_simulate() {
    let checked = sweep(TICKS_IN_THE_SUITE);
    eprintln!("launch = simulate, byte for byte: {checked:?}");
    for family in [
        "consensus-six.toml",
        "switching-five.toml",
        "spacecraft-nine-case3.toml",
        "satisficing-spiral.toml",
        "uav-trail-faults.toml",
        "double-integrator-above.toml",
        "ring-50.toml",
    ] {
        assert!(
            checked.iter().any(|c| c == family),
            "{family} missing from {checked:?}"
        );
    }
}

#[test]
#[ignore = "minutes of work: run by hand with --release"]
fn shipped_stepped_scenarios_launch_as_they_simulate_at_full_length() {
    let checked = sweep(u64::MAX);
    eprintln!("launch = simulate, byte for byte, full length: {checked:?}");
}
