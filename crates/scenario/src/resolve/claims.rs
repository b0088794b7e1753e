//! `[claims]`: each key known, listed once, and checkable on this scenario's agents.

use crate::claims::{ClaimCheck, ClaimId, ClaimSubject, FormationCase};
use crate::error::{ScenarioError, Source};
use crate::model::{Agents, ConsensusLaw};
use crate::raw::{RawClaims, S};

/// Resolves `[claims]` against the agents the scenario has.
pub(crate) fn resolve(
    raw: Option<&S<RawClaims>>,
    agents: &Agents,
    src: &Source,
) -> Result<Vec<ClaimCheck>, ScenarioError> {
    let Some(raw) = raw else {
        return Ok(Vec::new());
    };
    let listed_here = match agents {
        Agents::Consensus { .. } | Agents::Formation(_) => true,
        Agents::Study(_) => false,
    };
    if !listed_here {
        return Err(src.error(
            raw.span(),
            "[claims] lists claims about spacecraft formations (Sec. 4.2.4) and coordination-vector instantiations (Fig. 4.4); a [study] checks the claims about its own figures itself (`expect_claims` in [study])",
        ));
    }
    let r = raw.get_ref();
    let mut checks: Vec<ClaimCheck> = Vec::new();
    for (list, held) in [(&r.held, true), (&r.not_held, false)] {
        for key in list.iter().flat_map(|l| l.get_ref()) {
            let id = ClaimId::parse(key.get_ref()).ok_or_else(|| {
                let known: Vec<&str> = ClaimId::ALL.iter().map(|c| c.key()).collect();
                src.error(
                    key.span(),
                    format!(
                        "unknown claim {:?}: expected one of {}",
                        key.get_ref(),
                        known.join(", ")
                    ),
                )
            })?;
            if checks.iter().any(|c| c.id == id) {
                return Err(src.error(
                    key.span(),
                    format!(
                        "claim {:?} is listed twice: list each claim once, under `held` or `not_held`",
                        id.key()
                    ),
                ));
            }
            applicable(id, agents).map_err(|why| src.error(key.span(), why))?;
            checks.push(ClaimCheck { id, held });
        }
    }
    Ok(checks)
}

/// Why `id` cannot be checked on `agents`, if it cannot.
fn applicable(id: ClaimId, agents: &Agents) -> Result<(), String> {
    if id.subject() == ClaimSubject::Instantiations {
        let Agents::Consensus {
            law: ConsensusLaw::VirtualStructure(v),
            ..
        } = agents
        else {
            return Err(format!(
                "claim {:?} ({}) is about instantiations of the coordination vector on their own: it needs [virtual_structure]",
                id.key(),
                id.passage()
            ));
        };
        if v.sync_stiffness != 0.0 || v.sync_damping != 0.0 {
            return Err(format!(
                "claim {:?} ({}) is about r̃̈ + Γ_Gi r̃̇ + K_G r̃ = 0, the example with K_S = D_S = 0: set sync_stiffness and sync_damping to 0",
                id.key(),
                id.passage()
            ));
        }
        if v.goal_damping.len() < 3 {
            return Err(format!(
                "claim {:?} ({}) compares responses for different Γ_Gi: give at least three agents, this scenario has {}",
                id.key(),
                id.passage(),
                v.goal_damping.len()
            ));
        }
        return Ok(());
    }
    let Some(f) = agents.formation() else {
        return Err(format!(
            "claim {:?} ({}) is about spacecraft in formation: it needs [vehicle]",
            id.key(),
            id.passage()
        ));
    };
    if id.needs_nine() && f.agents() < 9 {
        return Err(format!(
            "claim {:?} ({}) names spacecraft #1–#9: it needs at least nine agents, this formation has {}",
            id.key(),
            id.passage(),
            f.agents()
        ));
    }
    let this = FormationCase::of(f.is_saturated(), f.has_formation_feedback());
    for case in id.cases() {
        let missing = match (
            case.saturated() && !this.saturated(),
            case.feedback() && !this.feedback(),
        ) {
            (true, true) => Some("actuator limits and formation feedback"),
            (true, false) => Some("actuator limits"),
            (false, true) => Some("formation feedback (K_F ≠ 0)"),
            (false, false) => None,
        };
        if let Some(missing) = missing {
            return Err(format!(
                "claim {:?} ({}) compares with case {} of Sec. 4.2.4, which is derived from this scenario by removing its limits or its formation feedback; this scenario (case {}) has no {missing} to keep",
                id.key(),
                id.passage(),
                case.number(),
                this.number()
            ));
        }
    }
    Ok(())
}
