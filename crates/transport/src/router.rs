//! The Zenoh router `flotilla launch` embeds (and `flotilla router` runs).
//!
//! A listen endpoint with port 0 (`tcp/127.0.0.1:0`, the default) gets a free port: Zenoh
//! itself would bind port 0 and rewrite its locator to the bound port, but reports locators only
//! through `SessionInfo::locators`, which needs Zenoh's `unstable` feature. So the port is
//! chosen here: bind `IP:0` with the operating system, read the port, release it, and let Zenoh
//! listen on it; if another process takes the port in between, Zenoh's listen fails and the
//! next attempt takes a new port.

use std::net::{TcpListener, ToSocketAddrs};
use std::path::Path;

use zenoh::Wait;

use crate::TransportError;
use crate::tls::{Identity, TlsDir, TlsError, secure_router_config};
use crate::zenoh_transport::{ZenohTransport, router_config};

/// The default listen endpoint: loopback, a free port.
pub const DEFAULT_LISTEN: &str = "tcp/127.0.0.1:0";

/// The default listen endpoint of a secure router: TLS on loopback, a free port.
pub const DEFAULT_TLS_LISTEN: &str = "tls/127.0.0.1:0";

/// The file name of the Unix socket a router listens on for the clients of its host.
pub const LOCAL_SOCKET_NAME: &str = "zenoh.sock";

/// The longest path a Unix socket address holds: `sun_path` is 108 bytes, the last a NUL.
const MAX_SOCKET_PATH_BYTES: usize = 107;

/// How many times a port-0 listen is retried with a fresh port.
const PORT_ATTEMPTS: usize = 8;

/// A running Zenoh router (a session in router mode). Closed by [`Router::close`] or on drop.
pub struct Router {
    session: zenoh::Session,
    endpoints: Vec<String>,
}

impl Router {
    /// The first listen endpoint, with its actual port: what clients connect to.
    pub fn endpoint(&self) -> &str {
        // Invariant: `open_router` always listens on at least one endpoint.
        self.endpoints
            .first()
            .map(String::as_str)
            .unwrap_or_default()
    }

    /// Every listen endpoint, with actual ports.
    pub fn endpoints(&self) -> &[String] {
        &self.endpoints
    }

    /// The router's own session as a transport (e.g. for the launcher's recorder), without a
    /// second connection.
    pub fn transport(&self) -> ZenohTransport {
        ZenohTransport::from_session(self.session.clone())
    }

    /// Closes the router: every client loses its link.
    pub fn close(&self) -> Result<(), TransportError> {
        self.session
            .close()
            .wait()
            .map_err(|e| TransportError::zenoh("close the router", e))
    }
}

/// Opens a router listening on `listen` (empty: [`DEFAULT_LISTEN`]), resolving port-0
/// endpoints to free ports. Returns the router and the endpoint clients should connect to.
///
/// ```no_run
/// # #[tokio::main] async fn main() -> Result<(), transport::TransportError> {
/// let (router, endpoint) = transport::open_router(&[]).await?;
/// assert!(endpoint.starts_with("tcp/127.0.0.1:"));
/// let client = transport::ZenohTransport::client(&[endpoint]).await?;
/// # drop((client, router)); Ok(()) }
/// ```
pub async fn open_router(listen: &[String]) -> Result<(Router, String), TransportError> {
    open_router_with(listen, router_config).await
}

/// How a router is opened by [`open_router_with_options`].
#[derive(Debug, Clone, Default)]
pub struct RouterOptions {
    /// TLS, mutual authentication and access control for agents 1…N (see
    /// [`open_secure_router`]).
    pub tls: Option<(TlsDir, u32)>,
    /// The link lease (see [`crate::set_lease`]); `None`: Zenoh's default.
    pub lease: Option<std::time::Duration>,
    /// Other routers to link to (`connect/endpoints`): routers exchange link state and forward
    /// between each other, so a client of this router reaches the subscribers of theirs (a run
    /// placed by Slurm: one router per node, linked to the launcher's).
    pub connect: Vec<String>,
}

