//! The launcher's place in the Zenoh star (docs/PROTOCOL.md §1): an embedded router on a Unix
//! socket in the run folder (on `--listen` endpoints, or TLS on a free loopback port, if asked),
//! or existing routers given with `--router`.
//!
//! With the embedded router the launcher's recorder uses the router's own session (no second
//! connection, and it sees every publication as the router forwards it). With `--router` the
//! launcher connects as one more client. Every child connects, as a client, to
//! [`Network::endpoints`].

use std::path::Path;

use transport::router::local_socket_endpoint;
use transport::tls::{Identity, TlsDir, TlsError, make_certificates, secure_client_config};
use transport::zenoh_transport::DEFAULT_CONNECT_TIMEOUT;
use transport::{
    Router, RouterOptions, Transport, ZenohTransport, client_config, config_from_file,
    open_router_with_options,
};

use crate::Security;
use crate::error::LaunchError;

/// The router the run uses and the launcher's session on it.
pub struct Network {
    router: Option<Router>,
    endpoints: Vec<String>,
    transport: ZenohTransport,
    tls: Option<TlsDir>,
}

impl Network {
    /// Opens the run's network. Without `routers`, starts a router inside this process,
    /// listening on `listen` (empty: `<run_folder>/zenoh.sock`, or TLS on a free port of 127.0.0.1
    /// in a secure run); with them, connects to those
    /// routers as a client (configured by `zenoh_config` if given, whose `connect/endpoints`
    /// the routers replace). With `security`, over TLS only: [`Security::Throwaway`] makes the
    /// run's certificates in `<run_folder>/tls` for agents 1…`agents` first.
    ///
    /// `zenoh_config` is also read when the router is embedded, so that a bad file is reported
    /// before any child is started.
    pub async fn open(
        routers: &[String],
        listen: &[String],
        zenoh_config: Option<&Path>,
        security: &Security,
        run_folder: &Path,
        agents: usize,
        lease: Option<std::time::Duration>,
    ) -> Result<Self, LaunchError> {
        Self::check(routers, listen, zenoh_config, security)?;
        let agents = u32::try_from(agents).unwrap_or(u32::MAX);
        let tls = match security {
            Security::Plain => None,
            Security::Throwaway => {
                let dir = std::path::absolute(run_folder.join("tls")).map_err(|source| {
                    LaunchError::Io {
                        action: "resolve the path of",
                        path: run_folder.join("tls"),
                        source,
                    }
                })?;
                let mut hosts: Vec<String> = transport::tls::DEFAULT_ROUTER_HOSTS
                    .iter()
                    .map(|h| (*h).to_owned())
                    .collect();
                hosts.extend(listen.iter().filter_map(|e| endpoint_host(e)));
                Some(make_certificates(&dir, agents, &hosts).map_err(LaunchError::Certificates)?)
            }
            Security::Certificates(dir) => Some(TlsDir::new(
                std::path::absolute(dir).unwrap_or_else(|_| dir.clone()),
            )),
        };
        if routers.is_empty() {
            let options = RouterOptions {
                tls: tls.clone().map(|tls| (tls, agents)),
                lease,
            };
            // Every process of a plain run without `--listen` is on this host: a Unix socket,
            // or TCP loopback where the run folder cannot hold one (some network filesystems).
            let opened = if listen.is_empty() && tls.is_none() {
                let socket = local_socket_endpoint(run_folder);
                match open_router_with_options(std::slice::from_ref(&socket), &options).await {
                    Err(e) => {
                        tracing::warn!("cannot listen on {socket}: {e}; on TCP loopback instead");
                        open_router_with_options(listen, &options).await
                    }
                    opened => opened,
                }
            } else {
                open_router_with_options(listen, &options).await
            };
            let opened = match opened {
                Ok(opened) => opened,
                Err(TlsError::Config(e)) if tls.is_none() => return Err(LaunchError::Router(e)),
                Err(e) => return Err(LaunchError::Certificates(e)),
            };
            let (router, _) = opened;
            let transport = router.transport();
            let endpoints = router.endpoints().to_vec();
            tracing::info!(
                "embedded Zenoh router listening on {}",
                endpoints.join(", ")
            );
            return Ok(Self {
                router: Some(router),
                endpoints,
                transport,
                tls,
            });
        }
        let config = match (&tls, zenoh_config) {
            (Some(tls), _) => secure_client_config(
                routers,
                tls,
                Identity::Launcher,
                Some(DEFAULT_CONNECT_TIMEOUT),
            )
            .map_err(LaunchError::Certificates)?,
            (None, Some(path)) => {
                config_from_file(path, routers).map_err(|source| LaunchError::RouterEndpoints {
                    endpoints: routers.to_vec(),
                    source,
                })?
            }
            (None, None) => {
                client_config(routers, Some(DEFAULT_CONNECT_TIMEOUT)).map_err(|source| {
                    LaunchError::RouterEndpoints {
                        endpoints: routers.to_vec(),
                        source,
                    }
                })?
            }
        };
        let mut config = config;
        if let Some(lease) = lease {
            transport::set_lease(&mut config, lease).map_err(LaunchError::Transport)?;
        }
        let transport =
            ZenohTransport::open(config)
                .await
                .map_err(|source| LaunchError::Connect {
                    endpoints: routers.to_vec(),
                    source,
                })?;
        Ok(Self {
            router: None,
            endpoints: routers.to_vec(),
            transport,
            tls,
        })
    }

