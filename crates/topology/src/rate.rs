//! Convergence-rate predictions from the spectra of C (3.4) and D (3.2).
//!
//! All rates here are *asymptotic*: the disagreement eventually decays like e^{−rate·t} (or
//! SLEM^k), but transients of a non-normal matrix and Jordan blocks of a repeated slowest
//! eigenvalue (a polynomial factor t^m) can delay them, so the times predicted from them are
//! estimates, not bounds.
//!
//! **Two methods.** Graphs of at most [`DENSE_LIMIT`] agents get every eigenvalue from a dense
//! real Schur form (O(n³)). Larger graphs get the eigenvalues nearest zero of C (or of D − I)
//! from shift-invert Arnoldi on the disagreement subspace, each step one pass through the
//! sparse LU of the matrix grounded at a root (near-linear in the graph for rings, lines, trees
//! and other graphs with small separators). Only those eigenvalues set the rate, and a
//! Gershgorin argument tells whether the ones found include the extreme one: then the result
//! is [`Certainty::Exact`] (to the Arnoldi tolerance); otherwise it is a rigorous bound, a
//! lower bound on a rate or an upper bound on a factor, and says so. With symmetric links
//! (σ_ij = σ_ji, an undirected graph) the spectrum is real and the eigenvalue nearest zero is
//! the slowest: the first converged Ritz value settles the rate (8 or 16 Krylov vectors for
//! bidirectional rings of 300 to 30,000 agents, where the disc argument needs O(√n)).

use nalgebra::{Complex, DMatrix};
use serde::Serialize;

use crate::equilibrium::sparse_left_null_vector;
use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::krylov::{Bounds, NearZero, near_zero_spectrum};
use crate::matrices::{continuous_matrix, discrete_matrix, discrete_row_totals};
use crate::schur::schur;
use crate::sparse::DENSE_LIMIT;
use crate::sparse::Generator;

/// An eigenvalue of C counts as zero when |λ| ≤ `ZERO_RELATIVE_TOLERANCE` · ‖C‖_∞ (the largest
/// absolute row sum, i.e. twice the largest in-weight). The zero eigenvalue of a Laplacian is
/// semisimple, so the Schur form finds it to rounding accuracy (~1e-16 ‖C‖), while the non-zero
/// eigenvalues of graphs with weights of comparable size are many orders larger. The same
/// tolerance (relative to ‖D‖_∞ = 1) tells D's eigenvalue 1 apart.
pub const ZERO_RELATIVE_TOLERANCE: f64 = 1e-9;

/// The sparse continuous spectrum of a graph with a complex spectrum keeps extending its Arnoldi
/// basis until the eigenvalues found certify the rate with this margin:
/// R² ≥ margin · 2g · min(−Re λ). A margin of 4 also certifies the forward-Euler factor of every
/// step with hγ·g ≤ 3/4. On a real spectrum (symmetric links) the slowest eigenvalue found
/// certifies the rate, and the factor of every step with hγ(2g + |λ|) ≤ 2.
const RATE_CERTIFICATE_MARGIN: f64 = 4.0;

/// The eigenvalues of a square matrix through nalgebra's real Schur form.
pub fn complex_eigenvalues(matrix: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, AnalysisError> {
    if matrix.is_empty() {
        return Ok(Vec::new());
    }
    let schur = schur(matrix.clone())?;
    // A 2×2 block of a double real eigenvalue (the double zero of the double integrator's
    // consensus motion, say) can have a discriminant that rounds to just below zero, and the
    // Schur form then gives the pair a NaN imaginary part: the pair is real.
    Ok(schur
        .complex_eigenvalues()
        .iter()
        .map(|z| {
            if z.im.is_nan() && z.re.is_finite() {
                Complex::new(z.re, 0.0)
            } else {
                *z
            }
        })
        .collect())
}

/// How a spectrum was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumMethod {
    /// Every eigenvalue, from a dense real Schur form.
    Dense,
    /// The eigenvalues nearest zero of C (or D − I), from sparse shift-invert Arnoldi.
    Sparse,
}

