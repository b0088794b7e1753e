//! `[virtual_structure]`: instantiations of the coordination vector on their own
//! (`crate::virtual_structure_model`).

use crate::error::{ScenarioError, Source};
use crate::raw::{OneOrList, RawVirtualStructure, S};
use crate::virtual_structure_model::VirtualStructure;

/// The number of agents `goal_damping` implies, for a scenario without `[topology]`.
pub(crate) fn agents_hint(raw: &S<RawVirtualStructure>) -> Option<usize> {
    raw.get_ref()
        .goal_damping
        .as_ref()
        .map(|g| g.get_ref().len())
}

/// Resolves `[virtual_structure]` for `n` agents.
pub(crate) fn resolve(
    raw: &S<RawVirtualStructure>,
    n: usize,
    src: &Source,
) -> Result<VirtualStructure, ScenarioError> {
    let v = raw.get_ref();
    let Some(damping) = &v.goal_damping else {
        return Err(src.error(
            raw.span(),
            "missing key `goal_damping` in [virtual_structure]: give Γ_Gi = D_G for every agent, e.g. goal_damping = [0.5, 2.0, 10.0]",
        ));
    };
    let goal_damping: Vec<f64> = damping
        .get_ref()
        .iter()
        .map(|g| g.get_ref().get())
        .collect();
    if goal_damping.len() != n {
        return Err(src.error(
            damping.span(),
            format!(
                "goal_damping has {} entries but the topology has {n} agents: give one Γ_Gi per agent",
                goal_damping.len()
            ),
        ));
    }
    let initial_errors = match v.initial_errors.as_ref().map(|e| (e, e.get_ref())) {
        None => vec![1.0; n],
        Some((_, OneOrList::One(x))) => vec![x.get(); n],
        Some((e, OneOrList::List(list))) => {
            if list.len() != n {
                return Err(src.error(
                    e.span(),
                    format!(
                        "initial_errors has {} entries but the topology has {n} agents: give one r̃_Fx(0) per agent, or one number for all",
                        list.len()
                    ),
                ));
            }
            list.iter().map(|x| x.get_ref().get()).collect()
        }
    };
    Ok(VirtualStructure {
        goal_stiffness: v.goal_stiffness.as_ref().map_or(1.0, |k| k.get_ref().get()),
        goal_damping,
        sync_stiffness: v.sync_stiffness.as_ref().map_or(0.0, |k| k.get_ref().get()),
        sync_damping: v.sync_damping.as_ref().map_or(0.0, |d| d.get_ref().get()),
        initial_errors,
    })
}
