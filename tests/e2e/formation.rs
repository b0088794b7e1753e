//! Formations as distributed processes (Sec. 4.2.2, Fig. 4.3): nine spacecraft agents and the
//! supervisor as real processes over Zenoh. Every stepped launch must record exactly what
//! `flotilla simulate` records, faults included; the supervisor sequences both patterns; a
//! killed daughter leaves the others to finish; a restarted one rejoins where its spacecraft
//! was; a killed supervisor leaves the pattern held and a restarted one resumes the sequence
//! without skipping or repeating a pattern.

use std::path::Path;

use crate::support::*;
use serde_json::Value;

/// The quick nine-spacecraft fixture (both patterns complete by 193 s of 240 s) with `extra`.
fn quick_formation_with(extra: &str) -> String {
    let text = std::fs::read_to_string(repo("tests/fixtures/launch-formation-short.toml"))
        .expect("the fixture");
    format!("{text}\n{extra}")
}

/// Launches `text`, simulates it, and checks both recorded the same: the telemetry files are
/// byte-identical (every recorded state, to the last bit) and so are the counters. Returns the
/// test's folder (removed when the test passes), the launch's run folder in it and its summary.
fn launch_and_compare(name: &str, text: &str, code: i32) -> (RunDir, std::path::PathBuf, Value) {
    let dir = fresh_dir(name);
    let file = write_scenario(&dir, &format!("{name}.toml"), text);
    let (launched, simulated) = (dir.join("launch"), dir.join("simulate"));
    let run = launch(&file, &launched, code);
    eprintln!("{name}: launch took {:.1} s", run.elapsed.as_secs_f64());
    simulate(&file, &simulated, code);
    assert_same_run_files(&launched, &simulated);
    let (a, b) = (summary(&launched), summary(&simulated));
    assert_eq!(a["messages"]["sent"], b["messages"]["sent"]);
    assert_eq!(a["messages"]["received"], b["messages"]["received"]);
    (dir, launched, a)
}

/// One agent's spacecraft state (the 13 `state_*` columns) at one tick, from telemetry.csv.
fn state_at(dir: &Path, agent: u64, tick: u64) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let columns: Vec<usize> = (0..header.len())
        .filter(|&c| header[c].starts_with("state_"))
        .collect();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells[1].parse::<u64>().ok() == Some(tick) && cells[2].parse::<u64>().ok() == Some(agent)
        {
            return columns
                .iter()
                .map(|&c| cells[c].parse().expect("a number"))
                .collect();
        }
    }
    panic!("no telemetry of agent {agent} at tick {tick}");
}

#[test]
fn the_default_launch_completes_every_pattern_exactly_as_the_reference() {
    let dir = fresh_dir("default-launch");
    let out = dir.join("launch");
    let run = run(&[
        "launch",
        "--out",
        out.to_str().expect("utf-8"),
        "--progress",
        "lines",
    ]);
    assert_eq!(
        run.code(),
        0,
        "flotilla launch (no scenario)\n{}\n{}",
        run.stdout,
        run.stderr
    );
    assert_no_process_left(&out);
    eprintln!("default launch took {:.1} s", run.elapsed.as_secs_f64());
    let s = summary(&out);
    assert_eq!(s["scenario"], "spacecraft-nine");
    assert_eq!(s["formation"]["patterns_total"], 2);
    assert_eq!(s["formation"]["patterns_completed"], 2);
    assert!(s["expect"]["passed"].as_bool().unwrap_or(false));
    let simulated = dir.join("simulate");
    simulate(&repo("scenarios/spacecraft-nine.toml"), &simulated, 0);
    assert_same_run_files(&out, &simulated);
    assert_every_pattern_once_in_order(&out);
}

#[test]
fn two_launches_of_a_formation_are_identical() {
    // One minute of the maneuver: too short to complete a pattern, so the [expect] checks fail
    // (exit 1) — in both runs alike.
    let text = quick_formation_with("").replace("duration = 240.0", "duration = 60.0");
    let (_first_dir, first, _) = launch_and_compare("formation-twice-a", &text, 1);
    let (_second_dir, second, _) = launch_and_compare("formation-twice-b", &text, 1);
    assert_same_run_files(&first, &second);
    // run.mcap: every spacecraft record also as a Foxglove transform and scene update.
    let counts = crate::recording::messages_per_topic(&first);
    let (rows, _) = crate::recording::rows_and_events(&first);
    assert_eq!(
        counts.get("/flotilla/transforms"),
        Some(&rows),
        "{counts:?}"
    );
    assert_eq!(counts.get("/flotilla/scene"), Some(&rows), "{counts:?}");
}

#[test]
fn the_eight_others_complete_every_pattern_when_a_daughter_is_killed_mid_maneuver() {
    let text = quick_formation_with("[[fault]]\nkind = \"kill\"\nagent = 4\nat = 60.3\n");
    let (_dir, out, s) = launch_and_compare("formation-kill", &text, 0);
    assert_eq!(s["agents_alive"], 8);
    assert_eq!(s["formation"]["patterns_completed"], 2);
    let detected = s["faults"][0]["detected_after_s"]
        .as_f64()
        .expect("a detection time");
    assert!(detected < 1.0, "detected after {detected} s");
    assert_every_pattern_once_in_order(&out);
}

#[test]
fn a_restarted_daughter_rejoins_where_its_spacecraft_was_and_completes() {
    let text = quick_formation_with(
        "[[fault]]\nkind = \"kill\"\nagent = 4\nat = 20.3\n\n[[fault]]\nkind = \"restart\"\nagent = 4\nat = 40.2\n",
    );
    let (_dir, out, s) = launch_and_compare("formation-restart", &text, 0);
    assert_eq!(s["agents_alive"], 9);
    assert_eq!(s["formation"]["patterns_completed"], 2);
    // The flight computer's crash does not move the spacecraft: its state when it rejoins is
    // the state it last recorded.
    assert_eq!(
        state_at(&out, 4, 203),
        state_at(&out, 4, 402),
        "position jumps across the restart"
    );
    assert_every_pattern_once_in_order(&out);
}

#[test]
fn a_killed_supervisor_leaves_the_pattern_held_and_a_restarted_one_resumes_the_sequence() {
    let (kill, restart) = (100.0, 110.5);
    let text = quick_formation_with(&format!(
        "[[fault]]\nkind = \"kill-supervisor\"\nat = {kill:?}\n\n[[fault]]\nkind = \"restart-supervisor\"\nat = {restart:?}\n"
    ));
    let (_dir, out, s) = launch_and_compare("formation-supervisor", &text, 0);
    assert_eq!(s["formation"]["patterns_completed"], 2);
    assert_every_pattern_once_in_order(&out);
    for (kind, index, time) in pattern_events(&out) {
        assert!(
            !(time > kill && time < restart),
            "{kind} {index} at {time} s while the supervisor was dead"
        );
    }
}
