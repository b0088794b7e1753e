//! Which law each agent runs: the one place that turns a scenario's [`Agents`] into the
//! [`Law`] of agent i, at the start of a run or resumed from its last recorded state. The
//! reference simulator and every agent process build their laws here, so both run the same
//! objects.

use std::sync::Arc;

use control::consensus::{ConsensusAgent, ConsensusScheme, InputSignal};
use control::double_integrator::DoubleIntegratorAgent;
use control::formation::{SpacecraftAgent, SpacecraftSetup};
use control::law::Law;
use control::spacecraft::SpacecraftState;
use control::uav::{TrailUav, UavAgent};
use control::unicycle::SatisficingAgent;
use control::virtual_structure::{CoordinationVector, InstantiationAgent, XI_LEN};
use scenario::{
    Agents, Consensus, ConsensusLaw, DoubleIntegrator, Formation, Scenario, Scheme, StudyKind,
    UavTrail, VirtualStructure,
};
use wire::AgentId;

use crate::Schedule;

/// An agent's last recorded state, from which a restarted agent resumes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resumed<'a> {
    /// ξᵢ as recorded.
    pub xi: &'a [f64],
    /// The vehicle's physical state as recorded, for vehicle agents.
    pub vehicle_state: Option<&'a [f64]>,
}

/// Why an agent's law could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LawError {
    /// The agent is not one of the scenario's.
    #[error("agent {agent} is outside 1…{agents}; pick an id the scenario has")]
    NoSuchAgent {
        /// The id asked for.
        agent: AgentId,
        /// The scenario's number of agents.
        agents: usize,
    },
    /// A single-vehicle study, which runs in one process.
    #[error(
        "the {study} study runs in one process: run it with `flotilla simulate` (of the studies, only [study.satisficing] without overhead-vision noise runs as agent processes)"
    )]
    SingleProcessStudy {
        /// The study's name.
        study: &'static str,
    },
    /// The resume state does not describe this agent's state.
    #[error("bad resume state: {0}")]
    Resume(String),
}

/// The number of values agent states have in `scenario` (what every `State` carries), or
/// `None` for a study that runs in one process.
pub fn state_len(scenario: &Scenario) -> Option<usize> {
    match &scenario.agents {
        Agents::Consensus { uavs: Some(_), .. } => Some(1),
        Agents::Consensus { law, uavs: None } => Some(law.state_len()),
        Agents::Formation(_) => Some(XI_LEN),
        Agents::Study(s) => match &s.kind {
            StudyKind::Satisficing(s) if s.noise.is_none() => {
                Some(control::unicycle::SATISFICING_STATE_LEN)
            }
            // The overhead camera's noise is drawn by the one process that sees both robots.
            StudyKind::Satisficing(_) | StudyKind::Uav(_) | StudyKind::Robot(_) => None,
        },
    }
}