/// [`open_router`] or [`open_secure_router`], as `options` say, with their lease.
pub async fn open_router_with_options(
    listen: &[String],
    options: &RouterOptions,
) -> Result<(Router, String), TlsError> {
    let with_lease = |mut config: zenoh::Config| -> Result<zenoh::Config, TransportError> {
        if let Some(lease) = options.lease {
            crate::set_lease(&mut config, lease)?;
        }
        if !options.connect.is_empty() {
            crate::zenoh_transport::check_endpoints(&options.connect)?;
            crate::zenoh_transport::insert(
                &mut config,
                "connect/endpoints",
                &crate::zenoh_transport::json_string_array(&options.connect),
            )?;
        }
        Ok(config)
    };
    match &options.tls {
        Some((tls, agents)) => {
            tls.check(Identity::Router)?;
            let listen: Vec<String> = if listen.is_empty() {
                vec![DEFAULT_TLS_LISTEN.to_owned()]
            } else {
                listen.to_vec()
            };
            let opened = open_router_with(&listen, |resolved| {
                let config = secure_router_config(resolved, tls, *agents).map_err(|e| match e {
                    TlsError::Config(inner) => inner,
                    other => TransportError::Config {
                        detail: other.to_string(),
                    },
                })?;
                with_lease(config)
            })
            .await?;
            Ok(opened)
        }
        None => {
            Ok(open_router_with(listen, |resolved| with_lease(router_config(resolved)?)).await?)
        }
    }
}

/// Opens a TLS-only router with mutual authentication and the access control of
/// [`crate::tls::access_control`] for agents 1…`agents`, listening on `listen` (`tls/…`
/// endpoints; empty: `tls/127.0.0.1:0`), port-0 endpoints resolved as by [`open_router`].
///
/// ```no_run
/// # #[tokio::main] async fn main() -> Result<(), transport::tls::TlsError> {
/// let certs = transport::tls::TlsDir::new("certs");
/// let (router, endpoint) = transport::open_secure_router(&[], &certs, 6).await?;
/// assert!(endpoint.starts_with("tls/127.0.0.1:"));
/// # drop(router); Ok(()) }
/// ```
pub async fn open_secure_router(
    listen: &[String],
    tls: &TlsDir,
    agents: u32,
) -> Result<(Router, String), TlsError> {
    let options = RouterOptions {
        tls: Some((tls.clone(), agents)),
        ..RouterOptions::default()
    };
    open_router_with_options(listen, &options).await
}

/// Opens a router whose configuration `make_config` builds from the resolved listen endpoints.
async fn open_router_with(
    listen: &[String],
    mut make_config: impl FnMut(&[String]) -> Result<zenoh::Config, TransportError>,
) -> Result<(Router, String), TransportError> {
    let listen: Vec<String> = if listen.is_empty() {
        vec![DEFAULT_LISTEN.to_owned()]
    } else {
        listen.to_vec()
    };
    let needs_port = listen.iter().any(|e| port_zero_address(e).is_some());
    let attempts = if needs_port { PORT_ATTEMPTS } else { 1 };
    let mut last_error = None;
    for attempt in 1..=attempts {
        let resolved = listen
            .iter()
            .map(|e| resolve_port_zero(e))
            .collect::<Result<Vec<_>, _>>()?;
        let config = make_config(&resolved)?;
        match zenoh::open(config).await {
            Ok(session) => {
                let endpoint = resolved[0].clone();
                let router = Router {
                    session,
                    endpoints: resolved,
                };
                return Ok((router, endpoint));
            }
            Err(error) => {
                tracing::debug!("router listen attempt {attempt} on {resolved:?} failed: {error}");
                last_error = Some(TransportError::zenoh(
                    format!("open a router listening on {}", resolved.join(", ")),
                    error,
                ));
            }
        }
    }
    Err(last_error.unwrap_or(TransportError::Closed))
}

