//! The messages Flotilla's processes exchange, and the header every one of them carries.
//!
//! All types here are plain data: they derive `serde` and are turned into bytes only by
//! [`crate::encode`]. The binary layout (postcard) depends on the order of fields and variants,
//! so **any** change to a type in this file — a new field, a new variant, a reordering — must
//! come with a bump of [`crate::PROTOCOL_VERSION`] (see `docs/PROTOCOL.md`, "Versioning").
//! New variants go at the end of their enum; new fields at the end of their struct.

use serde::{Deserialize, Serialize};

use crate::AgentId;
use crate::timing::AgentTiming;

/// Who sent a message: an agent (vehicle or information-only), the supervisor or the launcher.
///
/// Agent ids are 1-based, as in the dissertation and everywhere a user sees them; `Agent(0)` is
/// never valid and is rejected by [`crate::validate()`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Sender {
    /// Agent `i` (1-based, `1..=N`).
    Agent(u32),
    /// The discrete-event formation-pattern sequencer.
    Supervisor,
    /// `flotilla launch` (the orchestrator and recorder).
    Launcher,
}

impl Sender {
    /// The agent, if an agent sent it (`None` for agent id 0, which is never valid).
    ///
    /// ```
    /// assert_eq!(wire::Sender::Agent(3).agent(), wire::AgentId::new(3));
    /// assert_eq!(wire::Sender::Supervisor.agent(), None);
    /// ```
    pub fn agent(&self) -> Option<AgentId> {
        match self {
            Sender::Agent(id) => AgentId::new(*id),
            Sender::Supervisor | Sender::Launcher => None,
        }
    }
}

/// The header every message carries.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The protocol version the sender speaks; equal to [`crate::PROTOCOL_VERSION`] for
    /// messages built with [`Header::new`]. Also written, unencoded, in the frame prefix.
    pub version: u16,
    /// The run this message belongs to (the `<run-id>` key segment); messages of a foreign
    /// run are rejected.
    pub run_id: String,
    /// Who sent the message; must match the key it was published on.
    pub sender: Sender,
    /// The sender's logical tick at which the content was produced (stepped mode: the tick
    /// `k`; wall mode: the sender's own update counter).
    pub stamp: u64,
    /// The sender's simulated time in seconds at `stamp`.
    pub time: f64,
    /// When the sender built the message: microseconds since the run's origin on the sender's
    /// monotonic clock (docs/PROTOCOL.md §9.10); 0 before the run's `Start`. Receivers measure
    /// a message's age at use against it.
    pub sent_us: u64,
}

impl Header {
    /// A header of the current [`crate::PROTOCOL_VERSION`].
    ///
    /// ```
    /// use wire::{Header, Sender, PROTOCOL_VERSION};
    /// let header = Header::new("run-1", Sender::Agent(3), 42, 0.42);
    /// assert_eq!(header.version, PROTOCOL_VERSION);
    /// assert_eq!(header.sender, Sender::Agent(3));
    /// ```
    pub fn new(run_id: impl Into<String>, sender: Sender, stamp: u64, time: f64) -> Self {
        Self {
            version: crate::PROTOCOL_VERSION,
            run_id: run_id.into(),
            sender,
            stamp,
            time,
            sent_us: 0,
        }
    }

    /// The same header, sent `sent_us` microseconds after the run's origin.
    ///
    /// ```
    /// let header = wire::Header::new("r", wire::Sender::Agent(1), 4, 0.4).sent_at(1_250);
    /// assert_eq!(header.sent_us, 1_250);
    /// ```
    pub fn sent_at(mut self, sent_us: u64) -> Self {
        self.sent_us = sent_us;
        self
    }
}

/// One control update of a vehicle, as recorded in `telemetry.csv`.
///
/// Vector lengths depend on the vehicle model (e.g. 13 states for a rigid-body spacecraft,
/// 3 for a unicycle); the recorder takes them as they come.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehicleSample {
    /// The plant's physical state at this update, in the model's own ordering.
    pub state: Vec<f64>,
    /// The desired state derived from ξᵢ at this update ((4.1)/(4.2)), same ordering as `state`.
    pub desired: Vec<f64>,
    /// The controls applied (held until the next update), after actuator saturation.
    pub controls: Vec<f64>,
    /// The tracking error eTᵢ: distance between `state` and `desired` (model-defined norm).
    pub tracking_error: f64,
    /// The goal-seeking error of ξᵢ with respect to the current pattern's goal (4.9).
    pub goal_error: f64,
    /// The synchronisation error of ξᵢ with respect to its neighbours' instances (4.10).
    pub sync_error: f64,
}

