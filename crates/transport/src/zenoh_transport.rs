//! [`Transport`] over a Zenoh session (client mode, through a router).
//!
//! Configuration: [`client_config`] builds the star layout's client (connect to the given
//! router endpoints, multicast scouting off, wait for the router while it is not up yet);
//! [`config_from_file`] takes a user's JSON5 file (`--zenoh-config`) as it is. The lease is left
//! at Zenoh's default (10 s): a SIGKILLed process is detected when its TCP link closes, within
//! milliseconds, not by the lease.

use std::path::Path;
use std::time::Duration;

use tokio::sync::mpsc::{UnboundedSender, unbounded_channel};
use zenoh::Wait;
use zenoh::key_expr::KeyExpr;
use zenoh::qos::CongestionControl;
use zenoh::query::{ConsolidationMode, QueryTarget};
use zenoh::sample::SampleKind;

use crate::handles::PublishBackend;
use crate::keyexpr::check_key_expr;
use crate::{
    Alive, BoxFuture, Delivery, LivelinessToken, LivelinessWatch, PublishOptions, Publisher,
    QueryHandler, Queryable, Reply, Subscriber, Transport, TransportError,
};

/// How long [`ZenohTransport::client`] waits for the router before giving up.
pub const DEFAULT_CONNECT_TIMEOUT: Duration = Duration::from_secs(30);

/// How long (ms) a transmit queue may hold a batch back while more is being written to it.
const BATCHING_TIME_LIMIT: &str = "transport/link/tx/queue/batching/time_limit";

/// A Zenoh session behind the [`Transport`] trait.
///
/// ```no_run
/// # #[tokio::main] async fn main() -> Result<(), transport::TransportError> {
/// use transport::{Transport, ZenohTransport};
/// let transport = ZenohTransport::client(&["tcp/127.0.0.1:7447".to_owned()]).await?;
/// let _token = transport.declare_token("flotilla/demo/alive/agent/1")?;
/// # Ok(()) }
/// ```
#[derive(Clone)]
pub struct ZenohTransport {
    session: zenoh::Session,
}

impl ZenohTransport {
    /// Opens a session with `config`. Waits as long as the configuration says for the
    /// connection (see [`client_config`]). Must run on a multi-thread tokio runtime.
    pub async fn open(config: zenoh::Config) -> Result<Self, TransportError> {
        let session = zenoh::open(config)
            .await
            .map_err(|e| TransportError::zenoh("open a session", e))?;
        Ok(Self { session })
    }

    /// Opens a client session to the routers at `endpoints`, waiting up to
    /// [`DEFAULT_CONNECT_TIMEOUT`] for one to be up.
    pub async fn client(endpoints: &[String]) -> Result<Self, TransportError> {
        Self::open(client_config(endpoints, Some(DEFAULT_CONNECT_TIMEOUT))?).await
    }

    /// Wraps an already open session (e.g. the embedded router's own).
    pub fn from_session(session: zenoh::Session) -> Self {
        Self { session }
    }

    /// The underlying Zenoh session, for what the trait does not cover.
    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    fn require_open(&self) -> Result<(), TransportError> {
        if self.session.is_closed() {
            Err(TransportError::Closed)
        } else {
            Ok(())
        }
    }
}

/// Quotes strings as a JSON5 array.
pub(crate) fn json_string_array(items: &[String]) -> String {
    let quoted: Vec<String> = items
        .iter()
        .map(|s| format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\"")))
        .collect();
    format!("[{}]", quoted.join(","))
}

pub(crate) fn insert(
    config: &mut zenoh::Config,
    path: &str,
    value: &str,
) -> Result<(), TransportError> {
    config
        .insert_json5(path, value)
        .map_err(|e| TransportError::Config {
            detail: format!("setting {path} = {value}: {e}"),
        })
}

pub(crate) fn check_endpoints(endpoints: &[String]) -> Result<(), TransportError> {
    for endpoint in endpoints {
        endpoint
            .parse::<zenoh::config::EndPoint>()
            .map_err(|e| TransportError::Config {
                detail: format!(
                    "endpoint {endpoint:?} is not a Zenoh endpoint such as tcp/127.0.0.1:7447 ({e})"
                ),
            })?;
    }
    Ok(())
}

