//! `flotilla launch` of a `[study]` scenario — the single-process worked examples of Sec. 4.3.3
//! (satisficing spiral), 5.2.4 (UAV) and 5.3 (robot), which only `flotilla simulate` runs — is
//! refused up front: exit code 2 (bad usage, BRIEF §4), a message naming `flotilla simulate`,
//! and no run folder, hence no child process.

mod launch_support;

use launch_support::*;

#[test]
fn launching_a_study_is_a_usage_error_that_points_to_simulate() {
    for file in [
        "scenarios/satisficing-spiral.toml",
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

#[test]
fn the_same_study_runs_under_simulate() {
    let scenario = repo("scenarios/satisficing-spiral.toml");
    let out = fresh_dir("study-simulate");
    simulate(&scenario, &out, 0);
    assert!(summary(&out)["study"].is_object(), "a study summary");
}