/// The Unix-socket endpoint (`unixsock-stream/PATH`) for a router's clients on this host:
/// `<dir>/zenoh.sock`, when that absolute path fits a socket address (107 bytes, UTF-8); `None`
/// when it does not (the caller picks a shorter private folder; nothing falls back to a
/// predictable name). Zenoh removes the socket when the router closes.
///
/// ```
/// let endpoint = transport::router::local_socket_endpoint(std::path::Path::new("/tmp/run"));
/// assert_eq!(endpoint.as_deref(), Some("unixsock-stream//tmp/run/zenoh.sock"));
/// let deep = std::path::PathBuf::from(format!("/tmp/{}", "d".repeat(120)));
/// assert_eq!(transport::router::local_socket_endpoint(&deep), None);
/// ```
pub fn local_socket_endpoint(dir: &Path) -> Option<String> {
    let in_dir = std::path::absolute(dir)
        .unwrap_or_else(|_| dir.to_path_buf())
        .join(LOCAL_SOCKET_NAME);
    let fits = in_dir
        .to_str()
        .is_some_and(|p| p.len() <= MAX_SOCKET_PATH_BYTES);
    fits.then(|| format!("unixsock-stream/{}", in_dir.display()))
}

/// The socket file of a `unixsock-stream/PATH` endpoint; `None` for any other endpoint.
///
/// ```
/// use std::path::Path;
/// use transport::router::socket_path;
/// assert_eq!(socket_path("unixsock-stream//tmp/run/zenoh.sock"), Some(Path::new("/tmp/run/zenoh.sock")));
/// assert_eq!(socket_path("tcp/127.0.0.1:7447"), None);
/// ```
pub fn socket_path(endpoint: &str) -> Option<&Path> {
    endpoint.strip_prefix("unixsock-stream/").map(Path::new)
}

/// For `tcp/ADDR:0[?…][#…]` (or `tls/…`), the `ADDR:0` part.
fn port_zero_address(endpoint: &str) -> Option<&str> {
    let rest = endpoint
        .strip_prefix("tcp/")
        .or_else(|| endpoint.strip_prefix("tls/"))?;
    let address = rest.split(['?', '#']).next()?;
    address.ends_with(":0").then_some(address)
}

/// Replaces port 0 of a TCP endpoint by a port that is free now.
fn resolve_port_zero(endpoint: &str) -> Result<String, TransportError> {
    let Some(address) = port_zero_address(endpoint) else {
        return Ok(endpoint.to_owned());
    };
    let no_port = |source| TransportError::NoFreePort {
        endpoint: endpoint.to_owned(),
        source,
    };
    let socket_address = address
        .to_socket_addrs()
        .map_err(no_port)?
        .next()
        .ok_or_else(|| no_port(std::io::Error::other("the address resolves to nothing")))?;
    let port = TcpListener::bind(socket_address)
        .and_then(|listener| listener.local_addr())
        .map_err(no_port)?
        .port();
    let host = &address[..address.len() - 2];
    Ok(endpoint.replacen(address, &format!("{host}:{port}"), 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn port_zero_is_recognised_only_for_tcp() {
        assert_eq!(port_zero_address("tcp/127.0.0.1:0"), Some("127.0.0.1:0"));
        assert_eq!(port_zero_address("tcp/[::1]:0#iface=lo"), Some("[::1]:0"));
        assert_eq!(port_zero_address("tcp/127.0.0.1:7447"), None);
        assert_eq!(port_zero_address("tcp/127.0.0.1:10"), None);
        assert_eq!(port_zero_address("udp/127.0.0.1:0"), None);
        assert_eq!(port_zero_address("tls/127.0.0.1:0"), Some("127.0.0.1:0"));
    }

    #[test]
    fn a_local_socket_path_that_does_not_fit_is_refused_not_moved() {
        let short = local_socket_endpoint(Path::new("/tmp/a-run")).expect("fits");
        assert_eq!(short, "unixsock-stream//tmp/a-run/zenoh.sock");
        assert!(short.parse::<zenoh::config::EndPoint>().is_ok());
        let deep = format!("/tmp/{}", "d".repeat(120));
        assert_eq!(local_socket_endpoint(Path::new(&deep)), None);
    }

    #[test]
    fn port_zero_is_resolved_to_a_bindable_port() {
        let resolved = resolve_port_zero("tcp/127.0.0.1:0").expect("a free port");
        let port: u16 = resolved
            .strip_prefix("tcp/127.0.0.1:")
            .and_then(|p| p.parse().ok())
            .expect("tcp/127.0.0.1:PORT");
        assert_ne!(port, 0);
        assert!(TcpListener::bind(("127.0.0.1", port)).is_ok());
        assert_eq!(
            resolve_port_zero("tcp/127.0.0.1:7447").expect("unchanged"),
            "tcp/127.0.0.1:7447"
        );
    }
}