    /// Checks the `--router` and `--listen` endpoints, the `--zenoh-config` file and the
    /// security options without opening anything, so that bad input is reported before the run
    /// folder is created.
    pub fn check(
        routers: &[String],
        listen: &[String],
        zenoh_config: Option<&Path>,
        security: &Security,
    ) -> Result<(), LaunchError> {
        if let Some(path) = zenoh_config {
            config_from_file(path, routers).map_err(|source| LaunchError::ZenohConfig {
                path: path.to_path_buf(),
                source,
            })?;
        }
        if !routers.is_empty() {
            client_config(routers, None).map_err(|source| LaunchError::RouterEndpoints {
                endpoints: routers.to_vec(),
                source,
            })?;
            if !listen.is_empty() {
                return Err(LaunchError::SecurityOptions(
                    "--listen sets where the embedded router listens; with --router the run uses a router elsewhere".to_owned(),
                ));
            }
        }
        let secure = *security != Security::Plain;
        if secure && zenoh_config.is_some() {
            return Err(LaunchError::SecurityOptions(
                "--zenoh-config and --secure/--tls-dir both configure the Zenoh sessions; use one of them".to_owned(),
            ));
        }
        if *security == Security::Throwaway && !routers.is_empty() {
            return Err(LaunchError::SecurityOptions(
                "--secure makes a certificate authority for this run only, which a router started elsewhere does not trust; with --router use --tls-dir DIR and the certificates that router was started with".to_owned(),
            ));
        }
        let wanted_scheme = if secure { "tls/" } else { "tcp/" };
        for endpoint in routers.iter().chain(listen) {
            if secure != endpoint.starts_with("tls/") {
                return Err(LaunchError::SecurityOptions(format!(
                    "endpoint {endpoint}: this run needs {wanted_scheme}HOST:PORT endpoints{}",
                    if secure {
                        " (TLS only)"
                    } else {
                        "; tls/ endpoints need --secure or --tls-dir"
                    }
                )));
            }
        }
        if let Security::Certificates(dir) = security {
            let me = if routers.is_empty() {
                Identity::Router
            } else {
                Identity::Launcher
            };
            TlsDir::new(dir)
                .check(me)
                .map_err(LaunchError::Certificates)?;
        }
        Ok(())
    }

    /// The certificate folder every child gets with `--tls-dir`, in a secure run.
    pub fn tls_dir(&self) -> Option<&TlsDir> {
        self.tls.as_ref()
    }

    /// The endpoints every child connects to.
    pub fn endpoints(&self) -> &[String] {
        &self.endpoints
    }

    /// Checks that `identity`'s certificate files are in the run's certificate folder (secure
    /// runs; always true otherwise).
    pub fn check_identity(&self, identity: Identity) -> Result<(), TlsError> {
        match &self.tls {
            Some(tls) => tls.check(identity),
            None => Ok(()),
        }
    }

