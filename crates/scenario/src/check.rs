//! The checks that need more than the value itself (N, dt, the duration, another key), built
//! as the same [`Invalid`] as the checks of the value types ([`crate::value`]), so that every
//! value error reads `key = value problem: expected …`, the key found from the value's span.

use std::ops::Range;

use wire::AgentId;

use crate::at::At;
use crate::error::{Invalid, ScenarioError, Source};
use crate::value::{Checked, Finite, OneOrList};

/// Per-agent rows such as `initial` (named `key` in messages): one row per agent, all of
/// length p ≥ 1; or, for p = 1, one number per agent.
pub fn rows(
    v: &At<Vec<At<OneOrList<Finite>>>>,
    n: usize,
    key: &str,
    src: &Source,
) -> Result<Vec<Vec<f64>>, ScenarioError> {
    if v.len() != n {
        return Err(src.error(
            v.span(),
            format!(
                "{key} has {} entries but the topology has {n} agents: give one row per agent",
                v.len()
            ),
        ));
    }
    let scalars = v.first().is_some_and(|e| matches!(**e, OneOrList::One(_)));
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n);
    for (i, e) in v.iter().enumerate() {
        let row = match (&**e, scalars) {
            (OneOrList::One(x), true) => vec![x.get()],
            (OneOrList::List(list), false) => {
                if list.is_empty() {
                    return Err(src.error(
                        e.span(),
                        format!(
                            "{key}[{}] = [] is empty: expected agent {}'s row with at least one component",
                            i + 1,
                            AgentId::from_index(i)
                        ),
                    ));
                }
                let row: Vec<f64> = list.iter().map(|x| x.get()).collect();
                if let Some(first) = rows.first()
                    && first.len() != row.len()
                {
                    return Err(src.error(
                        e.span(),
                        format!(
                            "{key} row {} has {} component(s) but row 1 has {}: every agent's row has the same length p",
                            i + 1,
                            row.len(),
                            first.len()
                        ),
                    ));
                }
                row
            }
            _ => {
                return Err(src.error(
                    e.span(),
                    format!("{key} mixes numbers and rows: write one row [ … ] per agent, or (for scalar states) one number per agent"),
                ));
            }
        };
        rows.push(row);
    }
    Ok(rows)
}

/// Per-agent rows as the file writes them (for a default filled in).
pub fn written_rows(rows: &[Vec<f64>]) -> At<Vec<At<OneOrList<Finite>>>> {
    let list = rows
        .iter()
        .map(|row| {
            let row = row
                .iter()
                .map(|&x| At::unwritten(Finite::known(x)))
                .collect();
            At::unwritten(OneOrList::List(row))
        })
        .collect();
    At::unwritten(list)
}

/// The number of rows of a per-agent list, for a scenario without `[topology]`.
pub fn row_count(v: &Option<At<Vec<At<OneOrList<Finite>>>>>) -> Option<usize> {
    v.as_ref().map(|rows| rows.len())
}

/// Relative tolerance for "a whole number of ticks".
const TICK_TOLERANCE: f64 = 1e-9;

/// The value at `v` under the rule of `T`, where the rule depends on the section (an initial
/// speed is an airspeed > 0 for a UAV, any number for a robot).
pub fn rule<T: Checked>(src: &Source, v: &At<Finite>) -> Result<T, ScenarioError> {
    T::check(v.get()).map_err(|e| src.invalid(v.span(), &e))
}

/// `v` > `bound`, the value of the key `bound_key`.
pub fn above(
    src: &Source,
    v: &At<Finite>,
    bound_key: &str,
    bound: f64,
) -> Result<f64, ScenarioError> {
    let x = v.get();
    if x > bound {
        Ok(x)
    } else {
        let problem = format!("must be > {bound_key} = {bound}");
        Err(src.invalid(v.span(), &Invalid::value(x, problem).expecting("")))
    }
}

/// An agent id in 1…n as written in the file; `name` replaces the key in the message.
pub fn agent_id(
    src: &Source,
    v: &At<i64>,
    n: usize,
    name: Option<&'static str>,
) -> Result<AgentId, ScenarioError> {
    let id = **v;
    if let Some(agent) = u32::try_from(id)
        .ok()
        .and_then(AgentId::new)
        .filter(|a| a.index() < n)
    {
        return Ok(agent);
    }
    let invalid = Invalid::value(id, format!("is not an agent: expected an id in 1…{n}"));
    Err(src.invalid(
        v.span(),
        &name.map_or(invalid.clone(), |n| invalid.named(n)),
    ))
}

/// `x`, the value at `span`, as a time in [0, duration] seconds.
pub fn within_run(
    src: &Source,
    span: Range<usize>,
    x: f64,
    duration: f64,
) -> Result<f64, ScenarioError> {
    if (0.0..=duration).contains(&x) {
        return Ok(x);
    }
    let problem = format!("is outside the run: expected a time in [0, {duration}] s");
    Err(src.invalid(span, &Invalid::value(format!("{x} s"), problem)))
}

/// Whether `secs` is a whole number of ticks of `dt`.
pub fn is_whole_ticks(secs: f64, dt: f64) -> bool {
    let k = secs / dt;
    (k - k.round()).abs() <= TICK_TOLERANCE * k.abs().max(1.0)
}

/// Checks that `secs`, the value at `span`, is a whole number of ticks of `dt`; `why` says
/// why it must be.
pub fn whole_ticks(
    src: &Source,
    span: Range<usize>,
    secs: f64,
    dt: f64,
    why: &str,
) -> Result<(), ScenarioError> {
    if is_whole_ticks(secs, dt) {
        return Ok(());
    }
    let below = tidy((secs / dt).floor() * dt);
    let above = tidy((secs / dt).ceil() * dt);
    let suggestion = if below > 0.0 {
        format!("{below} or {above}")
    } else {
        format!("{above}")
    };
    let problem = format!(
        "is not a whole number of ticks of dt = {dt} s: {why}; use a multiple of dt such as {suggestion}"
    );
    Err(src.invalid(span, &Invalid::value(format!("{secs} s"), problem)))
}

/// A number rounded to 12 significant digits for messages (0.30000000000000004 → 0.3).
pub fn tidy(x: f64) -> f64 {
    significant(x, 12)
}

/// A positive limit rounded *down* to 4 significant digits, so that "keep x < short(limit)"
/// stays true (1/120 → 0.008333, 2/3 → 0.6666).
pub fn short(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(3 - x.log10().floor() as i32);
    // Rounding first removes binary noise (2 must stay 2, not 1.999).
    let exact = (x * scale * 1e6).round() / 1e6;
    exact.floor() / scale
}

fn significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_ticks_tolerate_rounding_only() {
        assert!(is_whole_ticks(0.3, 0.1));
        assert!(is_whole_ticks(40.0, 0.01));
        assert!(is_whole_ticks(0.0, 0.01));
        assert!(!is_whole_ticks(0.015, 0.01));
        assert!(!is_whole_ticks(0.25, 0.1));
    }

    #[test]
    fn tidy_removes_binary_noise() {
        assert_eq!(tidy(0.30000000000000004), 0.3);
        assert_eq!(tidy(0.0625), 0.0625);
        assert_eq!(tidy(-2.5e-7), -2.5e-7);
        assert_eq!(short(1.0 / 120.0), 0.008333);
        assert_eq!(short(100.0 / 3.0), 33.33);
        assert_eq!(short(2.0 / 3.0), 0.6666);
        assert_eq!(short(2.0), 2.0);
        assert_eq!(short(0.02), 0.02);
    }
}
