//! Every Zenoh key expression Flotilla uses, under `flotilla/<run-id>/…`, built by functions and
//! parsed back by [`parse`].
//!
//! The messages the run's own processes exchange live under the *verbatim* chunk
//! [`MEMBERS`] (`@members`): Zenoh's wildcards `*` and `**` never match a chunk that starts
//! with `@`, so a watcher subscribed to `flotilla/**` never receives them and can never hold
//! them up (they are published with congestion control *block*). What a watcher may follow is
//! published under `flotilla/<run>/watch/…` ([`watch`]) with congestion control *drop*.
//!
//! | key | published by | carries |
//! |---|---|---|
//! | `flotilla/<run>/@members/state/<i>` | agent i | [`Message::State`](crate::Message::State) |
//! | `flotilla/<run>/@members/telemetry/<i>` | agent i | [`Message::Telemetry`](crate::Message::Telemetry) |
//! | `flotilla/<run>/@members/status/<i>` | agent i | [`Message::Status`](crate::Message::Status) |
//! | `flotilla/<run>/@members/status/supervisor` | supervisor | [`Message::Status`](crate::Message::Status) |
//! | `flotilla/<run>/@members/event/<i>` | agent i | [`Message::Event`](crate::Message::Event) |
//! | `flotilla/<run>/@members/join/<i>` | agent i | [`Message::Join`](crate::Message::Join) |
//! | `flotilla/<run>/@members/command` | supervisor, launcher | [`Message::Command`](crate::Message::Command) |
//! | `flotilla/<run>/@members/query/agent/<i>` | agent i | queryable, replies are messages of agent i |
//! | `flotilla/<run>/@members/replay/<i>` | any agent | [`Message::Replay`](crate::Message::Replay) requests to agent i |
//! | `flotilla/<run>/alive/agent/<i>` | agent i | liveliness token |
//! | `flotilla/<run>/alive/supervisor` | supervisor | liveliness token |
//! | `flotilla/<run>/watch/<channel>` | launcher | the recording's JSON messages, for watchers |
//!
//! Agent ids `<i>` are written in decimal, 1-based, without leading zeros.

use crate::AgentId;
use crate::message::{MessageKind, Sender};

/// The first chunk of every key.
pub const ROOT: &str = "flotilla";

/// The verbatim chunk under which the run's own processes talk (see the module's docs).
pub const MEMBERS: &str = "@members";

/// The chunk under which watchers follow a run.
pub const WATCH: &str = "watch";

/// The longest run id accepted, in bytes.
pub const MAX_RUN_ID_BYTES: usize = 128;

/// A run id that is safe as one chunk of a Zenoh key expression.
///
/// ```
/// use wire::keys::RunId;
/// let run = RunId::new("consensus-six-20250101T120000")?;
/// assert_eq!(run.as_str(), "consensus-six-20250101T120000");
/// assert!(RunId::new("a/b").is_err());
/// # Ok::<(), wire::keys::RunIdError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunId(String);

/// Why a string is not a valid [`RunId`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RunIdError {
    /// The run id is empty.
    #[error("the run id is empty; give a non-empty name such as `consensus-six-1`")]
    Empty,
    /// The run id is longer than [`MAX_RUN_ID_BYTES`].
    #[error("the run id is {len} bytes long, the limit is {MAX_RUN_ID_BYTES}; use a shorter name")]
    TooLong {
        /// Its length in bytes.
        len: usize,
    },
    /// The run id starts with `@`, which would make it a verbatim chunk that no watcher's
    /// wildcard matches.
    #[error("the run id {0:?} starts with `@`; start it with a letter or a digit")]
    Verbatim(String),
    /// The run id contains a character Zenoh key expressions reserve, a space or a control
    /// character.
    #[error(
        "the run id {run_id:?} contains {found:?}, which a Zenoh key chunk cannot hold; use letters, digits, `-`, `_` or `.`"
    )]
    ForbiddenChar {
        /// The offending run id.
        run_id: String,
        /// The first forbidden character.
        found: char,
    },
}