/// The configuration of a Flotilla client: mode `client`, `connect/endpoints` = `endpoints`,
/// multicast scouting off; `connect_timeout` is how long opening waits for a router (`None`:
/// forever), retrying every 50 ms at first, backing off to 1 s. Lease: Zenoh's default.
///
/// ```
/// let config = transport::client_config(&["tcp/127.0.0.1:7447".into()], None)?;
/// assert_eq!(config.get_json("mode").ok().as_deref(), Some("\"client\""));
/// # Ok::<(), transport::TransportError>(())
/// ```
pub fn client_config(
    endpoints: &[String],
    connect_timeout: Option<Duration>,
) -> Result<zenoh::Config, TransportError> {
    if endpoints.is_empty() {
        return Err(TransportError::Config {
            detail: "no router endpoint given (multicast scouting is off)".into(),
        });
    }
    check_endpoints(endpoints)?;
    let mut config = zenoh::Config::default();
    insert(&mut config, "mode", "\"client\"")?;
    insert(
        &mut config,
        "connect/endpoints",
        &json_string_array(endpoints),
    )?;
    insert(&mut config, "scouting/multicast/enabled", "false")?;
    let timeout_ms = match connect_timeout {
        Some(timeout) => i64::try_from(timeout.as_millis())
            .unwrap_or(i64::MAX)
            .to_string(),
        None => "-1".to_owned(),
    };
    insert(&mut config, "connect/timeout_ms", &timeout_ms)?;
    insert(&mut config, "connect/exit_on_failure", "true")?;
    insert(&mut config, BATCHING_TIME_LIMIT, "0")?;
    insert(
        &mut config,
        "connect/retry",
        "{ period_init_ms: 50, period_max_ms: 1000, period_increase_factor: 2 }",
    )?;
    Ok(config)
}

/// Sets the link lease: how long a session may stay silent before the other side closes it
/// (Zenoh's default is 10 s; keep-alives go out four times per lease). Each side closes the link
/// by the lease the *other* side declared, so routers and clients of a run should use the same.
/// Shorter leases notice partitions sooner; under about 3 s, busy hosts risk false expirations.
///
/// ```
/// let mut config = transport::client_config(&["tcp/127.0.0.1:7447".into()], None)?;
/// transport::set_lease(&mut config, std::time::Duration::from_secs(3))?;
/// assert_eq!(config.get_json("transport/link/tx/lease").ok().as_deref(), Some("3000"));
/// # Ok::<(), transport::TransportError>(())
/// ```
pub fn set_lease(config: &mut zenoh::Config, lease: Duration) -> Result<(), TransportError> {
    let ms = u64::try_from(lease.as_millis()).unwrap_or(u64::MAX).max(1);
    insert(config, "transport/link/tx/lease", &ms.to_string())
}

/// Reads a user's Zenoh JSON5 configuration file. The file is authoritative (mode, TLS, access
/// control, timeouts …); only `connect/endpoints` is replaced, when `endpoints` is non-empty.
pub fn config_from_file(
    path: &Path,
    endpoints: &[String],
) -> Result<zenoh::Config, TransportError> {
    let mut config = zenoh::Config::from_file(path).map_err(|e| TransportError::Config {
        detail: format!("reading {}: {e}", path.display()),
    })?;
    if !endpoints.is_empty() {
        check_endpoints(endpoints)?;
        insert(
            &mut config,
            "connect/endpoints",
            &json_string_array(endpoints),
        )?;
    }
    Ok(config)
}

/// The configuration of a Flotilla router listening on `listen` (explicit ports): mode
/// `router`, no outgoing connections, multicast scouting off, no scouting delay at open, and
/// room for many clients connecting at once (`transport/unicast/accept_pending` 1024,
/// `max_sessions` 4096). Use [`crate::open_router`] to get free ports resolved.
pub fn router_config(listen: &[String]) -> Result<zenoh::Config, TransportError> {
    check_endpoints(listen)?;
    let mut config = zenoh::Config::default();
    insert(&mut config, "mode", "\"router\"")?;
    insert(&mut config, "listen/endpoints", &json_string_array(listen))?;
    insert(&mut config, "connect/endpoints", "[]")?;
    insert(&mut config, "scouting/multicast/enabled", "false")?;
    insert(&mut config, "scouting/delay", "0")?;
    insert(&mut config, "transport/unicast/accept_pending", "1024")?;
    insert(&mut config, "transport/unicast/max_sessions", "4096")?;
    insert(&mut config, BATCHING_TIME_LIMIT, "0")?;
    Ok(config)
}

