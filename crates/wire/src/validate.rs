//! Checks a decoded message against what the receiver expects before it is applied.
//!
//! Every inbound message goes through [`accept`] (= [`crate::decode`] + [`validate`]); a
//! message that fails is counted by its [`InboundError::label`] and dropped, never applied.

use crate::codec::{DecodeError, PROTOCOL_VERSION, decode};
use crate::finite::{NonFiniteAt, first_non_finite};
use crate::keys::RunId;
use crate::message::{AgentEvent, Message, MessageKind, Sender};

/// What the receiver expects of an inbound message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Expected {
    /// The receiver's run; messages of any other run are rejected.
    pub run_id: RunId,
    /// The sender the key the message arrived on names (see
    /// [`Key::sender`](crate::keys::Key::sender)); `None` where the key names none.
    pub sender_from_key: Option<Sender>,
    /// The only kind of message the key carries (see
    /// [`KeyKind::message_kind`](crate::keys::KeyKind::message_kind)); `None`: any kind.
    pub kind_from_key: Option<MessageKind>,
}

impl Expected {
    /// Expects messages of `run_id` from whoever the concrete key `key_expr` names.
    ///
    /// ```
    /// use wire::{keys, Expected, Sender};
    /// let run = keys::RunId::new("r")?;
    /// let expected = Expected::for_key(&run, &keys::state(&run, wire::AgentId::new(2).unwrap()));
    /// assert_eq!(expected.sender_from_key, Some(Sender::Agent(2)));
    /// # Ok::<(), wire::keys::RunIdError>(())
    /// ```
    pub fn for_key(run_id: &RunId, key_expr: &str) -> Self {
        let key = crate::keys::parse(key_expr);
        Self {
            run_id: run_id.clone(),
            sender_from_key: key.as_ref().and_then(|key| key.sender()),
            kind_from_key: key.and_then(|key| key.kind.message_kind()),
        }
    }
}

/// Why a decoded message is refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Rejection {
    /// The header names another protocol version than the frame prefix did.
    #[error(
        "header says protocol version {got}, this build speaks {PROTOCOL_VERSION}; the sender's build is inconsistent"
    )]
    HeaderVersion {
        /// The header's version.
        got: u16,
    },
    /// The message belongs to another run.
    #[error(
        "message of run {got:?}, this process belongs to run {expected:?}; two runs share a router with the same key space"
    )]
    WrongRun {
        /// The run id in the header.
        got: String,
        /// The receiver's run id.
        expected: String,
    },
    /// The header's sender is not who the key says.
    #[error("message on a key of {key} claims to come from {claimed}; it is spoofed or misrouted")]
    SpoofedSender {
        /// The sender in the header.
        claimed: Sender,
        /// The sender the key names.
        key: Sender,
    },
    /// A message of another kind than its key carries (e.g. a `Join` on a `state/<i>` key).
    #[error("a {kind} message on a key that carries {expected} messages")]
    WrongKind {
        /// The message's kind.
        kind: MessageKind,
        /// The kind the key carries.
        expected: MessageKind,
    },
    /// This kind of message may not come from this sender (e.g. a command from an agent).
    #[error("{kind} messages may not come from {sender}")]
    UnexpectedSender {
        /// The message kind.
        kind: MessageKind,
        /// The sender in the header.
        sender: Sender,
    },
    /// An agent id of 0 (ids are 1-based).
    #[error("agent id 0 in {field}; agent ids are 1-based")]
    ZeroAgentId {
        /// Where the id was: `"sender"` or the event field.
        field: &'static str,
    },
    /// A NaN or infinite number.
    #[error("non-finite number in field {field:?}{}", index.map(|i| format!(" at index {i}")).unwrap_or_default())]
    NonFinite {
        /// The innermost named field holding it (e.g. `"time"`, `"xi"`, `"controls"`).
        field: &'static str,
        /// Its index, if in a vector.
        index: Option<usize>,
    },
}

impl Rejection {
    /// A short stable label for counting rejections per reason.
    pub fn label(&self) -> &'static str {
        match self {
            Rejection::HeaderVersion { .. } => "header_version",
            Rejection::WrongRun { .. } => "wrong_run",
            Rejection::SpoofedSender { .. } => "spoofed_sender",
            Rejection::UnexpectedSender { .. } => "unexpected_sender",
            Rejection::WrongKind { .. } => "wrong_kind",
            Rejection::ZeroAgentId { .. } => "zero_agent_id",
            Rejection::NonFinite { .. } => "non_finite",
        }
    }
}

