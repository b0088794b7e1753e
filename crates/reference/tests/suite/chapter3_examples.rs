//! The dissertation's chapter-3 worked examples, run through the reference simulator from the
//! shipped scenario files.

use laws::Scenario;
use reference::simulate_agents;
use rundata::Collect;

fn load(name: &str) -> Scenario {
    let path = format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scenario::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn sec_3_3_1_reaches_nu_transpose_xi0_at_every_agent() {
    for file in ["consensus-six.toml", "consensus-six-gamma5.toml"] {
        let s = load(file);
        let end = simulate_agents(&s, &mut Collect::default()).unwrap();
        for xi in &end.final_xi {
            assert!((xi[0] - 1.3 / 7.0).abs() < 1e-6, "{file}: {xi:?}");
            assert!((xi[1] - 2.0 / 7.0).abs() < 1e-6, "{file}: {xi:?}");
        }
    }
}
