//! Whatever stops a launch before its end, every child is stopped and the run folder written:
//! `summary.json` with `"complete": false` and the reason, `events.jsonl`, `telemetry.csv`, and
//! `run.mcap` with its run record (docs/RUN-FOLDER.md, "A launch that did not reach its end").
//! The children here are shell scripts standing in for `flotilla`: one that never connects
//! (the stall watchdog ends the run) and one that crashes.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use launch::{LaunchError, LaunchOptions, ProgressMode};
use record::{Replayed, RunEnd};

fn six() -> laws::Scenario {
    laws::Scenario::from_toml_str(
        include_str!("../../../scenarios/consensus-six.toml"),
        "consensus-six.toml",
    )
    .expect("a shipped scenario")
}

/// A stand-in for the `flotilla` executable that runs `body` whatever it is asked.
fn stand_in(dir: &Path, body: &str) -> PathBuf {
    let path = dir.join("flotilla");
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).expect("write the stand-in");
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    path
}

/// Launches six agents run by a stand-in running `body`; returns the error, the run folder and
/// its temporary base.
async fn launch_with(body: &str, stall: Duration) -> (LaunchError, PathBuf, tempfile::TempDir) {
    let base = tempfile::Builder::new()
        .prefix("flotilla-launch-ends-")
        .tempdir()
        .expect("a temporary folder");
    let executable = stand_in(base.path(), body);
    let folder = base.path().join("run");
    let mut options = LaunchOptions::new("consensus-six.toml", six(), &folder, executable);
    options.stall_timeout = stall;
    options.progress = ProgressMode::Quiet;
    let error = launch::launch(options)
        .await
        .expect_err("the stand-ins never run the agents");
    (error, folder, base)
}

/// Checks the folder of a launch stopped by `error`; returns the reason `summary.json` gives.
fn assert_written_incomplete(error: &LaunchError, folder: &Path) -> String {
    let LaunchError::Incomplete {
        reason,
        folder: named,
    } = error
    else {
        panic!("not an incomplete run: {error}");
    };
    assert_eq!(named, folder);
    assert!(!error.is_usage(), "a runtime failure: exit code 3");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(folder.join("summary.json")).expect("summary.json"),
    )
    .expect("JSON");
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["reason"].as_str(), Some(reason.as_str()));
    for file in ["events.jsonl", "telemetry.csv", "scenario.toml"] {
        assert!(folder.join(file).is_file(), "{file}");
    }
    let replayed =
        Replayed::read(&std::fs::read(folder.join("run.mcap")).expect("run.mcap")).expect("a run");
    assert_eq!(replayed.end(), RunEnd::Stopped { reason });
    let pids: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(folder.join("logs/pids.json")).expect("pids.json"),
    )
    .expect("JSON");
    let children = pids["children"].as_array().expect("children");
    assert!(!children.is_empty());
    for child in children {
        let pid = child["pid"].as_u64().expect("a pid");
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
        assert!(
            stat.is_empty()
                || stat
                    .rsplit(')')
                    .next()
                    .is_some_and(|s| s.trim_start().starts_with('Z')),
            "{} is left running",
            child["name"]
        );
    }
    reason.clone()
}

#[tokio::test(flavor = "multi_thread")]
async fn the_stall_watchdog_ends_the_run_and_the_folder_is_written() {
    let (error, folder, _base) = launch_with("exec sleep 600", Duration::from_secs(2)).await;
    let reason = assert_written_incomplete(&error, &folder);
    assert!(reason.contains("no progress for 2 s"), "{reason}");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_crashing_child_ends_the_run_and_the_folder_is_written() {
    let (error, folder, _base) = launch_with("exit 7", Duration::from_secs(60)).await;
    let reason = assert_written_incomplete(&error, &folder);
    assert!(
        reason.contains("exited unexpectedly (exit code 7)"),
        "{reason}"
    );
}
