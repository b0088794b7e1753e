//! Consensus of double integrators: the extension to double-integrator dynamics that Chapter 6
//! names (Ren, "On consensus algorithms for double-integrator dynamics", IEEE TAC 2008).
//!
//! Each agent has a position-like ξ_i and a rate ζ_i:
//!
//! ξ̇_i = ζ_i,   ζ̇_i = −Σ_j σ_ij [(ξ_i − ξ_j) + γ(ζ_i − ζ_j)],
//!
//! with σ_ij the graph's weights (row = receiver, as C of (3.4)) and L = −C the Laplacian. In
//! the eigenbasis of L (or its Jordan basis) the closed loop [[0, I], [−L, −γL]] splits into one
//! 2×2 block per eigenvalue ℓ of L, with characteristic polynomial s² + γℓs + ℓ. The block of
//! ℓ = 0 gives the double zero eigenvalue of the consensus motion (every ξ_i follows the same
//! ramp); consensus (ξ_i − ξ_j → 0, ζ_i − ζ_j → 0) needs ℓ = 0 simple — a spanning tree,
//! Lemma 3.3.1 — and both roots of every other block in the open left half plane.
//!
//! **The continuous threshold.** Let ℓ = a + ib with a > 0 (Lemma 3.3.1). For γ → ∞ the roots
//! tend to −γℓ and −1/γ, both stable. A root crosses the imaginary axis at s = iω only if
//! ℓ(1 + iγω) = ω², i.e. 1/ℓ = (1 + iγω)/ω²: Re(1/ℓ) = a/|ℓ|² = 1/ω² and
//! Im(1/ℓ) = −b/|ℓ|² = γ/ω, so γ² = (b²/|ℓ|⁴)·(|ℓ|²/a) = b²/(a|ℓ|²) — one crossing value of
//! γ ≥ 0 per ℓ (s = 0 is no root since ℓ ≠ 0). Hence the block is stable iff γ > γ_ℓ with
//! γ_ℓ² = b²/(a|ℓ|²) (the same follows from the Routh–Hurwitz conditions for complex
//! coefficients, c₁ > 0 and c₁²c₂ + c₁d₁d₂ − d₂² > 0 for s² + (c₁ + id₁)s + (c₂ + id₂)), and the
//! law reaches consensus iff
//!
//! γ > γ*,   γ*² = max over the non-zero ℓ of Im(ℓ)² / (Re(ℓ)·|ℓ|²)
//!
//! (Yu, Chen and Cao, Automatica 2010; Ren 2008's condition is sufficient only). γ* = 0 when
//! every eigenvalue is real, e.g. on undirected graphs.
//!
//! **The sampled law** the agents run is forward Euler at the agent's step h with every
//! right-hand side at tick k: ξ[k+1] = ξ[k] + hζ[k], ζ[k+1] = ζ[k] − hL(ξ[k] + γζ[k]), i.e.
//! [[I, hI], [−hL, I − hγL]] = I + h·[[0, I], [−L, −γL]]. Its block of ℓ has
//! z² − (2 − hγℓ)z + (1 − hγℓ + h²ℓ) with roots z = 1 + hs, s the continuous roots. By the
//! Schur–Cohn test (z² + a₁z + a₀ is stable iff |a₀| < 1 and |a₁ − a₀ā₁| < 1 − |a₀|²) with
//! δ = γ − h and κ = |ℓ|²: a₀ = 1 − hℓδ, so 1 − |a₀|² = hδ(2a − hκδ), and
//! a₁ − a₀ā₁ = h[δ(hκγ − 2a) + 2ihb]. Squaring the second condition and using
//! (2a − hκδ)² − (2a − hκγ)² = h²κ(E − 2hκδ), the block is stable iff
//!
//! φ(δ) = κδ²(E − 2hκδ) − 4b² > 0,   E = 4a − h²κ,
//!
//! and 0 < δ < 2a/(hκ); φ < 0 at both ends of that range, so φ > 0 alone decides. φ(0) = −4b², φ rises to its peak
//! E³/(27h²κ) at δ = E/(3hκ) and falls after it, so the stable set of each ℓ is one interval
//! (h + δ₁, h + δ₂) between the two positive roots of φ (δ₁ = 0 for real ℓ, which gives
//! (h, 2/(hℓ) + h/2)), empty unless E > 0 and E³ > 108h²κb². The set of γ for the whole graph
//! is the intersection of these intervals: one interval (γ_low, γ_high) or empty. The roots of
//! φ are found by bisection to the last bit of its floating-point sign change, so the ends are
//! accurate to about 10⁻¹² relative for eigenvalues of ordinary size.

