//! The formation measure `F(x, s)` (4.29) and the formation-parameter law `ṡ` (4.30).
//!
//! `F`, `∂F/∂x ẋ` and `∂F/∂s` are sums over the agents, so each vehicle computes its own
//! [`FormationTerms`] and the terms add up (`+`, `Sum`) — in one process for the reference
//! simulator, or over the network in the distributed runtime.

use super::SatisficingError;

/// A class-𝒦 function `σ` (σ(0) = 0, strictly increasing), used for `l_i = σ_i(V_i)` and in
/// (4.30).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ClassK {
    /// `σ(V) = V²` (Sec. 4.3.3).
    Square,
    /// `σ(V) = V`.
    Identity,
    /// `σ(V) = V^p`, `p > 0`.
    Power(f64),
}

impl ClassK {
    /// `σ(v)` for `v ≥ 0` (negative arguments are treated as 0).
    ///
    /// ```
    /// use control::satisficing::ClassK;
    /// assert_eq!(ClassK::Square.eval(3.0), 9.0);
    /// assert_eq!(ClassK::Power(0.5).eval(4.0), 2.0);
    /// ```
    pub fn eval(&self, v: f64) -> f64 {
        let v = v.max(0.0);
        match *self {
            Self::Square => v * v,
            Self::Identity => v,
            Self::Power(p) => v.powf(p),
        }
    }
}

/// One agent's (or a group's) share of the formation measure (4.29) and its derivatives:
/// `β_i V_i`, `β_i ∂V_i/∂x_i ẋ_i` and `β_i ∂V_i/∂s`. Terms add up over agents.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct FormationTerms {
    /// `F = Σ β_i V_i(x_i, x_i^d(s))` (4.29).
    pub measure: f64,
    /// `∂F/∂x ẋ = Σ β_i ∂V_i/∂x_i ẋ_i` (negative under satisficing controls).
    pub rate_x: f64,
    /// `∂F/∂s = Σ β_i ∂V_i/∂x_i^d ∂x_i^d/∂s`.
    pub rate_s: f64,
}

impl FormationTerms {
    /// One agent's terms from its weight `β_i > 0`, `V_i`, `∂V_i/∂x_i ẋ_i` and `∂V_i/∂s`.
    pub fn agent(beta: f64, v: f64, v_rate_x: f64, v_rate_s: f64) -> Self {
        Self {
            measure: beta * v,
            rate_x: beta * v_rate_x,
            rate_s: beta * v_rate_s,
        }
    }
}

impl std::ops::Add for FormationTerms {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            measure: self.measure + o.measure,
            rate_x: self.rate_x + o.rate_x,
            rate_s: self.rate_s + o.rate_s,
        }
    }
}

impl std::iter::Sum for FormationTerms {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::default(), |a, b| a + b)
    }
}

/// The formation-parameter law (4.30):
///
/// ```text
/// ṡ = min{ v₀/(δ + ‖∂x₀/∂s‖),  (−∂F/∂x ẋ)/(δ + |∂F/∂s|) · σ(F_U)/σ(F) }   for s₁ ≤ s < s₂,
/// ṡ = 0                                                                for s = s₂.
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParameterLaw {
    /// Start of the parameter range `s₁`.
    pub s1: f64,
    /// End of the parameter range `s₂` (> s₁).
    pub s2: f64,
    /// Nominal formation speed `v₀` (m/s).
    pub v0: f64,
    /// Small positive constant `δ`.
    pub delta: f64,
    /// Upper bound `F_U` on the formation measure.
    pub f_upper: f64,
    /// The class-𝒦 function `σ` of (4.30).
    pub sigma: ClassK,
}

