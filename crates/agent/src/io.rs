//! The agent's side of the transport: its publishers, its subscriptions merged into one
//! inbound stream, inbound checking, and the counters of what went out and what was refused.
//!
//! Every inbound frame passes `wire::accept` (decode, version, run id, sender = key, finite
//! numbers); a refused frame is counted and logged, never applied (docs/PROTOCOL.md §6).

use std::collections::{BTreeSet, HashMap};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use rules::Watched;
use tokio::sync::mpsc::{UnboundedReceiver, UnboundedSender, unbounded_channel};
use tokio::task::JoinHandle;
use transport::{
    Alive, Delivery, LivelinessToken, PublishOptions, Publisher, Queryable, Subscriber, Transport,
    TransportError,
};
use wire::keys::{self, KeyKind, RunId};
use wire::{
    AgentEvent, AgentId, AgentTiming, Command, Counters, Expected, Header, Measures, Message,
    Phase, Sender, VehicleSample,
};

use crate::clock::RunClock;

/// What the loop learns from the outside world.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    /// A neighbour's state.
    State {
        /// Sender.
        sender: AgentId,
        /// Its tick.
        stamp: u64,
        /// Its ξ.
        xi: Vec<f64>,
        /// When it was sent, microseconds after the run's origin on the sender's clock.
        sent_us: u64,
    },
    /// An agent (re)joined from `start_stamp`.
    Join {
        /// Sender.
        sender: AgentId,
        /// First stamp of its new life.
        start_stamp: u64,
    },
    /// A command from the supervisor or the launcher.
    Command(Command),
    /// Another agent asks this one to replay its states.
    Replay {
        /// First stamp wanted.
        from_stamp: u64,
    },
    /// An agent lost its liveliness token.
    AgentDied(AgentId),
    /// The supervisor's token appeared (`true`) or vanished (`false`).
    Supervisor(bool),
}

/// At most this many keys keep their parsed [`Expected`]: the run's own keys are a few per
/// agent, and a flood of other keys matching a wildcard must not grow the map.
const EXPECTED_KEYS_KEPT: usize = 4096;

/// Raw inbound items before checking.
enum Raw {
    Frame(Delivery),
    Alive(Alive),
}

/// The agent's publishers and merged inbound stream.
pub struct Io {
    transport: Arc<dyn Transport>,
    run: RunId,
    me: AgentId,
    /// Every subscription delivers here, straight from the transport's receive path.
    frames_tx: UnboundedSender<Delivery>,
    frames_rx: UnboundedReceiver<Delivery>,
    /// Liveliness changes, forwarded by one task per watch.
    alive_tx: UnboundedSender<Alive>,
    alive_rx: UnboundedReceiver<Alive>,
    subscribers: Vec<Subscriber>,
    /// What each key a frame arrived on expects of it (the key parsed once, not per frame).
    expected: HashMap<String, Expected>,
    state: Publisher,
    telemetry: Publisher,
    status: Publisher,
    event: Publisher,
    join: Publisher,
    replay_publishers: Vec<(AgentId, Publisher)>,
    subscribed_states: BTreeSet<AgentId>,
    forwarders: Vec<JoinHandle<()>>,
    token: Option<LivelinessToken>,
    _queryable: Queryable,
    snapshot: Arc<Mutex<Vec<u8>>>,
    /// What went out and what was refused.
    pub counters: Counters,
    /// Telemetry messages published.
    pub telemetry_sent: u64,
    /// The latest supervisor decision held, echoed in every status (formation runs).
    pub decision: Option<wire::Decision>,
    /// Length every received ξ must have.
    xi_len: usize,
    /// The run's origin on this process's clock, for the `sent_us` of every header.
    pub(crate) clock: RunClock,
}

