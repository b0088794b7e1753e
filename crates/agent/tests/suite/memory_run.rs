//! N agents and a supervisor as tasks on one in-memory transport hub: the stepped runtime
//! must reproduce the reference simulator's numbers exactly.

use std::sync::Arc;

use agent::AgentConfig;
use laws::Scenario;
use supervisor::SupervisorConfig;
use transport::{MemoryHub, Transport};
use wire::keys::RunId;

fn load(name: &str) -> Scenario {
    let path = format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    Scenario::from_toml_str(&text, &path).unwrap()
}

fn with_text(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "inline.toml").unwrap()
}

async fn run_distributed(scenario: Scenario) -> Vec<Vec<f64>> {
    let scenario = Arc::new(scenario);
    let hub = MemoryHub::new();
    let run_id = RunId::new("memory-run").unwrap();
    let sup: Arc<dyn Transport> = Arc::new(hub.session());
    let sup_cfg = SupervisorConfig {
        scenario: scenario.clone(),
        run_id: run_id.clone(),
        recover: false,
    };
    let supervisor = tokio::spawn(supervisor::run(sup_cfg, sup));
    let mut agents = Vec::new();
    for i in wire::AgentId::all(scenario.topology.agents()) {
        let t: Arc<dyn Transport> = Arc::new(hub.session());
        let cfg = AgentConfig::new(scenario.clone(), i, run_id.clone(), None);
        agents.push(tokio::spawn(agent::run(cfg, t)));
    }
    let mut finals = Vec::new();
    for a in agents {
        finals.push(a.await.unwrap().unwrap().final_xi);
    }
    supervisor.await.unwrap().unwrap();
    finals
}

fn reference(scenario: &Scenario) -> Vec<Vec<f64>> {
    reference::simulate_agents(scenario, &mut rundata::Collect::default())
        .unwrap()
        .final_xi
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stepped_six_agents_equal_the_reference_exactly() {
    let s = load("consensus-six.toml");
    let expected = reference(&s);
    let got = run_distributed(s).await;
    assert_eq!(got, expected);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn dropout_delay_and_noise_equal_the_reference_exactly() {
    let s = with_text(
        r#"
name = "impaired"
[run]
dt = 0.01
duration = 5.0
seed = 7
[topology]
kind = "bidirectional-ring"
agents = 5
[links]
dropout = 0.3
delay = { min = 0.0, max = 0.05 }
noise = 0.001
[consensus]
initial = [0.1, 0.5, 0.9, 1.3, 1.7]
"#,
    );
    let expected = reference(&s);
    let got = run_distributed(s).await;
    assert_eq!(got, expected);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn switching_with_staggered_periods_equals_the_reference_exactly() {
    let s = load("switching-five.toml");
    let expected = reference(&s);
    let got = run_distributed(s).await;
    assert_eq!(got, expected);
}
