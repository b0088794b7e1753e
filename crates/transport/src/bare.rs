//! The bare-Zenoh baseline of `flotilla bench`: one ring peer that does what a Flotilla agent's
//! messages do and nothing else — no codec, no rules, no law, no recording — so that the bench
//! can put Flotilla's round rate beside the message pattern it is made of.
//!
//! Peer i of N (1-based) publishes on `bench/<i>` and hears its ring neighbours i ± 1 (mod N;
//! one neighbour when N = 2). Stepped: round r publishes a payload of the given size carrying
//! r, then waits until every neighbour's payload of round r has arrived. Wall: it publishes at a
//! fixed period and never waits. Every peer declares its subscriptions and then its liveliness
//! token `bench/alive/<i>`, and starts once it has seen all N tokens, so that no first
//! publication goes unheard. Publications are reliable with congestion control *block*, as
//! Flotilla's are.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use tokio::sync::mpsc::unbounded_channel;
use zenoh::Wait;
use zenoh::qos::CongestionControl;
use zenoh::sample::SampleKind;

use crate::TransportError;

/// How a bare peer paces its rounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BarePace {
    /// Publish, then wait for every neighbour's value of the same round.
    Stepped,
    /// Publish every `period`; never wait.
    Wall {
        /// The publication period.
        period: Duration,
    },
}

/// One bare ring peer's assignment.
#[derive(Debug, Clone, PartialEq)]
pub struct BarePeer {
    /// This peer, 1…`agents`.
    pub id: u32,
    /// The ring's size N ≥ 2.
    pub agents: u32,
    /// Rounds to run.
    pub rounds: u64,
    /// Bytes per publication (at least 8: the round number).
    pub payload_bytes: usize,
    /// Stepped or wall.
    pub pace: BarePace,
}

/// What one peer measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BareReport {
    /// Seconds from opening the session until every token was seen.
    pub ready_s: f64,
    /// Seconds from the start (every token seen) to the last round's end.
    pub run_s: f64,
    /// Rounds run.
    pub rounds: u64,
}

impl BarePeer {
    /// The ring neighbours of this peer, 1-based, without duplicates.
    ///
    /// ```
    /// use transport::bare::{BarePace, BarePeer};
    /// let peer = |id, agents| BarePeer { id, agents, rounds: 1, payload_bytes: 8, pace: BarePace::Stepped };
    /// assert_eq!(peer(1, 5).neighbours(), vec![2, 5]);
    /// assert_eq!(peer(2, 2).neighbours(), vec![1]);
    /// ```
    pub fn neighbours(&self) -> Vec<u32> {
        let n = self.agents;
        let left = (self.id + n - 2) % n + 1;
        let right = self.id % n + 1;
        let set: BTreeSet<u32> = [left, right]
            .into_iter()
            .filter(|&j| j != self.id)
            .collect();
        set.into_iter().collect()
    }
}

