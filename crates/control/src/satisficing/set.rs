//! The satisficing set (4.21) of an affine system (4.20) at one state, its parameterisation
//! (4.22)–(4.24), the robust satisficing set `S_R`, and the selection (4.25)/(4.31).

use super::{ControlWeight, SatisficingError};
use nalgebra::{RowSVector, SMatrix, SVector};

/// The data of Sec. 4.3.1 at one state `x` of `ẋ = f(x) + g(x) u` (4.20): the CLF gradient
/// `∂V/∂x`, the drift `f`, the input matrix `g`, the state cost `l(x) ≥ 0` and the weight `R`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SatisficingPoint<const N: usize, const M: usize> {
    /// `∂V/∂x` (a row).
    pub dv_dx: RowSVector<f64, N>,
    /// `f(x)`.
    pub f: SVector<f64, N>,
    /// `g(x)`.
    pub g: SMatrix<f64, N, M>,
    /// `l(x) ≥ 0`.
    pub l: f64,
    /// `R(x) = R(x)ᵀ > 0`.
    pub weight: ControlWeight<M>,
}

/// A robustly satisficing selection (4.31): `b = b̲ + κ` and
/// `ν = −c · R^{-1/2} gᵀ ∂Vᵀ / ‖R^{-1/2} gᵀ ∂Vᵀ‖` with `0 ≤ c < 1`, so that `‖ν‖ < 1` and
/// `∂V/∂x g R^{-1/2} ν ≤ 0` (ν = 0 where `∂V/∂x g = 0`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobustSelection {
    /// `κ > 0`: how far above the lower bound `b̲` (4.22) the selection `b` is.
    pub kappa: f64,
    /// `c ∈ [0, 1)`: the length of `ν`.
    pub nu_fraction: f64,
}

impl<const N: usize, const M: usize> SatisficingPoint<N, M> {
    /// `∂V/∂x f` (the drift's contribution to `V̇`).
    pub fn drift_rate(&self) -> f64 {
        (self.dv_dx * self.f)[0]
    }

    /// `∂V/∂x g` (a row of length `m`).
    pub fn input_gain(&self) -> RowSVector<f64, M> {
        self.dv_dx * self.g
    }

    /// `∂V/∂x g R⁻¹ gᵀ (∂V/∂x)ᵀ ≥ 0`.
    pub fn control_authority(&self) -> f64 {
        let lg = self.input_gain();
        (lg * self.weight.inv() * lg.transpose())[0]
    }

    /// Whether `x` is the equilibrium of the CLF (`∂V/∂x = 0`), where every satisficing control
    /// is `k(0) = 0`.
    pub fn is_equilibrium(&self) -> bool {
        self.dv_dx.iter().all(|v| *v == 0.0)
    }

    /// The lower bound `b̲(x)` of (4.22): `l/(−∂V/∂x f)` where `∂V/∂x g = 0`, otherwise
    /// `(2 ∂V/∂x f + 2√((∂V/∂x f)² + l ∂V/∂x gR⁻¹gᵀ∂V/∂xᵀ)) / (∂V/∂x gR⁻¹gᵀ∂V/∂xᵀ)`.
    ///
    /// For `∂V/∂x f < 0` the algebraically equal form `2l/(√(a² + lc) − a)` is used (no
    /// cancellation, and it is the first case at `c = 0`). Errors where `V` is not a CLF at
    /// `x` (`∂V/∂x g = 0` and `∂V/∂x f ≥ 0` away from the equilibrium).
    ///
    /// ```
    /// use control::satisficing::{ControlWeight, SatisficingPoint};
    /// use nalgebra::{Matrix1, RowVector1, Vector1};
    /// // ẋ = u, V = x²/2 at x = 2: ∂V/∂x = 2, f = 0, g = 1, l = 4, R = 1 ⇒ b̲ = 2√(4·4)/4 = 2.
    /// let p = SatisficingPoint { dv_dx: RowVector1::new(2.0), f: Vector1::new(0.0), g: Matrix1::new(1.0), l: 4.0, weight: ControlWeight::identity() };
    /// assert!((p.b_lower().unwrap() - 2.0).abs() < 1e-12);
    /// ```
    pub fn b_lower(&self) -> Result<f64, SatisficingError> {
        let a = self.drift_rate();
        let c = self.control_authority();
        let l = self.l;
        if !(a.is_finite() && c.is_finite() && l.is_finite()) {
            return Err(SatisficingError::NonFinite {
                what: "∂V/∂x f, ∂V/∂x g or l",
            });
        }
        if l < 0.0 {
            return Err(SatisficingError::NegativeStateCost { l });
        }
        if a < 0.0 {
            Ok(2.0 * l / ((a * a + l * c).sqrt() - a))
        } else if c > 0.0 {
            Ok((2.0 * a + 2.0 * (a * a + l * c).sqrt()) / c)
        } else if self.is_equilibrium() {
            Ok(0.0)
        } else {
            Err(SatisficingError::NotAClf { drift_rate: a })
        }
    }

