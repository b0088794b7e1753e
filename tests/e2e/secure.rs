//! Secure runs (docs/SECURITY.md): TLS with mutual authentication on every link and the
//! router's per-process access control. A secure stepped launch gives `simulate`'s numbers; a
//! client without a certificate, or with a certificate of another authority, cannot connect to
//! `flotilla router --tls-dir`; agent 2's own certificate cannot put on `state/3` of a live run
//! (nothing arrives, and the run's files equal `simulate`'s byte for byte).
//!
//! The in-process counterparts (the same router configuration, no `flotilla` processes) are the
//! tests of `crates/transport/src/tls.rs`.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::*;
use transport::tls::{Identity, TlsDir, secure_client_config};
use transport::{PublishOptions, Transport, ZenohTransport, client_config};
use wire::keys::{self, RunId};
use wire::{AgentId, Header, Message, Sender};

/// How long a client that should fail may try to connect.
const QUICK: Option<Duration> = Some(Duration::from_secs(2));

/// `flotilla certs make` of a fresh folder for `agents` agents.
fn make_certs(name: &str, agents: u32) -> RunDir {
    let dir = fresh_dir(name);
    let made = run(&[
        "certs",
        "make",
        dir.to_str().expect("utf-8"),
        "--agents",
        &agents.to_string(),
    ]);
    assert_eq!(made.code(), 0, "certs make: {}", made.stderr);
    dir
}

/// `flotilla router --tls-dir DIR --agents N` on a free loopback TLS port; its endpoint.
fn start_secure_router(certs: &Path, agents: u32) -> (Reaped, String) {
    let (certs, agents) = (certs.to_str().expect("utf-8"), agents.to_string());
    let (router, endpoint, _) = start_router(&[
        "--listen",
        "tls/127.0.0.1:0",
        "--tls-dir",
        certs,
        "--agents",
        &agents,
    ]);
    assert!(endpoint.starts_with("tls/127.0.0.1:"), "{endpoint}");
    (router, endpoint)
}

#[test]
fn a_secure_stepped_launch_of_consensus_six_equals_simulate() {
    let scenario = repo("scenarios/consensus-six.toml");
    let launched = fresh_dir("secure-six");
    let simulated = fresh_dir("secure-six-simulate");
    let scenario_arg = scenario.to_str().expect("utf-8");
    let finished = run(&[
        "launch",
        scenario_arg,
        "--secure",
        "--out",
        launched.to_str().expect("utf-8"),
        "--progress",
        "none",
    ]);
    assert_eq!(finished.code(), 0, "launch --secure: {}", finished.stderr);
    assert!(
        launched.join("tls/ca.pem").is_file(),
        "the run's throwaway authority is kept in its folder"
    );
    assert_no_process_left(&launched);
    simulate(&scenario, &simulated, 0);
    assert_same_run_files(&launched, &simulated);
}

#[test]
fn clients_without_a_certificate_of_the_run_cannot_connect_to_a_secure_router() {
    let certs = make_certs("secure-strangers", 2);
    let other = make_certs("secure-strangers-other-ca", 2);
    let (_router, endpoint) = start_secure_router(&certs, 2);
    let runtime = runtime();
    let endpoints = std::slice::from_ref(&endpoint);
    let run_ca = TlsDir::new(&certs).ca();
    let opens = |config| runtime.block_on(ZenohTransport::open(config)).is_ok();

    // A certificate of another authority, which trusts the run's authority (so only the
    // client's certificate can fail).
    std::fs::copy(&run_ca, TlsDir::new(&other).ca()).expect("trust the run's CA");
    let foreign = secure_client_config(endpoints, &TlsDir::new(&other), Identity::Agent(1), QUICK)
        .expect("config");
    assert!(!opens(foreign), "a certificate of another CA connected");

    // TLS that trusts the router but presents no certificate.
    let mut bare = client_config(endpoints, QUICK).expect("config");
    bare.insert_json5(
        "transport/link/tls/root_ca_certificate",
        &serde_json::to_string(&run_ca).expect("a path"),
    )
    .expect("root_ca_certificate");
    assert!(!opens(bare), "a client without a certificate connected");

    // Plain TCP to the TLS port.
    let plain = client_config(&[endpoint.replacen("tls/", "tcp/", 1)], QUICK).expect("config");
    assert!(!opens(plain), "a plain TCP client connected");

    // The run's own certificate does connect.
    let own = secure_client_config(endpoints, &TlsDir::new(&certs), Identity::Agent(1), QUICK)
        .expect("config");
    let client = runtime
        .block_on(ZenohTransport::open(own))
        .expect("agent-1's certificate connects");
    runtime.block_on(async { client.close() }).expect("close");
    eprintln!(
        "secure router {endpoint}: another CA's certificate, no certificate and plain TCP refused; \
         the run's certificate accepted"
    );
}

/// A well-formed `State` of `sender`: what a plain run would accept on that sender's key.
fn state(run: &str, sender: Sender, stamp: u64, p: usize) -> Vec<u8> {
    wire::encode(&Message::State {
        header: Header::new(run, sender, stamp, stamp as f64 * 0.01),
        xi: vec![9.0; p],
    })
}

