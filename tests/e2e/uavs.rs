//! UAVs in trail as processes (`[uavs]`): each agent process holds its consensus clock ξᵢ
//! (3.7), flies its own UAV (5.1) with the saturation controller (5.34)/(5.35) on its slot of
//! the reference path. A stepped launch must give `flotilla simulate`'s run folder — telemetry
//! byte for byte, with dropout, delay, a kill and a restart too — and two launches must agree.

use std::path::Path;

use crate::support::*;
use serde_json::Value;

/// `telemetry.csv` as (header, rows).
fn telemetry(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry.csv");
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn launch_and_simulate(name: &str, file: &str) -> (RunDir, RunDir) {
    let scenario = repo(file);
    let simulated = fresh_dir(&format!("{name}-simulate"));
    simulate(&scenario, &simulated, 0);
    let launched = fresh_dir(&format!("{name}-launch"));
    launch(&scenario, &launched, 0);
    let (a, b) = (telemetry(&launched), telemetry(&simulated));
    assert_eq!(a.0, b.0, "telemetry columns");
    assert_eq!(a.1.len(), b.1.len(), "telemetry rows");
    for (l, s) in a.1.iter().zip(&b.1) {
        assert_eq!(
            l, s,
            "a telemetry row of the launch differs from simulate's"
        );
    }
    assert_same_run_files(&launched, &simulated);
    let (l, s) = (summary(&launched), summary(&simulated));
    assert_launch_equals_simulate(&l, &s);
    assert_eq!(l["uavs"], s["uavs"], "the uavs block");
    (launched, simulated)
}

#[test]
fn three_uavs_in_trail_fly_the_reference_run_and_two_launches_agree() {
    let (launched, _) = launch_and_simulate("uav-trail", "scenarios/uav-trail.toml");
    let again = fresh_dir("uav-trail-again");
    launch(&repo("scenarios/uav-trail.toml"), &again, 0);
    assert!(
        std::fs::read(launched.join("telemetry.csv")).expect("csv")
            == std::fs::read(again.join("telemetry.csv")).expect("csv"),
        "two launches differ"
    );
    let s = summary(&launched);
    let uavs = &s["uavs"];
    assert_eq!(uavs["commands_outside_u1"], 0, "every command inside U1");
    assert_eq!(
        uavs["max_clock_disagreement_s"].as_f64(),
        Some(0.0),
        "perfect links: the clocks never disagree"
    );
    let vehicles = uavs["vehicles"].as_array().expect("vehicles");
    assert_eq!(vehicles.len(), 3);
    for v in vehicles {
        let first = v["max_position_error_m"].as_f64().expect("a number");
        let late = v["max_position_error_second_half_m"]
            .as_f64()
            .expect("a number");
        assert!(first > 9.0, "each UAV starts off its slot: {v}");
        // Lemma 5.2.3's controller brings it close and keeps it there; with Table 5.1's gains
        // (m = 1, η = 10, far below Theorem 5.2.2's bound) the speed command bangs between
        // v_min and v_max and the along-track error breathes by a few metres on the turns.
        assert!(
            late < 0.5 * first && late < 6.0,
            "and stays near it over the second half: {v}"
        );
    }
}

#[test]
fn dropout_delay_a_kill_and_a_restart_give_the_reference_run() {
    let (launched, _) = launch_and_simulate("uav-trail-faults", "scenarios/uav-trail-faults.toml");
    let s = summary(&launched);
    assert_eq!(s["agents_alive"], 3);
    assert!(s["messages"]["dropped"].as_u64().expect("dropped") > 0);
    let kill = &s["faults"][0];
    assert_eq!(kill["kind"], "kill");
    let detected = kill["detected_after_s"].as_f64().expect("detected");
    assert!(detected < 1.0, "kill detected after {detected} s");
    // The restarted UAV resumes where it was last recorded: no jump in its position.
    let (header, rows) = telemetry(&launched);
    let (agent, time, x, y) = (
        column(&header, "agent"),
        column(&header, "time"),
        column(&header, "x"),
        column(&header, "y"),
    );
    let restart_at = s["faults"][1]["at"].as_f64().expect("restart time");
    let kill_at = kill["at"].as_f64().expect("kill time");
    let number = |r: &Vec<String>, c: usize| -> f64 { r[c].parse().expect("a number") };
    let second: Vec<&Vec<String>> = rows.iter().filter(|r| r[agent] == "2").collect();
    let before = second
        .iter()
        .rev()
        .find(|r| number(r, time) <= kill_at)
        .expect("a record before the kill");
    let after = second
        .iter()
        .find(|r| number(r, time) >= restart_at)
        .expect("a record at the restart");
    assert_eq!(
        (number(before, x), number(before, y)),
        (number(after, x), number(after, y)),
        "position jumps across the restart"
    );
    assert!(
        second
            .iter()
            .all(|r| number(r, time) <= kill_at || number(r, time) >= restart_at),
        "no telemetry from the dead agent"
    );
    let uavs: &Value = &s["uavs"];
    assert_eq!(uavs["commands_outside_u1"], 0);
}
