//! The step-size bound of the sampled continuous consensus law (3.3)/(3.7).
//!
//! One forward-Euler step of length h gives ξ[k+1] = (I + hγC) ξ[k]; its row i is a
//! stochastic row with a positive diagonal exactly when h·γ·Σ_j σ_ij < 1 (see
//! `control::consensus`). Every agent's step h is its control period; every graph the agent
//! may see counts, including the graphs healed around killed agents (bypass healing can add
//! links into an agent).

use std::ops::Range;

use topology::Digraph;

use super::check::{short, tidy};
use crate::error::{ScenarioError, Source};
use crate::model::{FaultKind, Heal, Scenario, Scheme};

/// Checks h·γ·Σ_j σ_ij < 1 for every agent and graph; `span` is where to point on failure
/// (the key to change: gamma, periods or dt).
pub(crate) fn check(s: &Scenario, span: Range<usize>, src: &Source) -> Result<(), ScenarioError> {
    let Some(c) = s.agents.consensus() else {
        return Ok(());
    };
    if c.scheme != Scheme::Continuous {
        return Ok(());
    }
    let n = s.topology.agents;
    let many = s.topology.graphs.len() > 1;
    // (dead agents, how they died) for the fault-free start and after each kill.
    let mut states: Vec<(Vec<bool>, String)> = vec![(vec![false; n], String::new())];
    let mut dead = vec![false; n];
    for f in &s.faults {
        match f.kind {
            FaultKind::Kill(a) => {
                dead[a.index()] = true;
                if s.topology.heal == Heal::Bypass {
                    states.push((
                        dead.clone(),
                        format!(
                            ", healed by bypass after the kill of agent {} at {} s",
                            a, f.at
                        ),
                    ));
                }
            }
            FaultKind::Restart(a) => dead[a.index()] = false,
            FaultKind::KillSupervisor | FaultKind::RestartSupervisor => {}
        }
    }
    for (dead, how) in &states {
        for (k, g) in s.topology.graphs.iter().enumerate() {
            let healed: Digraph;
            let g = if dead.iter().any(|&d| d) {
                healed = g.bypassing(dead);
                &healed
            } else {
                g
            };
            for i in (0..n).filter(|&i| !dead[i]) {
                let h = s.timing.periods_secs[i];
                let sum: f64 = g.in_neighbours(i).iter().map(|e| e.weight).sum();
                let product = h * c.gamma * sum;
                if product >= 1.0 {
                    let graph = if many {
                        format!(" in graph {}", k + 1)
                    } else {
                        String::new()
                    };
                    let a = wire::AgentId::from_index(i);
                    return Err(src.error(
                        span,
                        format!(
                            "the sampled continuous law (3.3) is unstable for agent {a}: h·γ·Σ_j σ_{a}j = {h} × {} × {} = {} ≥ 1{graph}{how} \
                             (h is agent {a}'s control period in seconds, Σ_j σ_{a}j its total in-weight); each step must keep h·γ·Σ_j σ_ij < 1. \
                             Make h < {} s (dt, or its [timing] period), or gamma < {}, or the weights into agent {a} smaller",
                            c.gamma,
                            tidy(sum),
                            tidy(product),
                            short(1.0 / (c.gamma * sum)),
                            short(1.0 / (h * sum)),
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}
