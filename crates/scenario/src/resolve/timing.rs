//! `[timing]`: each agent's control period and start offset.
//!
//! Stepped mode: agent i updates at the ticks k = o_i/dt + m·P_i/dt, m = 0, 1, …, and holds its
//! value in between, so P_i and o_i must be whole numbers of ticks. Wall mode: agent i's
//! timer fires every P_i seconds of simulated time from o_i on (Sec. 4.2.4).

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::{Mode, Run, Timing};
use crate::raw::{RawNumOrList, RawTiming, S};

/// Resolves `[timing]`: periods default to `dt`, offsets to 0.
pub(crate) fn resolve(
    raw: Option<&S<RawTiming>>,
    n: usize,
    run: &Run,
    src: &Source,
) -> Result<Timing, ScenarioError> {
    let t = raw.map(|r| r.get_ref());
    let periods_secs = match t.and_then(|t| t.periods.as_ref()) {
        Some(v) => per_agent(v, n, "periods", run, src, |v, key| {
            check::positive(src, v, key, "a control period in seconds")
        })?,
        None => vec![run.dt; n],
    };
    let start_offsets_secs = match t.and_then(|t| t.start_offsets.as_ref()) {
        Some(v) => per_agent(v, n, "start_offsets", run, src, |v, key| {
            check::within_run(src, v, key, run.duration)
        })?,
        None => vec![0.0; n],
    };
    Ok(Timing {
        periods_secs,
        start_offsets_secs,
    })
}

/// One number for every agent, or a list with one per agent; each value checked by `value`
/// and, in stepped mode, required to be a whole number of ticks.
fn per_agent(
    v: &S<RawNumOrList>,
    n: usize,
    key: &str,
    run: &Run,
    src: &Source,
    value: impl Fn(&S<f64>, &str) -> Result<f64, ScenarioError>,
) -> Result<Vec<f64>, ScenarioError> {
    let entries: Vec<S<f64>> = match v.get_ref() {
        RawNumOrList::Num(x) => vec![S::new(v.span(), *x); n],
        RawNumOrList::List(list) => {
            if list.len() != n {
                return Err(src.error(
                    v.span(),
                    format!(
                        "{key} has {} entries but there are {n} agents: give one number for all agents or one per agent",
                        list.len()
                    ),
                ));
            }
            list.clone()
        }
    };
    let mut out = Vec::with_capacity(n);
    for e in &entries {
        let x = value(e, key)?;
        if run.mode == Mode::Stepped {
            check::whole_ticks(
                src,
                e,
                x,
                key,
                run.dt,
                "in stepped mode agents update on ticks",
            )?;
        }
        out.push(x);
    }
    Ok(out)
}