/// Whether a predicted number is exact or a rigorous one-sided bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Certainty {
    /// Computed from the eigenvalue that sets it (dense Schur, or converged Arnoldi Ritz values
    /// certified by the Gershgorin argument, or by a real spectrum, to contain the extreme
    /// one).
    Exact,
    /// The true value is at least this (a rate).
    LowerBound,
    /// The true value is at most this (a factor per step).
    UpperBound,
}

/// A predicted number and whether it is exact or a bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The value, or the bound.
    pub value: f64,
    /// Exact, or which side the bound is on.
    pub certainty: Certainty,
}

impl Estimate {
    fn lower(bounds: Bounds) -> Self {
        Self {
            value: bounds.lower,
            certainty: if bounds.is_exact() {
                Certainty::Exact
            } else {
                Certainty::LowerBound
            },
        }
    }

    fn upper(bounds: Bounds) -> Self {
        Self {
            value: bounds.upper,
            certainty: if bounds.is_exact() {
                Certainty::Exact
            } else {
                Certainty::UpperBound
            },
        }
    }
}

/// The spectrum of C (3.4) for γ = 1, with the zero eigenvalues told apart from the rest
/// (Lemma 3.3.1: at least one zero, the others in the open left half plane; exactly one zero
/// iff the graph has a spanning tree).
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousSpectrum {
    eigenvalues: Vec<Complex<f64>>,
    zero_count: usize,
    method: SpectrumMethod,
    /// The non-zero eigenvalues with their certificate; `None` where none were computed (no
    /// spanning tree on the sparse path).
    near_zero: Option<NearZero>,
}

impl ContinuousSpectrum {
    /// The spectrum of C of `graph` (γ = 1): [`dense`](Self::dense) for at most
    /// [`DENSE_LIMIT`] agents, [`sparse`](Self::sparse) above.
    ///
    /// ```
    /// use topology::{ContinuousSpectrum, Digraph};
    /// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
    /// let spectrum = ContinuousSpectrum::of(&g).unwrap();
    /// assert_eq!(spectrum.zero_count(), 1);
    /// assert!((spectrum.rate(1.0).unwrap() - 3.5).abs() < 1e-12);
    /// ```
    pub fn of(graph: &Digraph) -> Result<Self, AnalysisError> {
        match graph.agents() <= DENSE_LIMIT {
            true => Self::dense(graph),
            false => Self::sparse(graph),
        }
    }

