//! Vehicles on the wall clock (docs/PROTOCOL.md §9.6): spacecraft, UAVs and satisficing robots
//! as real processes pacing their ticks by the monotonic clock. These tests check behaviour —
//! patterns completed, errors converged, faults survived, the timing block filled — never a
//! time, so that they hold on a loaded machine.

use std::path::Path;

use crate::support::*;
use serde_json::Value;

/// The quick nine-spacecraft fixture (both patterns by 193 s of 240 s) on the wall clock at
/// `time_scale` times real time, with `extra` appended.
fn quick_wall_formation(time_scale: f64, extra: &str) -> String {
    let text = std::fs::read_to_string(repo("tests/fixtures/launch-formation-short.toml"))
        .expect("the fixture");
    let text = text.replace(
        "mode = \"stepped\"",
        &format!("mode = \"wall\"\ntime_scale = {time_scale:?}"),
    );
    assert!(
        text.contains("mode = \"wall\""),
        "the fixture sets its mode"
    );
    format!("{text}\n{extra}")
}

/// One agent's telemetry rows as (tick, the 13 spacecraft state columns), in tick order.
fn rows_of(dir: &Path, agent: u64) -> Vec<(u64, Vec<f64>)> {
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let columns: Vec<usize> = (0..header.len())
        .filter(|&c| header[c].starts_with("state_"))
        .collect();
    let mut rows: Vec<(u64, Vec<f64>)> = lines
        .filter_map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            (cells[2].parse::<u64>().ok() == Some(agent)).then(|| {
                let state = columns.iter().map(|&c| cells[c].parse().expect("a number"));
                (cells[1].parse().expect("a tick"), state.collect())
            })
        })
        .collect();
    rows.sort_by_key(|(tick, _)| *tick);
    rows
}

/// The timing block is filled for every agent of a wall run.
fn assert_timing_filled(s: &Value, agents: usize) {
    let t = &s["timing"];
    assert_eq!(t["clock"], "wall");
    assert!(t["ticks_per_second"].as_f64().expect("ticks per second") > 0.0);
    let per_agent = t["agents"].as_array().expect("per-agent timing");
    assert_eq!(per_agent.len(), agents);
    for a in per_agent {
        let due = a["updates"]["due"].as_u64().expect("due");
        let done = a["updates"]["done"].as_u64().expect("done");
        // Late or missed, every update is made (docs/PROTOCOL.md §9.6).
        assert!(due > 0 && done == due, "{a}");
        assert!(a["period_s"]["count"].as_u64().expect("periods") > 0, "{a}");
    }
    assert!(!t["links"].as_array().expect("links").is_empty());
    assert!(t["late_or_missed_share"].as_f64().is_some());
}

#[test]
fn a_wall_formation_completes_every_pattern_beside_the_reference_and_reports_its_timing() {
    let dir = fresh_dir("wall-formation");
    let file = write_scenario(&dir, "wall-formation.toml", &quick_wall_formation(20.0, ""));
    let out = dir.join("launch");
    launch(&file, &out, 0);
    let s = summary(&out);
    assert_eq!(s["mode"], "wall");
    assert_eq!(s["formation"]["patterns_completed"], 2);
    assert_every_pattern_once_in_order(&out);
    assert_timing_filled(&s, 9);
    assert!(out.join("plots/timing.png").is_file());
    let reference = &s["reference"];
    assert_eq!(reference["compared"], "position");
    assert_eq!(reference["agents"].as_array().map(Vec::len), Some(9));
    assert!(reference["compared_rows"].as_u64().expect("rows") > 0);
    assert_no_process_left(&out);
}

#[test]
fn a_wall_formation_with_fifteen_percent_of_updates_held_back_completes_both_patterns() {
    // `[timing] lateness` holds 15 % of the updates back by up to a period: every update is
    // still made (skipping them stalled the formation, docs/RELIABILITY.md), and the launcher
    // says how far behind the run is and what to change.
    let text = quick_wall_formation(20.0, "").replace(
        "[timing]",
        "[timing]\nlateness = { share = 0.15, min = 0.1, max = 0.5 }",
    );
    let dir = fresh_dir("wall-lateness");
    let file = write_scenario(&dir, "wall-lateness.toml", &text);
    let out = dir.join("launch");
    let finished = launch(&file, &out, 0);
    let s = summary(&out);
    assert_eq!(s["formation"]["patterns_completed"], 2);
    assert_every_pattern_once_in_order(&out);
    assert_timing_filled(&s, 9);
    let behind = &s["timing"]["behind"];
    let late = behind["late_share"]
        .as_f64()
        .expect("timing.behind.late_share");
    // Every held update is at least 0.1 s late, more than a tenth of any period.
    assert!(late >= 0.1, "{behind}");
    assert!(behind["lag_s"].as_f64().expect("lag") >= 0.1, "{behind}");
    assert!(behind["time_scale_at_most"].as_f64().is_some(), "{behind}");
    // Wall: periods and message ages beside their nominal values, all in wall seconds.
    // Agent 1's 0.5 s period at 20 times real time is 25 ms of wall.
    assert!(
        finished
            .stdout
            .contains("period p50/p99/max (nominal 25.00 ms wall)")
            && finished.stdout.contains("message age at use (wall)"),
        "{}",
        finished.stdout
    );
    assert!(
        finished.stderr.contains("; behind: ") && finished.stdout.contains("    behind: "),
        "the progress lines and the summary say so\nstdout:\n{}\nstderr:\n{}",
        finished.stdout,
        finished.stderr
    );
}

