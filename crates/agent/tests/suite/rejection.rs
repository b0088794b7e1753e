//! Hostile input on an agent's keys: malformed bytes, another run's messages, the wrong
//! protocol version, a spoofed sender, NaN and infinity in ξ, the wrong dimension. Each is
//! rejected and counted, never applied, never a panic: the run still equals the reference
//! exactly.

use std::sync::Arc;
use std::time::Duration;

use agent::AgentConfig;
use supervisor::SupervisorConfig;
use transport::{MemoryHub, PublishOptions, Transport};
use wire::keys::{self, RunId};
use wire::{Header, Message, Phase, Sender};

fn state(run: &str, sender: u32, stamp: u64, xi: Vec<f64>) -> Vec<u8> {
    wire::encode(&Message::State {
        header: Header::new(run, Sender::Agent(sender), stamp, 0.0),
        xi,
    })
}

/// The frames an attacker publishes on `state/2` (agents 1 and 3 listen to it).
fn hostile_frames() -> Vec<(&'static str, Vec<u8>)> {
    let mut wrong_version = state("hostile-run", 2, 5, vec![9.0]);
    wrong_version[2] = 99;
    vec![
        ("random bytes", vec![0xde, 0xad, 0xbe, 0xef, 0x00, 0x01]),
        ("empty", Vec::new()),
        (
            "truncated",
            state("hostile-run", 2, 5, vec![9.0])[..7].to_vec(),
        ),
        ("foreign run", state("another-run", 2, 5, vec![9.0])),
        ("wrong version", wrong_version),
        ("spoofed sender", state("hostile-run", 3, 5, vec![9.0])),
        ("NaN", state("hostile-run", 2, 5, vec![f64::NAN])),
        ("infinity", state("hostile-run", 2, 6, vec![f64::INFINITY])),
        (
            "wrong dimension",
            state("hostile-run", 2, 7, vec![9.0, 9.0]),
        ),
    ]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hostile_messages_are_rejected_counted_and_never_applied() {
    let scenario = Arc::new(crate::ring_of_three("hostile", 20.0));
    let expected = reference::simulate_agents(&scenario, &mut rundata::Collect::default()).unwrap();
    let hub = MemoryHub::new();
    let run = RunId::new("hostile-run").unwrap();

    // Watch the statuses to read the rejection counters at the end.
    let observer = hub.session();
    let mut statuses = observer.subscribe(&keys::status_all(&run)).unwrap();
    let mut alive = observer
        .watch_liveliness(&keys::agent_alive_all(&run))
        .unwrap();

    let mut agents = Vec::new();
    for i in wire::AgentId::all(3) {
        let t: Arc<dyn Transport> = Arc::new(hub.session());
        let cfg = AgentConfig::new(scenario.clone(), i, run.clone(), None);
        agents.push(tokio::spawn(agent::run(cfg, t)));
    }
    // Once every agent is subscribed (its token is up), publish the hostile frames, then start.
    let mut up = 0;
    while up < 3 {
        let change = tokio::time::timeout(Duration::from_secs(10), alive.recv())
            .await
            .unwrap()
            .unwrap();
        up += usize::from(change.alive);
    }
    let attacker = hub.session();
    let publisher = attacker
        .declare_publisher(
            &keys::state(&run, wire::AgentId::from_index(1)),
            PublishOptions::default(),
        )
        .unwrap();
    let frames = hostile_frames();
    for (_, frame) in &frames {
        publisher.put(frame.clone()).unwrap();
    }
    let sup: Arc<dyn Transport> = Arc::new(hub.session());
    let cfg = SupervisorConfig {
        scenario: scenario.clone(),
        run_id: run.clone(),
        recover: false,
    };
    let supervisor = tokio::spawn(supervisor::run(cfg, sup));

    let mut finals = Vec::new();
    for a in agents {
        finals.push(a.await.unwrap().unwrap().final_xi);
    }
    supervisor.await.unwrap().unwrap();
    assert_eq!(
        finals, expected.final_xi,
        "a hostile message changed the numbers"
    );

    let mut rejected = [0u64; 3];
    while let Some(sample) = statuses.try_recv() {
        if let Ok(Message::Status {
            header,
            phase: Phase::Finished,
            counters,
            ..
        }) = wire::decode(&sample.payload)
            && let Some(id) = header.sender.agent()
        {
            rejected[id.index()] = counters.rejected;
        }
    }
    // Agents 1 and 3 listen to state/2 and must each have refused every frame; agent 2 does
    // not listen to its own key.
    assert_eq!(
        rejected,
        [frames.len() as u64, 0, frames.len() as u64],
        "rejections per agent"
    );
}
