//! `[consensus]`: the information-only agents of chapter 3, (3.1), (3.3) and (3.7).

use super::check;
use crate::error::{ScenarioError, Source};
use crate::formula::Formula;
use crate::model::{Consensus, Links, Mode, Run, Scheme};
use crate::raw::{Finite, OneOrList, RawConsensus, RawScheme, S};
use wire::AgentId;

/// About the most tick times at which an input formula is checked to be finite.
const INPUT_SAMPLES: u64 = 10_000;

/// The number of agents `initial` implies, for a scenario without `[topology]`.
pub(crate) fn agents_hint(raw: &S<RawConsensus>) -> Option<usize> {
    raw.get_ref().initial.as_ref().map(|i| i.get_ref().len())
}

/// Resolves `[consensus]` for `n` agents.
pub(crate) fn resolve(
    raw: &S<RawConsensus>,
    n: usize,
    run: &Run,
    src: &Source,
) -> Result<Consensus, ScenarioError> {
    let c = raw.get_ref();
    let scheme = match c.scheme.as_ref().map(|s| *s.get_ref()) {
        None | Some(RawScheme::Continuous) => Scheme::Continuous,
        Some(RawScheme::Discrete) => Scheme::Discrete,
    };
    let gamma = match &c.gamma {
        Some(v) if scheme == Scheme::Discrete => {
            return Err(src.error(
                v.span(),
                "`gamma` scales C in (3.3) and applies to scheme = \"continuous\" only; the discrete scheme (3.1) uses `self_weight` and the link weights",
            ));
        }
        Some(v) => v.get_ref().get(),
        None => 1.0,
    };
    let self_weight = match &c.self_weight {
        Some(v) if scheme == Scheme::Continuous => {
            return Err(src.error(
                v.span(),
                "`self_weight` is α_ii of the discrete scheme (3.1) and applies to scheme = \"discrete\" only",
            ));
        }
        Some(v) => v.get_ref().get(),
        None => 1.0,
    };
    let Some(initial_raw) = &c.initial else {
        return Err(src.error(
            raw.span(),
            "missing key `initial` in [consensus]: give ξ_i(0) for every agent, e.g. initial = [[0.1, 0.2], [0.3, 0.4]]",
        ));
    };
    let initial = rows(initial_raw, n, "initial", src)?;
    let p = initial[0].len();
    let input = match &c.input {
        None => None,
        Some(v) if scheme == Scheme::Discrete => {
            return Err(src.error(
                v.span(),
                "`input` is the common input u(t) of (3.7) and applies to scheme = \"continuous\" only",
            ));
        }
        Some(v) => Some(input(v, p, run, src)?),
    };
    let self_delay = match &c.self_delay {
        Some(v) if *v.get_ref() && scheme == Scheme::Discrete => {
            return Err(src.error(
                v.span(),
                "`self_delay` delays the agent's own value in the sampled continuous law (3.3) and applies to scheme = \"continuous\" only",
            ));
        }
        Some(v) => *v.get_ref(),
        None => false,
    };
    Ok(Consensus {
        scheme,
        gamma,
        self_weight,
        initial,
        input,
        self_delay,
    })
}

/// `self_delay = true` needs what it is defined by: the stepped clock and one fixed delay,
/// a whole number of ticks, on every link (the agent delays its own value by that many ticks).
pub(crate) fn check_self_delay(
    raw: &S<RawConsensus>,
    law: &Consensus,
    links: &Links,
    run: &Run,
    src: &Source,
) -> Result<(), ScenarioError> {
    let Some(flag) = raw.get_ref().self_delay.as_ref().filter(|_| law.self_delay) else {
        return Ok(());
    };
    if run.mode == Mode::Wall {
        return Err(src.error(
            flag.span(),
            "`self_delay` delays the agent's own value by the link delay in ticks, which needs mode = \"stepped\"; in wall mode delays are per message",
        ));
    }
    let Some(secs) = links.uniform_fixed_delay_secs() else {
        return Err(src.error(
            flag.span(),
            "`self_delay` needs one fixed delay on every link (the agent delays its own value by it): give [links] delay = a number of seconds, no `jitter`, and no [[links.override]] with another delay",
        ));
    };
    let ticks = secs / run.dt;
    if (ticks - ticks.round()).abs() > 1e-9 * ticks.max(1.0) {
        return Err(src.error(
            flag.span(),
            format!(
                "`self_delay` needs the link delay to be a whole number of ticks, but delay = {} s is {} ticks of dt = {} s",
                check::tidy(secs),
                check::tidy(ticks),
                check::tidy(run.dt)
            ),
        ));
    }
    Ok(())
}

/// Per-agent rows such as `initial` (named `key` in messages): one row per agent, all of
/// length p ≥ 1; or, for p = 1, one number per agent.
pub(crate) fn rows(
    v: &S<Vec<S<OneOrList<Finite>>>>,
    n: usize,
    key: &str,
    src: &Source,
) -> Result<Vec<Vec<f64>>, ScenarioError> {
    let entries = v.get_ref();
    if entries.len() != n {
        return Err(src.error(
            v.span(),
            format!(
                "{key} has {} entries but the topology has {n} agents: give one row per agent",
                entries.len()
            ),
        ));
    }
    let scalars = matches!(entries[0].get_ref(), OneOrList::One(_));
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n);
    for (i, e) in entries.iter().enumerate() {
        let row = match (e.get_ref(), scalars) {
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
                let row: Vec<f64> = list.iter().map(|x| x.get_ref().get()).collect();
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

/// `input`: one formula of t per component, each finite over the run.
fn input(
    v: &S<Vec<S<String>>>,
    p: usize,
    run: &Run,
    src: &Source,
) -> Result<Vec<Formula>, ScenarioError> {
    let list = v.get_ref();
    if list.len() != p {
        return Err(src.error(
            v.span(),
            format!(
                "input has {} formula(s) but the information state has {p} component(s): give one formula of t per component",
                list.len()
            ),
        ));
    }
    // Checked at the tick times (every `stride`-th tick for long runs) and at the end.
    let ticks = run.ticks();
    let stride = ticks.div_ceil(INPUT_SAMPLES).max(1);
    let mut formulas = Vec::with_capacity(p);
    for s in list {
        let f = Formula::parse(s.get_ref())
            .map_err(|e| src.error(s.span(), format!("input formula {e}")))?;
        for k in (0..=ticks).step_by(stride as usize).chain([ticks]) {
            let t = k as f64 * run.dt;
            let u = f.eval(t);
            if !u.is_finite() {
                return Err(src.error(
                    s.span(),
                    format!("input formula \"{}\" is {u} at t = {} s: u(t) must be finite over the whole run", f.source(), check::tidy(t)),
                ));
            }
        }
        formulas.push(f);
    }
    Ok(formulas)
}