impl Io {
    /// Declares this agent's publishers, its queryable and its subscriptions to the command
    /// key, every `join/*`, its own `replay/<me>`, the liveliness of the agents it watches
    /// (`rules::Watched`) and of the supervisor. The liveliness token comes later
    /// ([`Io::announce`]), once everything the others rely on is declared (PROTOCOL §7,
    /// "Declaration order").
    pub fn open(
        transport: Arc<dyn Transport>,
        run: RunId,
        me: AgentId,
        xi_len: usize,
        watched: &Watched,
    ) -> Result<Self, TransportError> {
        let express = PublishOptions::EXPRESS;
        let batched = PublishOptions::BATCHED;
        let snapshot = Arc::new(Mutex::new(Vec::new()));
        let answer = Arc::clone(&snapshot);
        let queryable = transport.declare_queryable(
            &keys::agent_query(&run, me),
            Box::new(move |_| {
                answer
                    .lock()
                    .ok()
                    .map(|bytes| bytes.clone())
                    .filter(|b| !b.is_empty())
            }),
        )?;
        let (frames_tx, frames_rx) = unbounded_channel();
        let (alive_tx, alive_rx) = unbounded_channel();
        let mut io = Self {
            // States are not express: an idle link sends a lone message at once anyway, and the
            // router can then put the two states bound for one agent in one batch (measured:
            // express states made the stepped ring of 10 a third slower, docs/PERFORMANCE.md).
            state: transport.declare_publisher(&keys::state(&run, me), batched)?,
            telemetry: transport.declare_publisher(&keys::telemetry(&run, me), batched)?,
            status: transport.declare_publisher(&keys::status(&run, me), express)?,
            event: transport.declare_publisher(&keys::event(&run, me), express)?,
            join: transport.declare_publisher(&keys::join(&run, me), express)?,
            replay_publishers: Vec::new(),
            subscribed_states: BTreeSet::new(),
            forwarders: Vec::new(),
            token: None,
            _queryable: queryable,
            snapshot,
            counters: Counters::default(),
            telemetry_sent: 0,
            decision: None,
            xi_len,
            clock: RunClock::new(),
            transport,
            run,
            me,
            frames_tx,
            frames_rx,
            alive_tx,
            alive_rx,
            subscribers: Vec::new(),
            expected: HashMap::new(),
        };
        for key in [
            keys::command(&io.run),
            keys::join_all(&io.run),
            keys::replay(&io.run, me),
        ] {
            io.forward_subscription(&key)?;
        }
        let mut alive_keys = watched.liveliness_keys(&io.run, me);
        alive_keys.push(keys::supervisor_alive(&io.run));
        for key in alive_keys {
            io.forward_liveliness(&key)?;
        }
        Ok(io)
    }

    fn forward_subscription(&mut self, key_expr: &str) -> Result<(), TransportError> {
        let subscriber = self
            .transport
            .subscribe_into(key_expr, self.frames_tx.clone())?;
        self.subscribers.push(subscriber);
        Ok(())
    }

    fn forward_liveliness(&mut self, key_expr: &str) -> Result<(), TransportError> {
        let mut watch = self.transport.watch_liveliness(key_expr)?;
        let tx = self.alive_tx.clone();
        self.forwarders.push(tokio::spawn(async move {
            while let Some(change) = watch.recv().await {
                if tx.send(change).is_err() {
                    break;
                }
            }
        }));
        Ok(())
    }

    /// Subscribes to `sender`'s states unless already subscribed; returns whether a new
    /// subscription was made.
    pub fn listen_to(&mut self, sender: AgentId) -> Result<bool, TransportError> {
        if !self.subscribed_states.insert(sender) {
            return Ok(false);
        }
        let key = keys::state(&self.run, sender);
        self.forward_subscription(&key)?;
        Ok(true)
    }

    /// Asks `target` to replay its states from `from_stamp` (docs/PROTOCOL.md §9.5).
    pub fn request_replay(
        &mut self,
        target: AgentId,
        from_stamp: u64,
        stamp: u64,
        time: f64,
    ) -> Result<(), TransportError> {
        let index = match self
            .replay_publishers
            .iter()
            .position(|(t, _)| *t == target)
        {
            Some(index) => index,
            None => {
                let key = keys::replay(&self.run, target);
                let publisher = self
                    .transport
                    .declare_publisher(&key, PublishOptions::EXPRESS)?;
                self.replay_publishers.push((target, publisher));
                self.replay_publishers.len() - 1
            }
        };
        let message = Message::Replay {
            header: self.header(stamp, time),
            from_stamp,
        };
        self.replay_publishers[index].1.put(wire::encode(&message))
    }

    /// Declares the liveliness token: from now on the others may rely on this agent.
    pub fn announce(&mut self) -> Result<(), TransportError> {
        if self.token.is_none() {
            self.token = Some(
                self.transport
                    .declare_token(&keys::agent_alive(&self.run, self.me))?,
            );
        }
        Ok(())
    }

    fn header(&self, stamp: u64, time: f64) -> Header {
        Header::new(self.run.as_str(), Sender::Agent(self.me.get()), stamp, time)
            .sent_at(self.clock.sent_us())
    }

    /// Publishes ξ at `stamp` on `state/<me>` and counts it.
    pub fn publish_state(
        &mut self,
        stamp: u64,
        time: f64,
        xi: &[f64],
    ) -> Result<(), TransportError> {
        let frame = wire::encode(&Message::State {
            header: self.header(stamp, time),
            xi: xi.to_vec(),
        });
        self.counters.sent += 1;
        self.counters.bytes_sent += frame.len() as u64;
        self.state.put(frame)
    }

    /// Re-publishes a recorded state (a replay); not counted as a new `State`.
    pub fn republish_state(&self, stamp: u64, time: f64, xi: &[f64]) -> Result<(), TransportError> {
        self.state.put(wire::encode(&Message::State {
            header: self.header(stamp, time),
            xi: xi.to_vec(),
        }))
    }

    /// Publishes one telemetry record.
    pub fn publish_telemetry(
        &mut self,
        stamp: u64,
        time: f64,
        xi: &[f64],
        vehicle: Option<VehicleSample>,
    ) -> Result<(), TransportError> {
        let message = Message::Telemetry {
            header: self.header(stamp, time),
            xi: xi.to_vec(),
            vehicle,
        };
        self.telemetry_sent += 1;
        self.telemetry.put(wire::encode(&message))
    }