/// Why inbound bytes were not accepted: they did not decode, or the message was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum InboundError {
    /// The bytes are not a frame of this protocol version.
    #[error(transparent)]
    Decode(#[from] DecodeError),
    /// The message decoded but is refused.
    #[error(transparent)]
    Rejected(#[from] Rejection),
}

impl InboundError {
    /// A short stable label for counting per reason (`decode_*` or the [`Rejection::label`]).
    pub fn label(&self) -> &'static str {
        match self {
            InboundError::Decode(error) => match error {
                DecodeError::TooLarge { .. } => "decode_too_large",
                DecodeError::Truncated { .. } => "decode_truncated",
                DecodeError::BadMagic { .. } => "decode_bad_magic",
                DecodeError::WrongVersion { .. } => "decode_wrong_version",
                DecodeError::Malformed(_) => "decode_malformed",
                DecodeError::TrailingBytes { .. } => "decode_trailing_bytes",
            },
            InboundError::Rejected(rejection) => rejection.label(),
        }
    }
}

/// Checks a decoded message, in order: header version, run id, sender id ≠ 0, sender matches
/// the key, sender allowed for this kind, agent ids in events ≠ 0, every number finite.
///
/// ```
/// use wire::{keys::RunId, validate, Expected, Header, Message, Rejection, Sender};
/// let run = RunId::new("r")?;
/// let expected = Expected { run_id: run.clone(), sender_from_key: Some(Sender::Agent(1)), kind_from_key: None };
/// let good = Message::State { header: Header::new("r", Sender::Agent(1), 0, 0.0), xi: vec![1.0] };
/// assert_eq!(validate(&good, &expected), Ok(()));
/// let nan = Message::State { header: Header::new("r", Sender::Agent(1), 0, 0.0), xi: vec![f64::NAN] };
/// assert_eq!(validate(&nan, &expected), Err(Rejection::NonFinite { field: "xi", index: Some(0) }));
/// # Ok::<(), wire::keys::RunIdError>(())
/// ```
pub fn validate(message: &Message, expected: &Expected) -> Result<(), Rejection> {
    let header = message.header();
    if header.version != PROTOCOL_VERSION {
        return Err(Rejection::HeaderVersion {
            got: header.version,
        });
    }
    if header.run_id != expected.run_id.as_str() {
        return Err(Rejection::WrongRun {
            got: header.run_id.clone(),
            expected: expected.run_id.as_str().to_owned(),
        });
    }
    if header.sender == Sender::Agent(0) {
        return Err(Rejection::ZeroAgentId { field: "sender" });
    }
    if let Some(key) = expected.sender_from_key
        && key != header.sender
    {
        return Err(Rejection::SpoofedSender {
            claimed: header.sender,
            key,
        });
    }
    let kind = message.kind();
    if let Some(expected) = expected.kind_from_key
        && expected != kind
    {
        return Err(Rejection::WrongKind { kind, expected });
    }
    if !kind.allows(header.sender) {
        return Err(Rejection::UnexpectedSender {
            kind,
            sender: header.sender,
        });
    }
    if let Message::Event { event, .. } = message {
        check_event_agents(event)?;
    }
    match first_non_finite(message) {
        None => Ok(()),
        Some(NonFiniteAt { field, index }) => Err(Rejection::NonFinite { field, index }),
    }
}

fn check_event_agents(event: &AgentEvent) -> Result<(), Rejection> {
    let zero = |field| Err(Rejection::ZeroAgentId { field });
    match *event {
        AgentEvent::NeighbourLost { agent: 0 } | AgentEvent::NeighbourJoined { agent: 0 } => {
            zero("agent")
        }
        AgentEvent::RingHealed { from: 0, .. } => zero("from"),
        AgentEvent::RingHealed { to: 0, .. } => zero("to"),
        _ => Ok(()),
    }
}

