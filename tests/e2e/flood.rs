//! Hostile traffic at volume (docs/PROTOCOL.md §6, docs/SECURITY.md): random frames and
//! mutations of a corpus of valid frames, pushed at the decoder directly (10⁶ in-process, through
//! `wire::accept`, the one call a receiver makes) and at a live stepped run's keys (10⁶, all
//! published while the run goes on). Nothing may be applied, nothing may panic, every frame must
//! be counted as rejected, and the run's files must equal `simulate`'s.
//!
//! The corpus holds well-formed frames of every kind an agent receives (`State`, `Join`,
//! `Replay`, and `Telemetry`, `Event` of the wrong kind for those keys), from every agent, of a
//! *foreign* run whose id shares no byte with the real one's. A mutant is random bytes, or a
//! corpus frame with at most 8 bytes flipped, set, inserted or deleted, truncated, extended by
//! random bytes, or spliced from two corpus frames. So no mutant can carry the real run's id (16
//! bytes, none of them in the foreign id): each must be refused — by the decoder or by the checks
//! — and a frame that got through would be a failure of those, not luck.

use std::process::{Command, Stdio};
use std::time::Instant;

use crate::support::*;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use transport::{PublishOptions, Transport, ZenohTransport};
use wire::keys::{self, RunId};
use wire::{AgentEvent, AgentId, Expected, Header, Message, Sender};

const FIXTURE: &str = "tests/fixtures/launch-flood.toml";
/// Frames given to the decoder in-process.
const DECODER_FRAMES: u64 = 1_000_000;
/// Frames published at the live run's keys.
const LIVE_FRAMES: u64 = 1_000_000;
/// The foreign run of the corpus: upper-case letters only, the real ids have none.
const FOREIGN_RUN: &str = "QXZWQXZWQXZWQXZW";

/// The real run's id: 16 bytes of lower-case letters, digits and '-'.
fn real_run() -> RunId {
    let id = format!("flood-{:010}", std::process::id());
    assert!(!id.bytes().any(|b| FOREIGN_RUN.as_bytes().contains(&b)));
    RunId::new(&id).expect("a run id")
}

/// Well-formed frames of the foreign run: every kind an agent receives, from agents 1…`agents`.
fn corpus(agents: u32, p: usize) -> Vec<Vec<u8>> {
    let mut frames = Vec::new();
    for j in 1..=agents {
        let header = |stamp: u64| Header::new(FOREIGN_RUN, Sender::Agent(j), stamp, 0.5);
        for stamp in [0, 7, 300, 1 << 20] {
            frames.push(wire::encode(&Message::State {
                header: header(stamp),
                xi: vec![0.25 * f64::from(j); p],
            }));
        }
        frames.push(wire::encode(&Message::State {
            header: header(9),
            xi: vec![1e300, -1e-300],
        }));
        frames.push(wire::encode(&Message::Join {
            header: header(11),
            start_stamp: 40,
        }));
        frames.push(wire::encode(&Message::Replay {
            header: header(12),
            from_stamp: 3,
        }));
        frames.push(wire::encode(&Message::Telemetry {
            header: header(13),
            xi: vec![1.0; p],
            vehicle: None,
        }));
        frames.push(wire::encode(&Message::Event {
            header: header(14),
            event: AgentEvent::NeighbourLost {
                agent: j % agents + 1,
            },
        }));
    }
    frames
}

/// Random frames and mutants of the corpus (see the module documentation).
struct Mutator {
    rng: ChaCha8Rng,
    corpus: Vec<Vec<u8>>,
}

