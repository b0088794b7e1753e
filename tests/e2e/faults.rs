//! Fault injection end to end (docs/PROTOCOL.md §9.4): SIGKILL of an agent, its
//! restart, kill and restart of the supervisor — each applied by `flotilla launch` at exactly
//! the fault's tick, so the run still equals the reference, which applies the same rules.

use crate::support::*;

#[test]
fn killed_agent_is_detected_within_a_second_and_the_survivors_agree() {
    let scenario = repo("tests/fixtures/launch-kill.toml");
    let launched = fresh_dir("kill-launch");
    let simulated = fresh_dir("kill-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    let (l, s) = (summary(&launched), summary(&simulated));
    assert_launch_equals_simulate(&l, &s);
    assert_eq!(l["agents_alive"], 5);
    assert_eq!(
        l["consensus"]["alive"],
        serde_json::json!([true, true, false, true, true, true])
    );

    let faults = l["faults"].as_array().expect("faults");
    assert_eq!(faults.len(), 1, "{faults:?}");
    assert_eq!(
        (faults[0]["kind"].as_str(), faults[0]["agent"].as_u64()),
        (Some("kill"), Some(3))
    );
    assert_eq!(faults[0]["tick"], 500);
    let detected = faults[0]["detected_after_s"]
        .as_f64()
        .expect("detected_after_s");
    assert!(
        (0.0..=1.0).contains(&detected),
        "the kill must be detected within 1 s, took {detected} s"
    );

    // The five survivors agree; agent 3 keeps the value it had when it died.
    let disagreement = l["consensus"]["max_disagreement"]
        .as_f64()
        .expect("disagreement");
    assert!(disagreement < 1e-5, "survivors disagree by {disagreement}");
    let finals = finals(&l);
    let survivor = &finals[0];
    assert!(
        (finals[2][0] - survivor[0]).abs() > 1e-3,
        "agent 3 froze at 5 s: {finals:?}"
    );

    let kinds: Vec<String> = events(&launched)
        .iter()
        .map(|e| e["kind"].as_str().unwrap_or_default().to_owned())
        .collect();
    assert_eq!(kinds, ["start", "kill", "detection", "end"]);
    assert_same_run_files(&launched, &simulated);
    assert_eq!(l["expect"]["passed"], true);
}

#[test]
fn restarted_agent_and_supervisor_rejoin_exactly_where_the_reference_does() {
    let scenario = repo("tests/fixtures/launch-restart.toml");
    let launched = fresh_dir("restart-launch");
    let simulated = fresh_dir("restart-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    let (l, s) = (summary(&launched), summary(&simulated));
    assert_launch_equals_simulate(&l, &s);
    assert_eq!(l["agents_alive"], 5);
    assert_same_run_files(&launched, &simulated);

    // The second life of agent 2 resumed from its last recorded state, at the restart tick.
    let resume: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(launched.join("logs/agent-2-resume-400.json")).expect("resume"),
    )
    .expect("JSON");
    assert_eq!(resume["tick"], 400);
    assert_eq!(resume["dead"], serde_json::json!([]));
    let names: Vec<String> = child_pids(&launched).into_iter().map(|(n, _)| n).collect();
    for name in [
        "agent-2",
        "agent-2-life-2",
        "supervisor",
        "supervisor-life-2",
    ] {
        assert!(
            names.contains(&name.to_owned()),
            "{name} missing from {names:?}"
        );
    }
}

#[test]
fn without_a_supervisor_the_launcher_finishes_the_run() {
    let scenario = repo("tests/fixtures/launch-no-supervisor.toml");
    let launched = fresh_dir("no-supervisor-launch");
    let simulated = fresh_dir("no-supervisor-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    assert_launch_equals_simulate(&summary(&launched), &summary(&simulated));
    let kinds: Vec<String> = events(&launched)
        .iter()
        .map(|e| e["kind"].as_str().unwrap_or_default().to_owned())
        .collect();
    assert_eq!(kinds, ["start", "kill-supervisor", "end"]);
}

#[test]
fn wall_mode_kill_happens_at_its_wall_time_and_stays_close_to_the_reference() {
    let scenario = repo("tests/fixtures/launch-wall-kill.toml");
    let launched = fresh_dir("wall-kill-launch");
    let simulated = fresh_dir("wall-kill-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    let (l, s) = (summary(&launched), summary(&simulated));
    assert_eq!(l["mode"], "wall");
    assert_eq!(l["agents_alive"], 3);
    let faults = l["faults"].as_array().expect("faults");
    assert_eq!(
        (faults[0]["kind"].as_str(), faults[0]["agent"].as_u64()),
        (Some("kill"), Some(2))
    );
    assert!(faults[0]["detected_after_s"].as_f64().expect("detected") < 1.0);
    // Timers and arrival times vary from run to run: compare by tolerance. The survivors'
    // values converge to within a few 1e-3 of the reference's (agent 2 froze at about 1 s of
    // wall time, give or take a control period).
    let difference = largest_difference(&finals(&l), &finals(&s));
    assert!(
        difference < 0.1,
        "wall run and reference differ by {difference}"
    );
    let disagreement = l["consensus"]["max_disagreement"]
        .as_f64()
        .expect("disagreement");
    assert!(disagreement < 1e-2, "survivors disagree by {disagreement}");
}

#[test]
fn faults_off_the_record_grid_with_switching_and_impaired_links_launch_as_they_simulate() {
    let scenario = repo("tests/fixtures/launch-ring-faults-off-grid.toml");
    let launched = fresh_dir("off-grid-launch");
    let simulated = fresh_dir("off-grid-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    assert_same_run_files(&launched, &simulated);
    // The telemetry rule: rows at the fault ticks 101 and 147, off the grid of every = 10.
    let telemetry = std::fs::read_to_string(launched.join("telemetry.csv")).expect("telemetry");
    let ticks: std::collections::BTreeSet<u64> = telemetry
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(1)?.parse().ok())
        .collect();
    assert!(ticks.contains(&101) && ticks.contains(&147), "{ticks:?}");
    assert!(!ticks.contains(&102), "{ticks:?}");
    let kinds: Vec<String> = events(&launched)
        .iter()
        .map(|e| e["kind"].as_str().unwrap_or_default().to_owned())
        .collect();
    assert!(
        kinds.iter().filter(|k| *k == "switch").count() >= 6,
        "{kinds:?}"
    );
}
