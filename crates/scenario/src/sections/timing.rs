//! `[timing]`: each agent's control period and start offset, and the lateness injected into a
//! wall run.
//!
//! Agent i updates at the ticks k = o_i/dt + m·P_i/dt, m = 0, 1, …, and holds its value in
//! between, so P_i and o_i must be whole numbers of ticks — in wall mode too, whose ticks are
//! paced by the wall clock (Sec. 4.2.4's asynchronous sampling, on the reference's grid).
//!
//! `lateness` makes a wall run fall behind on purpose, reproducibly by the run's seed: the
//! agent holds a drawn share of its updates back (docs/PROTOCOL.md §9.6), as a loaded machine
//! does when it does not run the process on time.

use std::ops::Range;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::run::Run;
use crate::at::At;
use crate::check;
use crate::error::{ScenarioError, Source};
use crate::value::{Finite, NonNegative, Number, OneOrList, Positive, Probability};

/// `[timing]`: when each agent runs its control update. The step h of a sampled continuous law
/// is the agent's period.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// A control period in seconds: one for every agent, or a list with one per agent
    /// (default: dt).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periods: Option<At<OneOrList<Positive>>>,
    /// A start offset in seconds: one for every agent, or a list with one per agent (default:
    /// 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_offsets: Option<At<OneOrList<Finite>>>,
    /// Lateness injected into a wall run: { share, min, max }, a share of the updates held back
    /// by a delay drawn from [min, max] simulated seconds (stepped runs and the reference run
    /// on time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateness: Option<At<Lateness>>,
    #[serde(skip)]
    built: PerAgent,
}

/// `lateness = { share = 0.15, min = 0.1, max = 0.3 }`: in wall mode each update of each agent
/// is, with probability `share`, held back after it is due by a delay drawn uniformly from
/// [min, max] simulated seconds (min/time_scale to max/time_scale wall seconds), the agent
/// processing messages meanwhile; whether and how long are draws of the run's seed, the agent
/// and the tick (`rules::InjectedLateness`). The held update starts that late (late, or missed
/// if the next one is due by then; made all the same) and the agent's later ticks run behind
/// until it has caught up: what its neighbours hear of it is older meanwhile. Stepped runs and
/// `flotilla simulate` ignore it, so a stepped launch still equals the reference and a wall
/// run is compared with the reference run on time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Lateness {
    /// A probability: that an update is held back.
    pub share: Probability,
    /// The shortest hold in simulated seconds (default 0).
    #[serde(default)]
    pub min: NonNegative,
    /// The longest hold in simulated seconds, at least `min`.
    pub max: At<NonNegative>,
}

impl Lateness {
    /// The probability that an update is held back.
    pub fn share(&self) -> f64 {
        self.share.get()
    }

    /// The shortest and longest hold, simulated seconds.
    pub fn hold_secs(&self) -> [f64; 2] {
        [self.min.get(), self.max.get()]
    }
}

#[derive(Debug, Clone, PartialEq, Default)]
struct PerAgent {
    periods_secs: Vec<f64>,
    start_offsets_secs: Vec<f64>,
}

impl Timing {
    /// Control period P_i of each agent, seconds.
    pub fn periods_secs(&self) -> &[f64] {
        &self.built.periods_secs
    }

    /// Start offset o_i of each agent, seconds after the common start.
    pub fn start_offsets_secs(&self) -> &[f64] {
        &self.built.start_offsets_secs
    }

    /// The lateness injected into a wall run, if any.
    pub fn lateness(&self) -> Option<&Lateness> {
        self.lateness.as_deref()
    }

    /// Checks every value for `n` agents and fills the defaults: periods dt, offsets 0.
    pub(crate) fn resolve(
        mut self,
        n: usize,
        run: &Run,
        src: &Source,
    ) -> Result<Self, ScenarioError> {
        let periods = self
            .periods
            .get_or_insert_with(|| At::unwritten(OneOrList::One(*run.dt)));
        let periods_secs = per_agent(periods, n, "periods", run, src, |_, _| Ok(()))?;
        let offsets = self
            .start_offsets
            .get_or_insert_with(|| At::unwritten(OneOrList::One(Finite::known(0.0))));
        let start_offsets_secs = per_agent(offsets, n, "start_offsets", run, src, |span, x| {
            check::within_run(src, span, x, run.duration()).map(|_| ())
        })?;
        if let Some(lateness) = &self.lateness {
            let [min, max] = lateness.hold_secs();
            if max < min {
                let problem = format!("is below min = {min} s: expected max ≥ min");
                return Err(src.invalid(
                    lateness.max.span(),
                    &crate::error::Invalid::value(format!("{max} s"), problem),
                ));
            }
        }
        self.built = PerAgent {
            periods_secs,
            start_offsets_secs,
        };
        Ok(self)
    }
}

/// One number for every agent, or a list with one per agent; each value checked by `value`
/// and required to be a whole number of ticks.
fn per_agent<T: Number>(
    v: &At<OneOrList<T>>,
    n: usize,
    key: &str,
    run: &Run,
    src: &Source,
    value: impl Fn(Range<usize>, f64) -> Result<(), ScenarioError>,
) -> Result<Vec<f64>, ScenarioError> {
    let entries: Vec<At<T>> = match &**v {
        OneOrList::One(x) => vec![At::new(v.span(), *x); n],
        OneOrList::List(list) if list.len() == n => list.clone(),
        OneOrList::List(list) => {
            return Err(src.error(
                v.span(),
                format!(
                    "{key} has {} entries but there are {n} agents: give one number for all agents or one per agent",
                    list.len()
                ),
            ));
        }
    };
    let mut out = Vec::with_capacity(n);
    for e in &entries {
        let x = e.value();
        value(e.span(), x)?;
        check::whole_ticks(src, e.span(), x, run.dt(), "agents update on ticks")?;
        out.push(x);
    }
    Ok(out)
}