/// The life-cycle phase an agent reports in its [`Message::Status`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Phase {
    /// Connected and initialised, waiting for [`Command::Start`].
    Ready,
    /// Running the coordination and tracking loops towards the current pattern.
    Running,
    /// Holding the current pattern (e.g. while no supervisor is alive).
    Holding,
    /// Done: [`Command::Finish`] received or the run's duration elapsed.
    Finished,
}

/// Error measures of an agent at the stamp of a [`Message::Status`].
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Measures {
    /// Goal-seeking error of ξᵢ for the current pattern (4.9).
    pub goal_error: f64,
    /// Synchronisation error of ξᵢ with its neighbours (4.10); for information-only agents the
    /// local disagreement with the in-neighbours.
    pub sync_error: f64,
    /// Tracking error eTᵢ of the vehicle (0 for information-only agents).
    pub tracking_error: f64,
}

/// Message counters (docs/PROTOCOL.md §9.2): of an agent since it started (a restarted agent
/// starts again at 0), or of a whole run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counters {
    /// `State` messages published (one per live agent per tick k < K in stepped mode; replays
    /// are not counted).
    pub sent: u64,
    /// Neighbour values used in updates (a value that arrived but no update used is not
    /// counted).
    pub received: u64,
    /// Neighbour values an update wanted but dropout lost.
    pub dropped: u64,
    /// Inbound messages rejected: undecodable, wrong version or run, spoofed, non-finite, or a
    /// state of the wrong dimension.
    pub rejected: u64,
    /// Encoded bytes of the `State` messages published.
    pub bytes_sent: u64,
}

impl Counters {
    /// The counters of two agent lives (or runs) together.
    ///
    /// ```
    /// let a = wire::Counters { sent: 2, received: 3, ..Default::default() };
    /// let b = wire::Counters { sent: 1, dropped: 4, ..Default::default() };
    /// assert_eq!(a.plus(&b), wire::Counters { sent: 3, received: 3, dropped: 4, ..Default::default() });
    /// ```
    pub fn plus(&self, other: &Counters) -> Counters {
        Counters {
            sent: self.sent + other.sent,
            received: self.received + other.received,
            dropped: self.dropped + other.dropped,
            rejected: self.rejected + other.rejected,
            bytes_sent: self.bytes_sent + other.bytes_sent,
        }
    }
}

/// What the supervisor (or launcher) tells the agents.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Command {
    /// Begin running; the first tick every agent publishes is `start_stamp`.
    Start {
        /// The first tick of the run.
        start_stamp: u64,
        /// The instant tick `start_stamp` begins, on the supervisor's clock: wall-mode agents
        /// on the same clock pace their ticks from it (docs/PROTOCOL.md §9.6).
        origin: RunOrigin,
    },
    /// Switch to formation pattern `index` (0-based position in the scenario's pattern list)
    /// from tick `start_stamp` on.
    Pattern {
        /// The pattern's index in the scenario's sequence.
        index: u32,
        /// The first tick at which the new pattern applies.
        start_stamp: u64,
    },
    /// Stop: publish a final status and exit.
    Finish,
    /// Stepped mode: continue past the hold at fault tick `stamp` (docs/PROTOCOL.md §9.1).
    Resume {
        /// The fault tick at which the agents hold.
        stamp: u64,
    },
    /// The supervisor's state after its check at tick `check_stamp` (PROTOCOL §9.7): which
    /// pattern is in force from `check_stamp + L` on, and what was completed.
    Decision(Decision),
    /// A fault the agent applies to its own process, on whatever host it runs (a run placed by
    /// Slurm, docs/PROTOCOL.md §9.14): sent by the launcher only.
    Fault {
        /// The agent (1-based) that obeys.
        agent: u32,
        /// What it does.
        fault: SelfFault,
    },
}

/// A fault an agent applies to its own process ([`Command::Fault`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SelfFault {
    /// End at once, as by SIGKILL: no final status, its links closed by the kernel.
    Kill,
    /// Stop (SIGSTOP) for `wall_ms` milliseconds, then continue (SIGCONT).
    Freeze {
        /// How long the process stays stopped, in wall milliseconds.
        wall_ms: u64,
    },
}