fn key_expr(key: &str, concrete: bool) -> Result<KeyExpr<'static>, TransportError> {
    let invalid = |reason: String| TransportError::InvalidKey {
        key: key.to_owned(),
        reason,
    };
    check_key_expr(key, concrete).map_err(|e| invalid(e.to_string()))?;
    KeyExpr::try_from(key.to_owned()).map_err(|e| invalid(e.to_string()))
}

struct ZenohPublisher {
    session: zenoh::Session,
    publisher: zenoh::pubsub::Publisher<'static>,
}

impl PublishBackend for ZenohPublisher {
    fn put(&self, payload: Vec<u8>) -> Result<(), TransportError> {
        if self.session.is_closed() {
            return Err(TransportError::Closed);
        }
        self.publisher
            .put(payload)
            .wait()
            .map_err(|e| TransportError::zenoh(format!("put on {}", self.publisher.key_expr()), e))
    }

    fn has_subscribers(&self) -> Result<bool, TransportError> {
        if self.session.is_closed() {
            return Err(TransportError::Closed);
        }
        self.publisher
            .matching_status()
            .wait()
            .map(|status| status.matching())
            .map_err(|e| TransportError::zenoh("get a publisher's matching status", e))
    }
}

impl Transport for ZenohTransport {
    fn declare_publisher(
        &self,
        key: &str,
        options: PublishOptions,
    ) -> Result<Publisher, TransportError> {
        let ke = key_expr(key, true)?;
        self.require_open()?;
        let publisher = self
            .session
            .declare_publisher(ke)
            .congestion_control(match options.congestion {
                crate::Congestion::Block => CongestionControl::Block,
                crate::Congestion::Drop => CongestionControl::Drop,
            })
            .express(options.express)
            .wait()
            .map_err(|e| TransportError::zenoh(format!("declare a publisher on {key}"), e))?;
        let backend = ZenohPublisher {
            session: self.session.clone(),
            publisher,
        };
        Ok(Publisher::new(key.to_owned(), Box::new(backend)))
    }

    fn subscribe_into(
        &self,
        key_expr_text: &str,
        inbox: UnboundedSender<Delivery>,
    ) -> Result<Subscriber, TransportError> {
        let ke = key_expr(key_expr_text, false)?;
        self.require_open()?;
        let subscriber = self
            .session
            .declare_subscriber(ke)
            .callback(move |sample: zenoh::sample::Sample| {
                if sample.kind() == SampleKind::Put {
                    let _ = inbox.send(Delivery {
                        key: sample.key_expr().as_str().to_owned(),
                        payload: sample.payload().to_bytes().into_owned(),
                    });
                }
            })
            .wait()
            .map_err(|e| TransportError::zenoh(format!("subscribe to {key_expr_text}"), e))?;
        Ok(Subscriber::new(
            key_expr_text.to_owned(),
            Box::new(subscriber),
        ))
    }

    fn declare_token(&self, key: &str) -> Result<LivelinessToken, TransportError> {
        let ke = key_expr(key, true)?;
        self.require_open()?;
        let token = self
            .session
            .liveliness()
            .declare_token(ke)
            .wait()
            .map_err(|e| {
                TransportError::zenoh(format!("declare a liveliness token on {key}"), e)
            })?;
        Ok(LivelinessToken::new(key.to_owned(), Box::new(token)))
    }

