//! `flotilla router [--listen ENDPOINT] [--tls-dir DIR --agents N]`: a standalone Zenoh router,
//! for runs whose processes are on several hosts (`flotilla launch --router`, `flotilla agent
//! --router`); with `--tls-dir`, TLS only, mutual authentication and per-process access control
//! (docs/SECURITY.md). `--connect` links it to other routers; `--node-socket-dir` makes it the
//! router of one node of a `flotilla launch --slurm` run, which ends when its link to the
//! launcher's router does.

use std::path::PathBuf;

use anyhow::Context;
use transport::tls::{Identity, TlsDir, TlsError};

use crate::connect;
use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::out::say;

/// The default listen endpoint: loopback only, Zenoh's usual port. Other hosts need an
/// explicit `--listen` on an address they reach.
pub const DEFAULT_LISTEN: &str = "tcp/127.0.0.1:7447";

/// The default listen endpoint with `--tls-dir`.
pub const DEFAULT_TLS_LISTEN: &str = "tls/127.0.0.1:7447";

/// The options of `flotilla router`.
#[derive(Debug, clap::Args)]
pub struct RouterArgs {
    /// Where to listen (repeatable), e.g. tcp/192.168.1.10:7447 (an address the other hosts
    /// reach), tcp/0.0.0.0:7447 (every interface) or tcp/127.0.0.1:0 (loopback, a free port).
    /// Default: tcp/127.0.0.1:7447 (tls/127.0.0.1:7447 with --tls-dir).
    #[arg(long = "listen", value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Serve over TLS only with the certificates of DIR (`flotilla certs make`: ca.pem,
    /// router.pem, router.key), require a client certificate of the same authority, and let
    /// each process put only on its own keys.
    #[arg(long, value_name = "DIR", requires = "agents")]
    pub tls_dir: Option<PathBuf>,
    /// With --tls-dir: the runs' number of agents (access control for agent-1 … agent-N).
    #[arg(long, requires = "tls_dir", value_parser = crate::args::agent_count)]
    pub agents: Option<u32>,
    /// The Zenoh link lease in seconds (default: Zenoh's 10); give the run's processes the same.
    #[arg(long, value_name = "SECS", value_parser = crate::args::Seconds::parse)]
    pub lease: Option<crate::args::Seconds>,
    /// Link to this router (repeatable), e.g. the launcher's: clients of either reach the
    /// subscribers of both.
    #[arg(long = "connect", value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// In a Slurm step (`flotilla launch --slurm`): listen on this node's Unix socket,
    /// <DIR>/<SLURMD_NODENAME>/zenoh.sock (its folders made private, removed at the end), and
    /// end when the link to the --connect router ends.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["listen", "tls_dir"], requires = "connect")]
    pub node_socket_dir: Option<PathBuf>,
    /// Close the router and exit when stdin closes (`flotilla launch --slurm` holds it open
    /// through the `srun` of the routers' step, and closes it to end them).
    #[arg(long)]
    pub exit_with_parent: bool,
}

/// How often a node's router looks whether it is still linked to the launcher's.
const LINK_CHECK_PERIOD: std::time::Duration = std::time::Duration::from_millis(200);

/// The folders of a node router's socket (`--node-socket-dir`), removed when dropped.
struct NodeSocket {
    dir: PathBuf,
    node_dir: PathBuf,
    socket: PathBuf,
}

impl NodeSocket {
    /// Makes `<dir>/` and `<dir>/<node>/`, both private (0700). A folder that is already there
    /// (another router of the job on a host whose `/tmp` the nodes share) is used only if it is
    /// a folder of this user that nobody else may enter: the names are predictable (job id and
    /// launcher pid), and a folder another user made first would let them swap the socket.
    fn make(dir: &std::path::Path) -> Result<Self, Failure> {
        let socket = launch::slurm::node_socket(dir).or_usage()?;
        let node_dir = socket
            .parent()
            .map(std::path::Path::to_path_buf)
            .unwrap_or_else(|| dir.to_path_buf());
        for folder in [dir, node_dir.as_path()] {
            private_folder(folder)
                .with_context(|| format!("cannot use {} for the node's socket", folder.display()))
                .or_runtime()?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            node_dir,
            socket,
        })
    }
}