impl Mutator {
    fn frame(&mut self) -> Vec<u8> {
        let rng = &mut self.rng;
        let mut frame = self.corpus[rng.random_range(0..self.corpus.len())].clone();
        let at = |rng: &mut ChaCha8Rng, len: usize| rng.random_range(0..len.max(1));
        match rng.random_range(0..9u8) {
            0 => {
                let mut random = vec![0u8; rng.random_range(0..200)];
                rng.fill_bytes(&mut random);
                return random;
            }
            1 => {
                for _ in 0..rng.random_range(1..=8) {
                    let i = at(rng, frame.len());
                    frame[i] ^= 1 << rng.random_range(0..8);
                }
            }
            2 => {
                for _ in 0..rng.random_range(1..=8) {
                    let i = at(rng, frame.len());
                    frame[i] = rng.random();
                }
            }
            3 => frame.truncate(at(rng, frame.len())),
            4 => {
                let i = at(rng, frame.len());
                for _ in 0..rng.random_range(1..=8) {
                    frame.insert(i, rng.random());
                }
            }
            5 => {
                let i = at(rng, frame.len());
                let n = rng.random_range(1..=8).min(frame.len() - i);
                frame.drain(i..i + n);
            }
            6 => {
                let other = &self.corpus[rng.random_range(0..self.corpus.len())];
                let cut = at(rng, frame.len().min(other.len()));
                frame.truncate(cut);
                frame.extend_from_slice(&other[cut..]);
            }
            7 => {
                for _ in 0..rng.random_range(1..=8) {
                    frame.push(rng.random());
                }
            }
            // The corpus frame as it is: valid, of the foreign run.
            _ => {}
        }
        frame
    }
}

/// The attacked keys of agent j: its state, join and replay keys, and who listens to each.
fn attacked_keys(run: &RunId, agents: u32, listeners_of_state: &[u64]) -> Vec<(String, u64)> {
    let mut attacked = Vec::new();
    for j in 1..=agents {
        let id = AgentId::new(j).expect("ids start at 1");
        attacked.push((keys::state(run, id), listeners_of_state[j as usize - 1]));
        attacked.push((keys::join(run, id), u64::from(agents)));
        attacked.push((keys::replay(run, id), 1));
    }
    attacked
}

struct Fixture {
    agents: u32,
    p: usize,
    ticks: u64,
    /// Listeners of state/<j>: the agents with an in-link from j (docs/PROTOCOL.md §9.1).
    listeners_of_state: Vec<u64>,
}

fn fixture() -> Fixture {
    let text = std::fs::read_to_string(repo(FIXTURE)).expect("read the fixture");
    let scenario = laws::Scenario::from_toml_str(&text, FIXTURE).expect("a valid fixture");
    let n = scenario.topology.agents();
    let graph = &scenario.topology.graphs()[0];
    Fixture {
        agents: u32::try_from(n).expect("a few agents"),
        p: laws::state_len(&scenario).expect("agents that run as processes"),
        ticks: scenario.run.ticks(),
        listeners_of_state: (0..n)
            .map(|j| {
                (0..n)
                    .filter(|&i| graph.in_neighbours(i).iter().any(|e| e.from == j))
                    .count() as u64
            })
            .collect(),
    }
}

#[test]
fn a_million_random_and_mutated_frames_at_the_decoder_are_all_rejected() {
    let fixture = fixture();
    let run = real_run();
    let attacked = attacked_keys(&run, fixture.agents, &fixture.listeners_of_state);
    let expected: Vec<Expected> = attacked
        .iter()
        .map(|(key, _)| Expected::for_key(&run, key))
        .collect();
    let mut mutator = Mutator {
        rng: ChaCha8Rng::seed_from_u64(11),
        corpus: corpus(fixture.agents, fixture.p),
    };
    let mut labels = std::collections::BTreeMap::<&'static str, u64>::new();
    let (mut applied, mut panics) = (0u64, 0u64);
    for n in 0..DECODER_FRAMES {
        let frame = mutator.frame();
        let expected = &expected[n as usize % expected.len()];
        match std::panic::catch_unwind(|| wire::accept(&frame, expected)) {
            Ok(Ok(message)) => {
                applied += 1;
                eprintln!("accepted: {message:?} from {frame:?}");
            }
            Ok(Err(e)) => *labels.entry(e.label()).or_default() += 1,
            Err(_) => panics += 1,
        }
    }
    let rejected: u64 = labels.values().sum();
    eprintln!(
        "decoder: {DECODER_FRAMES} frames, {rejected} rejected, {applied} applied, {panics} \
         panics; by reason {labels:?}"
    );
    assert_eq!((applied, panics, rejected), (0, 0, DECODER_FRAMES));
}

/// The newest stamp among the telemetry frames waiting in `telemetry`.
fn newest_stamp(telemetry: &mut transport::Subscription, newest: u64) -> u64 {
    let mut newest = newest;
    while let Some(sample) = telemetry.try_recv() {
        if let Ok(message) = wire::decode(&sample.payload) {
            newest = newest.max(message.header().stamp);
        }
    }
    newest
}