    fn watch_liveliness(&self, key_expr_text: &str) -> Result<LivelinessWatch, TransportError> {
        let ke = key_expr(key_expr_text, false)?;
        self.require_open()?;
        let (sender, receiver) = unbounded_channel();
        let changes = std::sync::Mutex::new(LivelinessChanges::default());
        let subscriber = self
            .session
            .liveliness()
            .declare_subscriber(ke)
            .history(true)
            .callback(move |sample: zenoh::sample::Sample| {
                let change = changes
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner)
                    .of(sample.key_expr().as_str(), sample.kind() == SampleKind::Put);
                if let Some(change) = change {
                    let _ = sender.send(change);
                }
            })
            .wait()
            .map_err(|e| {
                TransportError::zenoh(format!("watch liveliness of {key_expr_text}"), e)
            })?;
        Ok(LivelinessWatch::new(
            key_expr_text.to_owned(),
            receiver,
            Box::new(subscriber),
        ))
    }

    fn declare_queryable(
        &self,
        key: &str,
        handler: QueryHandler,
    ) -> Result<Queryable, TransportError> {
        let ke = key_expr(key, true)?;
        self.require_open()?;
        let reply_key = ke.clone();
        let queryable = self
            .session
            .declare_queryable(ke)
            .callback(move |query: zenoh::query::Query| {
                if let Some(payload) = handler(query.key_expr().as_str())
                    && let Err(e) = query.reply(reply_key.clone(), payload).wait()
                {
                    tracing::warn!("could not reply to a query on {reply_key}: {e}");
                }
            })
            .wait()
            .map_err(|e| TransportError::zenoh(format!("declare a queryable on {key}"), e))?;
        Ok(Queryable::new(key.to_owned(), Box::new(queryable)))
    }

    fn query(
        &self,
        key_expr_text: &str,
        timeout: Duration,
    ) -> BoxFuture<'static, Result<Vec<Reply>, TransportError>> {
        let started = key_expr(key_expr_text, false).and_then(|ke| {
            self.require_open()?;
            let (sender, receiver) = unbounded_channel();
            self.session
                .get(ke)
                .target(QueryTarget::All)
                .consolidation(ConsolidationMode::None)
                .timeout(timeout)
                .callback(move |reply: zenoh::query::Reply| match reply.result() {
                    Ok(sample) => {
                        let _ = sender.send(Reply {
                            key: sample.key_expr().as_str().to_owned(),
                            payload: sample.payload().to_bytes().into_owned(),
                        });
                    }
                    Err(error) => tracing::debug!("error reply to a query: {error:?}"),
                })
                .wait()
                .map_err(|e| TransportError::zenoh(format!("query {key_expr_text}"), e))?;
            Ok(receiver)
        });
        Box::pin(async move {
            let mut receiver = started?;
            // Zenoh drops the callback (closing the channel) once every matching queryable
            // has sent its final reply or the timeout has passed.
            let mut replies = Vec::new();
            while let Some(reply) = receiver.recv().await {
                replies.push(reply);
            }
            Ok(replies)
        })
    }

    fn close(&self) -> Result<(), TransportError> {
        if self.session.is_closed() {
            return Ok(());
        }
        self.session
            .close()
            .wait()
            .map_err(|e| TransportError::zenoh("close the session", e))
    }
}

/// What a liveliness watch reports: a key's appearance or disappearance, each once. Zenoh can
/// deliver a token's put (or delete) twice — the history and the live declaration of the same
/// token, or an undeclaration looped back by a router (eclipse-zenoh/zenoh#1274, #1438) — and
/// [`Transport::watch_liveliness`] promises changes. A delete of a key never reported alive is
/// passed on: Zenoh can deliver a token's end without its start (a token killed as the watch
/// began), and a death must not be lost.
#[derive(Debug, Default)]
struct LivelinessChanges {
    /// Whether each key reported is alive now.
    reported: std::collections::HashMap<String, bool>,
}

impl LivelinessChanges {
    /// The change that `key` being `alive` makes, or `None` if the watch already says so.
    fn of(&mut self, key: &str, alive: bool) -> Option<Alive> {
        let before = self.reported.insert(key.to_owned(), alive);
        (before != Some(alive)).then(|| Alive {
            key: key.to_owned(),
            alive,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_repeated_put_or_delete_is_not_a_change() {
        let mut changes = LivelinessChanges::default();
        let alive = |key: &str, alive| {
            Some(Alive {
                key: key.to_owned(),
                alive,
            })
        };
        assert_eq!(changes.of("a", true), alive("a", true));
        assert_eq!(changes.of("a", true), None);
        assert_eq!(changes.of("b", true), alive("b", true));
        assert_eq!(changes.of("a", false), alive("a", false));
        assert_eq!(changes.of("a", false), None);
        // A key's end without its start is a change, once.
        assert_eq!(changes.of("c", false), alive("c", false));
        assert_eq!(changes.of("c", false), None);
        assert_eq!(changes.of("a", true), alive("a", true));
    }
}
