//! The `reference` block of a launched wall-mode run's `summary.json`: how far each vehicle's
//! trajectory lies from the reference's (`flotilla simulate` of the same scenario, which runs
//! the same periods, offsets and delays in ticks), at every tick both recorded.

use std::collections::HashMap;

use laws::{Compared, Scenario};
use rundata::Sample;
use serde::Serialize;
use wire::AgentId;

/// The largest deviation of a launched run from the reference (module doc).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferenceDeviation {
    /// What is compared: "position" (vehicles, metres) or "xi" (information-only agents, the
    /// largest component difference).
    pub compared: &'static str,
    /// The largest deviation of any agent.
    pub largest: f64,
    /// Ticks compared (agent, tick) pairs recorded by both.
    pub compared_rows: usize,
    /// Per agent.
    pub agents: Vec<AgentDeviation>,
}

/// One agent's largest deviation from the reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AgentDeviation {
    /// The agent.
    pub agent: AgentId,
    /// The largest deviation.
    pub largest: f64,
    /// The simulated time it occurred at, seconds.
    pub at_time: f64,
}

fn distance(what: Compared, a: &Sample, b: &Sample) -> Option<f64> {
    match what {
        Compared::Xi => Some(
            a.xi.iter()
                .zip(&b.xi)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max),
        ),
        Compared::Position(n) => {
            let (p, q) = (&a.vehicle.as_ref()?.state, &b.vehicle.as_ref()?.state);
            let squared: f64 = p.iter().zip(q).take(n).map(|(x, y)| (x - y).powi(2)).sum();
            Some(squared.sqrt())
        }
    }
}

/// The deviation of `launched` from `reference` (module doc).
///
/// ```
/// # let text = "name = \"d\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
/// let scenario = laws::Scenario::from_toml_str(text, "d.toml").unwrap();
/// let sample = |agent: usize, tick: u64, x: f64| rundata::Sample {
///     agent: wire::AgentId::from_index(agent), tick, time: tick as f64 * 0.01, xi: vec![x], vehicle: None,
/// };
/// let reference = [sample(0, 0, 0.0), sample(1, 0, 1.0), sample(0, 5, 0.5)];
/// let launched = [sample(0, 0, 0.0), sample(1, 0, 1.25), sample(0, 5, 0.4)];
/// let d = record::reference_deviation(&scenario, &launched, &reference);
/// assert_eq!((d.compared, d.largest, d.compared_rows), ("xi", 0.25, 3));
/// ```
pub fn reference_deviation(
    scenario: &Scenario,
    launched: &[Sample],
    reference: &[Sample],
) -> ReferenceDeviation {
    let what = scenario.law.spec().compared();
    let by_row: HashMap<(AgentId, u64), &Sample> =
        reference.iter().map(|s| ((s.agent, s.tick), s)).collect();
    let mut agents: Vec<Option<AgentDeviation>> = vec![None; scenario.topology.agents()];
    let mut compared_rows = 0;
    for s in launched {
        let Some(r) = by_row.get(&(s.agent, s.tick)) else {
            continue;
        };
        let Some(d) = distance(what, s, r) else {
            continue;
        };
        compared_rows += 1;
        if let Some(slot) = agents.get_mut(s.agent.index())
            && slot.is_none_or(|a| d > a.largest)
        {
            *slot = Some(AgentDeviation {
                agent: s.agent,
                largest: d,
                at_time: s.time,
            });
        }
    }
    let agents: Vec<AgentDeviation> = agents.into_iter().flatten().collect();
    ReferenceDeviation {
        compared: match what {
            Compared::Position(_) => "position",
            Compared::Xi => "xi",
        },
        largest: agents.iter().map(|a| a.largest).fold(0.0, f64::max),
        compared_rows,
        agents,
    }
}