/// Makes `folder` with mode 0700, or accepts it if it exists as a folder (not a link) of this
/// user with no access for group or others.
fn private_folder(folder: &std::path::Path) -> anyhow::Result<()> {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt};
    match std::fs::DirBuilder::new().mode(0o700).create(folder) {
        Ok(()) => return Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(e.into()),
    }
    let found = std::fs::symlink_metadata(folder)?;
    let me = rustix::process::geteuid().as_raw();
    let mode = found.mode() & 0o7777;
    if !found.file_type().is_dir() {
        anyhow::bail!(
            "it exists and is not a folder (a link or a file): remove it and submit the job again"
        );
    }
    if found.uid() != me {
        anyhow::bail!(
            "it exists and belongs to user {}, not to you (user {me}): someone may be waiting \
             to intercept the run; have it removed and submit the job again",
            found.uid()
        );
    }
    if mode & 0o077 != 0 {
        anyhow::bail!(
            "it exists and others may enter it (mode {mode:o}): remove it and submit the job again"
        );
    }
    Ok(())
}

impl Drop for NodeSocket {
    fn drop(&mut self) {
        if let Err(e) = std::fs::remove_dir_all(&self.node_dir) {
            tracing::warn!("cannot remove {}: {e}", self.node_dir.display());
        }
        // The other nodes' folders may still be there (nodes that share a /tmp).
        let _ = std::fs::remove_dir(&self.dir);
    }
}

/// Runs the router until SIGINT, SIGTERM or SIGHUP.
pub fn run(args: &RouterArgs) -> Result<Outcome, Failure> {
    let node_socket = args
        .node_socket_dir
        .as_deref()
        .map(NodeSocket::make)
        .transpose()?;
    let listen = if let Some(node) = &node_socket {
        vec![format!("unixsock-stream/{}", node.socket.display())]
    } else if !args.listen.is_empty() {
        args.listen.clone()
    } else if args.tls_dir.is_some() {
        vec![DEFAULT_TLS_LISTEN.to_owned()]
    } else {
        vec![DEFAULT_LISTEN.to_owned()]
    };
    connect::runtime()?.block_on(async {
        let tls = match (&args.tls_dir, args.agents) {
            (Some(dir), Some(agents)) => {
                let tls = TlsDir::new(dir);
                tls.check(Identity::Router)
                    .with_context(|| format!("--tls-dir {}", dir.display()))
                    .or_usage()?;
                Some((tls, agents))
            }
            _ => None,
        };
        let options = transport::RouterOptions {
            tls,
            lease: args.lease.map(crate::args::Seconds::get),
            connect: args.connect.clone(),
        };
        let opened = match transport::open_router_with_options(&listen, &options).await {
            Ok(opened) => opened,
            Err(TlsError::Config(e @ transport::TransportError::Config { .. })) => {
                return Err(e).context("bad --listen endpoint").or_usage();
            }
            Err(e) => {
                return Err(e)
                    .with_context(|| format!("cannot listen on {}", listen.join(", ")))
                    .or_runtime();
            }
        };
        let (router, endpoint) = opened;
        // The router serves whether or not anyone reads what it prints.
        let _ = say!("flotilla router listening on {}", router.endpoints().join(", "));
        let _ = match endpoint
            .strip_prefix("tcp/0.0.0.0:")
            .map(|port| ("tcp", port))
            .or_else(|| endpoint.strip_prefix("tls/0.0.0.0:").map(|port| ("tls", port)))
        {
            Some((scheme, port)) => say!(
                "connect with --router {scheme}/<this host's address>:{port} (or {scheme}/127.0.0.1:{port} on this host)"
            ),
            None => say!("connect with --router {endpoint}"),
        };
        let _ = say!("stop with Ctrl-C");
        let (closed, stdin_closed) = tokio::sync::oneshot::channel::<()>();
        if args.exit_with_parent {
            transport::on_eof(std::io::stdin(), move || {
                let _ = closed.send(());
            })
            .context("cannot watch stdin")
            .or_runtime()?;
        }
        let parent_gone = async {
            if stdin_closed.await.is_err() {
                std::future::pending::<()>().await;
            }
        };
        let link_gone = async {
            match node_socket {
                Some(_) => link_ended(&router).await,
                None => std::future::pending().await,
            }
        };
        let ended = tokio::select! {
            signal = wait_for_signal() => signal.context("cannot wait for signals").or_runtime()?,
            () = link_gone => "the link to the launcher's router ended",
            () = parent_gone => "stdin closed",
        };
        let _ = say!("{ended}: closing the router");
        router.close().context("closing the router").or_runtime()?;
        Ok(Outcome::Done)
    })
}