/// The law of `agent` in `scenario`: from its initial state, or from `resumed`.
///
/// ```
/// # let text = "name = \"s\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
/// let scenario = scenario::Scenario::from_toml_str(text, "s.toml").unwrap();
/// let second = wire::AgentId::from_index(1);
/// let law = rules::build_law(&scenario, second, None).unwrap();
/// assert_eq!(law.state(), [1.0]);
/// let resumed = rules::Resumed { xi: &[0.25], vehicle_state: None };
/// assert_eq!(rules::build_law(&scenario, second, Some(resumed)).unwrap().state(), [0.25]);
/// let stranger = wire::AgentId::from_index(2);
/// assert!(rules::build_law(&scenario, stranger, None).is_err());
/// ```
pub fn build_law(
    scenario: &Scenario,
    agent: AgentId,
    resumed: Option<Resumed<'_>>,
) -> Result<Box<dyn Law>, LawError> {
    let agents = scenario.topology.agents;
    if agent.index() >= agents {
        return Err(LawError::NoSuchAgent { agent, agents });
    }
    let dt = scenario.run.dt;
    match &scenario.agents {
        Agents::Consensus { law, uavs } => match (law, uavs) {
            (ConsensusLaw::SingleIntegrator(c), None) => Ok(Box::new(consensus_agent(
                c,
                agent,
                resumed,
                scenario.uniform_delay_ticks(),
            )?)),
            (ConsensusLaw::SingleIntegrator(c), Some(trail)) => Ok(Box::new(uav_agent(
                c,
                trail,
                agent,
                resumed,
                dt,
                scenario.uniform_delay_ticks(),
            )?)),
            // [uavs] flies on [consensus] only (validated).
            (ConsensusLaw::DoubleIntegrator(d), _) => {
                Ok(Box::new(double_integrator_agent(d, agent, resumed)?))
            }
            (ConsensusLaw::VirtualStructure(v), _) => {
                Ok(Box::new(instantiation_agent(v, agent, resumed)?))
            }
        },
        // Only formations need the schedule; it is O(N) to build, and the reference builds
        // every agent's law.
        Agents::Formation(f) => Ok(Box::new(spacecraft_agent(
            f,
            agent,
            resumed,
            &Schedule::of(scenario),
        )?)),
        Agents::Study(study) => match &study.kind {
            StudyKind::Satisficing(s) => {
                if s.noise.is_some() {
                    return Err(LawError::SingleProcessStudy {
                        study: "satisficing-spiral with [study.satisficing.noise]",
                    });
                }
                if resumed.is_some() {
                    return Err(LawError::Resume(
                        "a [study] has no faults, so its robots are never restarted".into(),
                    ));
                }
                let robots = SatisficingAgent::of_closed_loop(&s.closed_loop());
                let robot = robots
                    .get(agent.index())
                    .cloned()
                    .ok_or(LawError::NoSuchAgent {
                        agent,
                        agents: robots.len(),
                    })?;
                Ok(Box::new(robot.with_step(dt)))
            }
            StudyKind::Uav(_) | StudyKind::Robot(_) => Err(LawError::SingleProcessStudy {
                study: study.name(),
            }),
        },
    }
}

fn consensus_agent(
    law: &Consensus,
    agent: AgentId,
    resumed: Option<Resumed<'_>>,
    delay_ticks: Option<u64>,
) -> Result<ConsensusAgent, LawError> {
    let p = law.components();
    let xi = match resumed {
        Some(r) if r.xi.len() != p => {
            return Err(LawError::Resume(format!(
                "ξ has {} components, the scenario's ξ has {p}",
                r.xi.len()
            )));
        }
        Some(r) => r.xi.to_vec(),
        None => law.initial[agent.index()].clone(),
    };
    let scheme = match law.scheme {
        Scheme::Continuous => ConsensusScheme::Continuous { gamma: law.gamma },
        Scheme::Discrete => ConsensusScheme::Discrete {
            self_weight: law.self_weight,
        },
    };
    let input: Option<InputSignal> = law.input.as_ref().map(|_| {
        let law = law.clone();
        Arc::new(move |t: f64, out: &mut [f64]| law.input_at(t, out)) as InputSignal
    });
    let agent = ConsensusAgent::new(xi, scheme, input);
    // Validation gave a self-delayed law one fixed delay, in whole ticks, on every link.
    Ok(match delay_ticks {
        Some(d) if law.self_delay => agent.with_self_delay(d),
        _ => agent,
    })
}

fn double_integrator_agent(
    law: &DoubleIntegrator,
    agent: AgentId,
    resumed: Option<Resumed<'_>>,
) -> Result<DoubleIntegratorAgent, LawError> {
    let i = agent.index();
    match resumed {
        None => Ok(DoubleIntegratorAgent::new(
            law.initial[i].clone(),
            law.initial_rates[i].clone(),
            law.gamma,
        )),
        Some(r) if r.xi.len() == 2 * law.components() => {
            Ok(DoubleIntegratorAgent::from_state(r.xi.to_vec(), law.gamma))
        }
        Some(r) => Err(LawError::Resume(format!(
            "[ξ, ζ] has {} components, the scenario's has {}",
            r.xi.len(),
            2 * law.components()
        ))),
    }
}