/// Runs one bare peer on a client session to `endpoints` (module doc).
pub async fn run_bare_peer(
    endpoints: &[String],
    peer: &BarePeer,
) -> Result<BareReport, TransportError> {
    if peer.agents < 2 || peer.id == 0 || peer.id > peer.agents || peer.payload_bytes < 8 {
        return Err(TransportError::Config {
            detail: format!(
                "a bare ring peer needs 2 ≤ N, 1 ≤ id ≤ N and at least 8 payload bytes (got id {} of {}, {} bytes)",
                peer.id, peer.agents, peer.payload_bytes
            ),
        });
    }
    let opened = Instant::now();
    let config = crate::client_config(
        endpoints,
        Some(crate::zenoh_transport::DEFAULT_CONNECT_TIMEOUT),
    )?;
    let session = zenoh::open(config)
        .await
        .map_err(|e| TransportError::zenoh("open a session", e))?;
    let neighbours = peer.neighbours();
    let (sender, mut received) = unbounded_channel::<(u32, u64)>();
    let mut subscribers = Vec::new();
    for &j in &neighbours {
        let sender = sender.clone();
        let subscriber = session
            .declare_subscriber(format!("bench/{j}"))
            .callback(move |sample: zenoh::sample::Sample| {
                if sample.kind() == SampleKind::Put {
                    let bytes = sample.payload().to_bytes();
                    if let Some(round) = bytes.get(..8).and_then(|b| b.try_into().ok()) {
                        let _ = sender.send((j, u64::from_le_bytes(round)));
                    }
                }
            })
            .wait()
            .map_err(|e| TransportError::zenoh("declare a bench subscriber", e))?;
        subscribers.push(subscriber);
    }
    let publisher = session
        .declare_publisher(format!("bench/{}", peer.id))
        .congestion_control(CongestionControl::Block)
        .wait()
        .map_err(|e| TransportError::zenoh("declare a bench publisher", e))?;
    let (alive_tx, mut alive_rx) = unbounded_channel::<String>();
    let _watch = session
        .liveliness()
        .declare_subscriber("bench/alive/*")
        .history(true)
        .callback(move |sample: zenoh::sample::Sample| {
            if sample.kind() == SampleKind::Put {
                let _ = alive_tx.send(sample.key_expr().as_str().to_owned());
            }
        })
        .wait()
        .map_err(|e| TransportError::zenoh("watch the bench tokens", e))?;
    let _token = session
        .liveliness()
        .declare_token(format!("bench/alive/{}", peer.id))
        .wait()
        .map_err(|e| TransportError::zenoh("declare the bench token", e))?;
    let mut seen = BTreeSet::new();
    while seen.len() < peer.agents as usize {
        let key = alive_rx.recv().await.ok_or(TransportError::Closed)?;
        seen.insert(key);
    }
    let ready_s = opened.elapsed().as_secs_f64();
    let started = Instant::now();
    let mut payload = vec![0u8; peer.payload_bytes];
    // Per neighbour, the newest round heard (rounds arrive in order on one reliable link).
    let mut heard: Vec<Option<u64>> = vec![None; neighbours.len()];
    let slot = |j: u32| neighbours.iter().position(|&n| n == j);
    for round in 0..peer.rounds {
        payload[..8].copy_from_slice(&round.to_le_bytes());
        publisher
            .put(payload.clone())
            .wait()
            .map_err(|e| TransportError::zenoh("put a bench payload", e))?;
        match peer.pace {
            BarePace::Stepped => {
                while heard.iter().any(|h| h.is_none_or(|r| r < round)) {
                    let (j, r) = received.recv().await.ok_or(TransportError::Closed)?;
                    if let Some(i) = slot(j) {
                        heard[i] = Some(heard[i].map_or(r, |h| h.max(r)));
                    }
                }
            }
            BarePace::Wall { period } => {
                while let Ok((j, r)) = received.try_recv() {
                    if let Some(i) = slot(j) {
                        heard[i] = Some(r);
                    }
                }
                let due = started + period.mul_f64((round + 1) as f64);
                tokio::time::sleep_until(due.into()).await;
            }
        }
    }
    let run_s = started.elapsed().as_secs_f64();
    // The end barrier: a peer declares `bench/done/<i>` once it has heard its neighbours' last
    // round and closes once every peer has, so that no last publication is lost to a close.
    let (done_tx, mut done_rx) = unbounded_channel::<String>();
    let _done_watch = session
        .liveliness()
        .declare_subscriber("bench/done/*")
        .history(true)
        .callback(move |sample: zenoh::sample::Sample| {
            if sample.kind() == SampleKind::Put {
                let _ = done_tx.send(sample.key_expr().as_str().to_owned());
            }
        })
        .wait()
        .map_err(|e| TransportError::zenoh("watch the bench done tokens", e))?;
    let _done = session
        .liveliness()
        .declare_token(format!("bench/done/{}", peer.id))
        .wait()
        .map_err(|e| TransportError::zenoh("declare the bench done token", e))?;
    let mut done = BTreeSet::new();
    while done.len() < peer.agents as usize {
        let key = done_rx.recv().await.ok_or(TransportError::Closed)?;
        done.insert(key);
    }
    drop(subscribers);
    session
        .close()
        .await
        .map_err(|e| TransportError::zenoh("close the bench session", e))?;
    Ok(BareReport {
        ready_s,
        run_s,
        rounds: peer.rounds,
    })
}