impl RunId {
    /// Checks that `run_id` is non-empty, at most [`MAX_RUN_ID_BYTES`] long, and free of the
    /// characters Zenoh key expressions reserve (`/ * $ # ?`), whitespace and control
    /// characters, and does not start with `@`.
    pub fn new(run_id: &str) -> Result<Self, RunIdError> {
        if run_id.is_empty() {
            return Err(RunIdError::Empty);
        }
        if run_id.len() > MAX_RUN_ID_BYTES {
            return Err(RunIdError::TooLong { len: run_id.len() });
        }
        if run_id.starts_with('@') {
            return Err(RunIdError::Verbatim(run_id.to_owned()));
        }
        let forbidden = |c: char| matches!(c, '/' | '*' | '$' | '#' | '?') || c.is_whitespace();
        if let Some(found) = run_id.chars().find(|&c| forbidden(c) || c.is_control()) {
            return Err(RunIdError::ForbiddenChar {
                run_id: run_id.to_owned(),
                found,
            });
        }
        Ok(Self(run_id.to_owned()))
    }

    /// The run id as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::str::FromStr for RunId {
    type Err = RunIdError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        RunId::new(s)
    }
}

/// What a concrete key is for, with the agent it concerns where there is one (1-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KeyKind {
    /// `state/<i>`: agent i's ξᵢ.
    State(AgentId),
    /// `telemetry/<i>`: agent i's control-update records.
    Telemetry(AgentId),
    /// `status/<i>`: agent i's status.
    Status(AgentId),
    /// `status/supervisor`: the supervisor's status.
    SupervisorStatus,
    /// `event/<i>`: agent i's events.
    Event(AgentId),
    /// `join/<i>`: agent i's join announcement.
    Join(AgentId),
    /// `command`: commands to all agents.
    Command,
    /// `alive/agent/<i>`: agent i's liveliness token.
    AgentAlive(AgentId),
    /// `alive/supervisor`: the supervisor's liveliness token.
    SupervisorAlive,
    /// `query/agent/<i>`: agent i's queryable.
    AgentQuery(AgentId),
    /// `replay/<i>`: requests that agent i re-publish its states (any agent may send one).
    Replay(AgentId),
}

impl KeyKind {
    /// The only kind of message published on such a key: `State` on `state/<i>`, `Status` on
    /// `status/…` and on queryable replies (`query/agent/<i>`), and so on; `None` for liveliness
    /// keys, which carry no messages.
    pub fn message_kind(&self) -> Option<MessageKind> {
        Some(match self {
            KeyKind::State(_) => MessageKind::State,
            KeyKind::Telemetry(_) => MessageKind::Telemetry,
            KeyKind::Status(_) | KeyKind::SupervisorStatus | KeyKind::AgentQuery(_) => {
                MessageKind::Status
            }
            KeyKind::Event(_) => MessageKind::Event,
            KeyKind::Join(_) => MessageKind::Join,
            KeyKind::Command => MessageKind::Command,
            KeyKind::Replay(_) => MessageKind::Replay,
            KeyKind::AgentAlive(_) | KeyKind::SupervisorAlive => return None,
        })
    }
}

/// A parsed concrete key: its run and its kind.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The run the key belongs to.
    pub run: RunId,
    /// What the key is for.
    pub kind: KeyKind,
}

impl Key {
    /// The agent the key concerns, if any.
    pub fn agent(&self) -> Option<AgentId> {
        match self.kind {
            KeyKind::State(a)
            | KeyKind::Telemetry(a)
            | KeyKind::Status(a)
            | KeyKind::Event(a)
            | KeyKind::Join(a)
            | KeyKind::AgentAlive(a)
            | KeyKind::AgentQuery(a)
            | KeyKind::Replay(a) => Some(a),
            KeyKind::SupervisorStatus | KeyKind::Command | KeyKind::SupervisorAlive => None,
        }
    }