    /// Publishes the agent's status and keeps it as the queryable's answer.
    pub fn publish_status(
        &mut self,
        stamp: u64,
        time: f64,
        phase: Phase,
        pattern: Option<u32>,
        measures: Measures,
        timing: Option<AgentTiming>,
    ) -> Result<(), TransportError> {
        let message = Message::Status {
            header: self.header(stamp, time),
            phase,
            pattern,
            measures,
            counters: self.counters,
            telemetry_sent: self.telemetry_sent,
            decision: self.decision,
            timing,
        };
        let frame = wire::encode(&message);
        if let Ok(mut snapshot) = self.snapshot.lock() {
            snapshot.clone_from(&frame);
        }
        self.status.put(frame)
    }

    /// Publishes an event.
    pub fn publish_event(
        &self,
        stamp: u64,
        time: f64,
        event: AgentEvent,
    ) -> Result<(), TransportError> {
        self.event.put(wire::encode(&Message::Event {
            header: self.header(stamp, time),
            event,
        }))
    }

    /// Announces a (re)join from `start_stamp`.
    pub fn publish_join(&self, start_stamp: u64, time: f64) -> Result<(), TransportError> {
        self.join.put(wire::encode(&Message::Join {
            header: self.header(start_stamp, time),
            start_stamp,
        }))
    }

    /// The next checked signal, waiting at most `timeout`; `Ok(None)` on timeout, `Err(())`
    /// when the session's streams have all ended.
    pub async fn next(&mut self, timeout: Duration) -> Result<Option<Signal>, ()> {
        let deadline = tokio::time::Instant::now() + timeout;
        loop {
            let raw = tokio::select! {
                frame = self.frames_rx.recv() => frame.map(Raw::Frame),
                alive = self.alive_rx.recv() => alive.map(Raw::Alive),
                () = tokio::time::sleep_until(deadline) => return Ok(None),
            };
            let Some(raw) = raw else {
                return Err(());
            };
            if let Some(signal) = self.check(raw) {
                return Ok(Some(signal));
            }
        }
    }

    /// A signal that is already waiting, without blocking.
    pub fn try_next(&mut self) -> Option<Signal> {
        loop {
            let raw = match self.frames_rx.try_recv() {
                Ok(frame) => Raw::Frame(frame),
                Err(_) => Raw::Alive(self.alive_rx.try_recv().ok()?),
            };
            if let Some(signal) = self.check(raw) {
                return Some(signal);
            }
        }
    }

    /// Turns a raw item into a signal, or counts it as rejected / ignores our own echoes.
    fn check(&mut self, raw: Raw) -> Option<Signal> {
        let (key, payload) = match raw {
            Raw::Alive(Alive { key, alive }) => {
                return match keys::parse(&key).map(|k| k.kind) {
                    Some(KeyKind::AgentAlive(a)) if !alive && a != self.me => {
                        Some(Signal::AgentDied(a))
                    }
                    Some(KeyKind::SupervisorAlive) => Some(Signal::Supervisor(alive)),
                    _ => None,
                };
            }
            Raw::Frame(Delivery { key, payload }) => (key, payload),
        };
        if !self.expected.contains_key(&key) && self.expected.len() < EXPECTED_KEYS_KEPT {
            self.expected
                .insert(key.clone(), Expected::for_key(&self.run, &key));
        }
        let accepted = match self.expected.get(&key) {
            Some(expected) => wire::accept(&payload, expected),
            None => wire::accept(&payload, &Expected::for_key(&self.run, &key)),
        };
        let message = match accepted {
            Ok(message) => message,
            Err(e) => {
                self.counters.rejected += 1;
                tracing::warn!(key = %key, reason = e.label(), "rejected an inbound message: {e}");
                return None;
            }
        };
        let sender = message.header().sender.agent();
        match message {
            Message::State { header, xi } => {
                if xi.len() != self.xi_len {
                    self.counters.rejected += 1;
                    tracing::warn!(key = %key, got = xi.len(), expected = self.xi_len, "rejected a state of the wrong dimension");
                    return None;
                }
                Some(Signal::State {
                    sender: sender?,
                    stamp: header.stamp,
                    xi,
                    sent_us: header.sent_us,
                })
            }
            Message::Join {
                start_stamp,
                header,
            } if header.sender.agent() != Some(self.me) => Some(Signal::Join {
                sender: sender?,
                start_stamp,
            }),
            Message::Command {
                command: Command::Fault { agent, fault },
                header,
            } => {
                if agent == self.me.get() && header.sender == Sender::Launcher {
                    crate::obey::obey(fault);
                }
                None
            }
            Message::Command { command, .. } => Some(Signal::Command(command)),
            Message::Replay { from_stamp, .. } => Some(Signal::Replay { from_stamp }),
            _ => None,
        }
    }

    /// Closes the session: the token vanishes, subscriptions end.
    pub fn close(self) -> Result<(), TransportError> {
        for forwarder in &self.forwarders {
            forwarder.abort();
        }
        drop(self.subscribers);
        drop(self.token);
        self.transport.close()
    }
}
