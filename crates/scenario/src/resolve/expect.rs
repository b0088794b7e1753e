//! `[expect]` and `[record]`.

use crate::error::{ScenarioError, Source};
use crate::model::{Expect, Record, Topology};
use crate::raw::{RawExpect, RawRecord, S};
use crate::value::Given;

/// Resolves `[expect]` for `n` agents on `topology`.
pub(crate) fn resolve(
    raw: Option<&S<RawExpect>>,
    topology: &Topology,
    src: &Source,
) -> Result<Expect, ScenarioError> {
    let Some(raw) = raw else {
        return Ok(Expect::default());
    };
    let e = raw.get_ref();
    if let Some(v) = &e.equilibrium_within
        && topology.is_switching()
        && topology.leader().is_none()
    {
        return Err(src.error(
                v.span(),
                "equilibrium_within needs a predicted equilibrium, and a switching set has one only when a single agent leads (no graph has a link into it, and the union of the graphs has a spanning tree rooted at it): remove it, or check consensus_within instead",
            ));
    }
    let agents_alive = match &e.agents_alive {
        Some(v) => {
            let k = *v.get_ref();
            let n = topology.agents;
            if k < 0 || k as u64 > n as u64 {
                return Err(src.error(
                    v.span(),
                    format!("agents_alive = {k}: expected a number of agents in 0…{n}"),
                ));
            }
            Some(k as usize)
        }
        None => None,
    };
    Ok(Expect {
        consensus_within: e.consensus_within.value(),
        equilibrium_within: e.equilibrium_within.value(),
        disagreement_above: e.disagreement_above.value(),
        agents_alive,
        detection_within_secs: e.detection_within.value(),
        reference_within: e.reference_within.value(),
    })
}

/// Resolves `[record]`.
pub(crate) fn record(raw: Option<&S<RawRecord>>) -> Record {
    let every = raw.and_then(|r| r.get_ref().every.as_ref());
    Record {
        every: every.map_or(1, |v| v.get_ref().get()),
        states: raw
            .and_then(|r| r.get_ref().states.as_ref())
            .is_some_and(|s| *s.get_ref()),
    }
}