fn instantiation_agent(
    law: &VirtualStructure,
    agent: AgentId,
    resumed: Option<Resumed<'_>>,
) -> Result<InstantiationAgent, LawError> {
    let i = agent.index();
    let gains = law.gains(i);
    match resumed {
        None => Ok(InstantiationAgent::new(
            [law.initial_errors[i], 0.0, 0.0],
            gains,
        )),
        Some(r) => InstantiationAgent::from_state(r.xi, gains).ok_or_else(|| {
            LawError::Resume(format!(
                "[r_F, v_F] has 6 components, the resume state has {}",
                r.xi.len()
            ))
        }),
    }
}

fn uav_agent(
    law: &Consensus,
    trail: &UavTrail,
    agent: AgentId,
    resumed: Option<Resumed<'_>>,
    dt: f64,
    delay_ticks: Option<u64>,
) -> Result<UavAgent, LawError> {
    let clock = consensus_agent(law, agent, resumed, delay_ticks)
        .map_err(|_| LawError::Resume("ξ must be the agent's clock, one number".into()))?;
    let time = clock.state().first().copied().unwrap_or(0.0);
    let state = match resumed {
        None => trail.initial_state(agent.index(), time),
        Some(r) => r
            .vehicle_state
            .and_then(TrailUav::state_from_slice)
            .ok_or_else(|| {
                LawError::Resume("the UAV's 4-number state [x, y, ψ, v], finite, is needed".into())
            })?,
    };
    let uav = TrailUav::new(&trail.params, trail.velocity_plant(), state);
    Ok(UavAgent::new(
        clock,
        uav,
        trail.reference.trajectory.clone(),
        trail.slot_time(agent.index(), 0.0),
        dt,
    ))
}

fn spacecraft_agent(
    f: &Formation,
    agent: AgentId,
    resumed: Option<Resumed<'_>>,
    schedule: &Schedule,
) -> Result<SpacecraftAgent, LawError> {
    let i = agent.index();
    let setup = SpacecraftSetup {
        params: f.vehicles[i],
        tracking: f.tracking[i],
        place: f.places[i],
        gains: f.gains,
        dt: schedule.dt(),
        period_ticks: schedule.period_ticks(agent),
    };
    let (xi, state) = match resumed {
        None => (f.initial[i], f.initial_state(i)),
        Some(r) => {
            let xi = CoordinationVector::from_slice(r.xi).map_err(|e| {
                LawError::Resume(format!(
                    "ξ is not a coordination vector (19 numbers, a unit quaternion): {e}"
                ))
            })?;
            let state = r
                .vehicle_state
                .ok_or_else(|| "missing".to_string())
                .and_then(|s| SpacecraftState::from_slice(s).map_err(|e| e.to_string()))
                .map_err(|e| {
                    LawError::Resume(format!(
                        "the spacecraft's 13-number state (r, v, q, ω) is needed: {e}"
                    ))
                })?;
            (xi, state)
        }
    };
    Ok(SpacecraftAgent::new(setup, xi, state).with_patterns(f.patterns.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(name: &str) -> Scenario {
        let path = format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).expect("shipped scenario");
        Scenario::from_toml_str(&text, &path).expect("valid")
    }

    #[test]
    fn every_multi_agent_kind_builds_a_law_with_the_state_length_it_publishes() {
        for name in [
            "consensus-six.toml",
            "uav-trail.toml",
            "spacecraft-nine.toml",
            "satisficing-spiral.toml",
        ] {
            let s = load(name);
            let len = state_len(&s).expect("runs as agents");
            for agent in AgentId::all(s.topology.agents) {
                let law = build_law(&s, agent, None).expect("builds");
                assert_eq!(law.state().len(), len, "{name}, agent {agent}");
            }
        }
    }

    #[test]
    fn single_vehicle_studies_and_bad_resume_states_are_refused() {
        let uav = load("uav-tracking.toml");
        assert_eq!(state_len(&uav), None);
        let e = build_law(&uav, AgentId::from_index(0), None).err();
        assert!(
            matches!(e, Some(LawError::SingleProcessStudy { .. })),
            "{e:?}"
        );
        let formation = load("spacecraft-nine.toml");
        let bad = Resumed {
            xi: &[0.0; 19],
            vehicle_state: None,
        };
        let e = build_law(&formation, AgentId::from_index(0), Some(bad)).err();
        assert!(matches!(e, Some(LawError::Resume(_))), "{e:?}");
    }
}
