//! Flotilla transport: publish/subscribe, liveliness and queries over Zenoh or in memory.
//!
//! The agent, supervisor and launcher talk through the object-safe [`Transport`] trait, so that
//! the same code runs over [`ZenohTransport`] (real processes) and [`MemoryTransport`] (fast,
//! deterministic in-process tests). Payloads are opaque bytes; the `wire` crate gives them
//! meaning. Key expressions are the `wire::keys` ones.
//!
//! | need | call | delivered as |
//! |---|---|---|
//! | publish | [`Transport::declare_publisher`] → [`Publisher::put`] | — |
//! | subscribe | [`Transport::subscribe`] | [`Subscription::recv`] → [`Delivery`] |
//! | subscribe into a shared channel | [`Transport::subscribe_into`] → [`Subscriber`] | the caller's channel |
//! | announce "I am alive" | [`Transport::declare_token`] (gone on drop, close or death) | — |
//! | watch who is alive | [`Transport::watch_liveliness`] (current tokens first) | [`LivelinessWatch::recv`] → [`Alive`] |
//! | answer queries | [`Transport::declare_queryable`] | — |
//! | ask | [`Transport::query`] | `Vec<`[`Reply`]`>` |
//!
//! # Quality of service
//!
//! Every publication is reliable. The run's own messages use congestion control *block*
//! ([`Congestion::Block`], the default): a full transmit queue makes `put` wait rather than
//! drop, so stepped mode never loses a message to congestion. Dropout is injected by the
//! receiver, never by the transport. What is published for watchers uses [`Congestion::Drop`]:
//! a slow watcher loses messages instead of slowing the run. [`PublishOptions::express`] sends
//! each message in a batch of its own; without it a message goes out at once when the link is
//! idle and shares a batch with those written meanwhile when it is not (the client and router
//! configurations here never hold a batch back waiting for more: `batching/time_limit` 0).
//!
//! Subscriptions deliver into **unbounded** channels: a Zenoh callback pushes each sample and
//! returns at once, so a slow consumer never blocks Zenoh's receive path (a bounded FIFO would).
//! The consumer must keep up on average.
//!
//! # Runtime requirements
//!
//! Zenoh runs on its own tokio runtimes, and several of its blocking calls (opening, closing,
//! undeclaring on drop) use `tokio::task::block_in_place`, which **panics under tokio's
//! current-thread scheduler**. Use `#[tokio::main]` (multi-thread) and
//! `#[tokio::test(flavor = "multi_thread")]`. Don't drop Zenoh entities inside their own
//! callbacks, and don't call Zenoh from `atexit`/static destructors: close the transport
//! ([`Transport::close`]) before the process ends, or leave with `std::process::exit`.
//!
//! # Parent watchdog
//!
//! [`exit_when_stdin_closes`] makes a child process exit as soon as its parent dies, however it
//! dies (see [`watchdog`]).

pub mod bare;
pub mod clock;
mod handles;
pub mod inject;
mod keyexpr;
pub mod memory;
pub mod router;
pub mod tls;
pub mod watchdog;
pub mod zenoh_transport;

#[cfg(test)]
mod suite;
#[cfg(test)]
mod zenoh_tests;

use std::future::Future;
use std::pin::Pin;
use std::time::Duration;

use tokio::sync::mpsc::UnboundedSender;

pub use handles::{
    LivelinessToken, LivelinessWatch, Publisher, Queryable, Subscriber, Subscription,
};
pub use inject::{Injecting, Injector};
pub use keyexpr::{KeyExprError, check_key_expr, intersects};
pub use memory::{MemoryHub, MemoryTransport};
pub use router::{
    Router, RouterOptions, open_router, open_router_with_options, open_secure_router,
};
pub use watchdog::{exit_when_stdin_closes, on_eof};
pub use zenoh_transport::{
    ZenohTransport, client_config, config_from_file, router_config, set_lease,
};

/// Zenoh's configuration, as the functions of this crate build it.
pub use zenoh::Config as ZenohConfig;

/// A boxed, sendable future (what object-safe async methods return).
pub type BoxFuture<'a, T> = Pin<Box<dyn Future<Output = T> + Send + 'a>>;

/// One publication received by a [`Subscription`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Delivery {
    /// The concrete key it was published on.
    pub key: String,
    /// The bytes published.
    pub payload: Vec<u8>,
}

/// A liveliness change seen by a [`LivelinessWatch`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Alive {
    /// The token's key.
    pub key: String,
    /// `true`: the token exists (declared, or already there when the watch began);
    /// `false`: it is gone (dropped, its session closed, its process died).
    pub alive: bool,
}

/// One answer to [`Transport::query`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reply {
    /// The key of the queryable that answered.
    pub key: String,
    /// The bytes it answered.
    pub payload: Vec<u8>,
}

/// How a publisher sends. Reliability is fixed (reliable).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PublishOptions {
    /// Send each message at once instead of batching it with others (lower latency).
    pub express: bool,
    /// What a full transmit queue does to a publication.
    pub congestion: Congestion,
}

