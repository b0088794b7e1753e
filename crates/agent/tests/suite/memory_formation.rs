//! The nine-spacecraft formation as nine agent tasks and a supervisor on the in-memory
//! transport: the stepped runtime must reproduce the formation reference sample for sample —
//! with link delays, staggered clocks, the pattern sequence, a killed and restarted daughter
//! and a killed and restarted supervisor.

use std::sync::Arc;

use agent::AgentConfig;
use laws::Scenario;
use rules::Resume;
use rundata::{Collect, Sample};
use scenario::FaultKind;
use supervisor::SupervisorConfig;
use transport::{MemoryHub, Transport};
use wire::keys::{self, RunId};
use wire::{AgentEvent, AgentId, Message, Phase, Sender};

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

/// What the test's launcher has seen so far.
#[derive(Default)]
struct Seen {
    samples: Vec<Sample>,
    /// Each agent's last telemetry: what a restart resumes from.
    last: std::collections::BTreeMap<AgentId, Sample>,
    /// Each agent's latest Holding status: (tick, decision).
    holding: std::collections::BTreeMap<AgentId, (u64, Option<wire::Decision>)>,
    /// (reporter, event) pairs.
    events: Vec<(AgentId, AgentEvent)>,
    supervisor_up: bool,
}

/// The launcher's side of the in-memory run: it records telemetry, statuses, events and the
/// supervisor's liveliness, and waits on them (never on a timer).
struct Launcher {
    telemetry: transport::Subscription,
    statuses: transport::Subscription,
    events: transport::Subscription,
    supervisor: transport::LivelinessWatch,
    seen: Seen,
}

impl Launcher {
    async fn until(&mut self, what: &str, done: impl Fn(&Seen) -> bool) {
        let guard = std::time::Duration::from_secs(60);
        while !done(&self.seen) {
            let step = async {
                tokio::select! {
                    Some(s) = self.telemetry.recv() => Inbound::Telemetry(s.payload),
                    Some(s) = self.statuses.recv() => Inbound::Status(s.payload),
                    Some(s) = self.events.recv() => Inbound::Event(s.payload),
                    Some(a) = self.supervisor.recv() => Inbound::Supervisor(a.alive),
                }
            };
            let inbound = tokio::time::timeout(guard, step)
                .await
                .unwrap_or_else(|_| panic!("no news while waiting for {what}"));
            self.apply(inbound);
        }
    }

    fn apply(&mut self, inbound: Inbound) {
        let seen = &mut self.seen;
        match inbound {
            Inbound::Telemetry(p) => {
                if let Ok(Message::Telemetry {
                    header,
                    xi,
                    vehicle,
                }) = wire::decode(&p)
                    && let Some(agent) = header.sender.agent()
                {
                    let sample = Sample {
                        agent,
                        tick: header.stamp,
                        time: header.time,
                        xi,
                        vehicle,
                    };
                    seen.last.insert(sample.agent, sample.clone());
                    seen.samples.push(sample);
                }
            }
            Inbound::Status(p) => {
                if let Ok(Message::Status {
                    header,
                    phase: Phase::Holding,
                    decision,
                    ..
                }) = wire::decode(&p)
                    && let Some(a) = header.sender.agent()
                {
                    seen.holding.insert(a, (header.stamp, decision));
                }
            }
            Inbound::Event(p) => {
                if let Ok(Message::Event { header, event }) = wire::decode(&p)
                    && let Some(a) = header.sender.agent()
                {
                    seen.events.push((a, event));
                }
            }
            Inbound::Supervisor(up) => seen.supervisor_up = up,
        }
    }
}

enum Inbound {
    Telemetry(Vec<u8>),
    Status(Vec<u8>),
    Event(Vec<u8>),
    Supervisor(bool),
}

