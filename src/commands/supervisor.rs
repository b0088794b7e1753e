//! `flotilla supervisor …`: the supervisor process, as `launch` starts it.

use std::sync::Arc;

use anyhow::Context;
use supervisor::SupervisorConfig;
use wire::keys::RunId;

use crate::args::ProcessArgs;
use crate::connect;
use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;

/// Runs the supervisor until the run finishes.
pub fn run(process: &ProcessArgs, recover: bool) -> Result<Outcome, Failure> {
    connect::exit_with_parent(process.exit_with_parent)?;
    let scenario = Arc::new(load::scenario_file(&process.scenario)?);
    let run_id = RunId::new(&process.run_id)
        .context("bad --run-id")
        .or_usage()?;
    let config = SupervisorConfig {
        scenario,
        run_id,
        recover,
    };
    connect::small_runtime()?.block_on(async {
        let transport = connect::client(
            &process.routers()?,
            process.zenoh_config.as_deref(),
            process.tls_dir.as_deref(),
            transport::tls::Identity::Supervisor,
            process.lease.map(crate::args::Seconds::get),
        )
        .await?;
        let report = supervisor::run(config, Arc::new(transport))
            .await
            .context("the supervisor failed")
            .or_runtime()?;
        tracing::info!(agents_alive = report.agents_alive, "run finished");
        Ok(Outcome::Done)
    })
}