#[test]
fn agent_2s_certificate_cannot_put_on_state_3_of_a_live_run() {
    const FIXTURE: &str = "tests/fixtures/launch-hostile.toml";
    const FORGED: u64 = 200;
    let scenario = repo(FIXTURE);
    let text = std::fs::read_to_string(&scenario).expect("read the fixture");
    let parsed = laws::Scenario::from_toml_str(&text, FIXTURE).expect("a valid fixture");
    let agents = u32::try_from(parsed.topology.agents()).expect("a few agents");
    let p = laws::state_len(&parsed).expect("agents that run as processes");
    // Who listens to state/2: the agents with an in-link from agent 2 (docs/PROTOCOL.md §9.1).
    let graph = &parsed.topology.graphs()[0];
    let listeners_of_2 = (0..parsed.topology.agents())
        .filter(|&i| graph.in_neighbours(i).iter().any(|e| e.from == 1))
        .count() as u64;

    let certs = make_certs("secure-intruder-certs", agents);
    let (_router, endpoint) = start_secure_router(&certs, agents);
    let run_id = RunId::new(&format!("intruder-{}", std::process::id())).expect("a run id");
    let launched = fresh_dir("secure-intruder");
    let started = Instant::now();
    let mut launcher = Reaped(
        Command::new(flotilla())
            .args(["launch", scenario.to_str().expect("utf-8"), "--out"])
            .arg(&launched)
            .args(["--router", &endpoint, "--tls-dir"])
            .arg(&certs)
            .args(["--run-id", run_id.as_str(), "--progress", "none"])
            .env("NO_COLOR", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start flotilla launch"),
    );

    let runtime = runtime();
    let tls = TlsDir::new(&certs);
    let endpoints = std::slice::from_ref(&endpoint);
    let open = |identity| {
        let config = secure_client_config(endpoints, &tls, identity, None).expect("config");
        runtime
            .block_on(ZenohTransport::open(config))
            .expect("a client of the run's CA connects")
    };
    let listener = open(Identity::Launcher);
    let intruder = open(Identity::Agent(2));
    let mut states = listener
        .subscribe(&keys::state_all(&run_id))
        .expect("subscribe");
    let mut telemetry = listener
        .subscribe(&keys::telemetry_all(&run_id))
        .expect("subscribe");
    let id = |i| AgentId::new(i).expect("ids start at 1");
    let forged_key = keys::state(&run_id, id(3));
    let own_key = keys::state(&run_id, id(2));
    let (forged, own) = runtime.block_on(async {
        // The run is going once telemetry of a tick after 0 arrives.
        let tick = loop {
            let sample = tokio::time::timeout(HANG_GUARD, telemetry.recv())
                .await
                .expect("telemetry before the hang guard")
                .expect("the subscription is open");
            if let Ok(message) = wire::decode(&sample.payload)
                && message.header().stamp > 0
            {
                break message.header().stamp;
            }
        };
        let forged_publisher = intruder
            .declare_publisher(&forged_key, PublishOptions::default())
            .expect("a publisher on state/3 (declaring is not refused; putting is)");
        let own_publisher = intruder
            .declare_publisher(&own_key, PublishOptions::default())
            .expect("a publisher on state/2");
        // Agent 3's states for the ticks ahead, where an accepted one would be used.
        let forged: Vec<Vec<u8>> = (0..FORGED)
            .map(|k| state(run_id.as_str(), Sender::Agent(3), tick + 20 + k, p))
            .collect();
        for frame in &forged {
            forged_publisher.put(frame.clone()).expect("put");
        }
        // Then one frame on agent 2's own key, which the router lets through: a frame of
        // another run, so the agents that hear it reject it. Same session, same link, so a
        // forged frame that got through would arrive before it.
        let own = state("another-run", Sender::Agent(2), tick + 20, p);
        own_publisher.put(own.clone()).expect("put");
        let mut forged_seen = 0u64;
        loop {
            let sample = tokio::time::timeout(HANG_GUARD, states.recv())
                .await
                .expect("agent 2's own frame before the hang guard")
                .expect("the subscription is open");
            if sample.key == forged_key && forged.contains(&sample.payload) {
                forged_seen += 1;
            }
            if sample.key == own_key && sample.payload == own {
                break;
            }
        }
        (forged_seen, own)
    });
    assert_eq!(forged, 0, "forged frames on state/3 reached a subscriber");
    drop(own);

    let status = launcher.wait_within_guard(started);
    assert_eq!(status.code(), Some(0), "the run is unharmed");
    assert_no_process_left(&launched);
    runtime.block_on(async {
        listener.close().expect("close");
        intruder.close().expect("close");
    });
    // Only the frame on agent 2's own key reached the agents: its listeners rejected it.
    let rejected = summary(&launched)["messages"]["rejected"]
        .as_u64()
        .expect("messages.rejected");
    assert_eq!(rejected, listeners_of_2, "rejections counted by the agents");
    let simulated = fresh_dir("secure-intruder-simulate");
    simulate(&scenario, &simulated, 0);
    assert_same_run_files(&launched, &simulated);
    eprintln!(
        "secure intruder: {FORGED} of agent 3's states put with agent-2's certificate, 0 arrived; \
         the one frame on state/2 arrived and was rejected by its {listeners_of_2} listeners; \
         telemetry.csv and events.jsonl equal simulate's"
    );
}