impl ParameterLaw {
    /// Checks the constants: `s₁ < s₂`, `v₀ > 0`, `δ > 0`, `F_U > 0`, all finite.
    ///
    /// ```
    /// use control::satisficing::{ClassK, ParameterLaw};
    /// let law = ParameterLaw { s1: 0.0, s2: 5.0, v0: 1.0, delta: 0.01, f_upper: 0.2, sigma: ClassK::Square };
    /// assert!(law.validate().is_ok());
    /// assert!(ParameterLaw { delta: 0.0, ..law }.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), SatisficingError> {
        let finite = [self.s1, self.s2, self.v0, self.delta, self.f_upper]
            .iter()
            .all(|v| v.is_finite());
        if finite && self.s1 < self.s2 && self.v0 > 0.0 && self.delta > 0.0 && self.f_upper > 0.0 {
            Ok(())
        } else {
            Err(SatisficingError::BadParameterLaw { law: *self })
        }
    }

    /// `ṡ` of (4.30) at parameter `s`, for the summed terms and `‖∂x₀/∂s‖` of the virtual
    /// leader. Where `σ(F) = 0` (no formation error at all) the second term imposes no limit.
    pub fn s_dot(&self, s: f64, terms: &FormationTerms, dx0_ds_norm: f64) -> f64 {
        if s >= self.s2 {
            return 0.0;
        }
        let nominal = self.v0 / (self.delta + dx0_ds_norm);
        let sigma_f = self.sigma.eval(terms.measure);
        if sigma_f <= 0.0 {
            return nominal;
        }
        let limited = -terms.rate_x / (self.delta + terms.rate_s.abs())
            * (self.sigma.eval(self.f_upper) / sigma_f);
        nominal.min(limited)
    }

    /// `s` advanced by `s_dot · dt_s` (the rate held over the step) and kept in `[s₁, s₂]`.
    pub fn advance(&self, s: f64, s_dot: f64, dt_s: f64) -> f64 {
        (s + s_dot * dt_s).clamp(self.s1, self.s2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> ParameterLaw {
        ParameterLaw {
            s1: 0.0,
            s2: 5.0,
            v0: 1.0,
            delta: 0.01,
            f_upper: 0.2,
            sigma: ClassK::Square,
        }
    }

    #[test]
    fn s_dot_by_hand() {
        let l = law();
        // Far from F_U with fast convergence: the nominal speed v₀/(δ + 1).
        let t = FormationTerms {
            measure: 0.01,
            rate_x: -1.0,
            rate_s: 0.5,
        };
        assert!((l.s_dot(1.0, &t, 1.0) - 1.0 / 1.01).abs() < 1e-12);
        // At F = F_U: (−∂F/∂x ẋ)/(δ + |∂F/∂s|) = 0.1/0.51.
        let t = FormationTerms {
            measure: 0.2,
            rate_x: -0.1,
            rate_s: 0.5,
        };
        assert!((l.s_dot(1.0, &t, 1.0) - 0.1 / 0.51).abs() < 1e-12);
        // Above F_U the rate shrinks by σ(F_U)/σ(F) = (0.2/0.4)².
        let t = FormationTerms {
            measure: 0.4,
            rate_x: -0.1,
            rate_s: -0.5,
        };
        assert!((l.s_dot(1.0, &t, 1.0) - 0.1 / 0.51 * 0.25).abs() < 1e-12);
        // At s₂ the parameter stops.
        assert_eq!(l.s_dot(5.0, &t, 1.0), 0.0);
        assert_eq!(l.advance(4.99, 10.0, 0.01), 5.0);
        // No formation error: nominal speed.
        assert!((l.s_dot(0.0, &FormationTerms::default(), 1.0) - 1.0 / 1.01).abs() < 1e-12);
    }

    #[test]
    fn the_law_keeps_f_from_crossing_f_upper() {
        // At F = F_U, Ḟ = ∂F/∂x ẋ + ∂F/∂s ṡ ≤ ∂F/∂x ẋ · δ/(δ + |∂F/∂s|) < 0 (proof of Thm 4.3.2).
        let l = law();
        for &(rate_x, rate_s) in &[(-0.1, 0.5), (-2.0, 30.0), (-1e-3, 1e-4), (-0.5, -3.0)] {
            let t = FormationTerms {
                measure: l.f_upper,
                rate_x,
                rate_s,
            };
            let f_dot = rate_x + rate_s * l.s_dot(1.0, &t, 1.0);
            assert!(f_dot < 0.0 && f_dot <= rate_x * l.delta / (l.delta + rate_s.abs()) + 1e-15);
        }
    }

    #[test]
    fn terms_add_over_agents() {
        let a = FormationTerms::agent(2.0, 0.1, -0.3, 0.05);
        let b = FormationTerms::agent(2.0, 0.2, -0.1, -0.02);
        let s: FormationTerms = [a, b].into_iter().sum();
        assert!(
            (s.measure - 0.6).abs() < 1e-12
                && (s.rate_x + 0.8).abs() < 1e-12
                && (s.rate_s - 0.06).abs() < 1e-12
        );
    }
}