/// An instant on one host's monotonic clock (`CLOCK_MONOTONIC`), with the identity of that
/// clock: two processes share a clock exactly when they run under the same kernel boot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunOrigin {
    /// The clock: a hash of the host's boot id (0 when it is unknown, which matches nothing).
    pub clock: u64,
    /// Nanoseconds on that clock.
    pub monotonic_ns: u64,
}

/// The pattern sequencer's state after one check (`control::sequencer`), as the supervisor
/// publishes it at every check tick it is alive for, and as the agents echo it in their status
/// so that a restarted supervisor can rebuild it. Pattern indices are 0-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Decision {
    /// The check tick this decision was taken at.
    pub check_stamp: u64,
    /// The pattern in force at the check.
    pub current: u32,
    /// The tick from which `current` has been in force.
    pub current_start: u64,
    /// A committed transition not yet in force: (next pattern, its first tick).
    pub pending: Option<(u32, u64)>,
    /// Number of patterns accomplished so far.
    pub completed: u32,
}

impl Decision {
    /// The pattern in force at `tick` according to this decision (for ticks from the check on).
    pub fn pattern_at(&self, tick: u64) -> u32 {
        match self.pending {
            Some((next, start)) if tick >= start => next,
            _ => self.current,
        }
    }
}

/// Something an agent observed and reports for `events.jsonl` and the supervisor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AgentEvent {
    /// In-neighbour `agent`'s liveliness token vanished; it is no longer waited for.
    NeighbourLost {
        /// The lost neighbour (1-based).
        agent: u32,
    },
    /// In-neighbour `agent` (re)appeared and announced its first tick.
    NeighbourJoined {
        /// The joining neighbour (1-based).
        agent: u32,
    },
    /// The ring was healed around a lost agent: the reporting agent now listens to `from`
    /// instead, and `to` is the agent whose loss caused it.
    RingHealed {
        /// The new in-neighbour (1-based).
        from: u32,
        /// The lost agent that was bypassed (1-based).
        to: u32,
    },
    /// The communication graph switched to graph `graph` (0-based index in the scenario's
    /// switching set).
    TopologySwitched {
        /// Index of the now active graph.
        graph: u32,
    },
    /// The reporting agent considers pattern `index` reached (its errors under tolerance).
    PatternReached {
        /// Index of the pattern reached.
        index: u32,
    },
}

/// Every message of the protocol. Each carries a [`Header`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Message {
    /// An agent's coordination-vector instance ξᵢ at tick `header.stamp`, for its neighbours.
    State {
        /// Common header; `sender` is the agent.
        header: Header,
        /// ξᵢ, in the scenario's component order.
        xi: Vec<f64>,
    },
    /// One record per control update, for the recorder.
    Telemetry {
        /// Common header; `sender` is the agent.
        header: Header,
        /// ξᵢ at this update.
        xi: Vec<f64>,
        /// The vehicle's sample; `None` for information-only agents.
        vehicle: Option<VehicleSample>,
    },
    /// An agent's (or the supervisor's) periodic status, for progress display and recovery.
    Status {
        /// Common header.
        header: Header,
        /// Life-cycle phase.
        phase: Phase,
        /// Index of the pattern being pursued, if any.
        pattern: Option<u32>,
        /// Error measures at `header.stamp`.
        measures: Measures,
        /// Message counters since start.
        counters: Counters,
        /// Telemetry messages published since start.
        telemetry_sent: u64,
        /// The latest supervisor decision this agent holds (formation runs), for a restarted
        /// supervisor to rebuild its state from.
        decision: Option<Decision>,
        /// How well this agent's life kept time so far (agents; `None` from the supervisor).
        timing: Option<AgentTiming>,
    },
    /// A (re)started agent announcing the first tick it will publish.
    Join {
        /// Common header; `sender` is the agent.
        header: Header,
        /// The first tick this agent publishes a `State` for.
        start_stamp: u64,
    },
    /// A command from the supervisor (or the launcher) to every agent.
    Command {
        /// Common header; `sender` is the supervisor or the launcher.
        header: Header,
        /// The command.
        command: Command,
    },
    /// An event an agent reports.
    Event {
        /// Common header; `sender` is the agent.
        header: Header,
        /// What happened.
        event: AgentEvent,
    },
    /// A request, published on the target's `replay/<j>` key, that agent j re-publish its
    /// `State` messages from `from_stamp` on (docs/PROTOCOL.md §9.5).
    Replay {
        /// Common header; `sender` is the requesting agent.
        header: Header,
        /// The first stamp wanted.
        from_stamp: u64,
    },
}

