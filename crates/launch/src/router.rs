//! The launcher's place in the Zenoh star (docs/PROTOCOL.md §1): an embedded router on a Unix
//! socket in a folder only the caller may enter (on `--listen` endpoints, or TLS on a free
//! loopback port, if asked), or existing routers given with `--router`.
//!
//! With the embedded router the launcher's recorder uses the router's own session (no second
//! connection, and it sees every publication as the router forwards it). With `--router` the
//! launcher connects as one more client, and watches that it stays connected
//! ([`Network::router_lost`]). Every child connects, as a client, to [`Network::endpoints`].

use std::path::{Path, PathBuf};
use std::time::Duration;

use record::{Access, FolderDir, RunFolder};
use tokio::sync::watch;
use tokio::task::JoinHandle;
use transport::router::LOCAL_SOCKET_NAME;
use transport::tls::{Identity, TlsDir, TlsError, make_certificates, secure_client_config};
use transport::zenoh_transport::DEFAULT_CONNECT_TIMEOUT;
use transport::{
    Router, RouterOptions, Transport, ZenohTransport, client_config, config_from_file,
    open_router_with_options,
};

use crate::Security;
use crate::error::{LaunchError, error_text};

/// The longest path a Unix socket address holds: `sun_path` is 108 bytes, the last a NUL.
const MAX_SOCKET_PATH_BYTES: usize = 107;

/// The folder of the run's socket, in the run folder.
const SOCKET_FOLDER: &str = "zenoh";

/// How often the launcher checks that it is still linked to a `--router`.
const ROUTER_CHECK_PERIOD: Duration = Duration::from_millis(200);

/// The run's processes and their router.
pub struct Network {
    router: Option<Router>,
    endpoints: Vec<String>,
    transport: ZenohTransport,
    tls: Option<TlsDir>,
    /// `--secure`: the run's `tls/` folder, held for the children to read it through.
    tls_folder: Option<FolderDir>,
    socket: Option<SocketFolder>,
    link: Option<RouterLink>,
}

/// Where the embedded router's Unix socket lives: `<run>/zenoh/`, a folder only the caller may
/// enter (mode 0700), made through the run folder's handle. The router listens, and the
/// children connect, through the launcher's handle on that folder
/// (`/proc/<launcher pid>/fd/<n>/zenoh.sock`, [`FolderDir::held_path`]): the address is short
/// whatever the run folder's path, and no rename above the folder can point it elsewhere.
/// Removed at the end.
struct SocketFolder {
    run: FolderDir,
    folder: FolderDir,
}

impl SocketFolder {
    /// Makes the socket's folder in `run`.
    fn make(run: &RunFolder) -> Result<Self, LaunchError> {
        let folder = run
            .dir()
            .folder(SOCKET_FOLDER, Access::Private)
            .map_err(|e| LaunchError::Socket {
                path: run.dir().join(SOCKET_FOLDER),
                reason: error_text(&e),
            })?;
        Ok(Self {
            run: run.dir().clone(),
            folder,
        })
    }

    /// The socket's path: through the launcher's handle on the folder.
    fn socket(&self) -> Result<PathBuf, LaunchError> {
        let socket = self.folder.held_path().join(LOCAL_SOCKET_NAME);
        if fits_a_socket_address(&socket) {
            Ok(socket)
        } else {
            Err(LaunchError::Socket {
                reason: format!(
                    "the path is longer than a socket address holds ({MAX_SOCKET_PATH_BYTES} bytes) and /proc does not show the launcher's handle on its folder; choose a shorter --out"
                ),
                path: socket,
            })
        }
    }

    /// Removes the folder (once the router has closed, which removes the socket).
    fn remove(self) {
        if let Err(e) = self.run.remove_folder(SOCKET_FOLDER) {
            tracing::warn!("cannot remove the socket's folder: {}", error_text(&e));
        }
    }
}

/// Whether a socket in `folder` fits a socket address, and the folder can be written in an
/// endpoint (`unixsock-stream/PATH`; `?` and `#` would start its metadata and configuration).
fn fits_a_socket_address(folder: &Path) -> bool {
    folder
        .join(LOCAL_SOCKET_NAME)
        .to_str()
        .is_some_and(|p| p.len() <= MAX_SOCKET_PATH_BYTES && !p.contains(['?', '#']))
}

