//! Wiring an agent process: scenario + id + transport → the right clock's loop.

use std::sync::Arc;

use scenario::Mode;
use transport::Transport;

use crate::config::AgentConfig;
use crate::consensus_agent::ConsensusAgent;
use crate::error::AgentError;
use crate::io::Io;
use crate::stepped::{AgentReport, Stepped};
use crate::wall::Wall;

/// Runs one agent to the end of the run over `transport`.
///
/// Needs tokio's multi-thread runtime (Zenoh panics under the current-thread one).
pub async fn run(
    config: AgentConfig,
    transport: Arc<dyn Transport>,
) -> Result<AgentReport, AgentError> {
    let agents = config.scenario.topology.agents;
    if config.agent >= agents {
        return Err(AgentError::NoSuchAgent {
            id: config.id(),
            agents,
        });
    }
    let resume_xi = config.resume.as_ref().map(|r| r.xi.clone());
    let core = ConsensusAgent::new(&config.scenario, config.agent, resume_xi)
        .ok_or_else(|| AgentError::NoLaw(config.scenario.name.clone()))?;
    let p = config
        .scenario
        .consensus
        .as_ref()
        .map_or(0, |c| c.components());
    if core.xi().len() != p {
        return Err(AgentError::ResumeShape {
            got: core.xi().len(),
            expected: p,
        });
    }
    let io = Io::open(transport, config.run_id.clone(), config.id(), p)?;
    let (report, io) = match config.scenario.run.mode {
        Mode::Stepped => Stepped::new(config, core, io).run().await?,
        Mode::Wall => Wall::new(config, core, io).run().await?,
    };
    io.close()?;
    Ok(report)
}