use nalgebra::Complex;

use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::laplacian::nonzero_laplacian_eigenvalues;

/// What the double-integrator law does on one graph at one step h.
#[derive(Debug, Clone, PartialEq)]
pub struct DoubleIntegratorAnalysis {
    /// Number of agents.
    pub agents: usize,
    /// The agents' step h, seconds.
    pub step_secs: f64,
    /// Whether the graph has a spanning tree; without one no γ gives consensus.
    pub has_spanning_tree: bool,
    /// The non-zero eigenvalues ℓ of L = −C (empty without a spanning tree).
    pub laplacian_eigenvalues: Vec<Complex<f64>>,
    /// γ*: the continuous law reaches consensus iff γ > γ*; `None` without a spanning tree.
    pub continuous_threshold: Option<f64>,
    /// The eigenvalue ℓ of L that sets γ*.
    pub threshold_eigenvalue: Option<Complex<f64>>,
    /// (γ_low, γ_high): the sampled law at step h reaches consensus iff γ_low < γ < γ_high;
    /// `None` if no γ does (or without a spanning tree). (0, ∞) for a single agent.
    pub sampled_range: Option<(f64, f64)>,
}

impl DoubleIntegratorAnalysis {
    /// Analyses `graph` for the double-integrator law, continuous and sampled at `h` seconds.
    /// Dense: refused above [`WHOLE_SPECTRUM_LIMIT`](crate::WHOLE_SPECTRUM_LIMIT) agents.
    ///
    /// ```
    /// use topology::{Digraph, DoubleIntegratorAnalysis};
    /// // The directed ring of 4: ℓ = 1 − e^{iπk/2}, γ* = cot(π/4)/√2 = 1/√2.
    /// let a = DoubleIntegratorAnalysis::new(&Digraph::ring(4, 1.0).unwrap(), 0.01).unwrap();
    /// let threshold = a.continuous_threshold.unwrap();
    /// assert!((threshold - 0.5f64.sqrt()).abs() < 1e-12);
    /// let (low, high) = a.sampled_range.unwrap();
    /// assert!(threshold < low && low < 0.72 && high > 90.0);
    /// assert!(!a.sampled_converges(0.6) && a.sampled_converges(1.0));
    /// ```
    pub fn new(graph: &Digraph, h: f64) -> Result<Self, AnalysisError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(AnalysisError::BadStep { secs: h });
        }
        let agents = graph.agents();
        let Some(eigenvalues) =
            nonzero_laplacian_eigenvalues(graph, "the double-integrator analysis")?
        else {
            return Ok(Self {
                agents,
                step_secs: h,
                has_spanning_tree: false,
                laplacian_eigenvalues: Vec::new(),
                continuous_threshold: None,
                threshold_eigenvalue: None,
                sampled_range: None,
            });
        };
        let (continuous_threshold, threshold_eigenvalue) = eigenvalues
            .iter()
            .map(|&l| (continuous_threshold_of(l), Some(l)))
            .fold((0.0, None), |best, next| match next.0 > best.0 {
                true => next,
                false => best,
            });
        let threshold_eigenvalue = threshold_eigenvalue.or_else(|| eigenvalues.first().copied());
        let sampled_range = eigenvalues
            .iter()
            .try_fold((0.0, f64::INFINITY), |(lo, hi), &l| {
                let (l_lo, l_hi) = sampled_interval_of(l, h)?;
                let (lo, hi) = (f64::max(lo, l_lo), f64::min(hi, l_hi));
                (lo < hi).then_some((lo, hi))
            });
        Ok(Self {
            agents,
            step_secs: h,
            has_spanning_tree: true,
            laplacian_eigenvalues: eigenvalues,
            continuous_threshold: Some(continuous_threshold),
            threshold_eigenvalue,
            sampled_range,
        })
    }

    /// Whether the continuous law with velocity gain γ reaches consensus (γ > γ*).
    ///
    /// ```
    /// use topology::{Digraph, DoubleIntegratorAnalysis};
    /// let a = DoubleIntegratorAnalysis::new(&Digraph::ring(4, 1.0).unwrap(), 0.01).unwrap();
    /// assert!(!a.continuous_converges(0.7) && a.continuous_converges(0.71));
    /// ```
    pub fn continuous_converges(&self, gamma: f64) -> bool {
        self.continuous_threshold.is_some_and(|t| gamma > t)
    }

    /// Whether the sampled law with velocity gain γ reaches consensus (γ_low < γ < γ_high).
    ///
    /// ```
    /// use topology::{Digraph, DoubleIntegratorAnalysis};
    /// // Undirected: (h, 2/(hℓ_max) + h/2) with ℓ_max = 2 for two agents.
    /// let g = Digraph::bidirectional_ring(2, 1.0).unwrap();
    /// let a = DoubleIntegratorAnalysis::new(&g, 0.1).unwrap();
    /// assert!(a.sampled_converges(5.0) && !a.sampled_converges(10.1) && !a.sampled_converges(0.05));
    /// ```
    pub fn sampled_converges(&self, gamma: f64) -> bool {
        self.sampled_range
            .is_some_and(|(low, high)| low < gamma && gamma < high)
    }

    /// The asymptotic rate of the continuous law, 1/s: min over the non-zero ℓ and both roots s
    /// of s² + γℓs + ℓ of −Re s (negative: the disagreement grows). `None` without a spanning
    /// tree or for a single agent.
    ///
    /// ```
    /// use topology::{Digraph, DoubleIntegratorAnalysis};
    /// // Two agents listening to each other: ℓ = 2, s² + 2γs + 2 = 0; at γ = 1, s = −1 ± i.
    /// let g = Digraph::bidirectional_ring(2, 1.0).unwrap();
    /// let a = DoubleIntegratorAnalysis::new(&g, 0.01).unwrap();
    /// assert!((a.continuous_rate(1.0).unwrap().unwrap() - 1.0).abs() < 1e-12);
    /// ```
    pub fn continuous_rate(&self, gamma: f64) -> Result<Option<f64>, AnalysisError> {
        check_velocity_gain(gamma)?;
        Ok(self
            .laplacian_eigenvalues
            .iter()
            .flat_map(|&l| continuous_roots(l, gamma))
            .map(|s| -s.re)
            .reduce(f64::min))
    }

    /// The per-tick factor of the sampled law: the largest |z| = |1 + hs| over the non-zero ℓ
    /// (below 1 iff γ is in the sampled range). `None` without a spanning tree or for a single
    /// agent.
    ///
    /// ```
    /// use topology::{Digraph, DoubleIntegratorAnalysis};
    /// let g = Digraph::bidirectional_ring(2, 1.0).unwrap();
    /// let a = DoubleIntegratorAnalysis::new(&g, 0.01).unwrap();
    /// // z = 1 + 0.01(−1 ± i): |z|² = 0.99² + 0.01².
    /// let factor = a.sampled_factor(1.0).unwrap().unwrap();
    /// assert!((factor - (0.99f64.powi(2) + 1e-4).sqrt()).abs() < 1e-12);
    /// ```
    pub fn sampled_factor(&self, gamma: f64) -> Result<Option<f64>, AnalysisError> {
        check_velocity_gain(gamma)?;
        let one = Complex::new(1.0, 0.0);
        Ok(self
            .laplacian_eigenvalues
            .iter()
            .flat_map(|&l| continuous_roots(l, gamma))
            .map(|s| (one + s * self.step_secs).norm())
            .reduce(f64::max))
    }

    /// −ln(factor)/h, 1/s, of [`sampled_factor`](Self::sampled_factor) (negative: it diverges).
    ///
    /// ```
    /// use topology::{Digraph, DoubleIntegratorAnalysis};
    /// let a = DoubleIntegratorAnalysis::new(&Digraph::ring(5, 1.0).unwrap(), 0.01).unwrap();
    /// assert!(a.sampled_rate(0.5).unwrap().unwrap() < 0.0);
    /// assert!(a.sampled_rate(2.0).unwrap().unwrap() > 0.0);
    /// ```
    pub fn sampled_rate(&self, gamma: f64) -> Result<Option<f64>, AnalysisError> {
        Ok(self
            .sampled_factor(gamma)?
            .map(|f| -f.ln() / self.step_secs))
    }
}