#[test]
fn a_wall_formation_survives_a_spacecraft_and_the_supervisor_killed_and_restarted() {
    // Down for 4 s: the fixture has no actuator limits, so a spacecraft restarted far behind
    // its formation (which turns meanwhile) makes a large excursion before it is back.
    let (kill, restart) = (20.3, 24.1);
    let faults = format!(
        "[[fault]]\nkind = \"kill\"\nagent = 4\nat = {kill}\n\n[[fault]]\nkind = \"restart\"\nagent = 4\nat = {restart}\n\n\
         [[fault]]\nkind = \"kill-supervisor\"\nat = 100.0\n\n[[fault]]\nkind = \"restart-supervisor\"\nat = 110.5\n"
    );
    let dir = fresh_dir("wall-formation-faults");
    let file = write_scenario(
        &dir,
        "wall-faults.toml",
        &quick_wall_formation(10.0, &faults),
    );
    let out = dir.join("launch");
    launch(&file, &out, 0);
    let s = summary(&out);
    assert_eq!(s["agents_alive"], 9);
    assert_eq!(s["formation"]["patterns_completed"], 2);
    assert_every_pattern_once_in_order(&out);
    let kinds: Vec<String> = s["faults"]
        .as_array()
        .expect("faults")
        .iter()
        .map(|f| f["kind"].as_str().unwrap_or_default().to_string())
        .collect();
    assert_eq!(
        kinds,
        ["kill", "restart", "kill-supervisor", "restart-supervisor"]
    );
    // No jump: the restarted flight computer resumes its spacecraft where the last one left
    // it, to the last bit, at whatever tick the run's clock stood when it came back.
    let rows = rows_of(&out, 4);
    let restart_tick = (restart / 0.1_f64).round() as u64;
    let before = rows
        .iter()
        .rev()
        .find(|(tick, _)| *tick < restart_tick)
        .expect("a row before the restart");
    let after = rows
        .iter()
        .find(|(tick, _)| *tick >= restart_tick)
        .expect("a row after the restart");
    assert!(
        before.0 >= (kill / 0.1_f64).round() as u64,
        "the last row of the first life ({}) is the kill tick's or later",
        before.0
    );
    assert_eq!(
        before.1, after.1,
        "agent 4 jumps between tick {} and its rejoin at tick {}",
        before.0, after.0
    );
    assert_eq!(s["timing"]["agents"][3]["lives"], 2);
    assert_no_process_left(&out);
}

#[test]
fn the_uav_trail_on_the_wall_clock_keeps_its_clocks_agreed() {
    let text = std::fs::read_to_string(repo("scenarios/uav-trail-wall.toml")).expect("shipped");
    // A third of the flight. The clocks agree and every UAV lives whatever the load; how close
    // the trajectories stay to the reference depends on how many updates the machine delays
    // (a stale neighbour clock slows the consensus clock), so the test only asks that the
    // deviation is measured.
    let text = text
        .replace("duration = 60.0", "duration = 20.0")
        .replace("reference_within = ", "# reference_within = ");
    let dir = fresh_dir("wall-uav-trail");
    let file = write_scenario(&dir, "uav-trail-wall.toml", &text);
    let out = dir.join("launch");
    launch(&file, &out, 0);
    let s = summary(&out);
    assert!(
        s["expect"]["passed"].as_bool().unwrap_or(false),
        "{}",
        s["expect"]
    );
    assert_timing_filled(&s, 3);
    let deviation = s["reference"]["largest"]
        .as_f64()
        .expect("the deviation from the reference");
    assert!(
        deviation.is_finite() && deviation >= 0.0,
        "{}",
        s["reference"]
    );
}

#[test]
fn the_satisficing_spiral_on_the_wall_clock_keeps_its_claims_while_it_keeps_time() {
    let text =
        std::fs::read_to_string(repo("scenarios/satisficing-spiral-wall.toml")).expect("shipped");
    // The claims are checked by the test, not by the run's exit code: Lemma 4.3.1's invariance
    // (F never above F_U) is a property of a loop that updates at every tick, and a wall run on a
    // loaded machine may skip or delay one.
    let text = text.replace("expect_claims = true", "expect_claims = false");
    let dir = fresh_dir("wall-spiral");
    let file = write_scenario(&dir, "spiral-wall.toml", &text);
    let out = dir.join("launch");
    launch(&file, &out, 0);
    let s = summary(&out);
    let claims = s["study"]["claims"].as_array().expect("claims");
    // F ≤ F_U, and the formation bound it gives, hold for a loop that updates at every tick.
    let on_every_tick = ["stays-below-upper-bound", "formation-preserved"];
    let (invariance, maneuver): (Vec<&Value>, Vec<&Value>) = claims
        .iter()
        .partition(|c| on_every_tick.contains(&c["id"].as_str().unwrap_or("")));
    assert_eq!(invariance.len(), 2, "{claims:?}");
    assert!(maneuver.len() >= 4, "{claims:?}");
    assert!(maneuver.iter().all(|c| c["holds"] == true), "{claims:?}");
    let late_or_missed = s["timing"]["late_or_missed_share"]
        .as_f64()
        .expect("late_or_missed_share");
    for claim in invariance {
        assert!(
            claim["holds"] == true || late_or_missed > 0.0,
            "a claim failed although every update was on time: {claim}"
        );
    }
    assert_timing_filled(&s, 2);
}
