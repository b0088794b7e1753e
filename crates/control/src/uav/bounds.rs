//! The sufficient gain conditions of Theorem 5.2.2 and Lemma 5.2.3: the bound on `m`
//! ((5.17)–(5.21)) and the bounds `κ_ω`, `κ_v` on the controller gains ((5.29)–(5.33)).
//!
//! The suprema `M₁ … M₅` are over open boxes; the text says they "can be found by
//! straightforward numerical techniques". They are estimated here on a grid that is dense near
//! `α → 0` (log-spaced) and that also follows the rays `β = cα`, where the quotients have
//! their interesting limits. (Along those rays `M₃` tends to
//! `[ϑ + (k₁ − ϑ)²/(4k₁(1 − γ₁))]/m`, which is larger than the `1/m` that the text obtains on
//! `β = 0` alone.) A grid estimate of a supremum can only be low, so use the bounds with a
//! margin; [`TheoreticalBounds::satisfying_params`] applies one.

use super::model::{ClfGains, SaturationGains, UavParams};
use std::f64::consts::SQRT_2;

/// The bounds of Theorem 5.2.2 and Lemma 5.2.3 for given limits, margins and CLF gains.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TheoreticalBounds {
    /// `d₁` (5.18).
    pub d1: f64,
    /// `M₀` (5.17).
    pub m0: f64,
    /// `M₁` (5.20), grid estimate.
    pub m1: f64,
    /// `M₂` (5.21), grid estimate.
    pub m2: f64,
    /// `d₂` (5.19).
    pub d2: f64,
    /// The lower bound on `m` of Theorem 5.2.2: `max{M₀, 1 + d₂/ε_ω}`.
    pub m_lower_bound: f64,
    /// `M₃` (5.29) at the gains' `m`, grid estimate.
    pub m3: f64,
    /// `M₄` (5.30) at the gains' `m`, grid estimate.
    pub m4: f64,
    /// `M₅` (5.31), grid estimate.
    pub m5: f64,
    /// `κ_ω` (5.32): Lemma 5.2.3 needs `η_ω > κ_ω` (infinite when `m ≤ 1`).
    pub kappa_omega: f64,
    /// `κ_v` (5.33): Lemma 5.2.3 needs `η_v > κ_v`.
    pub kappa_v: f64,
}

fn log_grid(low: f64, high: f64, n: usize) -> impl Iterator<Item = f64> {
    let (a, b) = (low.ln(), high.ln());
    (0..n).map(move |i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
}

fn lin_grid(low: f64, high: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| low + (high - low) * i as f64 / (n - 1) as f64)
}

/// Grid estimate of `sup f(α, β)` over `0 < |α| < a`, `|β| < b` (both signs of α; `β` on a
/// uniform grid and on the rays `β = cα`).
fn sup2(a: f64, b: f64, both_signs: bool, f: impl Fn(f64, f64) -> f64) -> f64 {
    let inner = 1.0 - 1e-9;
    let mut best = f64::NEG_INFINITY;
    for alpha_abs in log_grid(1e-7 * a, a * inner, 240) {
        for alpha in [alpha_abs, -alpha_abs]
            .into_iter()
            .take(if both_signs { 2 } else { 1 })
        {
            let uniform = lin_grid(-b * inner, b * inner, 161);
            let rays = lin_grid(-6.0, 6.0, 121)
                .map(move |c| c * alpha)
                .filter(move |beta| beta.abs() < b);
            for beta in uniform.chain(rays) {
                let v = f(alpha, beta);
                if v > best {
                    best = v;
                }
            }
        }
    }
    best
}