    /// The only sender whose messages may arrive on this key, for
    /// [`Expected::sender_from_key`](crate::Expected::sender_from_key); `None` where the key
    /// admits several senders (`command`) or carries no messages (liveliness keys).
    pub fn sender(&self) -> Option<Sender> {
        match self.kind {
            KeyKind::State(a)
            | KeyKind::Telemetry(a)
            | KeyKind::Status(a)
            | KeyKind::Event(a)
            | KeyKind::Join(a)
            | KeyKind::AgentQuery(a) => Some(Sender::Agent(a.get())),
            KeyKind::SupervisorStatus => Some(Sender::Supervisor),
            KeyKind::Command
            | KeyKind::AgentAlive(_)
            | KeyKind::SupervisorAlive
            | KeyKind::Replay(_) => None,
        }
    }

    /// The key expression of this key; [`parse`] gives the key back.
    pub fn to_key_expr(&self) -> String {
        let run = &self.run;
        match self.kind {
            KeyKind::State(a) => state(run, a),
            KeyKind::Telemetry(a) => telemetry(run, a),
            KeyKind::Status(a) => status(run, a),
            KeyKind::SupervisorStatus => supervisor_status(run),
            KeyKind::Event(a) => event(run, a),
            KeyKind::Join(a) => join(run, a),
            KeyKind::Command => command(run),
            KeyKind::AgentAlive(a) => agent_alive(run, a),
            KeyKind::SupervisorAlive => supervisor_alive(run),
            KeyKind::AgentQuery(a) => agent_query(run, a),
            KeyKind::Replay(a) => replay(run, a),
        }
    }
}

/// A members' key: `flotilla/<run>/@members/<rest>`.
fn key(run: &RunId, rest: &str) -> String {
    format!("{ROOT}/{run}/{MEMBERS}/{rest}")
}

/// A liveliness key: `flotilla/<run>/alive/<rest>` (outside `@members`: a watcher may see who
/// is alive; liveliness has no congestion to pass on).
fn alive_key(run: &RunId, rest: &str) -> String {
    format!("{ROOT}/{run}/alive/{rest}")
}

/// `flotilla/<run>/@members/**`: every message the run's processes exchange (for debugging).
pub fn run_all(run: &RunId) -> String {
    key(run, "**")
}

/// `flotilla/<run>/watch/<channel>`: what the launcher republishes for watchers, with
/// congestion control *drop* (docs/PROTOCOL.md §7): a JSON message of the recording's
/// `channel` (`telemetry`, `events`, `status`, `decisions`, `scene`).
///
/// ```
/// let run = wire::keys::RunId::new("r1")?;
/// assert_eq!(wire::keys::watch(&run, "telemetry"), "flotilla/r1/watch/telemetry");
/// # Ok::<(), wire::keys::RunIdError>(())
/// ```
pub fn watch(run: &RunId, channel: &str) -> String {
    format!("{ROOT}/{run}/{WATCH}/{channel}")
}

/// `flotilla/<run>/watch/**`: everything a watcher may follow.
pub fn watch_all(run: &RunId) -> String {
    watch(run, "**")
}

/// `flotilla/<run>/@members/state/<agent>`: agent `agent`'s `State` messages (written 1-based).
///
/// ```
/// let run = wire::keys::RunId::new("r1")?;
/// let third = wire::AgentId::new(3).unwrap();
/// assert_eq!(wire::keys::state(&run, third), "flotilla/r1/@members/state/3");
/// # Ok::<(), wire::keys::RunIdError>(())
/// ```
pub fn state(run: &RunId, agent: AgentId) -> String {
    key(run, &format!("state/{agent}"))
}

/// `flotilla/<run>/@members/state/*`: every agent's `State` messages.
pub fn state_all(run: &RunId) -> String {
    key(run, "state/*")
}