    /// Every eigenvalue of C, from a dense real Schur form: O(n³) time, O(n²) memory.
    ///
    /// ```
    /// use topology::{ContinuousSpectrum, Digraph};
    /// let spectrum = ContinuousSpectrum::dense(&Digraph::ring(4, 1.0).unwrap()).unwrap();
    /// assert_eq!(spectrum.eigenvalues().len(), 4);
    /// assert!(spectrum.is_complete());
    /// ```
    pub fn dense(graph: &Digraph) -> Result<Self, AnalysisError> {
        let c = continuous_matrix(graph, 1.0);
        let eigenvalues = complex_eigenvalues(&c)?;
        let threshold =
            ZERO_RELATIVE_TOLERANCE * c.row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max);
        let is_zero = |l: &Complex<f64>| l.norm() <= threshold;
        let zero_count = eigenvalues.iter().filter(|l| is_zero(l)).count();
        // Order: zeros first, then by decreasing real part (slowest first).
        let mut eigenvalues = eigenvalues;
        eigenvalues.sort_by(|a, b| {
            is_zero(b)
                .cmp(&is_zero(a))
                .then(b.re.total_cmp(&a.re))
                .then(a.im.total_cmp(&b.im))
        });
        let gershgorin = Generator::continuous(graph).largest_diagonal();
        let near_zero = NearZero::complete(eigenvalues[zero_count..].to_vec(), gershgorin);
        Ok(Self {
            eigenvalues,
            zero_count,
            method: SpectrumMethod::Dense,
            near_zero: Some(near_zero),
        })
    }

    /// The zero eigenvalues of C (one per source component, Lemma 3.3.1) and, with a spanning
    /// tree, its non-zero eigenvalues nearest zero, from shift-invert Arnoldi on the
    /// disagreement subspace ker νᵀ with the sparse LU of −C grounded at a root. The basis grows
    /// until the eigenvalues found certify the rate (see [`Certainty`]). Time about linear in
    /// the graph for rings, lines and trees; memory O(n·k) for k ≤ 400 Krylov vectors.
    ///
    /// ```
    /// use topology::{Certainty, ContinuousSpectrum, Digraph};
    /// // The directed ring of n: C = −L, L's eigenvalues 1 − e^{2πik/n}.
    /// let n = 1000;
    /// let spectrum = ContinuousSpectrum::sparse(&Digraph::ring(n, 1.0).unwrap()).unwrap();
    /// let rate = spectrum.rate_estimate(1.0).unwrap();
    /// let closed_form = 1.0 - (2.0 * std::f64::consts::PI / n as f64).cos();
    /// assert_eq!(rate.certainty, Certainty::Exact);
    /// assert!((rate.value - closed_form).abs() < 1e-8 * closed_form);
    /// assert!(!spectrum.is_complete());
    /// ```
    pub fn sparse(graph: &Digraph) -> Result<Self, AnalysisError> {
        let sources = graph.source_components();
        let zero = Complex::new(0.0, 0.0);
        let [roots] = sources.as_slice() else {
            return Ok(Self {
                eigenvalues: vec![zero; sources.len()],
                zero_count: sources.len(),
                method: SpectrumMethod::Sparse,
                near_zero: None,
            });
        };
        let generator = Generator::continuous(graph);
        let nu = sparse_left_null_vector(&generator, roots)?;
        let near = near_zero_spectrum(&generator, roots[0], &nu, |z| {
            z.rate_bounds().is_some_and(|b| match z.is_real() {
                // Every unfound eigenvalue is real and beyond the radius: no margin to gain.
                true => b.is_exact(),
                false => {
                    z.radius() * z.radius() / (2.0 * generator.largest_diagonal())
                        >= RATE_CERTIFICATE_MARGIN * b.upper
                }
            })
        })?;
        let mut eigenvalues = vec![zero];
        let mut nonzero = near.eigenvalues().to_vec();
        nonzero.sort_by(|a, b| b.re.total_cmp(&a.re).then(a.im.total_cmp(&b.im)));
        eigenvalues.extend(nonzero);
        Ok(Self {
            eigenvalues,
            zero_count: 1,
            method: SpectrumMethod::Sparse,
            near_zero: Some(near),
        })
    }

    /// The eigenvalues of C computed: the zero ones first, then by decreasing real part. All of
    /// them on the dense path; on the sparse path the zeros and the non-zero ones of modulus
    /// below [`complete_below`](Self::complete_below).
    pub fn eigenvalues(&self) -> &[Complex<f64>] {
        &self.eigenvalues
    }

    /// How the spectrum was computed.
    pub fn method(&self) -> SpectrumMethod {
        self.method
    }

    /// Whether [`eigenvalues`](Self::eigenvalues) lists every eigenvalue of C.
    pub fn is_complete(&self) -> bool {
        self.complete_below() == f64::INFINITY
    }

    /// Every non-zero eigenvalue of C with modulus below this is listed (∞: every eigenvalue
    /// is; 0 when no non-zero one was computed).
    pub fn complete_below(&self) -> f64 {
        self.near_zero.as_ref().map_or(0.0, NearZero::radius)
    }

    /// How many eigenvalues are zero (within [`ZERO_RELATIVE_TOLERANCE`] on the dense path;
    /// the number of source components on the sparse path, by Lemma 3.3.1).
    pub fn zero_count(&self) -> usize {
        self.zero_count
    }

    /// The non-zero eigenvalues computed, slowest (largest real part) first.
    pub fn nonzero(&self) -> &[Complex<f64>] {
        &self.eigenvalues[self.zero_count..]
    }

    /// The non-zero eigenvalue of C with the smallest |Re λ| among those computed, which sets
    /// the asymptotic rate when [`rate_estimate`](Self::rate_estimate) is exact; `None` unless
    /// the zero eigenvalue is simple and there is another eigenvalue.
    pub fn slowest(&self) -> Option<Complex<f64>> {
        match self.zero_count {
            1 => self.nonzero().first().copied(),
            _ => None,
        }
    }

    /// The asymptotic rate of the continuous law with C replaced by γC (Sec. 3.3.1):
    /// γ · min |Re λ| over the non-zero eigenvalues λ of C, in 1/s, exact or (sparse path,
    /// uncertified) a lower bound. `None` without a spanning tree (or for a single agent).
    ///
    /// ```
    /// use topology::{Certainty, ContinuousSpectrum, Digraph};
    /// let spectrum = ContinuousSpectrum::of(&Digraph::bidirectional_ring(3, 1.0).unwrap()).unwrap();
    /// let rate = spectrum.rate_estimate(2.0).unwrap();
    /// assert_eq!(rate.certainty, Certainty::Exact);
    /// assert!((rate.value - 6.0).abs() < 1e-12); // γ·3, L's eigenvalues 0, 3, 3
    /// ```
    pub fn rate_estimate(&self, gamma: f64) -> Option<Estimate> {
        if self.zero_count != 1 {
            return None;
        }
        let bounds = self.near_zero.as_ref()?.rate_bounds()?;
        let estimate = Estimate::lower(bounds);
        Some(Estimate {
            value: gamma * estimate.value,
            ..estimate
        })
    }

    /// [`rate_estimate`](Self::rate_estimate)'s value: the asymptotic rate γ·min|Re λ| in 1/s,
    /// exact, or a lower bound where the sparse path could not certify it. `None` without a
    /// spanning tree (or for a single agent). Asymptotic: transients and Jordan blocks can delay
    /// it.
    ///
    /// ```
    /// use topology::{ContinuousSpectrum, Digraph};
    /// // 1 → 2: C = [[0, 0], [1, −1]], eigenvalues 0 and −1.
    /// let spectrum = ContinuousSpectrum::of(&Digraph::line(2, 1.0).unwrap()).unwrap();
    /// assert!((spectrum.rate(3.0).unwrap() - 3.0).abs() < 1e-12);
    /// assert_eq!(ContinuousSpectrum::of(&Digraph::new(2, []).unwrap()).unwrap().rate(1.0), None);
    /// ```
    pub fn rate(&self, gamma: f64) -> Option<f64> {
        self.rate_estimate(gamma).map(|e| e.value)
    }

    /// The per-tick contraction factor of the forward-Euler sampled law the agents run,
    /// `ξ[k+1] = (I + hγC) ξ[k]`: max |1 + hγλ| over the non-zero λ of C, exact or (sparse path,
    /// uncertified) an upper bound. `None` without a spanning tree (or for a single agent).
    ///
    /// ```
    /// use topology::{Certainty, ContinuousSpectrum, Digraph};
    /// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
    /// let factor = ContinuousSpectrum::of(&g).unwrap().euler_factor_estimate(1.0, 0.01).unwrap();
    /// assert_eq!(factor.certainty, Certainty::Exact);
    /// assert!((factor.value - (1.0 - 0.035)).abs() < 1e-12);
    /// ```
    pub fn euler_factor_estimate(&self, gamma: f64, h: f64) -> Option<Estimate> {
        if self.zero_count != 1 {
            return None;
        }
        let bounds = self.near_zero.as_ref()?.factor_bounds(h * gamma)?;
        Some(Estimate::upper(bounds))
    }

    /// [`euler_factor_estimate`](Self::euler_factor_estimate)'s value: max |1 + hγλ|, exact or
    /// an upper bound. Below 1 for a small enough step h (seconds).
    ///
    /// ```
    /// use topology::{ContinuousSpectrum, Digraph};
    /// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
    /// let factor = ContinuousSpectrum::of(&g).unwrap().euler_factor(1.0, 0.01).unwrap();
    /// assert!((factor - (1.0 - 0.035)).abs() < 1e-12);
    /// ```
    pub fn euler_factor(&self, gamma: f64, h: f64) -> Option<f64> {
        self.euler_factor_estimate(gamma, h).map(|e| e.value)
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
    method: SpectrumMethod,
    /// The SLEM with its certainty, with a spanning tree and more than one agent.
    slem: Option<Estimate>,
    /// Every eigenvalue μ ≠ 1 of D with |μ − 1| below this is listed.
    complete_below: f64,
}

