//! The claims of Sec. 4.2.3's illustrative example (Fig. 4.4) on a `[virtual_structure]` run:
//! each agent one instantiation with its own Γ_Gi, K_G = k I, K_S = D_S = 0, so that
//! r̃̈_Fx + Γ_Gi r̃̇_Fx + k r̃_Fx = 0 from r̃_Fx(0) = r̃₀, at rest. Γ_Gi ≥ 2√k — critical damping
//! and above — is what the text's "sufficiently large" is taken to mean (the project's reading:
//! below it the response oscillates, and a larger Γ_Gi first speeds it up).

use rundata::{Claim, Sample};
use scenario::{ClaimCheck, ClaimId};

use super::VirtualStructure;

/// A response has reached its goal once |r̃_Fx| stays within this fraction of |r̃₀| (the
/// project's choice).
pub const SETTLED_FRACTION: f64 = 0.02;

/// One agent's response, measured.
#[derive(Debug, Clone, PartialEq)]
struct Response {
    gamma: f64,
    /// Largest excursion past the goal, as a fraction of |r̃₀|.
    overshoot: f64,
    /// Sign changes of r̃_Fx.
    crossings: usize,
    /// From when on |r̃_Fx| ≤ [`SETTLED_FRACTION`]·|r̃₀| (none: not within the run).
    settle_s: Option<f64>,
    /// When |r̃_Fx| first fell to half |r̃₀|.
    half_s: Option<f64>,
    /// |r̃_Fx| at the end over |r̃₀|.
    remaining: f64,
}

fn responses(law: &VirtualStructure, samples: &[Sample]) -> Vec<Response> {
    let mut out = Vec::new();
    for (i, gamma) in law.goal_damping().enumerate() {
        let mut series: Vec<(f64, f64)> = samples
            .iter()
            .filter(|s| s.agent.index() == i)
            .filter_map(|s| s.xi.first().map(|x| (s.time, *x)))
            .collect();
        series.sort_by(|a, b| a.0.total_cmp(&b.0));
        let r0 = law.initial_error(i);
        let scale = r0.abs().max(f64::MIN_POSITIVE);
        let relative: Vec<(f64, f64)> = series.iter().map(|(t, x)| (*t, x / r0)).collect();
        let last_outside = relative
            .iter()
            .rposition(|(_, x)| x.abs() > SETTLED_FRACTION);
        out.push(Response {
            gamma,
            overshoot: relative.iter().map(|(_, x)| -x).fold(0.0, f64::max),
            crossings: relative
                .windows(2)
                .filter(|w| (w[0].1 > 0.0) != (w[1].1 > 0.0))
                .count(),
            settle_s: match last_outside {
                None => relative.first().map(|p| p.0),
                Some(k) => relative.get(k + 1).map(|p| p.0),
            },
            half_s: relative.iter().find(|(_, x)| x.abs() <= 0.5).map(|p| p.0),
            remaining: series.last().map_or(f64::NAN, |p| p.1.abs() / scale),
        });
    }
    out.sort_by(|a, b| a.gamma.total_cmp(&b.gamma));
    out
}

/// Checks the Fig. 4.4 claims `checks` on a `[virtual_structure]` run.
pub(crate) fn evaluate(
    law: &VirtualStructure,
    checks: &[ClaimCheck],
    samples: &[Sample],
) -> Vec<Claim> {
    let all = responses(law, samples);
    let critical = 2.0 * law.goal_stiffness.get().sqrt();
    let large: Vec<&Response> = all.iter().filter(|r| r.gamma >= critical).collect();
    let time = |t: Option<f64>| t.unwrap_or(f64::INFINITY);
    let per_gamma = |what: &str, f: &dyn Fn(&Response) -> f64| -> Vec<(String, f64)> {
        all.iter()
            .map(|r| (format!("Γ_G = {}: {what}", r.gamma), f(r)))
            .collect()
    };
    checks
        .iter()
        .map(|check| {
            let id = check.id;
            let (holds, statement, numbers) = match id {
                ClaimId::Fig44LargerGammaSlower => {
                    // Later settling; of two that do not settle in the run, the one with more
                    // of r̃(0) left at the end.
                    let later = |a: &Response, b: &Response| match (a.settle_s, b.settle_s) {
                        (None, None) => b.remaining > a.remaining,
                        _ => time(b.settle_s) > time(a.settle_s),
                    };
                    let slower = large.len() >= 2 && large.windows(2).all(|w| later(w[0], w[1]));
                    let mut numbers = per_gamma(
                        &format!("settled within {} % at (s; NaN: not in the run)", 100.0 * SETTLED_FRACTION),
                        &|r| r.settle_s.unwrap_or(f64::NAN),
                    );
                    numbers.extend(per_gamma("|r̃| down to half at (s)", &|r| {
                        r.half_s.unwrap_or(f64::NAN)
                    }));
                    (
                        slower,
                        format!("{}: \"the dynamics of the i th coordination vector instantiation evolve more slowly as the elements of Γ_Gi are increased to be sufficiently large. That is, it takes longer time ... to achieve its desired states\" — for Γ_Gi ≥ 2√K_G = {critical} (\"sufficiently large\": the project's reading), |r̃_Fx| settles within {} % of r̃_Fx(0) later for every larger Γ_Gi (of two that do not settle in the run, the larger Γ_Gi has more of r̃_Fx(0) left)", id.passage(), 100.0 * SETTLED_FRACTION),
                        numbers,
                    )
                }
                ClaimId::Fig44LargerGammaLessOscillatory => {
                    let shrinking = all.windows(2).all(|w| {
                        w[1].overshoot <= w[0].overshoot
                            && (w[0].overshoot == 0.0 || w[1].overshoot < w[0].overshoot)
                            && w[1].crossings <= w[0].crossings
                    });
                    let none_when_large = large.iter().all(|r| r.crossings == 0);
                    let mut numbers =
                        per_gamma("overshoot past the goal, fraction of r̃(0)", &|r| r.overshoot);
                    numbers.extend(per_gamma("sign changes of r̃", &|r| r.crossings as f64));
                    (
                        shrinking && none_when_large,
                        format!("{}: a larger Γ_Gi gives a less oscillatory response (the curves of Fig. 4.4) — the overshoot past r̃ = 0 and the number of sign changes of r̃_Fx shrink as Γ_Gi grows, and vanish for Γ_Gi ≥ 2√K_G = {critical}", id.passage()),
                        numbers,
                    )
                }
                ClaimId::Fig44LargeGammaStops => {
                    let growing = large.windows(2).all(|w| w[1].remaining > w[0].remaining);
                    let largest = all.last().map_or(f64::NAN, |r| r.remaining);
                    (
                        growing && largest > 0.5,
                        format!("{}: \"When Γ_Gi → ∞, the coordination vector instantiation will stop evolving\" — at the end of the run the fraction of r̃_Fx(0) left grows with Γ_Gi ≥ 2√K_G, and for the largest Γ_Gi more than half is left", id.passage()),
                        per_gamma("|r̃(end)| / |r̃(0)|", &|r| r.remaining),
                    )
                }
                _ => (false, format!("{}: not a claim about instantiations", id.passage()), Vec::new()),
            };
            let mut claim = Claim::new(id.key(), statement, holds, None, None);
            for (name, value) in &numbers {
                claim = claim.with_numbers([(name.as_str(), *value)]);
            }
            claim.expecting(Some(check.held))
        })
        .collect()
}