    /// Whether the router runs inside this process.
    pub fn is_embedded(&self) -> bool {
        self.router.is_some()
    }

    /// The launcher's own session.
    pub fn transport(&self) -> &ZenohTransport {
        &self.transport
    }

    /// Closes the launcher's session and, if embedded, the router.
    pub fn close(&self) {
        let closed = match &self.router {
            Some(router) => router.close(),
            None => self.transport.close(),
        };
        if let Err(e) = closed {
            tracing::warn!("closing the launcher's Zenoh session: {e}");
        }
    }
}

/// The host of a `tcp/HOST:PORT` or `tls/HOST:PORT` endpoint (brackets of IPv6 removed).
fn endpoint_host(endpoint: &str) -> Option<String> {
    let rest = endpoint.split_once('/')?.1;
    let address = rest.split(['?', '#']).next()?;
    let (host, _port) = address.rsplit_once(':')?;
    let host = host.trim_start_matches('[').trim_end_matches(']');
    (!host.is_empty() && host != "0.0.0.0" && host != "::").then(|| host.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;
    use transport::PublishOptions;

    #[tokio::test(flavor = "multi_thread")]
    async fn embedded_router_serves_clients_and_its_own_session() {
        let folder = std::env::temp_dir().join(format!("flotilla-network-{}", std::process::id()));
        std::fs::create_dir_all(&folder).expect("run folder");
        let network = Network::open(&[], &[], None, &Security::Plain, &folder, 1, None)
            .await
            .expect("router");
        assert!(network.is_embedded());
        let endpoint = network.endpoints()[0].clone();
        let socket = folder.join(transport::router::LOCAL_SOCKET_NAME);
        assert_eq!(endpoint, format!("unixsock-stream/{}", socket.display()));
        assert!(socket.exists());
        let mut subscription = network
            .transport()
            .subscribe("flotilla/test/**")
            .expect("subscribe");
        let client = ZenohTransport::client(&[endpoint]).await.expect("client");
        let publisher = client
            .declare_publisher("flotilla/test/x", PublishOptions::default())
            .expect("publisher");
        assert!(
            publisher
                .wait_for_subscribers(Duration::from_secs(20))
                .await
                .expect("matching")
        );
        publisher.put(b"hello".to_vec()).expect("put");
        let sample = tokio::time::timeout(Duration::from_secs(20), subscription.recv())
            .await
            .expect("delivered in time")
            .expect("a sample");
        assert_eq!(sample.payload, b"hello");
        client.close().expect("close client");
        network.close();
        assert!(
            !socket.exists(),
            "the router removes its socket when it closes"
        );
        std::fs::remove_dir(&folder).expect("nothing left in the run folder");
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn without_room_for_a_socket_the_router_listens_on_tcp_loopback() {
        let nowhere = Path::new("/nonexistent/flotilla-run");
        let network = Network::open(&[], &[], None, &Security::Plain, nowhere, 1, None)
            .await
            .expect("router");
        let endpoint = network.endpoints()[0].clone();
        assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{endpoint}");
        network.close();
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_missing_zenoh_config_file_is_reported_before_anything_starts() {
        let missing = Path::new("/nonexistent/flotilla-zenoh.json5");
        match Network::open(
            &[],
            &[],
            Some(missing),
            &Security::Plain,
            Path::new("."),
            1,
            None,
        )
        .await
        {
            Err(LaunchError::ZenohConfig { path, .. }) => assert_eq!(path, missing),
            Err(other) => panic!("wrong error: {other}"),
            Ok(_) => panic!("a missing config file was accepted"),
        }
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_malformed_router_endpoint_is_a_usage_error() {
        match Network::open(
            &["not an endpoint".to_owned()],
            &[],
            None,
            &Security::Plain,
            Path::new("."),
            1,
            None,
        )
        .await
        {
            Err(e @ LaunchError::RouterEndpoints { .. }) => assert!(e.is_usage()),
            Err(other) => panic!("wrong error: {other}"),
            Ok(_) => panic!("a malformed endpoint was accepted"),
        }
    }
}