/// `flotilla/<run>/@members/telemetry/<agent>`: agent `agent`'s `Telemetry` messages.
pub fn telemetry(run: &RunId, agent: AgentId) -> String {
    key(run, &format!("telemetry/{agent}"))
}

/// `flotilla/<run>/@members/telemetry/*`: every agent's `Telemetry` messages.
pub fn telemetry_all(run: &RunId) -> String {
    key(run, "telemetry/*")
}

/// `flotilla/<run>/@members/status/<agent>`: agent `agent`'s `Status` messages.
pub fn status(run: &RunId, agent: AgentId) -> String {
    key(run, &format!("status/{agent}"))
}

/// `flotilla/<run>/@members/status/supervisor`: the supervisor's `Status` messages.
pub fn supervisor_status(run: &RunId) -> String {
    key(run, "status/supervisor")
}

/// `flotilla/<run>/@members/status/*`: every status, the agents' and the supervisor's.
pub fn status_all(run: &RunId) -> String {
    key(run, "status/*")
}

/// `flotilla/<run>/@members/event/<agent>`: agent `agent`'s `Event` messages.
pub fn event(run: &RunId, agent: AgentId) -> String {
    key(run, &format!("event/{agent}"))
}

/// `flotilla/<run>/@members/event/*`: every agent's `Event` messages.
pub fn event_all(run: &RunId) -> String {
    key(run, "event/*")
}

/// `flotilla/<run>/@members/join/<agent>`: agent `agent`'s `Join` announcements.
pub fn join(run: &RunId, agent: AgentId) -> String {
    key(run, &format!("join/{agent}"))
}

/// `flotilla/<run>/@members/join/*`: every agent's `Join` announcements.
pub fn join_all(run: &RunId) -> String {
    key(run, "join/*")
}

/// `flotilla/<run>/@members/command`: `Command` messages to all agents.
pub fn command(run: &RunId) -> String {
    key(run, "command")
}

/// `flotilla/<run>/alive/agent/<agent>`: agent `agent`'s liveliness token.
pub fn agent_alive(run: &RunId, agent: AgentId) -> String {
    alive_key(run, &format!("agent/{agent}"))
}

/// `flotilla/<run>/alive/agent/*`: every agent's liveliness token.
pub fn agent_alive_all(run: &RunId) -> String {
    alive_key(run, "agent/*")
}

/// `flotilla/<run>/alive/supervisor`: the supervisor's liveliness token.
pub fn supervisor_alive(run: &RunId) -> String {
    alive_key(run, "supervisor")
}

/// `flotilla/<run>/alive/**`: every liveliness token of the run.
pub fn alive_all(run: &RunId) -> String {
    alive_key(run, "**")
}

/// `flotilla/<run>/@members/replay/<agent>`: replay requests to agent `agent` (docs/PROTOCOL.md §9.5).
pub fn replay(run: &RunId, agent: AgentId) -> String {
    key(run, &format!("replay/{agent}"))
}

/// `flotilla/<run>/@members/query/agent/<agent>`: agent `agent`'s queryable.
pub fn agent_query(run: &RunId, agent: AgentId) -> String {
    key(run, &format!("query/agent/{agent}"))
}

/// `flotilla/<run>/@members/query/agent/*`: every agent's queryable (a query reaches them all).
pub fn agent_query_all(run: &RunId) -> String {
    key(run, "query/agent/*")
}

/// Parses a 1-based agent id written without sign or leading zeros.
fn parse_agent(chunk: &str) -> Option<AgentId> {
    let canonical =
        !chunk.is_empty() && chunk.bytes().all(|b| b.is_ascii_digit()) && !chunk.starts_with('0');
    if !canonical {
        return None;
    }
    chunk.parse().ok().and_then(AgentId::new)
}