    /// `α₁(x, b) = ½ b R⁻¹ gᵀ (∂V/∂x)ᵀ` (4.23).
    pub fn alpha1(&self, b: f64) -> SVector<f64, M> {
        self.weight.inv() * self.input_gain().transpose() * (0.5 * b)
    }

    /// The scalar under the root of (4.24): `¼ b² ∂V/∂x gR⁻¹gᵀ∂V/∂xᵀ − l − b ∂V/∂x f`, which
    /// is positive exactly when `b > b̲`.
    pub fn alpha2_radicand(&self, b: f64) -> f64 {
        0.25 * b * b * self.control_authority() - self.l - b * self.drift_rate()
    }

    /// `α₂(x, b) = R^{-1/2} √(¼ b² ∂V/∂x gR⁻¹gᵀ∂V/∂xᵀ − l − b ∂V/∂x f)` (4.24); errors when
    /// `b < b̲` (the root is imaginary).
    pub fn alpha2(&self, b: f64) -> Result<SMatrix<f64, M, M>, SatisficingError> {
        let radicand = self.alpha2_radicand(b);
        if radicand < 0.0 {
            return Err(SatisficingError::BBelowLowerBound {
                b,
                b_lower: self.b_lower().unwrap_or(f64::NAN),
            });
        }
        Ok(self.weight.inv_sqrt() * radicand.sqrt())
    }

    /// The control `−α₁(x, b) + α₂(x, b) ν` of (4.25)/(4.31) (`0` at the equilibrium).
    pub fn select(
        &self,
        b: f64,
        nu: &SVector<f64, M>,
    ) -> Result<SVector<f64, M>, SatisficingError> {
        if self.is_equilibrium() {
            return Ok(SVector::zeros());
        }
        Ok(-self.alpha1(b) + self.alpha2(b)? * nu)
    }

    /// The robust direction `−c R^{-1/2} gᵀ∂Vᵀ/‖R^{-1/2} gᵀ∂Vᵀ‖` (0 where `∂V/∂x g = 0`).
    pub fn robust_nu(&self, nu_fraction: f64) -> SVector<f64, M> {
        let direction = self.weight.inv_sqrt() * self.input_gain().transpose();
        let norm = direction.norm();
        if norm > 0.0 {
            direction * (-nu_fraction / norm)
        } else {
            SVector::zeros()
        }
    }

    /// Selectability `p_s(u, x) = −∂V/∂x (f + g u)`.
    pub fn selectability(&self, u: &SVector<f64, M>) -> f64 {
        -(self.dv_dx * (self.f + self.g * u))[0]
    }

    /// Rejectability `p_r(u, x) = l + uᵀ R u`.
    pub fn rejectability(&self, u: &SVector<f64, M>) -> f64 {
        self.l + (u.transpose() * self.weight.matrix() * u)[0]
    }

    /// Whether `u ∈ S_b(x)` (4.21): `p_s(u, x) > p_r(u, x)/b`.
    pub fn in_satisficing_set_b(&self, u: &SVector<f64, M>, b: f64) -> bool {
        b > 0.0 && self.selectability(u) > self.rejectability(u) / b
    }

    /// Whether `u ∈ S(x)`, the union of `S_b` over `b > b̲`. Since `S_b` grows with `b`, this
    /// is `p_s(u, x) > 0`: every control that makes `V` decrease. At the equilibrium only `0`.
    pub fn in_satisficing_set(&self, u: &SVector<f64, M>) -> bool {
        if self.is_equilibrium() {
            return u.iter().all(|v| *v == 0.0);
        }
        self.selectability(u) > 0.0
    }

