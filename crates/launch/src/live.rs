//! `flotilla launch --live [ADDR]`: the recording's channels served over the Foxglove
//! WebSocket protocol while the run goes (the `foxglove` SDK's server). Each client has its own
//! queue, and a client that falls behind loses the oldest messages: watching never slows the
//! run.

use std::net::SocketAddr;
use std::sync::Arc;

use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};

/// The address `--live` serves on when none is given.
pub const DEFAULT_LIVE_ADDR: &str = "127.0.0.1:8765";

/// Told the address the live view listens on.
#[derive(Clone)]
pub struct LiveHook(pub Arc<dyn Fn(SocketAddr) + Send + Sync>);

impl std::fmt::Debug for LiveHook {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("LiveHook")
    }
}

/// Messages queued per client before the oldest are dropped.
const BACKLOG: usize = 4096;

/// Why the live view could not start.
#[derive(Debug, thiserror::Error)]
#[error(
    "cannot serve the live view on {addr}: {source}; choose another address with --live HOST:PORT"
)]
pub struct LiveError {
    /// The address asked for.
    pub addr: SocketAddr,
    /// The SDK's error.
    #[source]
    pub source: foxglove::FoxgloveError,
}

/// The live view's server.
pub struct LiveView {
    server: Option<foxglove::WebSocketServerHandle>,
    /// The channels' and the server's context: the server serves while it lives.
    _context: Arc<Context>,
    channels: Arc<Vec<(&'static str, Arc<RawChannel>)>>,
    port: u16,
}

impl std::fmt::Debug for LiveView {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveView")
            .field("port", &self.port)
            .finish()
    }
}

impl LiveView {
    /// Starts serving on `addr` (port 0: a free one) under the name `run`, with one channel per
    /// recording channel.
    pub async fn start(addr: SocketAddr, run: &str) -> Result<Self, LiveError> {
        let failed = |source| LiveError { addr, source };
        let context = Context::new();
        let channels = record::CHANNELS
            .iter()
            .map(|(topic, name, schema)| {
                ChannelBuilder::new(*topic)
                    .message_encoding("json")
                    .schema(Schema::new(*name, "jsonschema", schema.as_bytes()))
                    .context(&context)
                    .build_raw()
                    .map(|c| (*topic, c))
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(failed)?;
        let server = WebSocketServer::new()
            .name(format!("flotilla {run}"))
            .bind(addr.ip().to_string(), addr.port())
            .message_backlog_size(BACKLOG)
            .context(&context)
            .start()
            .await
            .map_err(failed)?;
        let port = server.port();
        Ok(Self {
            server: Some(server),
            _context: context,
            channels: Arc::new(channels),
            port,
        })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// A tap that logs every recorded message to the clients.
    pub fn tap(&self) -> LiveTap {
        LiveTap {
            channels: Arc::clone(&self.channels),
        }
    }

    /// Stops serving (clients are disconnected).
    pub fn stop(mut self) {
        if let Some(server) = self.server.take() {
            drop(server.stop());
        }
    }
}

/// Hands the recording to the live view's clients.
pub struct LiveTap {
    channels: Arc<Vec<(&'static str, Arc<RawChannel>)>>,
}

impl record::Tap for LiveTap {
    fn message(&mut self, topic: &'static str, log_time_ns: u64, json: &[u8]) {
        if let Some((_, channel)) = self.channels.iter().find(|(t, _)| *t == topic) {
            channel.log_with_meta(
                json,
                PartialMetadata {
                    log_time: Some(log_time_ns),
                },
            );
        }
    }
}
