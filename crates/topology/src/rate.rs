//! Convergence-rate predictions from the spectra of C (3.4) and D (3.2).
//!
//! All rates here are *asymptotic*: the disagreement eventually decays like e^{−rate·t} (or
//! SLEM^k), but transients of a non-normal matrix and Jordan blocks of a repeated slowest
//! eigenvalue (a polynomial factor t^m) can delay it, so the times predicted from them are
//! estimates, not bounds.

use nalgebra::{Complex, DMatrix, Schur};

use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::matrices::{continuous_matrix, discrete_matrix};

/// An eigenvalue of C counts as zero when |λ| ≤ `ZERO_RELATIVE_TOLERANCE` · ‖C‖_∞ (the largest
/// absolute row sum, i.e. twice the largest in-weight). The zero eigenvalue of a Laplacian is
/// semisimple, so the Schur form finds it to rounding accuracy (~1e-16 ‖C‖), while the non-zero
/// eigenvalues of graphs with weights of comparable size are many orders larger. The same
/// tolerance (relative to ‖D‖_∞ = 1) tells D's eigenvalue 1 apart.
pub const ZERO_RELATIVE_TOLERANCE: f64 = 1e-9;

/// Iteration limit for nalgebra's Schur decomposition.
const SCHUR_MAX_ITERATIONS: usize = 10_000;

