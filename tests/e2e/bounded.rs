//! Consensus with bounded inputs, the law added in one file (docs/EXTENDING.md), as agent
//! processes: a stepped `flotilla launch` writes `simulate`'s `telemetry.csv` and
//! `events.jsonl` byte for byte and the agents meet at the average theory names; on the wall
//! clock the six timers agree; `flotilla topology` says plainly what theory it has.

use crate::support::*;

#[test]
fn the_stepped_launch_is_the_reference_and_meets_at_the_average() {
    let scenario = repo("scenarios/bounded-consensus.toml");
    let launched = fresh_dir("bounded-launch");
    let simulated = fresh_dir("bounded-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    assert_same_run_files(&launched, &simulated);
    let s = summary(&launched);
    assert_eq!(
        s["consensus"]["predicted"][0], 5.0,
        "the average of 0, 2, …, 10"
    );
    assert!(s["consensus"]["prediction_error"].as_f64().unwrap() < 1e-6);
}

#[test]
fn on_the_wall_clock_the_agents_agree() {
    let scenario = repo("scenarios/bounded-consensus-wall.toml");
    let launched = fresh_dir("bounded-wall");
    let finished = launch(&scenario, &launched, 0);
    let s = summary(&launched);
    assert_eq!(
        (s["mode"].as_str(), s["agents_alive"].as_u64()),
        (Some("wall"), Some(6))
    );
    let disagreement = s["consensus"]["max_disagreement"].as_f64().unwrap();
    assert!(disagreement < 1e-3, "{disagreement:e}\n{}", finished.stdout);
    assert!(
        s["consensus"]["predicted"].is_null(),
        "no prediction on different clocks"
    );
}

#[test]
fn topology_says_what_theory_the_law_has() {
    let symmetric = run(&[
        "topology",
        repo("scenarios/bounded-consensus.toml").to_str().unwrap(),
    ]);
    assert_eq!(symmetric.code(), 0);
    assert!(
        symmetric
            .stdout
            .contains("law: consensus with bounded inputs")
    );
    assert!(
        symmetric
            .stdout
            .contains("theory: none — consensus with bounded inputs is nonlinear")
    );
    assert!(symmetric.stdout.contains("the average of ξ(0), [5.000000]"));
    let wall = run(&[
        "topology",
        repo("scenarios/bounded-consensus-wall.toml")
            .to_str()
            .unwrap(),
    ]);
    assert!(wall.stdout.contains("theory: none") && !wall.stdout.contains("the average"));
}