impl TheoreticalBounds {
    /// Evaluates (5.17)–(5.21) and (5.29)–(5.33) for the limits, margins and CLF gains in
    /// `params` (its controller gains are not used). Uses the symmetric margins of (5.5):
    /// `ε_v = eps_v_low`, `ε_ω = eps_omega_high`.
    ///
    /// ```
    /// use control::uav::{TheoreticalBounds, UavParams};
    /// let b = TheoreticalBounds::compute(&UavParams::table_5_1());
    /// // The text: "the value for m is much lower than the theoretical lower bound".
    /// assert!(b.m_lower_bound > 100.0);
    /// ```
    pub fn compute(params: &UavParams) -> Self {
        let l = &params.limits;
        let ClfGains {
            m,
            k1,
            gamma0,
            gamma1,
            gamma2,
        } = params.clf;
        let eps_v = params.margins.eps_v_low;
        let eps_w = params.margins.eps_omega_high;
        let v_low = l.v_min + eps_v;
        let vr_max = l.v_max - eps_v;
        let wr_max = l.omega_max - eps_w;
        let acos_ratio = (l.v_min / v_low).acos();
        let d1 = (k1 + 0.5) * (2.0 * l.v_max - eps_v)
            + gamma2 * (k1 - 0.5) * eps_v
            + k1 * (vr_max + gamma1 * v_low)
            + wr_max
            + vr_max
            + gamma0;
        let m0 = (2.0 / acos_ratio).max(1.0 + SQRT_2 * d1 / eps_w);
        let box0 = 1.0 / m0;
        let m1 = sup2(box0, box0, true, |a, b| {
            (((a - b).sin() + b.sin()) / a).abs()
        });
        let m2 = sup2(box0, box0, true, |a, b| {
            ((b.cos() - (a - b).cos()) / a).abs()
        });
        let d2 = vr_max * (SQRT_2 * (k1 - 0.5) * m2 / m0 + SQRT_2 * k1 * m1 / m0 + 1.0)
            + wr_max
            + gamma0;
        let m_lower_bound = m0.max(1.0 + d2 / eps_w);
        let m3_of = |theta: f64| {
            sup2(1.0, 1.0, true, |a, b| {
                let rho1 = (k1 * b + a / (a * a + 1.0).sqrt() * theta) * ((a - b) / m).sin()
                    + k1 * gamma1 * b * (b / m).sin();
                (a * a + 1.0) * rho1 / (a * a)
            })
        };
        // ρ₁ is affine in ϑ ∈ (0, 1], so its supremum is at an end.
        let m3 = m3_of(1e-12).max(m3_of(1.0)).max(0.0);
        let m4 = sup2(1.0, 1.0, false, |a, b| {
            let rho2 = a.abs() / (a * a + 1.0).sqrt() * wr_max
                + (k1 - 0.5) * (l.v_min - v_low * ((a - b) / m).cos())
                + gamma2 * (k1 - 0.5) * (v_low * (b / m).cos() - l.v_min);
            (a * a + 1.0) * rho2 / (a * a)
        })
        .max(0.0);
        let m5 = log_grid(1e-7, 1.0 - 1e-9, 4000)
            .map(|a| {
                let rho3 = a / (a * a + 1.0).sqrt() * wr_max + (k1 - 0.5) * (gamma2 - 1.0) * eps_v;
                (a * a + 1.0) * rho3 / (a * a)
            })
            .fold(0.0, f64::max);
        let d3 = m3 * vr_max + gamma0 + 0.5 * wr_max;
        let d4 = m3 * vr_max + gamma0 + m4.max(m5);
        let kappa_omega = if m > 1.0 {
            (2.0 * l.omega_max - eps_w)
                .max(d3 / (m - 1.0))
                .max(d4 / (m - 1.0))
        } else {
            f64::INFINITY
        };
        let kappa_v = wr_max / (2.0 * k1 - 1.0) + gamma2 * eps_v;
        Self {
            d1,
            m0,
            m1,
            m2,
            d2,
            m_lower_bound,
            m3,
            m4,
            m5,
            kappa_omega,
            kappa_v,
        }
    }

    /// `params` with `m` raised to `margin × m_lower_bound` and the controller gains set to
    /// `margin × κ` (recomputing `κ_ω` at the new `m`): gains for which Theorem 5.2.2 and
    /// Lemma 5.2.3 apply. `margin` must exceed 1.
    pub fn satisfying_params(params: &UavParams, margin: f64) -> (UavParams, TheoreticalBounds) {
        let mut p = *params;
        p.clf.m = margin * Self::compute(params).m_lower_bound;
        let bounds = Self::compute(&p);
        p.gains = SaturationGains {
            eta_omega: margin * bounds.kappa_omega,
            eta_v: margin * bounds.kappa_v,
        };
        (p, bounds)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_parts_by_hand() {
        let b = TheoreticalBounds::compute(&UavParams::table_5_1());
        // d₁ = 2.5·24.5 + 0.5·1.5·1.5 + 2(11.5 + 0.5·9.5) + 0.471 + 11.5 + 0.5 = 107.346
        assert!((b.d1 - 107.346).abs() < 1e-9, "{}", b.d1);
        assert!((b.m0 - (1.0 + SQRT_2 * 107.346 / 0.2)).abs() < 1e-9);
        // κ_v = 0.471/3 + 0.5·1.5
        assert!((b.kappa_v - (0.471 / 3.0 + 0.75)).abs() < 1e-12);
        // m = 1 leaves κ_ω undefined.
        assert!(b.kappa_omega.is_infinite());
    }

    #[test]
    fn suprema_have_their_analytic_limits() {
        // M₁ → sup cos β ≈ 1 and M₂ → sup |sin β| ≈ 1/M₀ for tiny boxes 1/M₀.
        let b = TheoreticalBounds::compute(&UavParams::table_5_1());
        assert!((b.m1 - 1.0).abs() < 2.0 / b.m0, "{}", b.m1);
        assert!(b.m2 < 2.0 / b.m0, "{}", b.m2);
        // With a large m, along β = cα as α → 0 the quotient of (5.29) tends to
        // [ϑ + (k₁ − ϑ)²/(4k₁(1 − γ₁))]/m = 1.25/m (ϑ = 1), above the text's 1/m; and at
        // α → 1, β = 0.646 it is ≈ 2[−β² + (2 − 1/√2)β + 1/√2]/m ≈ 2.25/m.
        let (p, bounds) = TheoreticalBounds::satisfying_params(&UavParams::table_5_1(), 1.05);
        let scaled = bounds.m3 * p.clf.m;
        println!(
            "Table 5.1 limits: m ≥ {:.1}; at m = {:.1}: κ_ω = {:.3}, κ_v = {:.3}, M₃ = {:.2e}, M₄ = {:.3}, M₅ = {:.3}",
            bounds.m_lower_bound,
            p.clf.m,
            bounds.kappa_omega,
            bounds.kappa_v,
            bounds.m3,
            bounds.m4,
            bounds.m5
        );
        assert!(scaled > 2.2 && scaled < 2.4, "{scaled}");
        assert!(p.gains.eta_omega > bounds.kappa_omega && p.gains.eta_v > bounds.kappa_v);
    }
}
