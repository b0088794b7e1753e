//! An in-process transport for fast, deterministic tests: many sessions on one [`MemoryHub`].
//!
//! Semantics follow [`ZenohTransport`](crate::ZenohTransport) as the shared test suite checks
//! them: publications reach every matching subscription (the publisher's own session's too) in
//! publication order; a liveliness key is alive while at least one token on it exists; a watch
//! first reports the living keys; queries reach every matching queryable. Delivery is
//! synchronous: when `put` returns, the sample is in every matching subscription's channel.
//!
//! [`MemoryTransport::kill`] simulates a crash: the session's tokens vanish (watchers see
//! `alive: false`), its subscriptions and watches end, its queryables stop answering.

use std::collections::{BTreeMap, HashSet};
use std::sync::{Arc, Mutex, MutexGuard, Weak};
use std::time::Duration;

use tokio::sync::mpsc::{UnboundedSender, unbounded_channel};

use crate::handles::{Guard, PublishBackend};
use crate::keyexpr::{check_key_expr, intersects};
use crate::{
    Alive, BoxFuture, Delivery, LivelinessToken, LivelinessWatch, PublishOptions, Publisher,
    QueryHandler, Queryable, Reply, Subscriber, Transport, TransportError,
};

type SessionId = u64;
type EntryId = u64;

struct SubscriberEntry {
    session: SessionId,
    key_expr: String,
    sender: UnboundedSender<Delivery>,
}

struct Watcher {
    session: SessionId,
    key_expr: String,
    sender: UnboundedSender<Alive>,
}

struct Token {
    session: SessionId,
    key: String,
}

struct Answerer {
    session: SessionId,
    key: String,
    handler: Arc<QueryHandler>,
}

#[derive(Default)]
struct HubState {
    next_id: u64,
    live_sessions: HashSet<SessionId>,
    subscribers: BTreeMap<EntryId, SubscriberEntry>,
    watchers: BTreeMap<EntryId, Watcher>,
    tokens: BTreeMap<EntryId, Token>,
    answerers: BTreeMap<EntryId, Answerer>,
}

impl HubState {
    fn next_id(&mut self) -> u64 {
        self.next_id += 1;
        self.next_id
    }

    fn require_live(&self, session: SessionId) -> Result<(), TransportError> {
        if self.live_sessions.contains(&session) {
            Ok(())
        } else {
            Err(TransportError::Closed)
        }
    }

    fn key_is_alive(&self, key: &str) -> bool {
        self.tokens.values().any(|t| t.key == key)
    }

    fn notify_watchers(&self, key: &str, alive: bool) {
        for watcher in self.watchers.values() {
            if intersects(&watcher.key_expr, key) {
                // A dropped receiver only means its handle is being dropped.
                let _ = watcher.sender.send(Alive {
                    key: key.to_owned(),
                    alive,
                });
            }
        }
    }

    fn remove_token(&mut self, id: EntryId) {
        if let Some(token) = self.tokens.remove(&id)
            && !self.key_is_alive(&token.key)
        {
            self.notify_watchers(&token.key, false);
        }
    }

    fn kill(&mut self, session: SessionId) {
        if !self.live_sessions.remove(&session) {
            return;
        }
        self.subscribers.retain(|_, s| s.session != session);
        self.watchers.retain(|_, w| w.session != session);
        self.answerers.retain(|_, a| a.session != session);
        let tokens: Vec<EntryId> = self
            .tokens
            .iter()
            .filter(|(_, t)| t.session == session)
            .map(|(id, _)| *id)
            .collect();
        for id in tokens {
            self.remove_token(id);
        }
    }
}

type SharedState = Arc<Mutex<HubState>>;

fn lock(state: &Mutex<HubState>) -> MutexGuard<'_, HubState> {
    // The hub's invariants hold between statements, so a panic elsewhere while holding the
    // lock (only possible in a test) leaves a usable state.
    state
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The in-process "network" that [`MemoryTransport`] sessions share.
///
/// ```
/// # #[tokio::main] async fn main() -> Result<(), transport::TransportError> {
/// use transport::{MemoryHub, PublishOptions, Transport};
/// let hub = MemoryHub::new();
/// let (a, b) = (hub.session(), hub.session());
/// let mut subscription = a.subscribe("demo/*")?;
/// b.declare_publisher("demo/1", PublishOptions::default())?.put(b"hi".to_vec())?;
/// assert_eq!(subscription.recv().await.map(|s| s.payload), Some(b"hi".to_vec()));
/// # Ok(()) }
/// ```
#[derive(Clone, Default)]
pub struct MemoryHub {
    state: SharedState,
}

impl MemoryHub {
    /// An empty hub.
    pub fn new() -> Self {
        Self::default()
    }