fn check_velocity_gain(gamma: f64) -> Result<(), AnalysisError> {
    match gamma.is_finite() && gamma >= 0.0 {
        true => Ok(()),
        false => Err(AnalysisError::BadVelocityGain { gamma }),
    }
}

/// γ_ℓ = sqrt(Im(ℓ)² / (Re(ℓ)|ℓ|²)): the block of ℓ is stable iff γ > γ_ℓ.
fn continuous_threshold_of(l: Complex<f64>) -> f64 {
    (l.im * l.im / (l.re * l.norm_sqr())).sqrt()
}

/// The two roots of s² + γℓs + ℓ.
fn continuous_roots(l: Complex<f64>, gamma: f64) -> [Complex<f64>; 2] {
    let b = l * gamma;
    let root = (b * b - l * 4.0).sqrt();
    [(-b + root) * 0.5, (-b - root) * 0.5]
}

/// The interval of γ on which both roots of z² − (2 − hγℓ)z + (1 − hγℓ + h²ℓ) lie strictly inside
/// the unit circle: (h + δ₁, h + δ₂) between the positive roots of
/// φ(δ) = κδ²(E − 2hκδ) − 4b² (see the module documentation); `None` if empty.
fn sampled_interval_of(l: Complex<f64>, h: f64) -> Option<(f64, f64)> {
    let (a, b, kappa) = (l.re, l.im, l.norm_sqr());
    let e = 4.0 * a - h * h * kappa;
    if !(e > 0.0 && a > 0.0) {
        return None;
    }
    let phi = |d: f64| kappa * d * d * (e - 2.0 * h * kappa * d) - 4.0 * b * b;
    let peak = e / (3.0 * h * kappa);
    if phi(peak).is_nan() || phi(peak) <= 0.0 {
        return None;
    }
    let low = match b == 0.0 {
        true => 0.0,
        false => sign_change(&phi, 0.0, peak),
    };
    let high = sign_change(&phi, peak, e / (2.0 * h * kappa));
    Some((h + low, h + high))
}

