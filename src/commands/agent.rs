//! `flotilla agent …`: one agent process, as `launch` starts it — or, on another host, as
//! `launch --external` prints it. In wall mode a neighbour whose token returns after a
//! partition rejoins ([`super::rejoin`]).

use std::path::Path;
use std::sync::Arc;

use agent::AgentConfig;
use anyhow::Context;
use rules::Resume;
use transport::Transport;
use wire::AgentId;
use wire::keys::RunId;

use crate::args::ProcessArgs;
use crate::connect;
use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;

/// Runs agent `id` (1-based; `None`: a task of the agents' Slurm step, `SLURM_PROCID` + 1)
/// until the run finishes.
pub fn run(
    process: &ProcessArgs,
    id: Option<u32>,
    resume: Option<&Path>,
) -> Result<Outcome, Failure> {
    connect::exit_with_parent(process.exit_with_parent)?;
    let id = match id {
        Some(id) => id,
        None => launch::slurm::task_agent_id().or_usage()?,
    };
    let scenario = Arc::new(load::scenario_file(&process.scenario)?);
    let run_id = RunId::new(&process.run_id)
        .context("bad --run-id")
        .or_usage()?;
    let n = scenario.topology.agents();
    let Some(agent) = AgentId::new(id).filter(|a| a.index() < n) else {
        return Err(Failure::Usage(anyhow::anyhow!(
            "--id {id} is outside 1…{n}: the scenario has {n} agents"
        )));
    };
    if let Ok(node) = std::env::var(launch::slurm::NODE_NAME_VARIABLE) {
        tracing::info!("agent {id} on Slurm node {node}");
    }
    let resume = resume.map(read_resume).transpose()?;
    let config = AgentConfig::new(scenario, agent, run_id, resume);
    connect::small_runtime()?.block_on(async {
        let client = connect::client(
            &process.routers()?,
            process.zenoh_config.as_deref(),
            process.tls_dir.as_deref(),
            transport::tls::Identity::Agent(id),
            process.lease.map(crate::args::Seconds::get),
        )
        .await?;
        let transport: Arc<dyn Transport> = match config.scenario().run.mode {
            scenario::Mode::Wall => {
                let watched = config.watched();
                super::rejoin::returning_neighbours_rejoin(
                    Arc::new(client),
                    &config.run_id,
                    agent,
                    &watched,
                )
                .context("cannot watch the other agents' liveliness")
                .or_runtime()?
            }
            scenario::Mode::Stepped => Arc::new(client),
        };
        // On the runtime's worker, beside the tasks that forward what Zenoh delivers: a
        // message then wakes the loop without a second thread switch.
        let report = tokio::spawn(agent::run(config, transport))
            .await
            .context("the agent's loop panicked")
            .or_runtime()?
            .with_context(|| format!("agent {id} failed"))
            .or_runtime()?;
        match report.ending {
            agent::Ending::Finish => {
                tracing::info!(agent = id, tick = report.last_tick, "finished")
            }
            agent::Ending::SupervisorGone => tracing::warn!(
                agent = id,
                tick = report.last_tick,
                "finished without hearing Finish: the run's supervisor is gone"
            ),
        }
        Ok(Outcome::Done)
    })
}

fn read_resume(path: &Path) -> Result<Resume, Failure> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the resume file {}", path.display()))
        .or_usage()?;
    serde_json::from_str(&text)
        .with_context(|| {
            format!(
                "{} is not a resume file (JSON with tick, xi, and optionally vehicle_state, dead, join_stamps, decision)",
                path.display()
            )
        })
        .or_usage()
}
