//! Hostile messages against a real run (docs/PROTOCOL.md §6): while a stepped
//! `flotilla launch` goes on, the test — a Zenoh client of the same router — publishes garbage
//! on every agent's `state/<j>` key: random bytes, truncated and corrupted frames, another run's
//! id, wrong frame and header versions, spoofed senders, NaN and ±∞ in ξ and in the header's
//! time, the wrong dimension, an oversized frame. Every listening agent must reject and count
//! each frame, apply none (the numbers equal `flotilla simulate` to 1e-12) and never panic (the
//! run ends with exit code 0), and no process may be left.
//!
//! The in-memory counterpart, one agent's key and exact per-agent counts, is
//! `crates/agent/tests/suite/rejection.rs`.

use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Instant;

use crate::support::*;
use rand::{Rng, SeedableRng};
use transport::{PublishOptions, Transport, ZenohTransport};
use wire::keys::{self, RunId};
use wire::{Header, Message, Sender};

const FIXTURE: &str = "tests/fixtures/launch-hostile.toml";

/// A `State` frame of agent `sender` (1-based) in `run`.
fn state(run: &str, sender: Sender, stamp: u64, xi: Vec<f64>) -> Vec<u8> {
    wire::encode(&Message::State {
        header: Header::new(run, sender, stamp, stamp as f64 * 0.01),
        xi,
    })
}

