//! Wiring an agent process: scenario + id + transport → the right law and clock.

use std::sync::Arc;

use scenario::Mode;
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
    if scenario.formation.is_some() {
        if scenario.run.mode == Mode::Wall {
            return Err(AgentError::WallFormation(scenario.name.clone()));
        }
        let resume = config
            .resume
            .as_ref()
            .map(|r| (r.xi.as_slice(), r.vehicle_state.as_deref()));
        let law = match FormationAgent::new(&scenario, config.agent, resume) {
            Some(Ok(law)) => law,
            Some(Err(e)) => return Err(AgentError::Resume(e.to_string())),
            None => return Err(AgentError::NoLaw(scenario.name.clone())),
        };
        let io = Io::open(
            transport,
            config.run_id.clone(),
            config.id(),
            control::virtual_structure::XI_LEN,
        )?;
        let (report, io) = Stepped::new(config, Box::new(law), io).run().await?;
        io.close()?;
        return Ok(report);
    }
    if scenario.study.is_some() {
        let law = SatisficingRobot::new(&scenario, config.agent)
            .ok_or_else(|| AgentError::StudyInOneProcess(scenario.name.clone()))?;
        if config.resume.is_some() {
            return Err(AgentError::Resume(
                "a [study] has no faults, so its robots are never restarted".into(),
            ));
        }
        let io = Io::open(
            transport,
            config.run_id.clone(),
            config.id(),
            SATISFICING_STATE_LEN,
        )?;
        let (report, io) = Stepped::new(config, Box::new(law), io).run().await?;
        io.close()?;
        return Ok(report);
    }
    if scenario.uavs.is_some() {
        if scenario.run.mode == Mode::Wall {
            return Err(AgentError::WallFormation(scenario.name.clone()));
        }
        let resume = config
            .resume
            .as_ref()
            .map(|r| (r.xi.as_slice(), r.vehicle_state.as_deref()));
        let law = match UavAgent::new(&scenario, config.agent, resume) {
            Some(Ok(law)) => law,
            Some(Err(e)) => return Err(AgentError::Resume(e.to_string())),
            None => return Err(AgentError::NoLaw(scenario.name.clone())),
        };
        let io = Io::open(transport, config.run_id.clone(), config.id(), 1)?;
        let (report, io) = Stepped::new(config, Box::new(law), io).run().await?;
        io.close()?;
        return Ok(report);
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
    let io = Io::open(transport, config.run_id.clone(), config.id(), p)?;
    let (report, io) = match scenario.run.mode {
        Mode::Stepped => {
            let law: Box<dyn Law> = Box::new(core);
            Stepped::new(config, law, io).run().await?
        }
        Mode::Wall => Wall::new(config, core, io).run().await?,
    };
    io.close()?;
    Ok(report)
}
