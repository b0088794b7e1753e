//! The constrained CLF of Theorem 5.2.2 and the positive-definite `W` of Lemma 5.2.2 (5.14).

use super::error::{ClfState, TransformedInputs};
use super::model::{ClfGains, ReferenceMargins, VelocityLimits};
use crate::trajectory::ReferenceSample;
use nalgebra::RowVector3;

/// `P(x) = √(xᵀx + 1) − 1` of Lemma 5.2.1: positive definite, radially unbounded, with
/// `‖∂P/∂x‖ ≤ 1`.
///
/// ```
/// use control::uav::p_function;
/// assert_eq!(p_function(&[0.0, 0.0]), 0.0);
/// assert!((p_function(&[3.0, 0.0, 0.0]) - (10f64.sqrt() - 1.0)).abs() < 1e-15);
/// ```
pub fn p_function(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() + 1.0).sqrt() - 1.0
}

/// The CLF of Theorem 5.2.2 (and `V₀` of (5.55)):
/// `V = P(x̄₀) + k₁ P([x₁, x₂]) = √(x̄₀² + 1) + k₁ √(x₁² + x₂² + 1) − (1 + k₁)`.
pub fn clf_value(chi: &ClfState, k1: f64) -> f64 {
    p_function(&[chi.xbar0]) + k1 * p_function(&[chi.x1, chi.x2])
}

/// `∂V/∂x = [x̄₀/π₂, k₁ x₁/π₁, k₁ x₂/π₁]` (proof of Lemma 5.2.4); every entry is bounded by 1
/// (times k₁).
pub fn clf_gradient(chi: &ClfState, k1: f64) -> RowVector3<f64> {
    let (pi1, pi2) = (chi.pi1(), chi.pi2());
    RowVector3::new(chi.xbar0 / pi2, k1 * chi.x1 / pi1, k1 * chi.x2 / pi1)
}

/// `V̇ = ∂V/∂x (f₁ + g₁ u)` along (5.11) under transformed inputs `u`.
pub fn clf_rate(
    chi: &ClfState,
    gains: &ClfGains,
    reference: &ReferenceSample,
    u: TransformedInputs,
) -> f64 {
    (clf_gradient(chi, gains.k1) * chi.derivative(gains.m, reference, u))[0]
}

/// `W(x)` of Lemma 5.2.2 (5.14):
///
/// ```text
/// W = γ₀ (x̄₀/π₂)² + γ₁ k₁ (v_min + ε_v) (x₁/π₁) sin(x₁/(m π₁))
///   + γ₂ (k₁ − ½) (x₂/π₁)² [(v_min + ε_v) cos(x₁/(m π₁)) − v_min].
/// ```
///
/// Positive definite when `k₁ > ½`, `γᵢ > 0` and `m > 2/cos⁻¹(v_min/(v_min + ε_v))`
/// (see [`w_is_positive_definite`]). `ε_v` is the lower speed margin (`ε_v1` in Sec. 5.3).
pub fn w_function(
    chi: &ClfState,
    gains: &ClfGains,
    limits: &VelocityLimits,
    margins: &ReferenceMargins,
) -> f64 {
    let (pi1, pi2) = (chi.pi1(), chi.pi2());
    let v_low = limits.v_min + margins.eps_v_low;
    let angle = chi.x1 / (gains.m * pi1);
    gains.gamma0 * (chi.xbar0 / pi2).powi(2)
        + gains.gamma1 * gains.k1 * v_low * (chi.x1 / pi1) * angle.sin()
        + gains.gamma2
            * (gains.k1 - 0.5)
            * (chi.x2 / pi1).powi(2)
            * (v_low * angle.cos() - limits.v_min)
}