#[test]
fn a_flood_of_random_and_mutated_frames_at_a_live_run_is_all_rejected() {
    let fixture = fixture();
    let run = real_run();
    let attacked = attacked_keys(&run, fixture.agents, &fixture.listeners_of_state);
    let (_router, endpoint, _) = start_router(&["--listen", "tcp/127.0.0.1:0"]);
    let launched = fresh_dir("flood-launch");
    let started = Instant::now();
    let mut launcher = Reaped(
        Command::new(flotilla())
            .args(["launch", repo(FIXTURE).to_str().expect("utf-8"), "--out"])
            .arg(&launched)
            .args(["--router", &endpoint, "--run-id", run.as_str()])
            .args(["--progress", "none"])
            // Every rejection is a warning in the agents' logs: keep them small.
            .env("FLOTILLA_LOG", "error")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start flotilla launch"),
    );
    let runtime = runtime();
    let client = runtime
        .block_on(ZenohTransport::client(std::slice::from_ref(&endpoint)))
        .expect("a Zenoh client of the router");
    let mut telemetry = client
        .subscribe(&keys::telemetry_all(&run))
        .expect("subscribe to telemetry");
    // The run is going once telemetry of a tick after 0 arrives.
    let first = runtime.block_on(async {
        loop {
            let sample = tokio::time::timeout(HANG_GUARD, telemetry.recv())
                .await
                .expect("telemetry before the hang guard")
                .expect("the subscription is open");
            if let Ok(message) = wire::decode(&sample.payload)
                && message.header().stamp > 0
            {
                break message.header().stamp;
            }
        }
    });
    let publishers: Vec<transport::Publisher> = attacked
        .iter()
        .map(|(key, _)| {
            client
                .declare_publisher(key, PublishOptions::default())
                .expect("a publisher on an agent's key")
        })
        .collect();
    let mut mutator = Mutator {
        rng: ChaCha8Rng::seed_from_u64(12),
        corpus: corpus(fixture.agents, fixture.p),
    };
    let mut choose = ChaCha8Rng::seed_from_u64(13);
    let flood_started = Instant::now();
    let (mut published, mut expected_rejections, mut newest) = (0u64, 0u64, first);
    // The run must still be going when the last frame arrives: the fixture is long enough that
    // a flooded run is far from its end after 10⁶ frames (measured: at about tick 100 of 6,000).
    while published < LIVE_FRAMES {
        assert!(
            newest < fixture.ticks * 9 / 10,
            "the run reached tick {newest} of {} after only {published} frames: lengthen {FIXTURE}",
            fixture.ticks
        );
        for _ in 0..256 {
            let k = choose.random_range(0..attacked.len());
            publishers[k].put(mutator.frame()).expect("publish a frame");
            published += 1;
            expected_rejections += attacked[k].1;
        }
        newest = newest_stamp(&mut telemetry, newest);
    }
    let flood_secs = flood_started.elapsed().as_secs_f64();

    let status = launcher.wait_within_guard(started);
    assert_eq!(status.code(), Some(0), "the run survives the flood");
    assert_no_process_left(&launched);
    assert_no_panic_in_logs(&launched);
    drop(publishers);
    runtime
        .block_on(async { client.close() })
        .expect("close the client");

    let launched_summary = summary(&launched);
    let rejected = launched_summary["messages"]["rejected"]
        .as_u64()
        .expect("messages.rejected");
    let simulated = fresh_dir("flood-simulate");
    simulate(&repo(FIXTURE), &simulated, 0);
    let reference = summary(&simulated);
    eprintln!(
        "live: {published} frames in {flood_secs:.1} s on {} keys from tick {first} to about \
         {newest} of {}; {expected_rejections} deliveries to listeners, {rejected} counted \
         rejected, 0 applied (telemetry.csv and events.jsonl equal simulate's)",
        attacked.len(),
        fixture.ticks
    );
    assert_eq!(
        rejected, expected_rejections,
        "every delivery of every frame counted as rejected"
    );
    for counter in ["sent", "received", "dropped"] {
        assert_eq!(
            launched_summary["messages"][counter], reference["messages"][counter],
            "messages.{counter}: rejected frames count as neither received nor dropped"
        );
    }
    assert_same_run_files(&launched, &simulated);
}
