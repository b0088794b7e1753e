//! The launcher's place in the Zenoh star (docs/PROTOCOL.md §1): an embedded router on a free
//! loopback port, or existing routers given with `--router`.
//!
//! With the embedded router the launcher's recorder uses the router's own session (no second
//! connection, and it sees every publication as the router forwards it). With `--router` the
//! launcher connects as one more client. Every child connects, as a client, to
//! [`Network::endpoints`].

use std::path::Path;

use transport::zenoh_transport::DEFAULT_CONNECT_TIMEOUT;
use transport::{Router, Transport, ZenohTransport, client_config, config_from_file, open_router};

use crate::error::LaunchError;

/// The router the run uses and the launcher's session on it.
pub struct Network {
    router: Option<Router>,
    endpoints: Vec<String>,
    transport: ZenohTransport,
}

impl Network {
    /// Opens the run's network. Without `routers`, starts a router inside this process on a
    /// free port of 127.0.0.1; with them, connects to those routers as a client (configured by
    /// `zenoh_config` if given, whose `connect/endpoints` the routers replace).
    ///
    /// `zenoh_config` is also read when the router is embedded, so that a bad file is reported
    /// before any child is started.
    pub async fn open(
        routers: &[String],
        zenoh_config: Option<&Path>,
    ) -> Result<Self, LaunchError> {
        if let Some(path) = zenoh_config {
            config_from_file(path, routers).map_err(|source| LaunchError::ZenohConfig {
                path: path.to_path_buf(),
                source,
            })?;
        }
        if routers.is_empty() {
            let (router, endpoint) = open_router(&[]).await.map_err(LaunchError::Router)?;
            let transport = router.transport();
            tracing::info!("embedded Zenoh router listening on {endpoint}");
            return Ok(Self {
                router: Some(router),
                endpoints: vec![endpoint],
                transport,
            });
        }
        let config = match zenoh_config {
            Some(path) => config_from_file(path, routers),
            None => client_config(routers, Some(DEFAULT_CONNECT_TIMEOUT)),
        }
        .map_err(|source| LaunchError::RouterEndpoints {
            endpoints: routers.to_vec(),
            source,
        })?;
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
        })
    }

    /// Checks the `--router` endpoints and the `--zenoh-config` file without opening anything,
    /// so that bad input is reported before the run folder is created.
    pub fn check(routers: &[String], zenoh_config: Option<&Path>) -> Result<(), LaunchError> {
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
        }
        Ok(())
    }

    /// The endpoints every child connects to.
    pub fn endpoints(&self) -> &[String] {
        &self.endpoints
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;
    use transport::PublishOptions;

    #[tokio::test(flavor = "multi_thread")]
    async fn embedded_router_serves_clients_and_its_own_session() {
        let network = Network::open(&[], None).await.expect("router");
        assert!(network.is_embedded());
        let endpoint = network.endpoints()[0].clone();
        assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{endpoint}");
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
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_missing_zenoh_config_file_is_reported_before_anything_starts() {
        let missing = Path::new("/nonexistent/flotilla-zenoh.json5");
        match Network::open(&[], Some(missing)).await {
            Err(LaunchError::ZenohConfig { path, .. }) => assert_eq!(path, missing),
            Err(other) => panic!("wrong error: {other}"),
            Ok(_) => panic!("a missing config file was accepted"),
        }
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_malformed_router_endpoint_is_a_usage_error() {
        match Network::open(&["not an endpoint".to_owned()], None).await {
            Err(e @ LaunchError::RouterEndpoints { .. }) => assert!(e.is_usage()),
            Err(other) => panic!("wrong error: {other}"),
            Ok(_) => panic!("a malformed endpoint was accepted"),
        }
    }
}
