//! `flotilla launch` under switching topologies and impaired links: the distributed stepped
//! run gives exactly the reference's numbers (docs/PROTOCOL.md §9), with and without dropout
//! and delay.

use crate::support::*;

#[test]
fn random_switching_five_equals_simulate() {
    let scenario = repo("scenarios/switching-five.toml");
    let launched = fresh_dir("switching-five-launch");
    let simulated = fresh_dir("switching-five-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    assert_launch_equals_simulate(&summary(&launched), &summary(&simulated));
    // The launcher realises the same switching schedule as the reference.
    let switches = |dir: &std::path::Path| -> Vec<serde_json::Value> {
        events(dir)
            .into_iter()
            .filter(|e| e["kind"] == "switch")
            .collect()
    };
    let launched_switches = switches(&launched);
    assert!(
        launched_switches.len() > 10,
        "60 s of random switching with dwell ≤ 1 s: {launched_switches:?}"
    );
    assert_eq!(launched_switches, switches(&simulated));
    assert_eq!(events(&launched), events(&simulated));
}

#[test]
fn dropout_delay_and_noise_equal_simulate() {
    let scenario = repo("tests/fixtures/launch-dropout-delay.toml");
    let launched = fresh_dir("dropout-delay-launch");
    let simulated = fresh_dir("dropout-delay-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    let (l, s) = (summary(&launched), summary(&simulated));
    assert_launch_equals_simulate(&l, &s);
    let dropped = l["messages"]["dropped"].as_u64().expect("dropped");
    let received = l["messages"]["received"].as_u64().expect("received");
    let share = dropped as f64 / (dropped + received) as f64;
    assert!(
        (0.25..0.35).contains(&share),
        "30 % dropout should drop about 30 % of the wanted values, dropped {dropped} of {}",
        dropped + received
    );
    let telemetry = |dir: &std::path::Path| {
        std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry.csv")
    };
    assert_eq!(telemetry(&launched), telemetry(&simulated));
}