impl DiscreteSpectrum {
    /// The spectrum of D of `graph` with self weights α_ii = `self_weights[i]`:
    /// [`dense`](Self::dense) for at most [`DENSE_LIMIT`] agents, [`sparse`](Self::sparse)
    /// above.
    ///
    /// ```
    /// use topology::{DiscreteSpectrum, Digraph};
    /// // 1 → 2 with α_21 = 1, α_22 = 1: D = [[1, 0], [0.5, 0.5]], eigenvalues 1 and 0.5.
    /// let d = DiscreteSpectrum::of(&Digraph::line(2, 1.0).unwrap(), &[1.0, 1.0]).unwrap();
    /// assert!((d.slem().unwrap() - 0.5).abs() < 1e-15);
    /// ```
    pub fn of(graph: &Digraph, self_weights: &[f64]) -> Result<Self, AnalysisError> {
        match graph.agents() <= DENSE_LIMIT {
            true => Self::dense(graph, self_weights),
            false => Self::sparse(graph, self_weights),
        }
    }

    /// Every eigenvalue of D, from a dense real Schur form (O(n³)).
    ///
    /// ```
    /// use topology::{DiscreteSpectrum, Digraph};
    /// let d = DiscreteSpectrum::dense(&Digraph::ring(3, 1.0).unwrap(), &[1.0; 3]).unwrap();
    /// assert_eq!((d.eigenvalues().len(), d.one_count()), (3, 1));
    /// ```
    pub fn dense(graph: &Digraph, self_weights: &[f64]) -> Result<Self, AnalysisError> {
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
        let slem = match one_count {
            1 => eigenvalues.get(1).map(|l| Estimate {
                value: l.norm(),
                certainty: Certainty::Exact,
            }),
            _ => None,
        };
        Ok(Self {
            eigenvalues,
            one_count,
            method: SpectrumMethod::Dense,
            slem,
            complete_below: f64::INFINITY,
        })
    }