    /// A witness `(b, ν)` that `u ∈ S_R(x)`: `b > b̲`, `‖ν‖ < 1`, `∂V/∂x g R^{-1/2} ν ≤ 0` and
    /// `u = −α₁(x, b) + α₂(x, b) ν`; `None` when `u ∉ S_R(x)`.
    ///
    /// With `c = ∂V/∂x gR⁻¹gᵀ∂V/∂xᵀ > 0`, the robustness condition is `b ≤ b* = −2 ∂V/∂x g u / c`
    /// and `‖ν(b)‖ < 1` is `u ∈ S_b`, which only gets easier as `b` grows; so `u ∈ S_R` exactly
    /// when `b* > b̲` and `u ∈ S_{b*}`. With `c = 0` the robustness condition is void and
    /// `S_R = S`.
    pub fn robust_witness(&self, u: &SVector<f64, M>) -> Option<(f64, SVector<f64, M>)> {
        if self.is_equilibrium() {
            return u.iter().all(|v| *v == 0.0).then(|| (0.0, SVector::zeros()));
        }
        let b_lower = self.b_lower().ok()?;
        let c = self.control_authority();
        let b = if c > 0.0 {
            let b_star = -2.0 * (self.input_gain() * u)[0] / c;
            if b_star <= b_lower || !self.in_satisficing_set_b(u, b_star) {
                return None;
            }
            b_star
        } else {
            let ps = self.selectability(u);
            if ps <= 0.0 {
                return None;
            }
            b_lower.max(self.rejectability(u) / ps) * 2.0 + 1.0
        };
        let s = self.alpha2_radicand(b).sqrt();
        let nu = self.weight.sqrt() * (u + self.alpha1(b)) / s;
        Some((b, nu))
    }

    /// Whether `u ∈ S_R(x)`, the robust satisficing set of Sec. 4.3.1.
    pub fn in_robust_satisficing_set(&self, u: &SVector<f64, M>) -> bool {
        self.robust_witness(u).is_some()
    }
}

impl RobustSelection {
    /// The robustly satisficing control (4.31) at `point`: `−α₁(x, b) + α₂(x, b) ν` with
    /// `b = b̲ + κ` and the robust `ν` (0 at the equilibrium).
    ///
    /// ```
    /// use control::satisficing::{ControlWeight, RobustSelection, SatisficingPoint};
    /// use nalgebra::{Matrix2, RowVector2, Vector2};
    /// let p = SatisficingPoint {
    ///     dv_dx: RowVector2::new(0.3, -0.4), f: Vector2::zeros(), g: Matrix2::identity(),
    ///     l: 0.125f64.powi(2), weight: ControlWeight::identity(),
    /// };
    /// let u = RobustSelection { kappa: 0.5, nu_fraction: 0.5 }.control(&p).unwrap();
    /// assert!(p.in_robust_satisficing_set(&u));
    /// ```
    pub fn control<const N: usize, const M: usize>(
        &self,
        point: &SatisficingPoint<N, M>,
    ) -> Result<SVector<f64, M>, SatisficingError> {
        if !(self.kappa > 0.0 && (0.0..1.0).contains(&self.nu_fraction)) {
            return Err(SatisficingError::BadSelection {
                kappa: self.kappa,
                nu_fraction: self.nu_fraction,
            });
        }
        if point.is_equilibrium() {
            return Ok(SVector::zeros());
        }
        let b = point.b_lower()? + self.kappa;
        point.select(b, &point.robust_nu(self.nu_fraction))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix2x3, Matrix3, RowVector2, RowVector3, Vector2, Vector3};
    use proptest::prelude::*;

    fn planar(e: Vector2<f64>, l: f64) -> SatisficingPoint<2, 2> {
        SatisficingPoint {
            dv_dx: e.transpose(),
            f: Vector2::zeros(),
            g: Matrix2::identity(),
            l,
            weight: ControlWeight::identity(),
        }
    }

