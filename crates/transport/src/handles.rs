//! The handles [`Transport`](crate::Transport) declarations return. Each undeclares its entity
//! when dropped.

use std::any::Any;
use std::time::Duration;

use tokio::sync::mpsc::UnboundedReceiver;

use crate::{Alive, Delivery, TransportError};

/// Something kept alive only for its `Drop` (a Zenoh entity or a hub registration).
pub(crate) type Guard = Box<dyn Any + Send + Sync>;

/// What a publisher needs from an implementation.
pub(crate) trait PublishBackend: Send + Sync {
    /// Sends `payload` on the publisher's key.
    fn put(&self, payload: Vec<u8>) -> Result<(), TransportError>;
    /// Whether at least one subscription currently matches the publisher's key.
    fn has_subscribers(&self) -> Result<bool, TransportError>;
}

/// Publishes on one concrete key. Reliable, congestion control *block*.
pub struct Publisher {
    key: String,
    backend: Box<dyn PublishBackend>,
}

impl Publisher {
    pub(crate) fn new(key: String, backend: Box<dyn PublishBackend>) -> Self {
        Self { key, backend }
    }

    /// The key this publisher sends on.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// Sends `payload` to every matching subscription (this session's included). Waits, rather
    /// than dropping, while the transmit queue is full. Fails with
    /// [`TransportError::Closed`] once the session is closed.
    pub fn put(&self, payload: Vec<u8>) -> Result<(), TransportError> {
        self.backend.put(payload)
    }

    /// Whether at least one subscription matching this key is known to exist now (in Zenoh:
    /// the publisher's matching status as the router reports it).
    pub fn has_subscribers(&self) -> Result<bool, TransportError> {
        self.backend.has_subscribers()
    }

    /// Waits until [`Publisher::has_subscribers`] is true or `timeout` passes; returns whether
    /// a subscriber was seen. Polls every 2 ms.
    pub async fn wait_for_subscribers(&self, timeout: Duration) -> Result<bool, TransportError> {
        let deadline = tokio::time::Instant::now() + timeout;
        loop {
            if self.has_subscribers()? {
                return Ok(true);
            }
            if tokio::time::Instant::now() >= deadline {
                return Ok(false);
            }
            tokio::time::sleep(Duration::from_millis(2)).await;
        }
    }
}

impl std::fmt::Debug for Publisher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Publisher").field("key", &self.key).finish()
    }
}

/// A subscription: publications matching its key expression, in arrival order (per publisher:
/// in publication order). Unsubscribes when dropped.
pub struct Subscription {
    key_expr: String,
    receiver: UnboundedReceiver<Delivery>,
    _guard: Guard,
}

impl Subscription {
    pub(crate) fn new(
        key_expr: String,
        receiver: UnboundedReceiver<Delivery>,
        guard: Guard,
    ) -> Self {
        Self {
            key_expr,
            receiver,
            _guard: guard,
        }
    }

    /// The key expression subscribed to.
    pub fn key_expr(&self) -> &str {
        &self.key_expr
    }

    /// The next sample; `None` once the session is closed and every buffered sample has been
    /// taken. Cancel-safe (usable in `tokio::select!`).
    pub async fn recv(&mut self) -> Option<Delivery> {
        self.receiver.recv().await
    }

    /// The next sample if one is buffered, without waiting.
    pub fn try_recv(&mut self) -> Option<Delivery> {
        self.receiver.try_recv().ok()
    }

    /// Whether the session has ended this subscription (buffered samples may remain).
    pub fn is_closed(&self) -> bool {
        self.receiver.is_closed()
    }
}

/// A subscription that delivers into a channel its caller owns
/// ([`Transport::subscribe_into`](crate::Transport::subscribe_into)); undeclared when dropped.
pub struct Subscriber {
    key_expr: String,
    _guard: Guard,
}

impl Subscriber {
    pub(crate) fn new(key_expr: String, guard: Guard) -> Self {
        Self {
            key_expr,
            _guard: guard,
        }
    }

    /// The key expression subscribed to.
    pub fn key_expr(&self) -> &str {
        &self.key_expr
    }
}

impl std::fmt::Debug for Subscriber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Subscriber")
            .field("key_expr", &self.key_expr)
            .finish()
    }
}

impl std::fmt::Debug for Subscription {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Subscription")
            .field("key_expr", &self.key_expr)
            .finish()
    }
}

/// A liveliness watch: `alive: true` for every matching token existing when it began, then
/// every appearance and disappearance. Ends when dropped.
pub struct LivelinessWatch {
    key_expr: String,
    receiver: UnboundedReceiver<Alive>,
    _guard: Guard,
}

impl LivelinessWatch {
    pub(crate) fn new(key_expr: String, receiver: UnboundedReceiver<Alive>, guard: Guard) -> Self {
        Self {
            key_expr,
            receiver,
            _guard: guard,
        }
    }

    /// The key expression watched.
    pub fn key_expr(&self) -> &str {
        &self.key_expr
    }

    /// The next change; `None` once the session is closed and every buffered change taken.
    /// Cancel-safe.
    pub async fn recv(&mut self) -> Option<Alive> {
        self.receiver.recv().await
    }

    /// The next change if one is buffered, without waiting.
    pub fn try_recv(&mut self) -> Option<Alive> {
        self.receiver.try_recv().ok()
    }
}

impl std::fmt::Debug for LivelinessWatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LivelinessWatch")
            .field("key_expr", &self.key_expr)
            .finish()
    }
}

/// A liveliness token: while it exists, watchers of a matching key expression see its key as
/// alive. Undeclared when dropped, when the session closes, or when the process dies.
pub struct LivelinessToken {
    key: String,
    _guard: Guard,
}

impl LivelinessToken {
    pub(crate) fn new(key: String, guard: Guard) -> Self {
        Self { key, _guard: guard }
    }

    /// The token's key.
    pub fn key(&self) -> &str {
        &self.key
    }
}

impl std::fmt::Debug for LivelinessToken {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LivelinessToken")
            .field("key", &self.key)
            .finish()
    }
}

/// A queryable: answers matching queries until dropped.
pub struct Queryable {
    key: String,
    _guard: Guard,
}

impl Queryable {
    pub(crate) fn new(key: String, guard: Guard) -> Self {
        Self { key, _guard: guard }
    }

    /// The key it answers on.
    pub fn key(&self) -> &str {
        &self.key
    }
}

impl std::fmt::Debug for Queryable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Queryable").field("key", &self.key).finish()
    }
}
