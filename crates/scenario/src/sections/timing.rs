//! `[timing]`: each agent's control period and start offset.
//!
//! Agent i updates at the ticks k = o_i/dt + m·P_i/dt, m = 0, 1, …, and holds its value in
//! between, so P_i and o_i must be whole numbers of ticks — in wall mode too, whose ticks are
//! paced by the wall clock (Sec. 4.2.4's asynchronous sampling, on the reference's grid).

use std::ops::Range;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::run::Run;
use crate::at::At;
use crate::check;
use crate::error::{ScenarioError, Source};
use crate::value::{Finite, Number, OneOrList, Positive};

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
    #[serde(skip)]
    built: PerAgent,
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