    #[test]
    fn single_integrator_by_hand() {
        // Sec. 4.3.3: f = 0, g = I, R = I, V = ½‖e‖², l = V². With e = (0.3, 0.4): ‖e‖ = 0.5,
        // V = 0.125, c = ‖e‖² = 0.25, b̲ = 2√(l c)/c = 2 V/‖e‖ = 0.5 = ‖e‖.
        let e = Vector2::new(0.3, 0.4);
        let p = planar(e, 0.125f64.powi(2));
        assert!((p.b_lower().unwrap() - 0.5).abs() < 1e-12);
        // b = 1: α₁ = ½ e, α₂ = √(¼·0.25 − 0.015625) I = √0.046875 I.
        assert!((p.alpha1(1.0) - e * 0.5).norm() < 1e-12);
        assert!((p.alpha2(1.0).unwrap()[(0, 0)] - 0.046875f64.sqrt()).abs() < 1e-12);
        // ν = −0.5 e/‖e‖ ⇒ u = −½e − 0.5 √0.046875 e/0.5.
        let u = p.select(1.0, &p.robust_nu(0.5)).unwrap();
        let expected = -e * 0.5 - e * (0.046875f64.sqrt());
        assert!((u - expected).norm() < 1e-12);
        assert!(p.alpha2(0.4).is_err());
    }

    #[test]
    fn lower_bound_with_drift_and_the_degenerate_case() {
        // ∂V/∂x g = 0 and ∂V/∂x f = −2, l = 3: b̲ = 3/2 (first case of (4.22)).
        let p = SatisficingPoint::<2, 1> {
            dv_dx: RowVector2::new(1.0, 0.0),
            f: Vector2::new(-2.0, 5.0),
            g: nalgebra::Matrix2x1::new(0.0, 1.0),
            l: 3.0,
            weight: ControlWeight::identity(),
        };
        assert!((p.b_lower().unwrap() - 1.5).abs() < 1e-12);
        // Same but the drift pushes V up: not a CLF at this x.
        let q = SatisficingPoint {
            f: Vector2::new(2.0, 0.0),
            ..p
        };
        assert!(matches!(q.b_lower(), Err(SatisficingError::NotAClf { .. })));
        // Second case, a > 0: ∂V f = 1, c = 4 (g = (0, 2)ᵀ... via dv = (1, 1)), l = 2.
        let r = SatisficingPoint::<2, 1> {
            dv_dx: RowVector2::new(1.0, 1.0),
            f: Vector2::new(1.0, 0.0),
            g: nalgebra::Matrix2x1::new(0.0, 2.0),
            l: 2.0,
            weight: ControlWeight::identity(),
        };
        let expected = (2.0 + 2.0 * (1.0f64 + 8.0).sqrt()) / 4.0;
        assert!((r.b_lower().unwrap() - expected).abs() < 1e-12);
        // And the stable form agrees with the text's form for a < 0.
        let s = SatisficingPoint {
            f: Vector2::new(-1.0, 0.0),
            ..r
        };
        let text = (-2.0 + 2.0 * (1.0f64 + 8.0).sqrt()) / 4.0;
        assert!((s.b_lower().unwrap() - text).abs() < 1e-12);
    }

    #[test]
    fn membership_by_hand() {
        let e = Vector2::new(1.0, 0.0);
        let p = planar(e, 0.25); // V = ½, l = V² = ¼, b̲ = 2√(¼)/1 = 1
        assert!((p.b_lower().unwrap() - 1.0).abs() < 1e-12);
        // u = (−1, 0): p_s = 1, p_r = ¼ + 1. In S_b for b > 1.25.
        let u = Vector2::new(-1.0, 0.0);
        assert!(p.in_satisficing_set(&u));
        assert!(!p.in_satisficing_set_b(&u, 1.2) && p.in_satisficing_set_b(&u, 1.3));
        // b* = −2(−1)/1 = 2 > b̲ and u ∈ S_2 ⇒ u ∈ S_R. At b* the robustness condition is
        // tight: u = −α₁(x, 2) exactly, so ν = 0.
        let (b, nu) = p.robust_witness(&u).unwrap();
        assert!((b - 2.0).abs() < 1e-12 && nu.norm() < 1e-12);
        assert!((p.select(b, &nu).unwrap() - u).norm() < 1e-12);
        // A sideways component that is still stabilising but not robust: u = (−0.1, 3).
        let side = Vector2::new(-0.1, 3.0);
        assert!(p.in_satisficing_set(&side) && !p.in_robust_satisficing_set(&side));
        // Destabilising controls are in neither set.
        assert!(!p.in_satisficing_set(&Vector2::new(0.5, 0.0)));
        // The equilibrium: only u = 0.
        let z = planar(Vector2::zeros(), 0.0);
        assert!(
            z.in_robust_satisficing_set(&Vector2::zeros())
                && !z.in_satisficing_set(&Vector2::new(1e-9, 0.0))
        );
    }

