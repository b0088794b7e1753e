//! A [`Transport`] that can also hand its own subscriptions publications made in this process
//! ([`Injector::deliver`]), as if they had arrived. Everything else goes to the wrapped
//! transport unchanged.
//!
//! `flotilla agent` uses it in wall mode to tell its agent that a neighbour whose liveliness
//! token came back after a partition has rejoined (docs/PROTOCOL.md §9.11): nothing crosses the
//! network, so no access control or sender check is bypassed.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::mpsc::{UnboundedSender, WeakUnboundedSender};

use crate::keyexpr::intersects;
use crate::{
    BoxFuture, Delivery, LivelinessToken, LivelinessWatch, PublishOptions, Publisher, QueryHandler,
    Queryable, Reply, Subscriber, Transport, TransportError,
};

/// One subscription of the wrapper: its key expression and where its deliveries go.
struct Tap {
    key_expr: String,
    sender: WeakUnboundedSender<Delivery>,
}

type Taps = Arc<Mutex<Vec<Tap>>>;

/// Wraps a transport; see the module documentation.
///
/// ```
/// # #[tokio::main] async fn main() -> Result<(), transport::TransportError> {
/// use std::sync::Arc;
/// use transport::{Injecting, MemoryHub, Transport};
/// let (transport, injector) = Injecting::new(Arc::new(MemoryHub::new().session()));
/// let mut joins = transport.subscribe("demo/join/*")?;
/// assert_eq!(injector.deliver("demo/join/2", b"hello".to_vec()), 1);
/// assert_eq!(joins.recv().await.map(|d| d.payload), Some(b"hello".to_vec()));
/// # Ok(()) }
/// ```
pub struct Injecting {
    inner: Arc<dyn Transport>,
    taps: Taps,
}

/// Delivers locally made publications to an [`Injecting`] transport's subscriptions.
#[derive(Clone)]
pub struct Injector {
    taps: Taps,
}

impl Injecting {
    /// Wraps `inner`; the [`Injector`] feeds the wrapper's subscriptions.
    pub fn new(inner: Arc<dyn Transport>) -> (Self, Injector) {
        let taps: Taps = Arc::default();
        let injector = Injector {
            taps: Arc::clone(&taps),
        };
        (Self { inner, taps }, injector)
    }
}

impl Injector {
    /// Hands `payload`, as published on the concrete `key`, to every live subscription of the
    /// wrapper whose key expression matches; returns how many got it.
    pub fn deliver(&self, key: &str, payload: Vec<u8>) -> usize {
        let mut taps = self
            .taps
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        taps.retain(|tap| tap.sender.strong_count() > 0);
        taps.iter()
            .filter(|tap| intersects(&tap.key_expr, key))
            .filter_map(|tap| tap.sender.upgrade())
            .filter(|sender| {
                sender
                    .send(Delivery {
                        key: key.to_owned(),
                        payload: payload.clone(),
                    })
                    .is_ok()
            })
            .count()
    }
}

impl Transport for Injecting {
    fn declare_publisher(
        &self,
        key: &str,
        options: PublishOptions,
    ) -> Result<Publisher, TransportError> {
        self.inner.declare_publisher(key, options)
    }

    /// Subscribes through the wrapped transport into `inbox`, where injected deliveries join
    /// what arrives.
    fn subscribe_into(
        &self,
        key_expr: &str,
        inbox: UnboundedSender<Delivery>,
    ) -> Result<Subscriber, TransportError> {
        let tap = Tap {
            key_expr: key_expr.to_owned(),
            sender: inbox.downgrade(),
        };
        let inner = self.inner.subscribe_into(key_expr, inbox)?;
        self.taps
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(tap);
        Ok(inner)
    }

    fn declare_token(&self, key: &str) -> Result<LivelinessToken, TransportError> {
        self.inner.declare_token(key)
    }

    fn watch_liveliness(&self, key_expr: &str) -> Result<LivelinessWatch, TransportError> {
        self.inner.watch_liveliness(key_expr)
    }

    fn declare_queryable(
        &self,
        key: &str,
        handler: QueryHandler,
    ) -> Result<Queryable, TransportError> {
        self.inner.declare_queryable(key, handler)
    }

    fn query(
        &self,
        key_expr: &str,
        timeout: Duration,
    ) -> BoxFuture<'static, Result<Vec<Reply>, TransportError>> {
        self.inner.query(key_expr, timeout)
    }

    fn close(&self) -> Result<(), TransportError> {
        self.inner.close()
    }
}
