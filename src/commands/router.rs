//! `flotilla router [--listen ENDPOINT]`: a standalone Zenoh router, for runs whose processes
//! are on several hosts (`flotilla launch --router`, `flotilla agent --router`).

use anyhow::Context;

use crate::connect;
use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};

/// The default listen endpoint: every interface, Zenoh's usual port.
pub const DEFAULT_LISTEN: &str = "tcp/0.0.0.0:7447";

/// The options of `flotilla router`.
#[derive(Debug, clap::Args)]
pub struct RouterArgs {
    /// Where to listen (repeatable), e.g. tcp/0.0.0.0:7447 (every interface; the default) or
    /// tcp/127.0.0.1:0 (loopback, a free port).
    #[arg(long = "listen", value_name = "ENDPOINT")]
    pub listen: Vec<String>,
}

/// Runs the router until SIGINT or SIGTERM.
pub fn run(args: &RouterArgs) -> Result<Outcome, Failure> {
    let listen = if args.listen.is_empty() {
        vec![DEFAULT_LISTEN.to_owned()]
    } else {
        args.listen.clone()
    };
    connect::runtime()?.block_on(async {
        let (router, endpoint) = match transport::open_router(&listen).await {
            Ok(opened) => opened,
            Err(e @ transport::TransportError::Config { .. }) => {
                return Err(e).context("bad --listen endpoint").or_usage();
            }
            Err(e) => {
                return Err(e)
                    .with_context(|| format!("cannot listen on {}", listen.join(", ")))
                    .or_runtime();
            }
        };
        println!("flotilla router listening on {}", router.endpoints().join(", "));
        match endpoint.strip_prefix("tcp/0.0.0.0:") {
            Some(port) => println!(
                "connect with --router tcp/<this host's address>:{port} (or tcp/127.0.0.1:{port} on this host)"
            ),
            None => println!("connect with --router {endpoint}"),
        }
        println!("stop with Ctrl-C");
        let signal = wait_for_signal().await.context("cannot wait for signals").or_runtime()?;
        println!("{signal}: closing the router");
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
        Ok(tokio::select! {
            _ = interrupt.recv() => "SIGINT",
            _ = terminate.recv() => "SIGTERM",
        })
    }
    #[cfg(not(unix))]
    {
        tokio::signal::ctrl_c().await?;
        Ok("Ctrl-C")
    }
}