/// The eigenvalues of a square matrix through nalgebra's real Schur form.
pub fn complex_eigenvalues(matrix: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, AnalysisError> {
    if matrix.is_empty() {
        return Ok(Vec::new());
    }
    let schur = Schur::try_new(matrix.clone(), f64::EPSILON, SCHUR_MAX_ITERATIONS)
        .ok_or(AnalysisError::EigenvaluesDidNotConverge { n: matrix.nrows() })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// The spectrum of C (3.4) for γ = 1, with the zero eigenvalues told apart from the rest
/// (Lemma 3.3.1: at least one zero, the others in the open left half plane; exactly one zero
/// iff the graph has a spanning tree).
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousSpectrum {
    eigenvalues: Vec<Complex<f64>>,
    zero_count: usize,
}

impl ContinuousSpectrum {
    /// Computes the eigenvalues of C of `graph` (γ = 1).
    ///
    /// ```
    /// use topology::{ContinuousSpectrum, Digraph};
    /// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
    /// let spectrum = ContinuousSpectrum::of(&g).unwrap();
    /// assert_eq!(spectrum.zero_count(), 1);
    /// assert!((spectrum.rate(1.0).unwrap() - 3.5).abs() < 1e-12);
    /// ```
    pub fn of(graph: &Digraph) -> Result<Self, AnalysisError> {
        let c = continuous_matrix(graph, 1.0);
        let eigenvalues = complex_eigenvalues(&c)?;
        let threshold =
            ZERO_RELATIVE_TOLERANCE * c.row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max);
        let zero_count = eigenvalues.iter().filter(|l| l.norm() <= threshold).count();
        // Order: zeros first, then by decreasing real part (slowest first).
        let mut eigenvalues = eigenvalues;
        eigenvalues.sort_by(|a, b| {
            let (za, zb) = (a.norm() <= threshold, b.norm() <= threshold);
            zb.cmp(&za)
                .then(b.re.total_cmp(&a.re))
                .then(a.im.total_cmp(&b.im))
        });
        Ok(Self {
            eigenvalues,
            zero_count,
        })
    }

    /// All eigenvalues of C: the zero ones first, then by decreasing real part.
    pub fn eigenvalues(&self) -> &[Complex<f64>] {
        &self.eigenvalues
    }

    /// How many eigenvalues are zero (within [`ZERO_RELATIVE_TOLERANCE`]).
    pub fn zero_count(&self) -> usize {
        self.zero_count
    }

    /// The non-zero eigenvalues, slowest (largest real part) first.
    pub fn nonzero(&self) -> &[Complex<f64>] {
        &self.eigenvalues[self.zero_count..]
    }

    /// The non-zero eigenvalue of C with the smallest |Re λ|, which sets the asymptotic rate;
    /// `None` unless the zero eigenvalue is simple and there is another eigenvalue.
    pub fn slowest(&self) -> Option<Complex<f64>> {
        match self.zero_count {
            1 => self.nonzero().first().copied(),
            _ => None,
        }
    }

    /// The asymptotic rate of the continuous law with C replaced by γC (Sec. 3.3.1):
    /// γ · min |Re λ| over the non-zero eigenvalues λ of C, in 1/s. `None` without a spanning
    /// tree (or for a single agent). Asymptotic: transients and Jordan blocks can delay it.
    pub fn rate(&self, gamma: f64) -> Option<f64> {
        self.slowest().map(|l| gamma * l.re.abs())
    }

    /// The exact per-tick contraction factor of the forward-Euler sampled law the agents run,
    /// `ξ[k+1] = (I + hγC) ξ[k]`: max |1 + hγλ| over the non-zero λ of C. Below 1 for a small
    /// enough step h (seconds); `None` without a spanning tree (or for a single agent).
    ///
    /// ```
    /// use topology::{ContinuousSpectrum, Digraph};
    /// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
    /// let factor = ContinuousSpectrum::of(&g).unwrap().euler_factor(1.0, 0.01).unwrap();
    /// assert!((factor - (1.0 - 0.035)).abs() < 1e-12);
    /// ```
    pub fn euler_factor(&self, gamma: f64, h: f64) -> Option<f64> {
        if self.zero_count != 1 || self.nonzero().is_empty() {
            return None;
        }
        let one = Complex::new(1.0, 0.0);
        Some(
            self.nonzero()
                .iter()
                .map(|l| (one + l * (h * gamma)).norm())
                .fold(0.0, f64::max),
        )
    }
}

/// The decay rate per second, −ln(factor)/h, of a law whose disagreement shrinks by `factor`
/// every step of `h` seconds (e.g. [`ContinuousSpectrum::euler_factor`]). Negative if
/// `factor` > 1 (an unstable step).
///
/// ```
/// assert!((topology::rate_of_factor(0.5, 2.0) - 2f64.ln() / 2.0).abs() < 1e-15);
/// ```
pub fn rate_of_factor(factor: f64, h: f64) -> f64 {
    -factor.ln() / h
}

/// The spectrum of D (3.2) and its second-largest eigenvalue modulus (SLEM).
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteSpectrum {
    eigenvalues: Vec<Complex<f64>>,
    one_count: usize,
}

impl DiscreteSpectrum {
    /// Computes the eigenvalues of D of `graph` with self weights α_ii = `self_weights[i]`.
    ///
    /// ```
    /// use topology::{DiscreteSpectrum, Digraph};
    /// // 1 → 2 with α_21 = 1, α_22 = 1: D = [[1, 0], [0.5, 0.5]], eigenvalues 1 and 0.5.
    /// let d = DiscreteSpectrum::of(&Digraph::line(2, 1.0).unwrap(), &[1.0, 1.0]).unwrap();
    /// assert!((d.slem().unwrap() - 0.5).abs() < 1e-15);
    /// ```
    pub fn of(graph: &Digraph, self_weights: &[f64]) -> Result<Self, AnalysisError> {
        let d = discrete_matrix(graph, self_weights)?;
        let mut eigenvalues = complex_eigenvalues(&d)?;
        let one = Complex::new(1.0, 0.0);
        let is_one = |l: &Complex<f64>| (l - one).norm() <= ZERO_RELATIVE_TOLERANCE;
        let one_count = eigenvalues.iter().filter(|l| is_one(l)).count();
        // Order: the eigenvalues 1 first, then by decreasing modulus.
        eigenvalues.sort_by(|a, b| {
            is_one(b)
                .cmp(&is_one(a))
                .then(b.norm().total_cmp(&a.norm()))
                .then(b.re.total_cmp(&a.re))
        });
        Ok(Self {
            eigenvalues,
            one_count,
        })
    }

    /// All eigenvalues of D: the eigenvalues 1 first, then by decreasing modulus.
    pub fn eigenvalues(&self) -> &[Complex<f64>] {
        &self.eigenvalues
    }

    /// How many eigenvalues equal 1 (within [`ZERO_RELATIVE_TOLERANCE`]); 1 iff the graph has
    /// a spanning tree (Corollary 3.3.4).
    pub fn one_count(&self) -> usize {
        self.one_count
    }

    /// The eigenvalue of D, other than the simple eigenvalue 1, of largest modulus; `None`
    /// without a spanning tree (or for a single agent).
    pub fn slowest(&self) -> Option<Complex<f64>> {
        match self.one_count {
            1 => self.eigenvalues.get(1).copied(),
            _ => None,
        }
    }

    /// The second-largest eigenvalue modulus: the disagreement of (3.2) eventually shrinks by
    /// this factor per step (asymptotically; transients and Jordan blocks can delay it). Below
    /// 1 with a spanning tree, since D has a positive diagonal (Corollary 3.3.4).
    pub fn slem(&self) -> Option<f64> {
        self.slowest().map(|l| l.norm())
    }
}

/// The time t ≈ ln(d₀/tol)/rate for a disagreement of `initial_disagreement` to fall to
/// `tolerance` at the asymptotic `rate` (1/s). Zero if it already is within tolerance. An
/// estimate from the asymptotic rate: transients and Jordan blocks can delay it.
///
/// ```
/// let t = topology::time_to_tolerance(2.0, 1.0, 1e-3).unwrap();
/// assert!((t - 1000f64.ln() / 2.0).abs() < 1e-12);
/// ```
pub fn time_to_tolerance(
    rate: f64,
    initial_disagreement: f64,
    tolerance: f64,
) -> Result<f64, AnalysisError> {
    check_positive("convergence rate", rate)?;
    check_positive("tolerance", tolerance)?;
    if !(initial_disagreement.is_finite() && initial_disagreement >= 0.0) {
        return Err(AnalysisError::BadTolerance {
            what: "initial disagreement",
            value: initial_disagreement,
        });
    }
    if initial_disagreement <= tolerance {
        return Ok(0.0);
    }
    Ok((initial_disagreement / tolerance).ln() / rate)
}

/// The number of steps k ≈ ln(d₀/tol)/(−ln SLEM) for the discrete scheme (3.2) to shrink a
/// disagreement of `initial_disagreement` to `tolerance`, as a real number (round up for whole
/// steps). Zero if already within tolerance, and for SLEM = 0 (D^k reaches 1νᵀ in finitely many
/// steps; ignore the estimate). Asymptotic: transients and Jordan blocks can delay it.
///
/// ```
/// let k = topology::steps_to_tolerance(0.5, 1.0, 1e-3).unwrap();
/// assert!((k - 1000f64.ln() / 2f64.ln()).abs() < 1e-12);
/// ```
pub fn steps_to_tolerance(
    slem: f64,
    initial_disagreement: f64,
    tolerance: f64,
) -> Result<f64, AnalysisError> {
    if !(slem.is_finite() && (0.0..1.0).contains(&slem)) {
        return Err(AnalysisError::BadTolerance {
            what: "second-largest eigenvalue modulus (below 1)",
            value: slem,
        });
    }
    if slem == 0.0 {
        // D^k = 1νᵀ after finitely many steps: no asymptotic estimate; check the inputs only.
        time_to_tolerance(1.0, initial_disagreement, tolerance)?;
        return Ok(0.0);
    }
    time_to_tolerance(-slem.ln(), initial_disagreement, tolerance)
}

fn check_positive(what: &'static str, value: f64) -> Result<(), AnalysisError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::BadTolerance { what, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples;
    use crate::matrices::continuous_matrix;

    /// Largest spread of any component across the rows (the disagreement).
    fn disagreement(x: &DMatrix<f64>) -> f64 {
        x.column_iter()
            .map(|c| c.max() - c.min())
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_six_vehicle_rates_scale_with_gamma() {
        let g = examples::six_vehicles();
        let spectrum = ContinuousSpectrum::of(&g).unwrap();
        assert_eq!(spectrum.zero_count(), 1);
        let r1 = spectrum.rate(1.0).unwrap();
        let r5 = spectrum.rate(5.0).unwrap();
        assert!((r5 - 5.0 * r1).abs() < 1e-12);
        // All non-zero eigenvalues in the open left half plane (Lemma 3.3.1).
        assert!(spectrum.nonzero().iter().all(|l| l.re < 0.0));
        // The roots' block [[-1.5, 1.5], [2, -2]] contributes −3.5; the slowest is no faster.
        assert!(r1 <= 3.5 + 1e-12);
        println!(
            "six vehicles: eigenvalues of C = {:?}",
            spectrum.eigenvalues()
        );
        println!("six vehicles: rate γ=1 {r1}, γ=5 {r5}");
        for gamma in [1.0, 5.0] {
            let f = spectrum.euler_factor(gamma, 0.01).unwrap();
            println!(
                "six vehicles: Euler factor γ={gamma} h=0.01: {f}, rate {}",
                rate_of_factor(f, 0.01)
            );
        }
    }

    /// The disagreement of the sampled law measured over a late stretch decays at the predicted
    /// per-tick factor, and close to the continuous rate for a small step.
    #[test]
    fn measured_decay_matches_the_euler_factor() {
        let g = examples::six_vehicles();
        let spectrum = ContinuousSpectrum::of(&g).unwrap();
        let initial = examples::six_vehicles_initial();
        for gamma in [1.0, 5.0] {
            let h = 0.01;
            let step = DMatrix::identity(6, 6) + continuous_matrix(&g, gamma) * h;
            let mut x = DMatrix::from_fn(6, 2, |i, c| initial[i][c]);
            let factor = spectrum.euler_factor(gamma, h).unwrap();
            let rate = spectrum.rate(gamma).unwrap();
            // Run until the slowest mode dominates (disagreement ~1e-6 of its start).
            let k0 = (14.0 / (rate * h)).ceil() as usize;
            let span = (2.0 / (rate * h)).ceil() as usize;
            for _ in 0..k0 {
                x = &step * x;
            }
            let d0 = disagreement(&x);
            for _ in 0..span {
                x = &step * x;
            }
            let d1 = disagreement(&x);
            let measured = (d1 / d0).ln() / span as f64;
            assert!(
                (measured - factor.ln()).abs() < 1e-3 * factor.ln().abs(),
                "γ={gamma}: measured per-tick log factor {measured}, predicted {}",
                factor.ln()
            );
            let measured_rate = -measured / h;
            assert!(
                (measured_rate - rate).abs() < 0.05 * rate,
                "γ={gamma}: measured rate {measured_rate}, continuous prediction {rate}"
            );
        }
    }

    #[test]
    fn discrete_slem_matches_the_measured_decay() {
        let g = examples::six_vehicles();
        let weights = [1.0; 6];
        let spectrum = DiscreteSpectrum::of(&g, &weights).unwrap();
        assert_eq!(spectrum.one_count(), 1);
        let slem = spectrum.slem().unwrap();
        assert!(slem < 1.0);
        let d = discrete_matrix(&g, &weights).unwrap();
        let initial = examples::six_vehicles_initial();
        let mut x = DMatrix::from_fn(6, 2, |i, c| initial[i][c]);
        let k0 = (14.0 / -slem.ln()).ceil() as usize;
        let span = (2.0 / -slem.ln()).ceil() as usize;
        for _ in 0..k0 {
            x = &d * x;
        }
        let d0 = disagreement(&x);
        for _ in 0..span {
            x = &d * x;
        }
        let measured = (disagreement(&x) / d0).ln() / span as f64;
        println!(
            "six vehicles: SLEM of D (α_ii = 1) = {slem}, measured factor {}",
            measured.exp()
        );
        assert!((measured - slem.ln()).abs() < 2e-2 * slem.ln().abs());
    }

    #[test]
    fn without_a_spanning_tree_there_is_no_rate() {
        let g = Digraph::new(3, []).unwrap();
        let spectrum = ContinuousSpectrum::of(&g).unwrap();
        assert_eq!(spectrum.zero_count(), 3);
        assert_eq!(
            (spectrum.rate(1.0), spectrum.euler_factor(1.0, 0.1)),
            (None, None)
        );
        assert_eq!(DiscreteSpectrum::of(&g, &[1.0; 3]).unwrap().slem(), None);
        // A single agent has nothing to converge.
        assert_eq!(
            ContinuousSpectrum::of(&Digraph::new(1, []).unwrap())
                .unwrap()
                .rate(1.0),
            None
        );
    }

    #[test]
    fn tolerance_times_are_checked_and_zero_when_already_within() {
        assert_eq!(time_to_tolerance(1.0, 1e-4, 1e-3), Ok(0.0));
        assert!(time_to_tolerance(0.0, 1.0, 1e-3).is_err());
        assert!(time_to_tolerance(1.0, 1.0, -1.0).is_err());
        assert!(steps_to_tolerance(1.0, 1.0, 1e-3).is_err());
        assert_eq!(steps_to_tolerance(0.0, 1.0, 1e-3), Ok(0.0));
    }
}
