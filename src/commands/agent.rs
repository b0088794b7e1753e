//! `flotilla agent …`: one agent process, as `launch` starts it (usable by hand on other hosts).

use std::path::Path;
use std::sync::Arc;

use agent::{AgentConfig, Resume};
use anyhow::Context;
use wire::keys::RunId;

use crate::cli::ProcessArgs;
use crate::connect;
use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;

/// Runs agent `id` (1-based) until the run finishes.
pub fn run(process: &ProcessArgs, id: u32, resume: Option<&Path>) -> Result<Outcome, Failure> {
    connect::exit_with_parent(process.exit_with_parent)?;
    let scenario = Arc::new(load::scenario_file(&process.scenario)?);
    let run_id = RunId::new(&process.run_id)
        .context("bad --run-id")
        .or_usage()?;
    if id == 0 || id as usize > scenario.topology.agents {
        return Err(Failure::Usage(anyhow::anyhow!(
            "--id {id} is outside 1…{}: the scenario has {} agents",
            scenario.topology.agents,
            scenario.topology.agents
        )));
    }
    let resume = resume.map(read_resume).transpose()?;
    let config = AgentConfig {
        scenario,
        agent: id as usize - 1,
        run_id,
        resume,
    };
    connect::runtime()?.block_on(async {
        let transport = connect::client(&process.router, process.zenoh_config.as_deref()).await?;
        let report = agent::run(config, Arc::new(transport))
            .await
            .with_context(|| format!("agent {id} failed"))
            .or_runtime()?;
        tracing::info!(agent = id, tick = report.last_tick, "finished");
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
                "{} is not a resume file (JSON with tick, xi, dead, join_stamps)",
                path.display()
            )
        })
        .or_usage()
}