/// Parses a concrete key built by this module back into its run and kind; `None` for anything
/// else (wildcards, foreign roots, unknown kinds, agent id 0 or with leading zeros).
///
/// ```
/// use wire::keys::{self, KeyKind, RunId};
/// let run = RunId::new("r1")?;
/// let seventh = wire::AgentId::new(7).unwrap();
/// let key = keys::parse(&keys::agent_alive(&run, seventh)).expect("a key of ours");
/// assert_eq!((key.run, key.kind), (run, KeyKind::AgentAlive(seventh)));
/// assert_eq!(keys::parse("flotilla/r1/@members/state/*"), None);
/// assert_eq!(keys::parse("flotilla/r1/state/7"), None);
/// # Ok::<(), wire::keys::RunIdError>(())
/// ```
pub fn parse(key_expr: &str) -> Option<Key> {
    let mut chunks = key_expr.split('/');
    if chunks.next()? != ROOT {
        return None;
    }
    let run = RunId::new(chunks.next()?).ok()?;
    let rest: Vec<&str> = chunks.collect();
    let kind = match rest.as_slice() {
        [MEMBERS, "state", a] => KeyKind::State(parse_agent(a)?),
        [MEMBERS, "telemetry", a] => KeyKind::Telemetry(parse_agent(a)?),
        [MEMBERS, "status", "supervisor"] => KeyKind::SupervisorStatus,
        [MEMBERS, "status", a] => KeyKind::Status(parse_agent(a)?),
        [MEMBERS, "event", a] => KeyKind::Event(parse_agent(a)?),
        [MEMBERS, "join", a] => KeyKind::Join(parse_agent(a)?),
        [MEMBERS, "command"] => KeyKind::Command,
        [MEMBERS, "query", "agent", a] => KeyKind::AgentQuery(parse_agent(a)?),
        [MEMBERS, "replay", a] => KeyKind::Replay(parse_agent(a)?),
        ["alive", "agent", a] => KeyKind::AgentAlive(parse_agent(a)?),
        ["alive", "supervisor"] => KeyKind::SupervisorAlive,
        _ => return None,
    };
    Some(Key { run, kind })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn arb_run() -> impl Strategy<Value = RunId> {
        "[A-Za-z0-9._-]{1,40}".prop_map(|s| RunId::new(&s).expect("strategy yields valid ids"))
    }

    fn arb_kind() -> impl Strategy<Value = KeyKind> {
        let agent = (1..=u32::MAX).prop_map(|a| AgentId::new(a).expect("nonzero"));
        prop_oneof![
            agent.clone().prop_map(KeyKind::State),
            agent.clone().prop_map(KeyKind::Telemetry),
            agent.clone().prop_map(KeyKind::Status),
            Just(KeyKind::SupervisorStatus),
            agent.clone().prop_map(KeyKind::Event),
            agent.clone().prop_map(KeyKind::Join),
            Just(KeyKind::Command),
            agent.clone().prop_map(KeyKind::AgentAlive),
            Just(KeyKind::SupervisorAlive),
            agent.clone().prop_map(KeyKind::AgentQuery),
            agent.prop_map(KeyKind::Replay),
        ]
    }

    proptest! {
        #[test]
        fn build_then_parse_round_trips(run in arb_run(), kind in arb_kind()) {
            let key = Key { run, kind };
            let text = key.to_key_expr();
            prop_assert!(text.starts_with("flotilla/"));
            prop_assert_eq!(parse(&text), Some(key));
        }

        #[test]
        fn parse_never_panics(text in "\\PC{0,60}") {
            let _ = parse(&text);
        }

        #[test]
        fn valid_run_ids_are_single_clean_chunks(text in "\\PC{0,40}") {
            if let Ok(run) = RunId::new(&text) {
                prop_assert!(!run.as_str().is_empty());
                prop_assert!(!run.as_str().starts_with('@'));
                prop_assert!(!run.as_str().contains(['/', '*', '$', '#', '?']));
            }
        }
    }

    #[test]
    fn run_id_rejects_reserved_characters() {
        assert_eq!(RunId::new(""), Err(RunIdError::Empty));
        for bad in ["a/b", "a*", "$x", "a#b", "why?", "a b", "tab\t", "nl\n"] {
            assert!(
                matches!(RunId::new(bad), Err(RunIdError::ForbiddenChar { .. })),
                "{bad:?} accepted"
            );
        }
        let long = "x".repeat(MAX_RUN_ID_BYTES + 1);
        assert_eq!(
            RunId::new(&long),
            Err(RunIdError::TooLong {
                len: MAX_RUN_ID_BYTES + 1
            })
        );
        assert!(RunId::new(&"x".repeat(MAX_RUN_ID_BYTES)).is_ok());
        assert!(RunId::new("consensus-six_2025.01").is_ok());
        assert_eq!(RunId::new("@x"), Err(RunIdError::Verbatim("@x".to_owned())));
        assert!(RunId::new("x@y").is_ok());
    }

    #[test]
    fn the_members_traffic_is_under_the_verbatim_chunk_and_liveliness_is_not() {
        let run = RunId::new("r").expect("valid");
        let one = AgentId::new(1).expect("nonzero");
        for members in [
            state(&run, one),
            telemetry(&run, one),
            status(&run, one),
            supervisor_status(&run),
            event(&run, one),
            join(&run, one),
            command(&run),
            agent_query(&run, one),
            replay(&run, one),
        ] {
            assert!(members.starts_with("flotilla/r/@members/"), "{members}");
        }
        for outside in [
            agent_alive(&run, one),
            supervisor_alive(&run),
            watch(&run, "events"),
        ] {
            assert!(!outside.contains('@'), "{outside}");
        }
    }

    #[test]
    fn wildcards_and_foreign_keys_do_not_parse() {
        let run = RunId::new("r").expect("valid");
        for text in [
            state_all(&run),
            telemetry_all(&run),
            status_all(&run),
            event_all(&run),
            join_all(&run),
            agent_alive_all(&run),
            alive_all(&run),
            agent_query_all(&run),
            run_all(&run),
            "other/r/state/1".to_owned(),
            watch(&run, "telemetry"),
            "flotilla/r/state/1".to_owned(),
            "flotilla/r/@members/state/0".to_owned(),
            "flotilla/r/@members/state/01".to_owned(),
            "flotilla/r/@members/state/+1".to_owned(),
            "flotilla/r/@members/state/1/extra".to_owned(),
            "flotilla/r/@members/state/4294967296".to_owned(),
            "flotilla/r/@members/unknown/1".to_owned(),
            "flotilla/r/@members/alive/agent/1".to_owned(),
            "flotilla//@members/state/1".to_owned(),
            "flotilla/r".to_owned(),
            "flotilla".to_owned(),
        ] {
            assert_eq!(parse(&text), None, "{text} parsed");
        }
    }

    #[test]
    fn keys_name_their_sender() {
        let run = RunId::new("r").expect("valid");
        let sender_of = |text: String| parse(&text).and_then(|k| k.sender());
        assert_eq!(
            sender_of(state(&run, AgentId::new(2).unwrap())),
            Some(Sender::Agent(2))
        );
        assert_eq!(
            sender_of(telemetry(&run, AgentId::new(5).unwrap())),
            Some(Sender::Agent(5))
        );
        assert_eq!(sender_of(supervisor_status(&run)), Some(Sender::Supervisor));
        assert_eq!(
            sender_of(agent_query(&run, AgentId::new(9).unwrap())),
            Some(Sender::Agent(9))
        );
        assert_eq!(sender_of(command(&run)), None);
        assert_eq!(sender_of(agent_alive(&run, AgentId::new(1).unwrap())), None);
        assert_eq!(
            parse(&supervisor_alive(&run)).map(|k| k.agent()),
            Some(None)
        );
        assert_eq!(
            parse(&join(&run, AgentId::new(4).unwrap())).and_then(|k| k.agent()),
            AgentId::new(4)
        );
    }
}
