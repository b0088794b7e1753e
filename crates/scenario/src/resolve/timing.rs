//! `[timing]`: each agent's control period and start offset.
//!
//! Agent i updates at the ticks k = o_i/dt + m·P_i/dt, m = 0, 1, …, and holds its value in
//! between, so P_i and o_i must be whole numbers of ticks — in wall mode too, whose ticks are
//! paced by the wall clock (Sec. 4.2.4's asynchronous sampling, on the reference's grid).

use std::ops::Range;

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::{Run, Timing};
use crate::raw::{OneOrList, RawTiming, S};
use crate::value::Number;

/// Resolves `[timing]`: periods default to `dt`, offsets to 0.
pub(crate) fn resolve(
    raw: Option<&S<RawTiming>>,
    n: usize,
    run: &Run,
    src: &Source,
) -> Result<Timing, ScenarioError> {
    let t = raw.map(|r| r.get_ref());
    let periods_secs = match t.and_then(|t| t.periods.as_ref()) {
        Some(v) => per_agent(v, n, "periods", run, src, |_, _| Ok(()))?,
        None => vec![run.dt; n],
    };
    let start_offsets_secs = match t.and_then(|t| t.start_offsets.as_ref()) {
        Some(v) => per_agent(v, n, "start_offsets", run, src, |span, x| {
            check::within_run(src, span, x, run.duration).map(|_| ())
        })?,
        None => vec![0.0; n],
    };
    Ok(Timing {
        periods_secs,
        start_offsets_secs,
    })
}

/// One number for every agent, or a list with one per agent; each value checked by `value`
/// and required to be a whole number of ticks.
fn per_agent<T: Number>(
    v: &S<OneOrList<T>>,
    n: usize,
    key: &str,
    run: &Run,
    src: &Source,
    value: impl Fn(Range<usize>, f64) -> Result<(), ScenarioError>,
) -> Result<Vec<f64>, ScenarioError> {
    let entries: Vec<S<T>> = match v.get_ref() {
        OneOrList::One(x) => vec![S::new(v.span(), *x); n],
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
        let x = e.get_ref().value();
        value(e.span(), x)?;
        check::whole_ticks(src, e.span(), x, run.dt, "agents update on ticks")?;
        out.push(x);
    }
    Ok(out)
}
