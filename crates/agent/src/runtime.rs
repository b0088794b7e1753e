//! Wiring an agent process: scenario + id + transport → the right law and clock.

use std::sync::Arc;

use scenario::{Mode, Scenario};
use transport::Transport;

use crate::config::AgentConfig;
use crate::consensus_agent::ConsensusAgent;
use crate::error::AgentError;
use crate::formation_agent::FormationAgent;
use crate::io::Io;
use crate::law::Law;
use crate::satisficing_agent::{SATISFICING_STATE_LEN, SatisficingRobot};
use crate::stepped::{AgentReport, Stepped};
use crate::uav_agent::UavAgent;
use crate::wall::Wall;

/// Runs one agent to the end of the run over `transport`.
///
/// Needs tokio's multi-thread runtime (Zenoh panics under the current-thread one).
pub async fn run(
    config: AgentConfig,
    transport: Arc<dyn Transport>,
) -> Result<AgentReport, AgentError> {
    let scenario = Arc::clone(&config.scenario);
    let agents = scenario.topology.agents;
    if config.agent >= agents {
        return Err(AgentError::NoSuchAgent {
            id: config.id(),
            agents,
        });
    }
    let vehicles = scenario.formation.is_some() || scenario.uavs.is_some();
    if vehicles && scenario.run.mode == Mode::Wall {
        return Err(AgentError::WallFormation(scenario.name.clone()));
    }
    let resume = config
        .resume
        .as_ref()
        .map(|r| (r.xi.as_slice(), r.vehicle_state.as_deref()));
    if scenario.formation.is_some() {
        let law = built(
            &scenario,
            FormationAgent::new(&scenario, config.agent, resume),
        )?;
        let xi_len = control::virtual_structure::XI_LEN;
        return run_stepped(config, transport, Box::new(law), xi_len).await;
    }
    if scenario.study.is_some() {
        let law = SatisficingRobot::new(&scenario, config.agent)
            .ok_or_else(|| AgentError::StudyInOneProcess(scenario.name.clone()))?;
        if config.resume.is_some() {
            return Err(AgentError::Resume(
                "a [study] has no faults, so its robots are never restarted".into(),
            ));
        }
        return run_stepped(config, transport, Box::new(law), SATISFICING_STATE_LEN).await;
    }
    if scenario.uavs.is_some() {
        let law = built(&scenario, UavAgent::new(&scenario, config.agent, resume))?;
        return run_stepped(config, transport, Box::new(law), 1).await;
    }
    let resume_xi = config.resume.as_ref().map(|r| r.xi.clone());
    let core = ConsensusAgent::new(&scenario, config.agent, resume_xi)
        .ok_or_else(|| AgentError::NoLaw(scenario.name.clone()))?;
    let p = scenario.consensus.as_ref().map_or(0, |c| c.components());
    if core.state().len() != p {
        return Err(AgentError::ResumeShape {
            got: core.state().len(),
            expected: p,
        });
    }
    match scenario.run.mode {
        Mode::Stepped => run_stepped(config, transport, Box::new(core), p).await,
        Mode::Wall => {
            let io = Io::open(transport, config.run_id.clone(), config.id(), p)?;
            let (report, io) = Wall::new(config, core, io).run().await?;
            io.close()?;
            Ok(report)
        }
    }
}

/// A vehicle law's constructor result: `None` (no such section) and a bad resume state become
/// the agent's errors.
fn built<L, E: std::fmt::Display>(
    scenario: &Scenario,
    law: Option<Result<L, E>>,
) -> Result<L, AgentError> {
    match law {
        Some(Ok(law)) => Ok(law),
        Some(Err(e)) => Err(AgentError::Resume(e.to_string())),
        None => Err(AgentError::NoLaw(scenario.name.clone())),
    }
}

/// Runs `law` on the stepped clock over `transport`, its `State` of `xi_len` numbers.
async fn run_stepped(
    config: AgentConfig,
    transport: Arc<dyn Transport>,
    law: Box<dyn Law>,
    xi_len: usize,
) -> Result<AgentReport, AgentError> {
    let io = Io::open(transport, config.run_id.clone(), config.id(), xi_len)?;
    let (report, io) = Stepped::new(config, law, io).run().await?;
    io.close()?;
    Ok(report)
}
