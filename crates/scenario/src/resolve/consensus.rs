//! `[consensus]`: the information-only agents of chapter 3, (3.1), (3.3) and (3.7).

use super::check;
use crate::error::{ScenarioError, Source};
use crate::formula::Formula;
use crate::model::{Consensus, Run, Scheme};
use crate::raw::{RawConsensus, RawNumOrList, RawScheme, S};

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
        Some(v) => check::positive(src, v, "gamma", "the gain γ that multiplies C in (3.4)")?,
        None => 1.0,
    };
    let self_weight = match &c.self_weight {
        Some(v) if scheme == Scheme::Continuous => {
            return Err(src.error(
                v.span(),
                "`self_weight` is α_ii of the discrete scheme (3.1) and applies to scheme = \"discrete\" only",
            ));
        }
        Some(v) => check::positive(
            src,
            v,
            "self_weight",
            "the weight α_ii of an agent's own value in (3.1)",
        )?,
        None => 1.0,
    };
    let Some(initial_raw) = &c.initial else {
        return Err(src.error(
            raw.span(),
            "missing key `initial` in [consensus]: give ξ_i(0) for every agent, e.g. initial = [[0.1, 0.2], [0.3, 0.4]]",
        ));
    };
    let initial = initial(initial_raw, n, src)?;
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
    Ok(Consensus {
        scheme,
        gamma,
        self_weight,
        initial,
        input,
    })
}

/// `initial`: one row per agent, all of length p ≥ 1; or, for p = 1, one number per agent.
fn initial(
    v: &S<Vec<S<RawNumOrList>>>,
    n: usize,
    src: &Source,
) -> Result<Vec<Vec<f64>>, ScenarioError> {
    let entries = v.get_ref();
    if entries.len() != n {
        return Err(src.error(
            v.span(),
            format!(
                "initial has {} entries but the topology has {n} agents: give one row ξ_i(0) per agent",
                entries.len()
            ),
        ));
    }
    let scalars = matches!(entries[0].get_ref(), RawNumOrList::Num(_));
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n);
    for (i, e) in entries.iter().enumerate() {
        let key = format!("initial[{}]", i + 1);
        let row = match (e.get_ref(), scalars) {
            (RawNumOrList::Num(x), true) => {
                vec![check::finite(
                    src,
                    &S::new(e.span(), *x),
                    &key,
                    "the value ξ_i(0)",
                )?]
            }
            (RawNumOrList::List(list), false) => {
                if list.is_empty() {
                    return Err(src.error(
                        e.span(),
                        format!(
                            "{key} = [] is empty: expected ξ_{}(0) with at least one component",
                            i + 1
                        ),
                    ));
                }
                let mut row = Vec::with_capacity(list.len());
                for x in list {
                    row.push(check::finite(src, x, &key, "a component of ξ_i(0)")?);
                }
                if let Some(first) = rows.first()
                    && first.len() != row.len()
                {
                    return Err(src.error(
                            e.span(),
                            format!(
                                "initial row {} has {} component(s) but row 1 has {}: every ξ_i(0) has the same length p",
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
                    "initial mixes numbers and rows: write one row [ … ] per agent, or (for scalar states) one number per agent",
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