/// Resolves once `router` has been linked to another router and is no longer.
async fn link_ended(router: &transport::Router) {
    let session = router.transport();
    let mut period = tokio::time::interval(LINK_CHECK_PERIOD);
    let mut seen = false;
    loop {
        period.tick().await;
        let linked = session.session().info().routers_zid().await.count() > 0;
        if linked {
            seen = true;
        } else if seen {
            return;
        }
    }
}

async fn wait_for_signal() -> std::io::Result<&'static str> {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        let mut interrupt = signal(SignalKind::interrupt())?;
        let mut terminate = signal(SignalKind::terminate())?;
        let mut hangup = signal(SignalKind::hangup())?;
        Ok(tokio::select! {
            _ = interrupt.recv() => "SIGINT",
            _ = terminate.recv() => "SIGTERM",
            _ = hangup.recv() => "SIGHUP",
        })
    }
    #[cfg(not(unix))]
    {
        tokio::signal::ctrl_c().await?;
        Ok("Ctrl-C")
    }
}

#[cfg(test)]
mod tests {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};

    use super::private_folder;

    fn mode(path: &std::path::Path) -> u32 {
        std::fs::symlink_metadata(path).unwrap().mode() & 0o7777
    }

    #[test]
    fn a_new_folder_is_private_and_a_private_one_of_this_user_is_taken_as_it_is() {
        let base = tempfile::tempdir().unwrap();
        let folder = base.path().join("job");
        private_folder(&folder).unwrap();
        assert_eq!(mode(&folder), 0o700);
        private_folder(&folder).unwrap();
    }

    #[test]
    fn a_folder_others_may_enter_a_link_or_a_file_is_refused() {
        let base = tempfile::tempdir().unwrap();
        let open = base.path().join("open");
        std::fs::create_dir(&open).unwrap();
        std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o755)).unwrap();
        let text = private_folder(&open).unwrap_err().to_string();
        assert!(text.contains("others may enter it (mode 755)"), "{text}");
        let link = base.path().join("link");
        let target = base.path().join("target");
        std::fs::create_dir(&target).unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o700)).unwrap();
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let text = private_folder(&link).unwrap_err().to_string();
        assert!(text.contains("not a folder"), "{text}");
        let file = base.path().join("file");
        std::fs::write(&file, "").unwrap();
        assert!(private_folder(&file).is_err());
    }

    /// Another user's folder at the predictable name: refused even though it is private to them.
    #[test]
    fn another_users_folder_is_refused() {
        if !rustix::process::geteuid().is_root() {
            eprintln!("skipped: changing a folder's owner needs root");
            return;
        }
        let base = tempfile::tempdir().unwrap();
        let theirs = base.path().join("theirs");
        std::fs::create_dir(&theirs).unwrap();
        std::fs::set_permissions(&theirs, std::fs::Permissions::from_mode(0o700)).unwrap();
        std::os::unix::fs::chown(&theirs, Some(65534), Some(65534)).unwrap();
        let text = private_folder(&theirs).unwrap_err().to_string();
        assert!(text.contains("belongs to user 65534"), "{text}");
    }
}