/// The point in [lo, hi] where `f` changes sign (f(lo) and f(hi) of opposite signs, or one of
/// them zero), by bisection down to adjacent floating-point numbers.
fn sign_change(f: &impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    let lo_positive = f(lo) > 0.0;
    for _ in 0..2000 {
        let mid = lo + (hi - lo) / 2.0;
        if mid <= lo || mid >= hi {
            break;
        }
        match (f(mid) > 0.0) == lo_positive {
            true => lo = mid,
            false => hi = mid,
        }
    }
    lo + (hi - lo) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples;
    use std::f64::consts::PI;

    /// The largest root modulus of z² − (2 − hγℓ)z + (1 − hγℓ + h²ℓ), from the quadratic
    /// formula on its own coefficients (not through s).
    fn sampled_root_modulus(l: Complex<f64>, h: f64, gamma: f64) -> f64 {
        let one = Complex::new(1.0, 0.0);
        let p = -(one * 2.0 - l * (h * gamma));
        let q = one - l * (h * gamma) + l * (h * h);
        let root = (p * p - q * 4.0).sqrt();
        ((-p + root) * 0.5).norm().max(((-p - root) * 0.5).norm())
    }

    #[test]
    fn directed_rings_have_the_closed_form_threshold() {
        // ℓ_k = 1 − e^{2πik/n}: Im²/(Re|ℓ|²) = cot²(πk/n)/2, largest at k = 1.
        for n in 3..9 {
            let a = DoubleIntegratorAnalysis::new(&Digraph::ring(n, 1.0).unwrap(), 0.01).unwrap();
            let exact = 1.0 / (PI / n as f64).tan() / 2f64.sqrt();
            let threshold = a.continuous_threshold.unwrap();
            assert!(
                (threshold - exact).abs() < 1e-12,
                "n = {n}: {threshold} vs {exact}"
            );
            let l = a.threshold_eigenvalue.unwrap();
            assert!((l.norm() - 2.0 * (PI / n as f64).sin()).abs() < 1e-12);
            assert!(
                a.continuous_converges(exact * 1.001) && !a.continuous_converges(exact * 0.999)
            );
        }
    }

    #[test]
    fn undirected_graphs_have_a_zero_threshold_and_the_real_sampled_range() {
        let g = Digraph::bidirectional_ring(6, 1.0).unwrap();
        let h = 0.05;
        let a = DoubleIntegratorAnalysis::new(&g, h).unwrap();
        assert_eq!(a.continuous_threshold, Some(0.0));
        // Real ℓ: (h, 2/(hℓ) + h/2), binding at ℓ_max = 4.
        let (low, high) = a.sampled_range.unwrap();
        assert_eq!(low, h);
        assert!((high - (2.0 / (h * 4.0) + h / 2.0)).abs() < 1e-12, "{high}");
        assert!(a.continuous_rate(0.01).unwrap().unwrap() > 0.0);
    }

    #[test]
    fn the_sampled_range_ends_where_a_root_leaves_the_unit_disk() {
        let g = examples::six_vehicles();
        for h in [0.01, 0.05, 0.2] {
            let a = DoubleIntegratorAnalysis::new(&g, h).unwrap();
            let (low, high) = a.sampled_range.unwrap();
            let largest = |gamma: f64| {
                a.laplacian_eigenvalues
                    .iter()
                    .map(|&l| sampled_root_modulus(l, h, gamma))
                    .fold(0.0, f64::max)
            };
            for (gamma, inside) in [
                (low * (1.0 - 1e-6), false),
                (low * (1.0 + 1e-6), true),
                ((low + high) / 2.0, true),
                (high * (1.0 - 1e-6), true),
                (high * (1.0 + 1e-6), false),
            ] {
                assert_eq!(
                    largest(gamma) < 1.0,
                    inside,
                    "h {h}, γ {gamma}: {}",
                    largest(gamma)
                );
                assert_eq!(a.sampled_converges(gamma), inside);
                let factor = a.sampled_factor(gamma).unwrap().unwrap();
                assert!((factor - largest(gamma)).abs() < 1e-12);
            }
            // The sampled lower end tends to γ* as h → 0 and is above it.
            let threshold = a.continuous_threshold.unwrap();
            assert!(low > threshold, "h {h}: {low} ≤ γ* {threshold}");
        }
        let fine = DoubleIntegratorAnalysis::new(&g, 1e-4).unwrap();
        let (low, _) = fine.sampled_range.unwrap();
        assert!(
            (low - fine.continuous_threshold.unwrap()).abs() < 1e-3,
            "{low}"
        );
    }

    #[test]
    fn a_step_too_long_leaves_no_gain() {
        // Directed ring of 3: ℓ = 3/2 ± i√3/2, a = 3/2, κ = 3, so E = 6 − 3h² < 0 for h = 2
        // and no γ is stable.
        let a = DoubleIntegratorAnalysis::new(&Digraph::ring(3, 1.0).unwrap(), 2.0).unwrap();
        assert_eq!(a.sampled_range, None);
        assert!(!a.sampled_converges(1.0));
        let none = DoubleIntegratorAnalysis::new(&Digraph::new(3, []).unwrap(), 0.01).unwrap();
        assert!(!none.has_spanning_tree && none.continuous_threshold.is_none());
        assert_eq!(none.continuous_rate(1.0), Ok(None));
        assert_eq!(
            DoubleIntegratorAnalysis::new(&Digraph::ring(3, 1.0).unwrap(), 0.0),
            Err(AnalysisError::BadStep { secs: 0.0 })
        );
        let a = DoubleIntegratorAnalysis::new(&Digraph::ring(3, 1.0).unwrap(), 0.01).unwrap();
        assert_eq!(
            a.sampled_factor(-1.0),
            Err(AnalysisError::BadVelocityGain { gamma: -1.0 })
        );
    }

    #[test]
    fn the_shipped_examples_lie_clearly_on_either_side_of_the_threshold() {
        // scenarios/double-integrator-{above,below}.toml: the directed ring of 5 at h = 0.01 s,
        // γ = 2 and γ = 0.5; each must stay on its side by a clear margin (a tenth), so that
        // the shipped runs show convergence and divergence rather than a borderline case.
        let ring = DoubleIntegratorAnalysis::new(&Digraph::ring(5, 1.0).unwrap(), 0.01).unwrap();
        let threshold = ring.continuous_threshold.unwrap();
        let (low, high) = ring.sampled_range.unwrap();
        assert!(threshold <= low, "sampling only narrows the range");
        let (above, below) = (2.0, 0.5);
        assert!(
            above > 1.1 * low && above < high / 1.1,
            "γ = {above} in ({low}, {high})"
        );
        assert!(
            below < threshold / 1.1,
            "γ = {below} under γ* = {threshold}"
        );
        assert!(ring.sampled_rate(above).unwrap().unwrap() > 0.0);
        assert!(ring.sampled_rate(below).unwrap().unwrap() < 0.0);
    }
}
