//! The nine-spacecraft formation as nine agent tasks and a supervisor on the in-memory
//! transport: the stepped runtime must reproduce the formation reference sample for sample —
//! with link delays, staggered clocks, the pattern sequence, a killed and restarted daughter
//! and a killed and restarted supervisor.

use std::sync::Arc;

use agent::{AgentConfig, Resume};
use reference::{Collect, Sample};
use scenario::Scenario;
use supervisor::SupervisorConfig;
use transport::{MemoryHub, Transport};
use wire::keys::{self, RunId};
use wire::{Message, Phase};

fn spacecraft(extra: &str, duration: f64) -> Scenario {
    let path = format!(
        "{}/../../scenarios/spacecraft-nine.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("duration = 1200.0", &format!("duration = {duration:?}"));
    Scenario::from_toml_str(&format!("{text}\n{extra}"), "spacecraft-nine-test.toml").unwrap()
}

/// Everything a formation run recorded, sorted by (tick, agent).
fn sorted(mut samples: Vec<Sample>) -> Vec<Sample> {
    samples.sort_by_key(|s| (s.tick, s.agent));
    samples
}

/// Runs the scenario distributed; faults are applied the launcher's way (hold, act, resume).
async fn distributed(scenario: Scenario) -> Vec<Sample> {
    let scenario = Arc::new(scenario);
    let hub = MemoryHub::new();
    let run = RunId::new("memory-formation").unwrap();
    let recorder = hub.session();
    let mut telemetry = recorder.subscribe(&keys::telemetry_all(&run)).unwrap();
    let mut statuses = recorder.subscribe(&keys::status_all(&run)).unwrap();
    let command = recorder
        .declare_publisher(&keys::command(&run), Default::default())
        .unwrap();
    let spawn_agent = |i: usize, resume: Option<Resume>| {
        let t = Arc::new(hub.session());
        let cfg = AgentConfig {
            scenario: scenario.clone(),
            agent: i,
            run_id: run.clone(),
            resume,
        };
        let handle: Arc<dyn Transport> = t.clone();
        (t, tokio::spawn(agent::run(cfg, handle)))
    };
    let spawn_supervisor = |recover: bool| {
        let t = Arc::new(hub.session());
        let cfg = SupervisorConfig {
            scenario: scenario.clone(),
            run_id: run.clone(),
            recover,
        };
        let handle: Arc<dyn Transport> = t.clone();
        (t, tokio::spawn(supervisor::run(cfg, handle)))
    };
    let mut sup = Some(spawn_supervisor(false));
    let mut agents: Vec<Option<_>> = (0..scenario.topology.agents)
        .map(|i| Some(spawn_agent(i, None)))
        .collect();
    let mut samples = Vec::new();
    let mut last: Vec<Option<Sample>> = vec![None; agents.len()];
    let mut holding: std::collections::BTreeMap<usize, (u64, Option<wire::Decision>)> =
        Default::default();
    let dt = scenario.run.dt;
    let mut dead: Vec<u32> = Vec::new();
    for fault in &scenario.faults {
        let k = (fault.at / dt).round() as u64;
        // wait until every live agent holds at k
        loop {
            while let Some(s) = telemetry.try_recv() {
                if let Ok(Message::Telemetry {
                    header,
                    xi,
                    vehicle,
                }) = wire::decode(&s.payload)
                {
                    let agent = match header.sender {
                        wire::Sender::Agent(a) => a as usize - 1,
                        _ => continue,
                    };
                    let sample = Sample {
                        agent,
                        tick: header.stamp,
                        time: header.time,
                        xi,
                        vehicle,
                    };
                    last[agent] = Some(sample.clone());
                    samples.push(sample);
                }
            }
            if let Some(s) = statuses.try_recv() {
                if let Ok(Message::Status {
                    header,
                    phase: Phase::Holding,
                    decision,
                    ..
                }) = wire::decode(&s.payload)
                    && let wire::Sender::Agent(a) = header.sender
                {
                    holding.insert(a as usize - 1, (header.stamp, decision));
                }
                continue;
            }
            let live = (0..agents.len()).filter(|i| !dead.contains(&(*i as u32 + 1)));
            if live
                .clone()
                .all(|i| holding.get(&i).is_some_and(|h| h.0 == k))
            {
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(1)).await;
        }
        match fault.kind {
            scenario::FaultKind::Kill(a) => {
                if let Some((t, _)) = agents[a].take() {
                    t.kill();
                }
                dead.push(a as u32 + 1);
                holding.remove(&a);
            }
            scenario::FaultKind::Restart(a) => {
                dead.retain(|d| *d != a as u32 + 1);
                let rec = last[a].clone().unwrap();
                let decision = holding
                    .values()
                    .filter_map(|h| h.1)
                    .max_by_key(|d| d.check_stamp);
                let resume = Resume {
                    tick: k,
                    xi: rec.xi.clone(),
                    vehicle_state: rec.vehicle.map(|v| v.state),
                    dead: dead.clone(),
                    join_stamps: Vec::new(),
                    decision,
                };
                agents[a] = Some(spawn_agent(a, Some(resume)));
                while !holding.get(&a).is_some_and(|h| h.0 == k) {
                    if let Some(s) = statuses.recv().await
                        && let Ok(Message::Status {
                            header,
                            phase: Phase::Holding,
                            decision,
                            ..
                        }) = wire::decode(&s.payload)
                        && let wire::Sender::Agent(x) = header.sender
                    {
                        holding.insert(x as usize - 1, (header.stamp, decision));
                    }
                }
            }
            scenario::FaultKind::KillSupervisor => {
                if let Some((t, _)) = sup.take() {
                    t.kill();
                }
            }
            scenario::FaultKind::RestartSupervisor => sup = Some(spawn_supervisor(true)),
        }
        // crude but sufficient in memory: let the kill/join propagate before resuming
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        let header = wire::Header::new(run.as_str(), wire::Sender::Launcher, k, k as f64 * dt);
        command
            .put(wire::encode(&Message::Command {
                header,
                command: wire::Command::Resume { stamp: k },
            }))
            .unwrap();
    }
    for a in agents.into_iter().flatten() {
        a.1.await.unwrap().unwrap();
    }
    if let Some(s) = sup {
        s.1.await.unwrap().unwrap();
    }
    while let Some(s) = telemetry.try_recv() {
        if let Ok(Message::Telemetry {
            header,
            xi,
            vehicle,
        }) = wire::decode(&s.payload)
        {
            let agent = match header.sender {
                wire::Sender::Agent(a) => a as usize - 1,
                _ => continue,
            };
            samples.push(Sample {
                agent,
                tick: header.stamp,
                time: header.time,
                xi,
                vehicle,
            });
        }
    }
    sorted(samples)
}

fn reference(scenario: &Scenario) -> Vec<Sample> {
    let mut out = Collect::default();
    reference::simulate_formation(scenario, &mut out).unwrap();
    sorted(out.samples)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn nine_spacecraft_equal_the_reference_sample_for_sample() {
    let s = spacecraft("", 120.0);
    let expected = reference(&s);
    let got = distributed(s).await;
    assert_eq!(got.len(), expected.len());
    assert!(
        got == expected,
        "first difference: {:?}",
        got.iter().zip(&expected).find(|(a, b)| a != b)
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn kills_and_restarts_of_a_daughter_and_the_supervisor_equal_the_reference() {
    let faults = "[[fault]]\nkind = \"kill\"\nagent = 4\nat = 30.3\n\n[[fault]]\nkind = \"kill-supervisor\"\nat = 40.0\n\n[[fault]]\nkind = \"restart\"\nagent = 4\nat = 50.2\n\n[[fault]]\nkind = \"restart-supervisor\"\nat = 60.5\n";
    let s = spacecraft(faults, 120.0);
    let expected = reference(&s);
    let got = distributed(s).await;
    assert_eq!(got.len(), expected.len());
    assert!(
        got == expected,
        "first difference: {:?}",
        got.iter().zip(&expected).find(|(a, b)| a != b)
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_whole_pattern_sequence_with_faults_equals_the_reference() {
    let faults = "[[fault]]\nkind = \"kill\"\nagent = 4\nat = 100.3\n\n[[fault]]\nkind = \"restart\"\nagent = 4\nat = 150.2\n\n[[fault]]\nkind = \"kill-supervisor\"\nat = 650.0\n\n[[fault]]\nkind = \"restart-supervisor\"\nat = 690.5\n";
    let s = spacecraft(faults, 1200.0);
    let mut out = Collect::default();
    let end = reference::simulate_formation(&s, &mut out).unwrap();
    assert_eq!(
        end.patterns_completed, 2,
        "the reference completes both patterns despite the faults: {:?}",
        end.patterns
    );
    let expected = sorted(out.samples);
    let got = distributed(s).await;
    assert_eq!(got.len(), expected.len());
    assert!(
        got == expected,
        "first difference: {:?}",
        got.iter().zip(&expected).find(|(a, b)| a != b)
    );
}
