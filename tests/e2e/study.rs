//! `flotilla launch` of a `[study]` scenario.
//!
//! The satisficing spiral of Sec. 4.3.3 launches as two robot processes, each with its own
//! copy of `s` and its own share of the formation measure (4.29): its run folder equals
//! `flotilla simulate`'s — telemetry byte for byte, the events, and the study's metrics and
//! claims — and two launches are identical. The single-vehicle tracking studies (Sec. 5.2.4,
//! 5.3), with their baselines and sweeps, run in one process: launching them is refused up
//! front (exit code 2, README.md) with a message naming `flotilla simulate`, and no run folder,
//! hence no child process.

use std::path::Path;

use crate::support::*;
use serde_json::Value;

/// The summary without what differs between runs by nature: wall time and message counts
/// (a launch sends messages, the reference none), the bandwidth they give, and the timing (a
/// launch reports its processes', the reference its own pace) with its plot.
fn comparable(mut summary: Value) -> Value {
    let object = summary.as_object_mut().expect("a summary object");
    for key in [
        "wall_seconds",
        "messages",
        "bytes_per_agent_per_second",
        "timing",
    ] {
        object.remove(key);
    }
    if let Some(plots) = object.get_mut("plots").and_then(Value::as_array_mut) {
        plots.retain(|p| p != "plots/timing.png");
    }
    summary
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file))
        .unwrap_or_else(|e| panic!("{}/{file}: {e}", dir.display()))
}

#[test]
fn the_satisficing_spiral_launched_as_two_robot_processes_is_the_reference_run() {
    let scenario = repo("tests/fixtures/launch-spiral.toml");
    let simulated = fresh_dir("spiral-simulate");
    simulate(&scenario, &simulated, 0);
    let first = fresh_dir("spiral-launch-1");
    let second = fresh_dir("spiral-launch-2");
    launch(&scenario, &first, 0);
    launch(&scenario, &second, 0);
    for file in ["telemetry.csv", "events.jsonl"] {
        assert!(
            read(&first, file) == read(&simulated, file),
            "{file} of the launch differs from simulate's"
        );
        assert!(
            read(&first, file) == read(&second, file),
            "{file} differs between two launches"
        );
    }
    let launched = summary(&first);
    assert_eq!(
        comparable(launched.clone()),
        comparable(summary(&simulated))
    );
    assert_eq!(comparable(launched.clone()), comparable(summary(&second)));
    // The run is the text's: s reaches s₂ and every claim holds, in the launched run too.
    let study = &launched["study"];
    let completion = study["completion_time_s"].as_f64().expect("s reaches s₂");
    assert!(
        (240.0..290.0).contains(&completion),
        "completion {completion} s"
    );
    let claims = study["claims"].as_array().expect("claims");
    assert!(!claims.is_empty());
    assert!(
        claims.iter().all(|c| c["holds"] == Value::Bool(true)),
        "{claims:#?}"
    );
    // Both robots published a State at every tick but the last, and heard each other's.
    let ticks = launched["ticks"].as_u64().expect("ticks");
    assert_eq!(launched["messages"]["sent"].as_u64(), Some(2 * ticks));
    assert_eq!(launched["messages"]["received"].as_u64(), Some(2 * ticks));
    assert_eq!(launched["agents_alive"].as_u64(), Some(2));
}

#[test]
fn launching_a_tracking_study_is_a_usage_error_that_points_to_simulate() {
    for file in [
        "scenarios/uav-tracking.toml",
        "scenarios/robot-tracking.toml",
    ] {
        let scenario = repo(file);
        let out = fresh_dir("study-launch");
        let finished = run(&[
            "launch",
            scenario.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
            "--progress",
            "none",
        ]);
        assert_eq!(finished.code(), 2, "{file}: {}", finished.stderr);
        assert!(
            finished.stderr.contains("[study]")
                && finished
                    .stderr
                    .contains(&format!("flotilla simulate {}", scenario.display())),
            "{file}: the message must say to use flotilla simulate:\n{}",
            finished.stderr
        );
        assert!(
            !out.exists(),
            "{file}: a refused launch creates no run folder and starts no process"
        );
    }
}
