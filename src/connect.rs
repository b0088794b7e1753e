//! Opening the Zenoh client session of an `agent` or `supervisor` process, and the tokio
//! runtime it needs (multi-thread: Zenoh panics under the current-thread scheduler).

use std::path::Path;
use std::time::Duration;

use anyhow::Context;
use transport::ZenohTransport;
use transport::tls::{Identity, TlsDir};

use crate::exit::{Failure, RuntimeContext, UsageContext};

/// A multi-thread tokio runtime for one process.
pub fn runtime() -> Result<tokio::runtime::Runtime, Failure> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the tokio runtime")
        .or_runtime()
}

/// The runtime of an agent, supervisor or bench peer: multi-thread (Zenoh panics under the
/// current-thread scheduler) with one worker, since the process runs one loop, and timers only:
/// these processes do no I/O through tokio (Zenoh runs its own runtimes), so the worker parks
/// on a condition variable instead of polling an I/O driver on every wake.
pub fn small_runtime() -> Result<tokio::runtime::Runtime, Failure> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_time()
        .build()
        .context("cannot start the tokio runtime")
        .or_runtime()
}

/// A client session to the router(s) at `endpoints`: over TLS as `identity` with the
/// certificates of `tls_dir` when given, or as the Zenoh JSON5 file says (its
/// `connect/endpoints` replaced by `endpoints` when some are given).
pub async fn client(
    endpoints: &[String],
    zenoh_config: Option<&Path>,
    tls_dir: Option<&Path>,
    identity: Identity,
    lease: Option<Duration>,
) -> Result<ZenohTransport, Failure> {
    let with_lease =
        |mut config: transport::ZenohConfig| -> Result<transport::ZenohConfig, Failure> {
            if let Some(lease) = lease {
                transport::set_lease(&mut config, lease)
                    .context("bad --lease")
                    .or_usage()?;
            }
            Ok(config)
        };
    if let Some(dir) = tls_dir {
        let config = transport::tls::secure_client_config(
            endpoints,
            &TlsDir::new(dir),
            identity,
            Some(transport::zenoh_transport::DEFAULT_CONNECT_TIMEOUT),
        )
        .with_context(|| format!("--tls-dir {}", dir.display()))
        .or_usage()?;
        return ZenohTransport::open(with_lease(config)?)
            .await
            .with_context(|| {
                format!(
                    "cannot reach the Zenoh router at {} over TLS as {identity}",
                    endpoints.join(", ")
                )
            })
            .or_runtime();
    }
    match zenoh_config {
        Some(path) => {
            let config = transport::config_from_file(path, endpoints).or_usage()?;
            ZenohTransport::open(with_lease(config)?)
                .await
                .context("cannot open the Zenoh session")
                .or_runtime()
        }
        None => {
            let config = transport::client_config(
                endpoints,
                Some(transport::zenoh_transport::DEFAULT_CONNECT_TIMEOUT),
            )
            .context("bad --router")
            .or_usage()?;
            ZenohTransport::open(with_lease(config)?)
                .await
                .with_context(|| {
                    format!("cannot reach the Zenoh router at {}", endpoints.join(", "))
                })
                .or_runtime()
        }
    }
}

/// Makes this process exit (code 3) when its stdin closes: the launcher that started it died.
pub fn exit_with_parent(enabled: bool) -> Result<(), Failure> {
    if enabled {
        transport::exit_when_stdin_closes(3)
            .context("cannot watch stdin")
            .or_runtime()?;
    }
    Ok(())
}