    /// Opens a new session on this hub.
    pub fn session(&self) -> MemoryTransport {
        let mut state = lock(&self.state);
        let id = state.next_id();
        state.live_sessions.insert(id);
        MemoryTransport {
            state: self.state.clone(),
            session: id,
        }
    }
}

/// One session on a [`MemoryHub`].
pub struct MemoryTransport {
    state: SharedState,
    session: SessionId,
}

impl MemoryTransport {
    /// Simulates the session's process being killed: same effect as [`Transport::close`].
    pub fn kill(&self) {
        lock(&self.state).kill(self.session);
    }

    /// Whether the session has not been killed or closed.
    pub fn is_alive(&self) -> bool {
        lock(&self.state).live_sessions.contains(&self.session)
    }

    fn registration(&self, entry: Entry, id: EntryId) -> Guard {
        Box::new(Registration {
            state: Arc::downgrade(&self.state),
            entry,
            id,
        })
    }
}

fn check(key_expr: &str, concrete: bool) -> Result<(), TransportError> {
    check_key_expr(key_expr, concrete).map_err(|e| TransportError::InvalidKey {
        key: key_expr.to_owned(),
        reason: e.to_string(),
    })
}

#[derive(Clone, Copy)]
enum Entry {
    Subscriber,
    Watcher,
    Token,
    Answerer,
}

/// Removes a hub entry when the handle owning it is dropped.
struct Registration {
    state: Weak<Mutex<HubState>>,
    entry: Entry,
    id: EntryId,
}

impl Drop for Registration {
    fn drop(&mut self) {
        let Some(state) = self.state.upgrade() else {
            return;
        };
        let mut state = lock(&state);
        match self.entry {
            Entry::Subscriber => {
                state.subscribers.remove(&self.id);
            }
            Entry::Watcher => {
                state.watchers.remove(&self.id);
            }
            Entry::Token => state.remove_token(self.id),
            Entry::Answerer => {
                state.answerers.remove(&self.id);
            }
        }
    }
}

struct MemoryPublisher {
    state: SharedState,
    session: SessionId,
    key: String,
}

impl PublishBackend for MemoryPublisher {
    fn put(&self, payload: Vec<u8>) -> Result<(), TransportError> {
        let state = lock(&self.state);
        state.require_live(self.session)?;
        for subscriber in state.subscribers.values() {
            if intersects(&subscriber.key_expr, &self.key) {
                let _ = subscriber.sender.send(Delivery {
                    key: self.key.clone(),
                    payload: payload.clone(),
                });
            }
        }
        Ok(())
    }

    fn has_subscribers(&self) -> Result<bool, TransportError> {
        let state = lock(&self.state);
        state.require_live(self.session)?;
        Ok(state
            .subscribers
            .values()
            .any(|s| intersects(&s.key_expr, &self.key)))
    }
}

impl Transport for MemoryTransport {
    fn declare_publisher(
        &self,
        key: &str,
        _options: PublishOptions,
    ) -> Result<Publisher, TransportError> {
        check(key, true)?;
        lock(&self.state).require_live(self.session)?;
        let backend = MemoryPublisher {
            state: self.state.clone(),
            session: self.session,
            key: key.to_owned(),
        };
        Ok(Publisher::new(key.to_owned(), Box::new(backend)))
    }

    fn subscribe_into(
        &self,
        key_expr: &str,
        sender: UnboundedSender<Delivery>,
    ) -> Result<Subscriber, TransportError> {
        check(key_expr, false)?;
        let mut state = lock(&self.state);
        state.require_live(self.session)?;
        let id = state.next_id();
        state.subscribers.insert(
            id,
            SubscriberEntry {
                session: self.session,
                key_expr: key_expr.to_owned(),
                sender,
            },
        );
        drop(state);
        Ok(Subscriber::new(
            key_expr.to_owned(),
            self.registration(Entry::Subscriber, id),
        ))
    }

    fn declare_token(&self, key: &str) -> Result<LivelinessToken, TransportError> {
        check(key, true)?;
        let mut state = lock(&self.state);
        state.require_live(self.session)?;
        let was_alive = state.key_is_alive(key);
        let id = state.next_id();
        state.tokens.insert(
            id,
            Token {
                session: self.session,
                key: key.to_owned(),
            },
        );
        if !was_alive {
            state.notify_watchers(key, true);
        }
        drop(state);
        Ok(LivelinessToken::new(
            key.to_owned(),
            self.registration(Entry::Token, id),
        ))
    }

