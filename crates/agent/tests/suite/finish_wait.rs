//! After its last tick an agent waits for `Finish` (docs/PROTOCOL.md §9.3). When the supervisor
//! is gone and no `Finish` comes — a host cut off when it went out (§9.11) — the agent ends
//! by itself once the supervisor's token has stayed away 30 s of the wait, and says so; while
//! the token is there it keeps waiting. Tokio's clock is paused: the 30 s pass at once.

use std::sync::Arc;
use std::time::Duration;

use agent::{AgentConfig, Ending};
use tokio::time::Instant;
use transport::{MemoryHub, PublishOptions, Transport};
use wire::keys::{self, RunId};
use wire::{AgentId, Command, Header, Message, Phase, RunOrigin, Sender};

type Agents = Vec<tokio::task::JoinHandle<Result<agent::AgentReport, agent::AgentError>>>;

/// Three agents started by a stand-in supervisor that never sends `Finish`; returns its
/// session and token, once every agent reported `Finished`, and the agents.
async fn run_to_the_last_tick(
    hub: &MemoryHub,
    run: &RunId,
) -> (
    transport::MemoryTransport,
    transport::LivelinessToken,
    Agents,
) {
    let scenario = Arc::new(crate::ring_of_three("finish-wait", 1.0));
    let supervisor = hub.session();
    let token = supervisor
        .declare_token(&keys::supervisor_alive(run))
        .unwrap();
    let mut statuses = supervisor.subscribe(&keys::status_all(run)).unwrap();
    let mut alive = supervisor
        .watch_liveliness(&keys::agent_alive_all(run))
        .unwrap();
    let command = supervisor
        .declare_publisher(&keys::command(run), PublishOptions::default())
        .unwrap();
    let agents: Vec<_> = AgentId::all(3)
        .map(|i| {
            let t: Arc<dyn Transport> = Arc::new(hub.session());
            let cfg = AgentConfig::new(scenario.clone(), i, run.clone(), None);
            tokio::spawn(agent::run(cfg, t))
        })
        .collect();
    let mut up = 0;
    while up < 3 {
        up += usize::from(alive.recv().await.unwrap().alive);
    }
    let start = Command::Start {
        start_stamp: 0,
        origin: RunOrigin {
            clock: transport::clock::clock_id(),
            monotonic_ns: transport::clock::monotonic_ns(),
        },
    };
    let header = Header::new(run.as_str(), Sender::Supervisor, 0, 0.0);
    command
        .put(wire::encode(&Message::Command {
            header,
            command: start,
        }))
        .unwrap();
    let mut finished = std::collections::BTreeSet::new();
    while finished.len() < 3 {
        let sample = statuses.recv().await.unwrap();
        if let Ok(Message::Status {
            header,
            phase: Phase::Finished,
            ..
        }) = wire::decode(&sample.payload)
            && let Some(id) = header.sender.agent()
        {
            finished.insert(id);
        }
    }
    (supervisor, token, agents)
}

#[tokio::test(start_paused = true)]
async fn a_finished_agent_ends_30_s_after_the_supervisor_is_gone_without_finish() {
    let hub = MemoryHub::new();
    let run = RunId::new("finish-wait").unwrap();
    let (_supervisor, token, agents) = run_to_the_last_tick(&hub, &run).await;

    // The token up: four minutes pass and every agent still waits.
    tokio::time::sleep(Duration::from_secs(240)).await;
    assert!(
        agents.iter().all(|a| !a.is_finished()),
        "ended with the supervisor up"
    );

    let gone = Instant::now();
    drop(token);
    for agent in agents {
        let report = agent
            .await
            .unwrap()
            .expect("the agent ends without an error");
        assert_eq!(report.ending, Ending::SupervisorGone);
        assert_eq!(report.last_tick, 100);
        let waited = gone.elapsed();
        assert!(
            waited >= Duration::from_secs(30) && waited < Duration::from_secs(31),
            "ended {waited:?} after the token went"
        );
    }
}

#[tokio::test(start_paused = true)]
async fn finish_ends_the_wait_at_once() {
    let hub = MemoryHub::new();
    let run = RunId::new("finish-wait").unwrap();
    let (_supervisor, _token, agents) = run_to_the_last_tick(&hub, &run).await;
    let launcher = hub.session();
    let command = launcher
        .declare_publisher(&keys::command(&run), PublishOptions::default())
        .unwrap();
    let header = Header::new(run.as_str(), Sender::Launcher, 100, 1.0);
    let sent = Instant::now();
    command
        .put(wire::encode(&Message::Command {
            header,
            command: Command::Finish,
        }))
        .unwrap();
    for agent in agents {
        let report = agent.await.unwrap().unwrap();
        assert_eq!(report.ending, Ending::Finish);
        assert_eq!(sent.elapsed(), Duration::ZERO);
    }
}