/// Decodes and validates inbound bytes: the one call a receiver makes.
pub fn accept(frame: &[u8], expected: &Expected) -> Result<Message, InboundError> {
    let message = decode(frame)?;
    validate(&message, expected)?;
    Ok(message)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AgentId;
    use crate::codec::encode;
    use crate::keys;
    use crate::message::{Command, Header};
    use crate::test_support::{arb_message, float_slots};
    use proptest::prelude::*;

    fn run() -> RunId {
        RunId::new("run-7").expect("valid")
    }

    fn expected_for(message: &Message) -> Expected {
        Expected {
            run_id: RunId::new(&message.header().run_id).expect("strategy run ids are valid"),
            sender_from_key: Some(message.header().sender),
            kind_from_key: Some(message.kind()),
        }
    }

    fn state(sender: Sender) -> Message {
        Message::State {
            header: Header::new("run-7", sender, 3, 0.03),
            xi: vec![0.25, 0.5],
        }
    }

    proptest! {
        #[test]
        fn generated_messages_are_valid(message in arb_message()) {
            prop_assert_eq!(validate(&message, &expected_for(&message)), Ok(()));
        }

        #[test]
        fn any_non_finite_number_is_rejected(
            mut message in arb_message(),
            slot in any::<prop::sample::Index>(),
            bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
        ) {
            let expected = expected_for(&message);
            let mut slots = float_slots(&mut message);
            let chosen = slot.index(slots.len());
            *slots[chosen] = bad;
            let result = validate(&message, &expected);
            prop_assert!(matches!(result, Err(Rejection::NonFinite { .. })), "{:?}", result);
            // And through the codec: the NaN survives encoding and is caught by accept.
            let result = accept(&encode(&message), &expected);
            prop_assert_eq!(result.map_err(|e| e.label()), Err("non_finite"));
        }

        #[test]
        fn a_foreign_run_id_is_rejected(message in arb_message()) {
            let mut expected = expected_for(&message);
            expected.run_id = RunId::new(&format!("{}-other", expected.run_id)).expect("valid");
            let rejected = matches!(validate(&message, &expected), Err(Rejection::WrongRun { .. }));
            prop_assert!(rejected);
        }
    }

    #[test]
    fn nan_in_header_time_is_located() {
        let mut message = state(Sender::Agent(1));
        if let Message::State { header, .. } = &mut message {
            header.time = f64::INFINITY;
        }
        let expected = Expected::for_key(&run(), &keys::state(&run(), AgentId::new(1).unwrap()));
        assert_eq!(
            validate(&message, &expected),
            Err(Rejection::NonFinite {
                field: "time",
                index: None
            })
        );
    }

    #[test]
    fn spoofed_sender_is_rejected() {
        let expected = Expected::for_key(&run(), &keys::state(&run(), AgentId::new(2).unwrap()));
        assert_eq!(
            validate(&state(Sender::Agent(3)), &expected),
            Err(Rejection::SpoofedSender {
                claimed: Sender::Agent(3),
                key: Sender::Agent(2)
            })
        );
        assert_eq!(validate(&state(Sender::Agent(2)), &expected), Ok(()));
    }

    #[test]
    fn commands_from_agents_are_rejected() {
        let message = Message::Command {
            header: Header::new("run-7", Sender::Agent(1), 0, 0.0),
            command: Command::Finish,
        };
        let expected = Expected::for_key(&run(), &keys::command(&run()));
        assert_eq!(expected.sender_from_key, None);
        assert_eq!(
            validate(&message, &expected),
            Err(Rejection::UnexpectedSender {
                kind: MessageKind::Command,
                sender: Sender::Agent(1)
            })
        );
    }

    #[test]
    fn a_message_of_another_kind_than_its_key_carries_is_rejected() {
        let join = Message::Join {
            header: Header::new("run-7", Sender::Agent(2), 3, 0.03),
            start_stamp: 3,
        };
        let on_state_key =
            Expected::for_key(&run(), &keys::state(&run(), AgentId::new(2).unwrap()));
        assert_eq!(on_state_key.kind_from_key, Some(MessageKind::State));
        assert_eq!(
            validate(&join, &on_state_key),
            Err(Rejection::WrongKind {
                kind: MessageKind::Join,
                expected: MessageKind::State
            })
        );
        assert_eq!(validate(&state(Sender::Agent(2)), &on_state_key), Ok(()));
        let on_join_key = Expected::for_key(&run(), &keys::join(&run(), AgentId::new(2).unwrap()));
        assert_eq!(validate(&join, &on_join_key), Ok(()));
        assert_eq!(
            accept(&encode(&join), &on_state_key).map_err(|e| e.label()),
            Err("wrong_kind")
        );
    }

    #[test]
    fn zero_agent_ids_are_rejected() {
        let expected = Expected {
            run_id: run(),
            sender_from_key: None,
            kind_from_key: None,
        };
        assert_eq!(
            validate(&state(Sender::Agent(0)), &expected),
            Err(Rejection::ZeroAgentId { field: "sender" })
        );
        let event = Message::Event {
            header: Header::new("run-7", Sender::Agent(1), 0, 0.0),
            event: AgentEvent::RingHealed { from: 2, to: 0 },
        };
        assert_eq!(
            validate(&event, &expected),
            Err(Rejection::ZeroAgentId { field: "to" })
        );
    }

    #[test]
    fn header_version_must_match() {
        let mut message = state(Sender::Agent(1));
        if let Message::State { header, .. } = &mut message {
            header.version = PROTOCOL_VERSION + 1;
        }
        let expected = Expected::for_key(&run(), &keys::state(&run(), AgentId::new(1).unwrap()));
        assert_eq!(
            validate(&message, &expected),
            Err(Rejection::HeaderVersion {
                got: PROTOCOL_VERSION + 1
            })
        );
    }

    #[test]
    fn accept_labels_decode_failures() {
        let expected = Expected::for_key(&run(), &keys::state(&run(), AgentId::new(1).unwrap()));
        let mut frame = encode(&state(Sender::Agent(1)));
        assert!(accept(&frame, &expected).is_ok());
        frame.push(0);
        assert_eq!(
            accept(&frame, &expected).map_err(|e| e.label()),
            Err("decode_trailing_bytes")
        );
        assert_eq!(
            accept(b"nope", &expected).map_err(|e| e.label()),
            Err("decode_bad_magic")
        );
    }
}