impl PublishOptions {
    /// Sent at once, blocking when congested: the run's messages that someone waits for.
    pub const EXPRESS: Self = Self {
        express: true,
        congestion: Congestion::Block,
    };
    /// Batched, blocking when congested (the default).
    pub const BATCHED: Self = Self {
        express: false,
        congestion: Congestion::Block,
    };
    /// Batched, dropped when congested: for watchers.
    pub const WATCH: Self = Self {
        express: false,
        congestion: Congestion::Drop,
    };
}

/// What a full transmit queue — here or, through the router, towards any one subscriber —
/// does to a publication.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Congestion {
    /// Wait until there is room: nothing is lost, and the slowest subscriber sets the pace.
    /// Every message the run's processes exchange.
    #[default]
    Block,
    /// Drop the message for whoever cannot take it now: the publisher never waits. What the
    /// launcher publishes for watchers (`watch/…`).
    Drop,
}

/// Answers a query: given the query's key expression, the bytes to reply, or `None` for no
/// reply. Runs on a transport thread: keep it short and never block on the transport in it.
pub type QueryHandler = Box<dyn Fn(&str) -> Option<Vec<u8>> + Send + Sync + 'static>;

/// What can go wrong in the transport.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// A key expression is not valid (see [`check_key_expr`]).
    #[error("invalid key expression {key:?}: {reason}")]
    InvalidKey {
        /// The key expression given.
        key: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The session was closed (or, in memory, killed); nothing more can be sent or declared.
    #[error("the transport session is closed; open a new one")]
    Closed,
    /// A Zenoh operation failed.
    #[error("zenoh failed to {action}")]
    Zenoh {
        /// What was being done.
        action: String,
        /// Zenoh's error.
        #[source]
        source: zenoh::Error,
    },
    /// The Zenoh configuration is invalid.
    #[error("invalid zenoh configuration: {detail}; check the endpoints and the config file")]
    Config {
        /// What was wrong.
        detail: String,
    },
    /// No free local port could be found for a listener.
    #[error("no free TCP port for {endpoint}; pass an explicit listen endpoint")]
    NoFreePort {
        /// The endpoint asked for (with port 0).
        endpoint: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

impl TransportError {
    pub(crate) fn zenoh(action: impl Into<String>, source: zenoh::Error) -> Self {
        TransportError::Zenoh {
            action: action.into(),
            source,
        }
    }
}

/// The transport the runtime crates use: publish/subscribe, liveliness, queries.
///
/// Object safe: share it as `Arc<dyn Transport>`. Declarations return handles that undeclare
/// when dropped. All methods except [`Transport::query`] return at once (Zenoh's declarations
/// are local; `put` may wait only while the transmit queue is full).
pub trait Transport: Send + Sync {
    /// Declares a publisher on the concrete key `key`.
    fn declare_publisher(
        &self,
        key: &str,
        options: PublishOptions,
    ) -> Result<Publisher, TransportError>;

    /// Subscribes to the key expression `key_expr` (wildcards `*` and `**` allowed), delivering
    /// every sample into `inbox` from the transport's receive path, without a task between:
    /// several subscriptions may share one inbox, so that one consumer waits on one channel.
    /// Publications of this same session are delivered too. Dropping the returned handle
    /// undeclares the subscription.
    fn subscribe_into(
        &self,
        key_expr: &str,
        inbox: UnboundedSender<Delivery>,
    ) -> Result<Subscriber, TransportError>;

    /// Subscribes to `key_expr` with a channel of its own ([`Transport::subscribe_into`]).
    fn subscribe(&self, key_expr: &str) -> Result<Subscription, TransportError> {
        let (inbox, receiver) = tokio::sync::mpsc::unbounded_channel();
        let subscriber = self.subscribe_into(key_expr, inbox)?;
        Ok(Subscription::new(
            key_expr.to_owned(),
            receiver,
            Box::new(subscriber),
        ))
    }

    /// Declares a liveliness token on the concrete key `key`; it vanishes when the returned
    /// handle is dropped, the session closes, or the process dies.
    fn declare_token(&self, key: &str) -> Result<LivelinessToken, TransportError>;

    /// Watches the liveliness tokens matching `key_expr`: first an `alive: true` for every
    /// token existing now, then every change. A key's reports alternate: never alive (or
    /// gone) twice in a row.
    fn watch_liveliness(&self, key_expr: &str) -> Result<LivelinessWatch, TransportError>;

    /// Declares a queryable on the concrete key `key`, answering with `handler`'s bytes; the
    /// reply is sent on `key`.
    fn declare_queryable(
        &self,
        key: &str,
        handler: QueryHandler,
    ) -> Result<Queryable, TransportError>;

    /// Queries every queryable matching `key_expr` and collects their replies, waiting at most
    /// `timeout` (less if all matching queryables have answered).
    fn query(
        &self,
        key_expr: &str,
        timeout: Duration,
    ) -> BoxFuture<'static, Result<Vec<Reply>, TransportError>>;

    /// Closes the session: its tokens vanish (watchers see `alive: false`), its subscriptions
    /// and watches end (`recv` gives `None`), further calls fail with
    /// [`TransportError::Closed`]. Closing twice is harmless.
    fn close(&self) -> Result<(), TransportError>;
}
