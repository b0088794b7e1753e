//! `flotilla router [--listen ENDPOINT] [--tls-dir DIR --agents N]`: a standalone Zenoh router,
//! for runs whose processes are on several hosts (`flotilla launch --router`, `flotilla agent
//! --router`); with `--tls-dir`, TLS only, mutual authentication and per-process access control
//! (docs/SECURITY.md).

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
}

/// Runs the router until SIGINT, SIGTERM or SIGHUP.
pub fn run(args: &RouterArgs) -> Result<Outcome, Failure> {
    let listen = if !args.listen.is_empty() {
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
        let signal = wait_for_signal().await.context("cannot wait for signals").or_runtime()?;
        let _ = say!("{signal}: closing the router");
        router.close().context("closing the router").or_runtime()?;
        Ok(Outcome::Done)
    })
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