/// The hostile frames for key `state/<j>` of `run` (agents 1…`agents`, ξ of dimension `p`),
/// with stamps from `stamp` on (ahead of the run, where a wrongly accepted value would be used).
fn hostile_frames(
    run: &str,
    j: u32,
    agents: u32,
    p: usize,
    stamp: u64,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Vec<(&'static str, Vec<u8>)> {
    let me = Sender::Agent(j);
    let good = |s: u64| state(run, me, stamp + s, vec![9.0; p]);
    let with_xi = |s: u64, value: f64| {
        let mut xi = vec![0.5; p];
        xi[p - 1] = value;
        state(run, me, stamp + s, xi)
    };
    let mut random = vec![0u8; 48];
    rng.fill_bytes(&mut random);
    let mut random_after_magic = good(0);
    rng.fill_bytes(&mut random_after_magic[4..]);
    let mut bad_magic = good(1);
    bad_magic[0] = b'X';
    let mut frame_version = good(2);
    frame_version[2] = 99;
    let mut header_version = Header::new(run, me, stamp + 3, 0.0);
    header_version.version = wire::PROTOCOL_VERSION + 1;
    let header_version = wire::encode(&Message::State {
        header: header_version,
        xi: vec![9.0; p],
    });
    let mut trailing = good(4);
    trailing.push(0);
    let mut nan_time = Header::new(run, me, stamp + 5, 0.0);
    nan_time.time = f64::NAN;
    let nan_time = wire::encode(&Message::State {
        header: nan_time,
        xi: vec![9.0; p],
    });
    let other_agent = Sender::Agent(j % agents + 1);
    vec![
        ("random bytes", random),
        ("random body after a valid prefix", random_after_magic),
        ("empty", Vec::new()),
        ("magic only", b"FL".to_vec()),
        ("truncated header", good(6)[..7].to_vec()),
        ("truncated body", {
            let frame = good(7);
            frame[..frame.len() - 1].to_vec()
        }),
        ("bad magic", bad_magic),
        ("trailing bytes", trailing),
        ("too large", vec![0x46; wire::MAX_MESSAGE_BYTES + 1]),
        ("wrong frame version", frame_version),
        ("wrong header version", header_version),
        (
            "foreign run",
            state("another-run", me, stamp + 8, vec![9.0; p]),
        ),
        (
            "spoofed agent",
            state(run, other_agent, stamp + 9, vec![9.0; p]),
        ),
        (
            "spoofed supervisor",
            state(run, Sender::Supervisor, stamp + 10, vec![9.0; p]),
        ),
        (
            "agent id 0",
            state(run, Sender::Agent(0), stamp + 11, vec![9.0; p]),
        ),
        ("NaN in ξ", with_xi(12, f64::NAN)),
        ("+∞ in ξ", with_xi(13, f64::INFINITY)),
        ("−∞ in ξ", with_xi(14, f64::NEG_INFINITY)),
        ("NaN time", nan_time),
        ("ξ too long", state(run, me, stamp + 15, vec![9.0; p + 1])),
        ("ξ too short", state(run, me, stamp + 16, vec![9.0; p - 1])),
    ]
}

/// The run id from the launcher's log line "launching NAME (FILE) as run RUN-ID into DIR".
fn run_id_from(lines: &mpsc::Receiver<String>, seen: &mut Vec<String>) -> RunId {
    loop {
        let line = lines
            .recv_timeout(HANG_GUARD)
            .unwrap_or_else(|e| panic!("no run id from the launcher ({e}); stderr: {seen:#?}"));
        seen.push(line.clone());
        if let Some(rest) = line.split(" as run ").nth(1) {
            let id = rest.split_whitespace().next().expect("a run id");
            return RunId::new(id).expect("a valid run id");
        }
    }
}

/// Makes the frames to publish on `state/<j>`: (run, j, agents, p, first stamp, rng).
type FrameMaker =
    fn(&str, u32, u32, usize, u64, &mut rand_chacha::ChaCha8Rng) -> Vec<(&'static str, Vec<u8>)>;

/// What an attack on a launch saw.
struct Attack {
    /// The launch's `summary.json`.
    launched: serde_json::Value,
    /// `flotilla simulate` of the same file.
    reference: serde_json::Value,
    /// Frames published, over all keys.
    published: usize,
    /// Σ_j frames on state/<j> × listeners of state/<j>.
    expected_rejections: u64,
    /// Listeners of each state key.
    listeners: Vec<usize>,
    /// The kinds of frame, in publication order.
    kinds: Vec<&'static str>,
    /// The tick the run had reached when the attack began.
    tick: u64,
    /// Wall seconds of the launch.
    launch_secs: f64,
}

/// Launches the fixture through a standalone router, publishes `make`'s frames on every
/// agent's state key once the run is going, and waits for the launch to end: exit code 0, no
/// process left, no panic in any log.
fn attack(make: FrameMaker) -> Attack {
    let started = Instant::now();
    let scenario_path = repo(FIXTURE);
    let text = std::fs::read_to_string(&scenario_path).expect("read the fixture");
    let scenario = laws::Scenario::from_toml_str(&text, FIXTURE).expect("a valid fixture");
    let agents = scenario.topology.agents();
    let p = laws::state_len(&scenario).expect("agents that run as processes");
    assert!(p >= 2, "the fixture needs p ≥ 2 for the short-ξ frame");
    assert_eq!(scenario.topology.graphs().len(), 1, "one fixed graph");
    assert!(
        scenario.faults.is_empty(),
        "nobody dies: listeners are fixed"
    );
    // Who listens to state/<j>: the agents with an in-link from j (docs/PROTOCOL.md §9.1).
    let graph = &scenario.topology.graphs()[0];
    let listeners: Vec<usize> = (0..agents)
        .map(|j| {
            (0..agents)
                .filter(|&i| graph.in_neighbours(i).iter().any(|e| e.from == j))
                .count()
        })
        .collect();

    let (router, endpoint, _router_lines) = start_router(&["--listen", "tcp/127.0.0.1:0"]);
    let runtime = runtime();
    let client = runtime
        .block_on(ZenohTransport::client(std::slice::from_ref(&endpoint)))
        .expect("a Zenoh client of the router");

    let out = fresh_dir("hostile-launch");
    let mut launcher = Command::new(flotilla())
        .args(["launch", scenario_path.to_str().expect("utf-8"), "--out"])
        .arg(&out)
        .args(["--router", &endpoint, "--progress", "none"])
        .env("FLOTILLA_LOG", "info")
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start flotilla launch");
    let stdout = lines_of(launcher.stdout.take().expect("piped stdout"));
    let stderr = lines_of(launcher.stderr.take().expect("piped stderr"));
    let mut launcher = Reaped(launcher);
    let mut seen = Vec::new();
    let run = run_id_from(&stderr, &mut seen);

    // The run is going once telemetry of a tick after 0 arrives.
    let mut telemetry = client
        .subscribe(&keys::telemetry_all(&run))
        .expect("subscribe to telemetry");
    let ticks = scenario.run.ticks();
    let tick = runtime.block_on(async {
        loop {
            let sample = tokio::time::timeout(HANG_GUARD, telemetry.recv())
                .await
                .expect("telemetry before the hang guard")
                .expect("the subscription is open");
            if let Ok(message) = wire::decode(&sample.payload) {
                let stamp = message.header().stamp;
                if stamp > 0 {
                    break stamp;
                }
            }
        }
    });
    assert!(
        tick < ticks / 2,
        "the run must still have most of its ticks ahead (at {tick} of {ticks})"
    );

    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2004);
    let mut published = 0;
    let mut expected_rejections = 0;
    let mut kinds = Vec::new();
    for j in 1..=agents as u32 {
        let publisher = client
            .declare_publisher(
                &keys::state(&run, wire::AgentId::new(j).expect("ids start at 1")),
                PublishOptions::default(),
            )
            .expect("declare a publisher on the agent's key");
        let frames = make(run.as_str(), j, agents as u32, p, tick + 20, &mut rng);
        for (kind, frame) in &frames {
            publisher
                .put(frame.clone())
                .expect("publish a hostile frame");
            if j == 1 {
                kinds.push(*kind);
            }
        }
        published += frames.len();
        expected_rejections += (frames.len() * listeners[j as usize - 1]) as u64;
    }

    let status = launcher.wait_within_guard(started);
    let launch_secs = started.elapsed().as_secs_f64();
    seen.extend(stderr.try_iter());
    let printed: Vec<String> = stdout.try_iter().collect();
    assert_eq!(
        status.code(),
        Some(0),
        "the launch must survive the attack\nstdout: {printed:#?}\nstderr: {seen:#?}"
    );
    assert_no_process_left(&out);
    assert_no_panic_in_logs(&out);
    runtime
        .block_on(async { client.close() })
        .expect("close the client");
    drop(router);

    let simulated = fresh_dir("hostile-simulate");
    simulate(&scenario_path, &simulated, 0);
    Attack {
        launched: summary(&out),
        reference: summary(&simulated),
        published,
        expected_rejections,
        listeners,
        kinds,
        tick,
        launch_secs,
    }
}

/// Every frame rejected and counted by every listener, none applied.
fn assert_rejected_and_never_applied(attack: &Attack) {
    let rejected = attack.launched["messages"]["rejected"]
        .as_u64()
        .expect("messages.rejected");
    assert!(
        rejected >= attack.expected_rejections,
        "{rejected} rejections counted; {} frames on state keys with {:?} listeners each should \
         give at least {} ({:?})",
        attack.published,
        attack.listeners,
        attack.expected_rejections,
        attack.kinds
    );
    let difference = largest_difference(&finals(&attack.launched), &finals(&attack.reference));
    assert!(
        difference <= 1e-12,
        "a hostile frame changed the numbers: launch and simulate differ by {difference:e}"
    );
    for counter in ["sent", "received", "dropped"] {
        assert_eq!(
            attack.launched["messages"][counter], attack.reference["messages"][counter],
            "messages.{counter}: rejected frames must not count as received or dropped"
        );
    }
    eprintln!(
        "hostile: published {} frames ({} kinds × {} keys) from tick {}, listeners {:?}, \
         expected ≥ {} rejections, counted {rejected}; final difference {difference:e}; \
         launch {:.1} s",
        attack.published,
        attack.kinds.len(),
        attack.listeners.len(),
        attack.tick,
        attack.listeners,
        attack.expected_rejections,
        attack.launch_secs
    );
}

#[test]
fn hostile_frames_on_every_state_key_are_rejected_counted_and_never_applied() {
    assert_rejected_and_never_applied(&attack(hostile_frames));
}

/// Well-formed messages of the wrong kind for the key: a `Join` and a `Telemetry` of agent j,
/// published on `state/<j>`.
fn wrong_kind_frames(
    run: &str,
    j: u32,
    _agents: u32,
    p: usize,
    stamp: u64,
    _rng: &mut rand_chacha::ChaCha8Rng,
) -> Vec<(&'static str, Vec<u8>)> {
    let header = Header::new(run, Sender::Agent(j), stamp, stamp as f64 * 0.01);
    vec![
        (
            "join on the state key",
            wire::encode(&Message::Join {
                header: header.clone(),
                start_stamp: stamp + 500,
            }),
        ),
        (
            "telemetry on the state key",
            wire::encode(&Message::Telemetry {
                header,
                xi: vec![9.0; p],
                vehicle: None,
            }),
        ),
    ]
}

#[test]
fn messages_of_the_wrong_kind_for_the_key_are_rejected_too() {
    assert_rejected_and_never_applied(&attack(wrong_kind_frames));
}