impl Message {
    /// The header of any message.
    pub fn header(&self) -> &Header {
        match self {
            Message::State { header, .. }
            | Message::Telemetry { header, .. }
            | Message::Status { header, .. }
            | Message::Join { header, .. }
            | Message::Command { header, .. }
            | Message::Event { header, .. }
            | Message::Replay { header, .. } => header,
        }
    }

    /// The kind of this message, without its contents.
    pub fn kind(&self) -> MessageKind {
        match self {
            Message::State { .. } => MessageKind::State,
            Message::Telemetry { .. } => MessageKind::Telemetry,
            Message::Status { .. } => MessageKind::Status,
            Message::Join { .. } => MessageKind::Join,
            Message::Command { .. } => MessageKind::Command,
            Message::Event { .. } => MessageKind::Event,
            Message::Replay { .. } => MessageKind::Replay,
        }
    }
}

/// The kind of a [`Message`], for counting and for error messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MessageKind {
    /// [`Message::State`].
    State,
    /// [`Message::Telemetry`].
    Telemetry,
    /// [`Message::Status`].
    Status,
    /// [`Message::Join`].
    Join,
    /// [`Message::Command`].
    Command,
    /// [`Message::Event`].
    Event,
    /// [`Message::Replay`].
    Replay,
}

impl MessageKind {
    /// Whether `sender` may send a message of this kind: agents send everything except
    /// commands; commands come from the supervisor or the launcher; the supervisor may also
    /// publish a status.
    pub fn allows(self, sender: Sender) -> bool {
        match (self, sender) {
            (MessageKind::Command, Sender::Supervisor | Sender::Launcher) => true,
            (MessageKind::Command, Sender::Agent(_)) => false,
            (MessageKind::Status, Sender::Supervisor) => true,
            (_, Sender::Agent(_)) => true,
            _ => false,
        }
    }
}

impl std::fmt::Display for Sender {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Sender::Agent(id) => write!(f, "agent {id}"),
            Sender::Supervisor => f.write_str("supervisor"),
            Sender::Launcher => f.write_str("launcher"),
        }
    }
}

impl std::fmt::Display for MessageKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match self {
            MessageKind::State => "State",
            MessageKind::Telemetry => "Telemetry",
            MessageKind::Status => "Status",
            MessageKind::Join => "Join",
            MessageKind::Command => "Command",
            MessageKind::Event => "Event",
            MessageKind::Replay => "Replay",
        };
        f.write_str(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(sender: Sender) -> Header {
        Header::new("r", sender, 0, 0.0)
    }

    #[test]
    fn header_and_kind_are_reported_for_every_variant() {
        let h = header(Sender::Agent(2));
        let messages = [
            Message::State {
                header: h.clone(),
                xi: vec![],
            },
            Message::Telemetry {
                header: h.clone(),
                xi: vec![],
                vehicle: None,
            },
            Message::Status {
                header: h.clone(),
                phase: Phase::Ready,
                pattern: None,
                measures: Measures::default(),
                counters: Counters::default(),
                telemetry_sent: 0,
                decision: None,
                timing: None,
            },
            Message::Join {
                header: h.clone(),
                start_stamp: 0,
            },
            Message::Command {
                header: h.clone(),
                command: Command::Finish,
            },
            Message::Event {
                header: h.clone(),
                event: AgentEvent::PatternReached { index: 0 },
            },
        ];
        let kinds: Vec<_> = messages.iter().map(Message::kind).collect();
        for (i, a) in kinds.iter().enumerate() {
            for b in &kinds[i + 1..] {
                assert_ne!(a, b);
            }
        }
        assert!(messages.iter().all(|m| m.header() == &h));
    }

    #[test]
    fn only_supervisor_and_launcher_command() {
        assert!(MessageKind::Command.allows(Sender::Supervisor));
        assert!(MessageKind::Command.allows(Sender::Launcher));
        assert!(!MessageKind::Command.allows(Sender::Agent(1)));
        assert!(MessageKind::State.allows(Sender::Agent(1)));
        assert!(!MessageKind::State.allows(Sender::Supervisor));
        assert!(!MessageKind::State.allows(Sender::Launcher));
        assert!(MessageKind::Status.allows(Sender::Supervisor));
        assert!(!MessageKind::Status.allows(Sender::Launcher));
    }
}
