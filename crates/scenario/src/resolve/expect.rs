//! `[expect]` and `[record]`.

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::{Expect, Record, Topology};
use crate::raw::{RawExpect, RawRecord, S};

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
    let tolerance =
        |v: &Option<S<f64>>, key: &str, what: &str| -> Result<Option<f64>, ScenarioError> {
            v.as_ref()
                .map(|v| check::non_negative(src, v, key, what))
                .transpose()
        };
    let consensus_within = tolerance(
        &e.consensus_within,
        "consensus_within",
        "the largest disagreement allowed at the end",
    )?;
    let equilibrium_within = tolerance(
        &e.equilibrium_within,
        "equilibrium_within",
        "the largest distance allowed from the predicted equilibrium",
    )?;
    let disagreement_above = tolerance(
        &e.disagreement_above,
        "disagreement_above",
        "the smallest disagreement required at the end",
    )?;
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
    let detection_within_secs = e
        .detection_within
        .as_ref()
        .map(|v| {
            check::positive(
                src,
                v,
                "detection_within",
                "the seconds within which each kill must be detected",
            )
        })
        .transpose()?;
    Ok(Expect {
        consensus_within,
        equilibrium_within,
        disagreement_above,
        agents_alive,
        detection_within_secs,
    })
}

/// Resolves `[record]`.
pub(crate) fn record(raw: Option<&S<RawRecord>>, src: &Source) -> Result<Record, ScenarioError> {
    let every = match raw.and_then(|r| r.get_ref().every.as_ref()) {
        Some(v) => {
            let k = *v.get_ref();
            if k < 1 {
                return Err(src.error(
                    v.span(),
                    format!("every = {k}: expected a whole number of control updates ≥ 1"),
                ));
            }
            k as u64
        }
        None => 1,
    };
    Ok(Record { every })
}