    fn spd3() -> impl Strategy<Value = Matrix3<f64>> {
        proptest::array::uniform9(-1.0..1.0f64).prop_map(|a| {
            let m = Matrix3::from_row_slice(&a);
            m * m.transpose() + Matrix3::identity() * 0.1
        })
    }

    proptest! {
        /// For every b > b̲ and ‖ν‖ < 1, −α₁ + α₂ν lies in S_b (4.21), and a robust ν puts it
        /// in S_R; the witness recovers b ≥ the chosen b and a ν of norm < 1.
        #[test]
        fn parameterisation_covers_the_sets(
            dv in proptest::array::uniform3(-2.0..2.0f64),
            f in proptest::array::uniform3(-2.0..2.0f64),
            g in proptest::array::uniform6(-2.0..2.0f64),
            l in 0.0..3.0f64, kappa in 0.01..3.0f64,
            nu_raw in proptest::array::uniform3(-1.0..1.0f64), frac in 0.0..0.99f64,
            r in spd3(),
        ) {
            let p = SatisficingPoint::<3, 3> {
                dv_dx: RowVector3::from_row_slice(&dv),
                f: Vector3::from_row_slice(&f),
                g: Matrix3::from_row_slice(&[g[0], g[1], g[2], g[3], g[4], g[5], 0.0, 0.0, 0.0]),
                l,
                weight: ControlWeight::new(r).unwrap(),
            };
            let Ok(b_lower) = p.b_lower() else { return Ok(()) };
            prop_assert!(b_lower >= 0.0);
            let b = b_lower + kappa;
            let nu = Vector3::from_row_slice(&nu_raw);
            let nu = if nu.norm() > 0.0 { nu * (frac / nu.norm()) } else { nu };
            let u = p.select(b, &nu).unwrap();
            prop_assert!(p.in_satisficing_set_b(&u, b));
            let robust = RobustSelection { kappa, nu_fraction: frac }.control(&p).unwrap();
            let (bw, nuw) = p.robust_witness(&robust).expect("robust selection must be in S_R");
            prop_assert!(bw >= b * (1.0 - 1e-9) && nuw.norm() < 1.0);
            prop_assert!((p.select(bw, &nuw).unwrap() - robust).norm() < 1e-8 * (1.0 + robust.norm()));
        }

        /// The stable formula for b̲ and (4.22) as printed agree; b̲ is the largest root of the
        /// radicand of (4.24).
        #[test]
        fn b_lower_is_the_root_of_the_alpha2_radicand(
            dv in proptest::array::uniform2(-2.0..2.0f64),
            f in proptest::array::uniform2(-2.0..2.0f64),
            g in proptest::array::uniform6(-2.0..2.0f64),
            l in 0.01..3.0f64,
        ) {
            let p = SatisficingPoint::<2, 3> {
                dv_dx: RowVector2::from_row_slice(&dv),
                f: Vector2::from_row_slice(&f),
                g: Matrix2x3::from_row_slice(&g),
                l,
                weight: ControlWeight::identity(),
            };
            let Ok(b) = p.b_lower() else { return Ok(()) };
            let (a, c) = (p.drift_rate(), p.control_authority());
            prop_assume!(c > 1e-6);
            let printed = (2.0 * a + 2.0 * (a * a + l * c).sqrt()) / c;
            prop_assert!((b - printed).abs() < 1e-7 * (1.0 + b));
            prop_assert!(p.alpha2_radicand(b).abs() < 1e-7 * (1.0 + b * b * c));
            prop_assert!(p.alpha2_radicand(b * 1.01 + 1e-6) > 0.0);
        }
    }
}