/// The sufficient conditions of Lemma 5.2.2 for `W` to be positive definite:
/// `k₁ > ½`, `γᵢ > 0` and `m > 2/cos⁻¹(v_min/(v_min + ε_v))`.
///
/// ```
/// use control::uav::{w_is_positive_definite, UavParams};
/// let p = UavParams::table_5_1();
/// // Table 5.1's m = 1 is below 2/acos(8/9.5) ≈ 3.51.
/// assert!(!w_is_positive_definite(&p.clf, &p.limits, &p.margins));
/// ```
pub fn w_is_positive_definite(
    gains: &ClfGains,
    limits: &VelocityLimits,
    margins: &ReferenceMargins,
) -> bool {
    let v_low = limits.v_min + margins.eps_v_low;
    gains.k1 > 0.5
        && gains.gamma0 > 0.0
        && gains.gamma1 > 0.0
        && gains.gamma2 > 0.0
        && gains.m > 2.0 / (limits.v_min / v_low).acos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uav::model::UavParams;
    use proptest::prelude::*;

    #[test]
    fn clf_by_hand() {
        // x̄₀ = 1, x₁ = 2, x₂ = 2, k₁ = 2: V = √2 + 2·3 − 3 = √2 + 3.
        let chi = ClfState {
            xbar0: 1.0,
            x1: 2.0,
            x2: 2.0,
        };
        assert!((clf_value(&chi, 2.0) - (2f64.sqrt() + 3.0)).abs() < 1e-12);
        let g = clf_gradient(&chi, 2.0);
        assert!((g[0] - 1.0 / 2f64.sqrt()).abs() < 1e-12);
        assert!((g[1] - 4.0 / 3.0).abs() < 1e-12 && (g[2] - 4.0 / 3.0).abs() < 1e-12);
        assert_eq!(clf_value(&ClfState::default(), 2.0), 0.0);
    }

    #[test]
    fn w_by_hand() {
        // x̄₀ = 1, x₁ = 0, x₂ = 0: only the first term, γ₀/2.
        let p = UavParams::table_5_1();
        let chi = ClfState {
            xbar0: 1.0,
            x1: 0.0,
            x2: 0.0,
        };
        assert!((w_function(&chi, &p.clf, &p.limits, &p.margins) - 0.25).abs() < 1e-12);
        // x₂ = 1 only: γ₂ (k₁ − ½) (1/2) [(9.5) − 8] = 0.5 · 1.5 · 0.5 · 1.5.
        let chi = ClfState {
            xbar0: 0.0,
            x1: 0.0,
            x2: 1.0,
        };
        assert!((w_function(&chi, &p.clf, &p.limits, &p.margins) - 0.5625).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn w_is_positive_away_from_the_origin_when_lemma_5_2_2_holds(
            a in -1e3..1e3f64, b in -1e3..1e3f64, c in -1e3..1e3f64,
        ) {
            let mut p = UavParams::table_5_1();
            p.clf.m = 3.6; // > 2/acos(8/9.5) ≈ 3.51
            prop_assume!(a.abs() + b.abs() + c.abs() > 1e-6);
            prop_assert!(w_is_positive_definite(&p.clf, &p.limits, &p.margins));
            let chi = ClfState { xbar0: a, x1: b, x2: c };
            prop_assert!(w_function(&chi, &p.clf, &p.limits, &p.margins) > 0.0);
        }

        #[test]
        fn clf_gradient_matches_finite_differences(a in -50.0..50.0f64, b in -50.0..50.0f64, c in -50.0..50.0f64) {
            let k1 = 2.0;
            let chi = ClfState { xbar0: a, x1: b, x2: c };
            let g = clf_gradient(&chi, k1);
            let h = 1e-6;
            let d = |i: usize| {
                let mut p = chi.to_vector();
                let mut q = chi.to_vector();
                p[i] += h;
                q[i] -= h;
                let s = |v: nalgebra::Vector3<f64>| clf_value(&ClfState { xbar0: v[0], x1: v[1], x2: v[2] }, k1);
                (s(p) - s(q)) / (2.0 * h)
            };
            for i in 0..3 {
                prop_assert!((g[i] - d(i)).abs() < 1e-6);
            }
            prop_assert!(g[0].abs() < 1.0 && g[1].abs() < k1 && g[2].abs() < k1);
        }
    }
}