/// Runs the scenario distributed; faults are applied the launcher's way: wait until every live
/// agent holds at the fault tick, apply the fault, wait until its effect is seen, resume.
async fn distributed(scenario: Scenario) -> Vec<Sample> {
    let scenario = Arc::new(scenario);
    let hub = MemoryHub::new();
    let run = RunId::new("memory-formation").unwrap();
    let session = hub.session();
    let mut launcher = Launcher {
        telemetry: session.subscribe(&keys::telemetry_all(&run)).unwrap(),
        statuses: session.subscribe(&keys::status_all(&run)).unwrap(),
        events: session.subscribe(&keys::event_all(&run)).unwrap(),
        supervisor: session
            .watch_liveliness(&keys::supervisor_alive(&run))
            .unwrap(),
        seen: Seen::default(),
    };
    let command = session
        .declare_publisher(&keys::command(&run), Default::default())
        .unwrap();
    let spawn_agent = |i: AgentId, resume: Option<Resume>| {
        let t = Arc::new(hub.session());
        let cfg = AgentConfig::new(scenario.clone(), i, run.clone(), resume);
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
    let n = scenario.topology.agents();
    let mut agents: Vec<Option<_>> = AgentId::all(n)
        .map(|i| Some(spawn_agent(i, None)))
        .collect();
    let mut dead: Vec<AgentId> = Vec::new();
    let schedule = rules::Schedule::of(&scenario);
    for fault in schedule.faults() {
        let k = fault.tick;
        let live: Vec<AgentId> = AgentId::all(n).filter(|i| !dead.contains(i)).collect();
        launcher
            .until("every live agent to hold", |s| {
                live.iter()
                    .all(|i| s.holding.get(i).is_some_and(|h| h.0 == k))
            })
            .await;
        match fault.kind {
            FaultKind::Kill(a) => {
                if let Some((t, _)) = agents[a.index()].take() {
                    t.kill();
                }
                dead.push(a);
                let others: Vec<AgentId> = live.iter().copied().filter(|&i| i != a).collect();
                let lost = AgentEvent::NeighbourLost { agent: a.get() };
                launcher
                    .until("every survivor to see the death", |s| {
                        others.iter().all(|i| s.events.contains(&(*i, lost)))
                    })
                    .await;
            }
            FaultKind::Restart(a) => {
                dead.retain(|d| *d != a);
                let last = launcher.seen.last[&a].clone();
                let decision = launcher
                    .seen
                    .holding
                    .values()
                    .filter_map(|h| h.1)
                    .max_by_key(|d| d.check_stamp);
                let resume = Resume {
                    tick: k,
                    xi: last.xi,
                    vehicle_state: last.vehicle.map(|v| v.state),
                    dead: dead.clone(),
                    join_stamps: Vec::new(),
                    decision,
                    run_origin: None,
                };
                agents[a.index()] = Some(spawn_agent(a, Some(resume)));
                let others: Vec<AgentId> = live.clone();
                let joined = AgentEvent::NeighbourJoined { agent: a.get() };
                launcher
                    .until(
                        "the restarted agent to hold and the others to see it",
                        |s| {
                            s.holding.get(&a).is_some_and(|h| h.0 == k)
                                && others.iter().all(|i| s.events.contains(&(*i, joined)))
                        },
                    )
                    .await;
            }
            FaultKind::KillSupervisor => {
                if let Some((t, _)) = sup.take() {
                    t.kill();
                }
                launcher
                    .until("the supervisor's token to vanish", |s| !s.supervisor_up)
                    .await;
            }
            FaultKind::RestartSupervisor => {
                sup = Some(spawn_supervisor(true));
                launcher
                    .until("the supervisor's token", |s| s.supervisor_up)
                    .await;
            }
            // No freeze or partition in this test's scenarios: the launcher's e2e tests run them.
            FaultKind::Freeze(_)
            | FaultKind::Thaw(_)
            | FaultKind::Partition(_)
            | FaultKind::Heal(_) => {}
        }
        let header = wire::Header::new(run.as_str(), Sender::Launcher, k, schedule.time(k));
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
    while let Some(s) = launcher.telemetry.try_recv() {
        launcher.apply(Inbound::Telemetry(s.payload));
    }
    sorted(launcher.seen.samples)
}

fn reference(scenario: &Scenario) -> Vec<Sample> {
    let mut out = Collect::default();
    reference::simulate_agents(scenario, &mut out).unwrap();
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
    let end = reference::simulate_agents(&s, &mut out).unwrap();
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