    fn watch_liveliness(&self, key_expr: &str) -> Result<LivelinessWatch, TransportError> {
        check(key_expr, false)?;
        let (sender, receiver) = unbounded_channel();
        let mut state = lock(&self.state);
        state.require_live(self.session)?;
        // History: the living keys, once each, in the order they were first declared.
        let mut seen = HashSet::new();
        for token in state.tokens.values() {
            if intersects(key_expr, &token.key) && seen.insert(token.key.clone()) {
                let _ = sender.send(Alive {
                    key: token.key.clone(),
                    alive: true,
                });
            }
        }
        let id = state.next_id();
        state.watchers.insert(
            id,
            Watcher {
                session: self.session,
                key_expr: key_expr.to_owned(),
                sender,
            },
        );
        drop(state);
        Ok(LivelinessWatch::new(
            key_expr.to_owned(),
            receiver,
            self.registration(Entry::Watcher, id),
        ))
    }

    fn declare_queryable(
        &self,
        key: &str,
        handler: QueryHandler,
    ) -> Result<Queryable, TransportError> {
        check(key, true)?;
        let mut state = lock(&self.state);
        state.require_live(self.session)?;
        let id = state.next_id();
        state.answerers.insert(
            id,
            Answerer {
                session: self.session,
                key: key.to_owned(),
                handler: Arc::new(handler),
            },
        );
        drop(state);
        Ok(Queryable::new(
            key.to_owned(),
            self.registration(Entry::Answerer, id),
        ))
    }

    fn query(
        &self,
        key_expr: &str,
        _timeout: Duration,
    ) -> BoxFuture<'static, Result<Vec<Reply>, TransportError>> {
        let result = check(key_expr, false).and_then(|()| {
            let state = lock(&self.state);
            state.require_live(self.session)?;
            let matching: Vec<(String, Arc<QueryHandler>)> = state
                .answerers
                .values()
                .filter(|a| intersects(key_expr, &a.key))
                .map(|a| (a.key.clone(), a.handler.clone()))
                .collect();
            drop(state);
            // Handlers run without the hub lock: they may use the transport themselves.
            Ok(matching
                .into_iter()
                .filter_map(|(key, handler)| {
                    handler(key_expr).map(|payload| Reply { key, payload })
                })
                .collect())
        });
        Box::pin(std::future::ready(result))
    }

    fn close(&self) -> Result<(), TransportError> {
        self.kill();
        Ok(())
    }
}

impl Drop for MemoryTransport {
    /// Dropping a session closes it, as dropping a Zenoh session does.
    fn drop(&mut self) {
        self.kill();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::suite;

    struct Fixture(MemoryHub);

    impl suite::Fixture for Fixture {
        fn open(&self) -> BoxFuture<'_, Arc<dyn Transport>> {
            let session: Arc<dyn Transport> = Arc::new(self.0.session());
            Box::pin(std::future::ready(session))
        }
    }

    fn fixture() -> Fixture {
        Fixture(MemoryHub::new())
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn suite_publish_subscribe_in_order() {
        suite::publish_subscribe_in_order(&fixture()).await;
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn suite_liveliness_put_then_delete() {
        suite::liveliness_put_then_delete(&fixture()).await;
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn suite_liveliness_is_per_key() {
        suite::liveliness_is_per_key(&fixture()).await;
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn suite_publication_after_token_is_delivered() {
        suite::publication_after_token_is_delivered(&fixture()).await;
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn suite_queryable_round_trip() {
        suite::queryable_round_trip(&fixture()).await;
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn suite_close_ends_everything() {
        suite::close_ends_everything(&fixture()).await;
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn suite_dropping_handles_undeclares() {
        suite::dropping_handles_undeclares(&fixture()).await;
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn kill_is_seen_by_watchers_and_stops_subscriptions() {
        let hub = MemoryHub::new();
        let (observer, victim) = (hub.session(), hub.session());
        let _token = victim.declare_token("run/alive/3").expect("declare");
        let mut victim_subscription = victim.subscribe("run/state/*").expect("subscribe");
        let mut watch = observer.watch_liveliness("run/alive/*").expect("watch");
        assert_eq!(
            watch.recv().await,
            Some(Alive {
                key: "run/alive/3".into(),
                alive: true
            })
        );
        victim.kill();
        assert!(!victim.is_alive());
        assert_eq!(
            watch.recv().await,
            Some(Alive {
                key: "run/alive/3".into(),
                alive: false
            })
        );
        assert_eq!(victim_subscription.recv().await, None);
        let publisher = observer
            .declare_publisher("run/state/1", PublishOptions::default())
            .expect("declare");
        assert!(!publisher.has_subscribers().expect("alive"));
        assert!(matches!(
            victim.subscribe("run/**"),
            Err(TransportError::Closed)
        ));
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn invalid_keys_are_refused() {
        let session = MemoryHub::new().session();
        assert!(matches!(
            session.declare_publisher("a/*", PublishOptions::default()),
            Err(TransportError::InvalidKey { .. })
        ));
        assert!(matches!(
            session.subscribe("a//b"),
            Err(TransportError::InvalidKey { .. })
        ));
        assert!(matches!(
            session.declare_token("a/**"),
            Err(TransportError::InvalidKey { .. })
        ));
    }
}
