//! Double-integrator consensus (`control::double_integrator`) through the shipped scenarios:
//! above its γ threshold positions and rates agree, at the rate the sampled law's spectrum
//! predicts; below it they drift apart.

use laws::Scenario;
use reference::simulate_agents;
use rundata::Collect;

fn load(name: &str) -> Scenario {
    let path = format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scenario::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

fn disagreement(finals: &[Vec<f64>]) -> f64 {
    control::consensus::disagreement(finals.iter().map(Vec::as_slice))
}

#[test]
fn above_the_threshold_positions_and_rates_agree() {
    let s = load("double-integrator-above.toml");
    let end = simulate_agents(&s, &mut Collect::default()).expect("runs");
    assert!(disagreement(&end.final_xi) < 1e-6, "{:?}", end.final_xi);
    // The rates sum to zero initially and the ring is balanced, so the agents meet at the mean
    // position 2 and stop there.
    for state in &end.final_xi {
        assert!(
            (state[0] - 2.0).abs() < 1e-6 && state[1].abs() < 1e-6,
            "{state:?}"
        );
    }
}

#[test]
fn below_the_threshold_they_drift_apart() {
    let s = load("double-integrator-below.toml");
    let end = simulate_agents(&s, &mut Collect::default()).expect("runs");
    let initial_spread = 4.0;
    assert!(
        disagreement(&end.final_xi) > 1e3 * initial_spread,
        "{:?}",
        end.final_xi
    );
}
