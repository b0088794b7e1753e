//! `[double_integrator]`: double-integrator consensus (`crate::double_integrator_model`).

use super::consensus::rows;
use crate::double_integrator_model::DoubleIntegrator;
use crate::error::{ScenarioError, Source};
use crate::raw::{RawDoubleIntegrator, S};

/// The number of agents `initial` implies, for a scenario without `[topology]`.
pub(crate) fn agents_hint(raw: &S<RawDoubleIntegrator>) -> Option<usize> {
    raw.get_ref().initial.as_ref().map(|i| i.get_ref().len())
}

/// Resolves `[double_integrator]` for `n` agents.
pub(crate) fn resolve(
    raw: &S<RawDoubleIntegrator>,
    n: usize,
    src: &Source,
) -> Result<DoubleIntegrator, ScenarioError> {
    let d = raw.get_ref();
    let Some(initial_raw) = &d.initial else {
        return Err(src.error(
            raw.span(),
            "missing key `initial` in [double_integrator]: give ξ_i(0) for every agent, e.g. initial = [0.0, 1.0, 2.0]",
        ));
    };
    let initial = rows(initial_raw, n, "initial", src)?;
    let p = initial[0].len();
    let initial_rates = match &d.initial_rates {
        None => vec![vec![0.0; p]; n],
        Some(v) => {
            let rates = rows(v, n, "initial_rates", src)?;
            if rates[0].len() != p {
                return Err(src.error(
                    v.span(),
                    format!(
                        "initial_rates rows have {} component(s) but initial rows have {p}: ζ_i(0) has the dimension of ξ_i(0)",
                        rates[0].len()
                    ),
                ));
            }
            rates
        }
    };
    Ok(DoubleIntegrator {
        gamma: d.gamma.as_ref().map_or(1.0, |g| g.get_ref().get()),
        initial,
        initial_rates,
    })
}