/// The watch on the launcher's link to a `--router`: a task that checks, every
/// [`ROUTER_CHECK_PERIOD`], that the session still has a router.
struct RouterLink {
    lost: watch::Receiver<bool>,
    task: JoinHandle<()>,
}

impl RouterLink {
    fn watch(transport: &ZenohTransport) -> Self {
        let session = transport.session().clone();
        let (tell, lost) = watch::channel(false);
        let task = tokio::spawn(async move {
            let mut period = tokio::time::interval(ROUTER_CHECK_PERIOD);
            let mut seen = false;
            loop {
                period.tick().await;
                let routers = session.info().routers_zid().await.count();
                if routers > 0 {
                    seen = true;
                } else if seen {
                    let _ = tell.send(true);
                    return;
                }
            }
        });
        Self { lost, task }
    }
}

impl Drop for RouterLink {
    fn drop(&mut self) {
        self.task.abort();
    }
}

impl Network {
    /// Opens the run's network. Without `routers`, starts a router inside this process,
    /// listening on `listen` (empty: a Unix socket in a private folder, [`SocketFolder`], or
    /// TLS on a free port of 127.0.0.1 in a secure run); with them, connects to those routers
    /// as a client (configured by `zenoh_config` if given, whose `connect/endpoints` the
    /// routers replace). With `security`, over TLS only: [`Security::Throwaway`] makes the
    /// run's certificates in `<run>/tls` for agents 1…`agents` first.
    ///
    /// `zenoh_config` is also read when the router is embedded, so that a bad file is reported
    /// before any child is started.
    pub async fn open(
        routers: &[String],
        listen: &[String],
        zenoh_config: Option<&Path>,
        security: &Security,
        run_folder: &RunFolder,
        agents: usize,
        lease: Option<std::time::Duration>,
    ) -> Result<Self, LaunchError> {
        Self::check(routers, listen, zenoh_config, security)?;
        let agents = u32::try_from(agents).unwrap_or(u32::MAX);
        let (tls, tls_folder) = match security {
            Security::Plain => (None, None),
            Security::Throwaway => {
                let mut hosts: Vec<String> = transport::tls::DEFAULT_ROUTER_HOSTS
                    .iter()
                    .map(|h| (*h).to_owned())
                    .collect();
                hosts.extend(listen.iter().filter_map(|e| endpoint_host(e)));
                let (tls, folder) = throwaway_certificates(run_folder, agents, &hosts)?;
                (Some(tls), Some(folder))
            }
            Security::Certificates(dir) => (
                Some(TlsDir::new(
                    std::path::absolute(dir).unwrap_or_else(|_| dir.clone()),
                )),
                None,
            ),
        };
        if routers.is_empty() {
            let options = RouterOptions {
                tls: tls.clone().map(|tls| (tls, agents)),
                lease,
                connect: Vec::new(),
            };
            // Every process of a plain run without `--listen` is on this host: a Unix socket in
            // a folder only the caller may enter, and nothing else.
            let (opened, socket) = if listen.is_empty() && tls.is_none() {
                let folder = SocketFolder::make(run_folder)?;
                let path = match folder.socket() {
                    Ok(path) => path,
                    Err(e) => {
                        folder.remove();
                        return Err(e);
                    }
                };
                let endpoint = format!("unixsock-stream/{}", path.display());
                match open_router_with_options(std::slice::from_ref(&endpoint), &options).await {
                    Ok(opened) => (opened, Some(folder)),
                    Err(e) => {
                        folder.remove();
                        // Without TLS a failure is Zenoh's own, whatever wraps it.
                        let reason = match &e {
                            TlsError::Config(inner) => error_text(inner),
                            other => error_text(other),
                        };
                        return Err(LaunchError::Socket { path, reason });
                    }
                }
            } else {
                let opened = match open_router_with_options(listen, &options).await {
                    Ok(opened) => opened,
                    Err(TlsError::Config(e)) if tls.is_none() => {
                        return Err(LaunchError::Router(e));
                    }
                    Err(e) => return Err(LaunchError::Certificates(e)),
                };
                (opened, None)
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
                tls_folder,
                socket,
                link: None,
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
        let link = Some(RouterLink::watch(&transport));
        Ok(Self {
            router: None,
            endpoints: routers.to_vec(),
            transport,
            tls,
            tls_folder,
            socket: None,
            link,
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

    /// `--secure`: the run's certificate folder through the launcher's handle on it, for the
    /// children started here.
    pub fn tls_dir_for_children(&self) -> Option<PathBuf> {
        self.tls_folder.as_ref().map(FolderDir::held_path)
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

    /// How many routers the launcher's session is linked to (`--slurm`: the node routers).
    pub async fn linked_routers(&self) -> usize {
        self.transport.session().info().routers_zid().await.count()
    }

    /// Whether the router runs inside this process.
    pub fn is_embedded(&self) -> bool {
        self.router.is_some()
    }

    /// The launcher's own session.
    pub fn transport(&self) -> &ZenohTransport {
        &self.transport
    }

    /// Resolves once the launcher's link to a `--router` has closed (never with the embedded
    /// router). Cancel-safe.
    pub async fn router_lost(&self) {
        let Some(link) = &self.link else {
            return std::future::pending().await;
        };
        let mut lost = link.lost.clone();
        if lost.wait_for(|lost| *lost).await.is_err() {
            // The watch ended without a loss: nothing more to wait for.
            std::future::pending::<()>().await;
        }
    }

    /// Closes the launcher's session and, if embedded, the router; removes the socket's
    /// folder.
    pub fn close(&mut self) {
        self.link = None;
        let closed = match &self.router {
            Some(router) => router.close(),
            None => self.transport.close(),
        };
        if let Err(e) = closed {
            tracing::warn!("closing the launcher's Zenoh session: {e}");
        }
        if let Some(socket) = self.socket.take() {
            socket.remove();
        }
    }
}

/// Makes a throwaway certificate authority and every process's certificate (`--secure`) in a
/// private scratch folder, and writes them into `<run>/tls` (mode 0700; keys 0600) through the
/// run folder's handle; returns the folder, by its path and by its handle.
fn throwaway_certificates(
    run_folder: &RunFolder,
    agents: u32,
    hosts: &[String],
) -> Result<(TlsDir, FolderDir), LaunchError> {
    let io = |action, path: &Path, source| LaunchError::Io {
        action,
        path: path.to_path_buf(),
        source,
    };
    let scratch =
        record::private_folder("flotilla-certs-", &std::env::temp_dir()).map_err(|e| {
            io(
                "make a private folder for the certificates in",
                &std::env::temp_dir(),
                e,
            )
        })?;
    make_certificates(scratch.path(), agents, hosts).map_err(LaunchError::Certificates)?;
    let tls = run_folder.dir().folder("tls", Access::Private)?;
    let mut names: Vec<(String, PathBuf)> = Vec::new();
    for entry in std::fs::read_dir(scratch.path()).map_err(|e| io("read", scratch.path(), e))? {
        let entry = entry.map_err(|e| io("read", scratch.path(), e))?;
        if let Some(name) = entry.file_name().to_str() {
            names.push((name.to_owned(), entry.path()));
        }
    }
    names.sort();
    for (name, path) in names {
        let bytes = std::fs::read(&path).map_err(|e| io("read", &path, e))?;
        let access = if name.ends_with(".key") {
            Access::Private
        } else {
            Access::Shared
        };
        tls.write_new(&name, &bytes, access)?;
    }
    let dir =
        std::path::absolute(tls.path()).map_err(|e| io("resolve the path of", tls.path(), e))?;
    Ok((TlsDir::new(dir), tls))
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
    use std::os::unix::fs::PermissionsExt;
    use std::time::Duration;
    use transport::PublishOptions;

    /// A run folder in a private temporary folder removed at the end of the test.
    fn run_folder(name: &str) -> (tempfile::TempDir, RunFolder) {
        let base = tempfile::Builder::new()
            .prefix(&format!("flotilla-network-{name}-"))
            .tempdir()
            .expect("a temporary folder");
        let folder = RunFolder::create(&base.path().join("run")).expect("run folder");
        (base, folder)
    }

    fn mode(path: &Path) -> u32 {
        std::fs::metadata(path)
            .expect("metadata")
            .permissions()
            .mode()
            & 0o7777
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn embedded_router_serves_clients_and_its_own_session() {
        let (_base, folder) = run_folder("serve");
        let mut network = Network::open(&[], &[], None, &Security::Plain, &folder, 1, None)
            .await
            .expect("router");
        assert!(network.is_embedded());
        let endpoint = network.endpoints()[0].clone();
        let socket = transport::router::socket_path(&endpoint)
            .expect("a Unix socket")
            .to_path_buf();
        assert!(
            socket.starts_with(format!("/proc/{}/fd/", std::process::id())),
            "through the launcher's handle: {endpoint}"
        );
        let on_disk = folder.path().join("zenoh").join(LOCAL_SOCKET_NAME);
        assert!(
            on_disk.exists(),
            "{} is where the socket is",
            on_disk.display()
        );
        assert_eq!(mode(on_disk.parent().expect("folder")), 0o700);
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
            !on_disk.exists(),
            "the router removes its socket when it closes"
        );
        let left: Vec<String> = std::fs::read_dir(folder.path())
            .expect("list")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left, ["plots"], "the socket's folder is removed");
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_run_folder_too_long_for_a_socket_address_still_gets_its_socket() {
        let base = tempfile::Builder::new()
            .prefix("flotilla-network-long-")
            .tempdir()
            .expect("a temporary folder");
        let deep = base.path().join("d".repeat(60)).join("e".repeat(60));
        let folder = RunFolder::create(&deep).expect("run folder");
        let mut network = Network::open(&[], &[], None, &Security::Plain, &folder, 1, None)
            .await
            .expect("router");
        let endpoint = network.endpoints()[0].clone();
        let socket = transport::router::socket_path(&endpoint).expect("a Unix socket, never TCP");
        assert!(
            socket
                .to_str()
                .is_some_and(|p| p.len() <= MAX_SOCKET_PATH_BYTES),
            "{endpoint}"
        );
        let on_disk = deep.join("zenoh").join(LOCAL_SOCKET_NAME);
        assert!(on_disk.exists(), "in the run folder: {}", on_disk.display());
        assert_eq!(mode(&deep.join("zenoh")), 0o700);
        network.close();
        assert!(
            !deep.join("zenoh").exists(),
            "the socket's folder is removed"
        );
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_socket_that_cannot_be_made_stops_the_launch_and_nothing_listens_on_tcp() {
        let (_base, folder) = run_folder("no-socket");
        // `zenoh` taken by a file: the socket's folder cannot be made.
        std::fs::write(folder.path().join("zenoh"), "in the way").expect("a file");
        match Network::open(&[], &[], None, &Security::Plain, &folder, 1, None).await {
            Err(e @ LaunchError::Socket { .. }) => {
                assert!(!e.is_usage());
                let text = e.to_string();
                assert!(text.contains("not a folder"), "{text}");
            }
            Err(other) => panic!("wrong error: {other}"),
            Ok(network) => panic!("it listens on {:?}", network.endpoints()),
        }
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_socket_zenoh_cannot_listen_on_stops_the_launch_with_zenohs_reason() {
        use std::os::unix::fs::DirBuilderExt;
        let (_base, folder) = run_folder("locked");
        let socket_folder = folder.path().join("zenoh");
        std::fs::DirBuilder::new()
            .mode(0o700)
            .create(&socket_folder)
            .expect("the socket's folder");
        // Another router holds the socket's lock.
        let lock = std::fs::File::create(socket_folder.join("zenoh.sock.lock")).expect("lock");
        lock.lock().expect("flock");
        match Network::open(&[], &[], None, &Security::Plain, &folder, 1, None).await {
            Err(e @ LaunchError::Socket { .. }) => {
                let text = e.to_string();
                assert!(text.contains("lock"), "{text}");
                assert!(!text.contains("TLS configuration"), "{text}");
            }
            Err(other) => panic!("wrong error: {other}"),
            Ok(network) => panic!("it listens on {:?}", network.endpoints()),
        }
        lock.unlock().expect("unlock");
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_missing_zenoh_config_file_is_reported_before_anything_starts() {
        let (_base, folder) = run_folder("config");
        let missing = Path::new("/nonexistent/flotilla-zenoh.json5");
        match Network::open(&[], &[], Some(missing), &Security::Plain, &folder, 1, None).await {
            Err(LaunchError::ZenohConfig { path, .. }) => assert_eq!(path, missing),
            Err(other) => panic!("wrong error: {other}"),
            Ok(_) => panic!("a missing config file was accepted"),
        }
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_malformed_router_endpoint_is_a_usage_error() {
        let (_base, folder) = run_folder("endpoint");
        match Network::open(
            &["not an endpoint".to_owned()],
            &[],
            None,
            &Security::Plain,
            &folder,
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
