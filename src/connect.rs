//! Opening the Zenoh client session of an `agent` or `supervisor` process, and the tokio
//! runtime it needs (multi-thread: Zenoh panics under the current-thread scheduler).

use std::path::Path;

use anyhow::Context;
use transport::ZenohTransport;

use crate::exit::{Failure, RuntimeContext, UsageContext};

/// A multi-thread tokio runtime for one process.
pub fn runtime() -> Result<tokio::runtime::Runtime, Failure> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the tokio runtime")
        .or_runtime()
}

/// A client session to the router(s) at `endpoints`, or as the Zenoh JSON5 file says (its
/// `connect/endpoints` replaced by `endpoints` when some are given).
pub async fn client(
    endpoints: &[String],
    zenoh_config: Option<&Path>,
) -> Result<ZenohTransport, Failure> {
    match zenoh_config {
        Some(path) => {
            let config = transport::config_from_file(path, endpoints).or_usage()?;
            ZenohTransport::open(config)
                .await
                .context("cannot open the Zenoh session")
                .or_runtime()
        }
        None => ZenohTransport::client(endpoints)
            .await
            .with_context(|| format!("cannot reach the Zenoh router at {}", endpoints.join(", ")))
            .or_runtime(),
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