    /// The eigenvalue 1 of D (one per source component) and, with a spanning tree, the
    /// eigenvalues of D nearest 1, from shift-invert Arnoldi on D − I (as for
    /// [`ContinuousSpectrum::sparse`]); the basis grows until they certify the SLEM.
    ///
    /// ```
    /// use topology::{Certainty, DiscreteSpectrum, Digraph};
    /// // Directed ring, α_ii = 1, unit links: D = (I + P)/2, eigenvalues (1 + e^{2πik/n})/2.
    /// let n = 1000;
    /// let d = DiscreteSpectrum::sparse(&Digraph::ring(n, 1.0).unwrap(), &vec![1.0; n]).unwrap();
    /// let slem = d.slem_estimate().unwrap();
    /// let closed_form = (2.0 * std::f64::consts::PI / n as f64 / 2.0).cos();
    /// assert_eq!(slem.certainty, Certainty::Exact);
    /// assert!((slem.value - closed_form).abs() < 1e-12);
    /// ```
    pub fn sparse(graph: &Digraph, self_weights: &[f64]) -> Result<Self, AnalysisError> {
        let totals = discrete_row_totals(graph, self_weights)?;
        let sources = graph.source_components();
        let one = Complex::new(1.0, 0.0);
        let [roots] = sources.as_slice() else {
            return Ok(Self {
                eigenvalues: vec![one; sources.len()],
                one_count: sources.len(),
                method: SpectrumMethod::Sparse,
                slem: None,
                complete_below: 0.0,
            });
        };
        let generator = Generator::discrete(graph, &totals);
        let nu = sparse_left_null_vector(&generator, roots)?;
        // On a real spectrum more eigenvalues cannot settle the SLEM once the slowest is found:
        // the bound left, |1 − 2g|, comes from the far end of the spectrum.
        let near = near_zero_spectrum(&generator, roots[0], &nu, |z| match z.is_real() {
            true => z.rate_bounds().is_some_and(|b| b.is_exact()),
            false => z.factor_bounds(1.0).is_some_and(|b| b.is_exact()),
        })?;
        let mut eigenvalues = vec![one];
        let mut others: Vec<Complex<f64>> = near.eigenvalues().iter().map(|l| one + l).collect();
        others.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.re.total_cmp(&a.re)));
        eigenvalues.extend(others);
        Ok(Self {
            eigenvalues,
            one_count: 1,
            method: SpectrumMethod::Sparse,
            slem: near.factor_bounds(1.0).map(Estimate::upper),
            complete_below: near.radius(),
        })
    }

    /// The eigenvalues of D computed: the eigenvalues 1 first, then by decreasing modulus. All
    /// of them on the dense path; on the sparse path those μ with |μ − 1| below
    /// [`complete_below`](Self::complete_below).
    pub fn eigenvalues(&self) -> &[Complex<f64>] {
        &self.eigenvalues
    }

    /// How the spectrum was computed.
    pub fn method(&self) -> SpectrumMethod {
        self.method
    }

    /// Every eigenvalue μ ≠ 1 of D with |μ − 1| below this is listed (∞: every one is).
    pub fn complete_below(&self) -> f64 {
        self.complete_below
    }

    /// How many eigenvalues equal 1 (within [`ZERO_RELATIVE_TOLERANCE`] on the dense path; the
    /// number of source components on the sparse path); 1 iff the graph has a spanning tree
    /// (Corollary 3.3.4).
    pub fn one_count(&self) -> usize {
        self.one_count
    }

    /// The eigenvalue of D, other than the simple eigenvalue 1, of largest modulus among those
    /// computed; `None` without a spanning tree (or for a single agent).
    pub fn slowest(&self) -> Option<Complex<f64>> {
        match self.one_count {
            1 => self.eigenvalues.get(1).copied(),
            _ => None,
        }
    }

    /// The second-largest eigenvalue modulus, exact or (sparse path, uncertified) an upper
    /// bound; `None` without a spanning tree (or for a single agent).
    ///
    /// ```
    /// use topology::{Certainty, DiscreteSpectrum, Digraph};
    /// let d = DiscreteSpectrum::of(&Digraph::line(2, 1.0).unwrap(), &[1.0, 1.0]).unwrap();
    /// assert_eq!(d.slem_estimate().unwrap().certainty, Certainty::Exact);
    /// ```
    pub fn slem_estimate(&self) -> Option<Estimate> {
        self.slem
    }

    /// [`slem_estimate`](Self::slem_estimate)'s value: the disagreement of (3.2) eventually
    /// shrinks by this factor per step (asymptotically; transients and Jordan blocks can delay
    /// it). Below 1 with a spanning tree, since D has a positive diagonal (Corollary 3.3.4).
    ///
    /// ```
    /// use topology::{DiscreteSpectrum, Digraph};
    /// // Two agents hearing each other, α_ii = 1: D = [[½, ½], [½, ½]], eigenvalues 1 and 0.
    /// let d = DiscreteSpectrum::of(&Digraph::bidirectional_ring(2, 1.0).unwrap(), &[1.0; 2]);
    /// assert!(d.unwrap().slem().unwrap() < 1e-15);
    /// ```
    pub fn slem(&self) -> Option<f64> {
        self.slem.map(|e| e.value)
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
