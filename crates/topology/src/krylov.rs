//! The eigenvalues of a generator G nearest zero, by shift-invert Arnoldi on the disagreement
//! subspace, and what they certify about the rate of Lemma 3.3.2 and the factor of (3.2).
//!
//! G is C of (3.4) or D − I for D of (3.2); with a spanning tree its zero eigenvalue is simple
//! (Lemma 3.3.1), with right eigenvector 1 and left eigenvector ν (Lemma 3.3.2/3.3.5). The
//! disagreement subspace ker νᵀ is invariant and G is invertible on it. Arnoldi on that inverse
//! finds the eigenvalues of G nearest zero first: they are the largest of the inverse and well
//! separated from the rest even when they crowd zero (a ring of 10,000 agents has
//! λ₁ ≈ −2·10⁻⁷ + 6·10⁻⁴ i). Each solve is one pass through the sparse factors of the grounded
//! matrix ([`GroundedLu`]).
//!
//! **Certificate.** Arnoldi returns the k non-zero eigenvalues of smallest modulus, i.e. every
//! non-zero eigenvalue with |λ| < R for R the largest of their moduli. The others lie in G's
//! Gershgorin discs |λ + g_i| ≤ g_i (g = max g_i), so with λ = −x + iy: x² + y² ≤ 2gx, hence
//! x ≥ |λ|²/(2g) ≥ R²/(2g), and for t ≤ 1/g,
//! |1 + tλ|² = 1 − 2tx + t²|λ|² ≤ 1 − 2tx(1 − tg) ≤ 1 − tR²(1 − tg)/g.
//! These bound the rate min(−Re λ) from below and the factor max|1 + tλ| from above over the
//! eigenvalues not found; when the bound is no worse than the best found eigenvalue, the found
//! one is the extreme one and the result is exact (to the Arnoldi tolerance). The certificate
//! assumes, as every Krylov method does, that the start vector is not deficient in any
//! eigendirection: it is a fixed pseudo-random vector.
//!
//! **Real spectra.** With symmetric links G is similar to a symmetric matrix
//! ([`Generator::has_real_spectrum`]): every eigenvalue is real, in [−2g, 0]. Then the eigenvalue
//! nearest zero is also the slowest, and those not found have −λ = |λ| ≥ R: they lie in
//! [−2g, −R], where |1 + tλ| ≤ max(|1 − tR|, |1 − 2tg|). The rate is settled by the first
//! converged Ritz value (for a ring, λ₂(L) = 2 − 2cos(2π/n), after 8 or 16 vectors instead of
//! the O(√n) eigenvalues the disc argument needs), and the factor as soon as
//! |1 − 2tg| is no larger than the best found.

use nalgebra::{Complex, DMatrix};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::AnalysisError;
use crate::schur::schur;
use crate::sparse::{Generator, GroundedLu};

/// A Ritz value θ of the inverse counts as converged when its residual ‖G⁻¹v − θv‖ is at most
/// this times |θ|.
pub(crate) const RITZ_TOLERANCE: f64 = 1e-10;

/// Relative slack of the Gershgorin disc test of Ritz values.
const GERSHGORIN_SLACK: f64 = 1e-9;

/// Most Krylov vectors kept.
const MAX_KRYLOV: usize = 400;

/// Fewest Krylov vectors allowed by the memory cap below.
const MIN_KRYLOV: usize = 40;

/// At most this many numbers in the Krylov basis (8 bytes each).
const KRYLOV_MEMORY: usize = 40_000_000;

/// The seed of the start vector.
const START_SEED: u64 = 0x5eed_0fa7_001d;

/// The non-zero eigenvalues of G found nearest zero and what they certify.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NearZero {
    /// Non-zero eigenvalues of G, by increasing modulus.
    eigenvalues: Vec<Complex<f64>>,
    /// Every non-zero eigenvalue with |λ| < `radius` is in `eigenvalues`; infinite when all are.
    radius: f64,
    /// g = max |G_ii|, the Gershgorin radius.
    gershgorin: f64,
    /// Whether G's spectrum is known to be real ([`Generator::has_real_spectrum`]).
    real: bool,
}

/// A quantity known to lie in `lower..=upper`; exact when the two meet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bounds {
    pub(crate) lower: f64,
    pub(crate) upper: f64,
}

impl Bounds {
    pub(crate) fn is_exact(&self) -> bool {
        self.lower >= self.upper
    }
}

impl NearZero {
    /// The spectrum of a generator whose non-zero eigenvalues are all known (`radius` = ∞).
    pub(crate) fn complete(eigenvalues: Vec<Complex<f64>>, gershgorin: f64) -> Self {
        let mut eigenvalues = eigenvalues;
        eigenvalues.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        Self {
            eigenvalues,
            radius: f64::INFINITY,
            gershgorin,
            real: false,
        }
    }

    /// The non-zero eigenvalues found, by increasing modulus.
    pub(crate) fn eigenvalues(&self) -> &[Complex<f64>] {
        &self.eigenvalues
    }

    /// Every non-zero eigenvalue of modulus below this was found (∞: all were).
    pub(crate) fn radius(&self) -> f64 {
        self.radius
    }

    /// Bounds on min over the non-zero eigenvalues of −Re λ (the rate of Lemma 3.3.2 for γ = 1);
    /// `None` without non-zero eigenvalues. The upper end is the best eigenvalue found (∞ if
    /// none); the lower end also allows for those not found.
    pub(crate) fn rate_bounds(&self) -> Option<Bounds> {
        let found = self
            .eigenvalues
            .iter()
            .map(|l| -l.re)
            .fold(f64::INFINITY, f64::min);
        let unfound = match (self.radius.is_finite(), self.real) {
            (false, _) => f64::INFINITY,
            // Real and not found: λ ≤ −R.
            (true, true) => self.radius,
            // In the disc and not found: −Re λ ≥ |λ|²/2g ≥ R²/2g.
            (true, false) => self.radius * self.radius / (2.0 * self.gershgorin),
        };
        match found.is_finite() || unfound.is_finite() {
            true => Some(Bounds {
                lower: found.min(unfound),
                upper: found,
            }),
            false => None,
        }
    }

    /// Bounds on max over the non-zero eigenvalues of |1 + tλ| (the per-step factor of the
    /// matrix I + tG); `None` without non-zero eigenvalues.
    pub(crate) fn factor_bounds(&self, t: f64) -> Option<Bounds> {
        let one = Complex::new(1.0, 0.0);
        let found = self
            .eigenvalues
            .iter()
            .map(|l| (one + l * t).norm())
            .fold(f64::NEG_INFINITY, f64::max);
        let g = self.gershgorin;
        let unfound = if !self.radius.is_finite() {
            f64::NEG_INFINITY
        } else if self.real {
            // Real and not found: λ in [−2g, −R], |1 + tλ| largest at an end.
            (1.0 - t * self.radius).abs().max((1.0 - 2.0 * t * g).abs())
        } else if t * g <= 1.0 {
            (1.0 - t * self.radius * self.radius * (1.0 - t * g) / g)
                .max(0.0)
                .sqrt()
        } else {
            // The Gershgorin discs of I + tG reach out to |1 − tg| + tg = 2tg − 1.
            2.0 * t * g - 1.0
        };
        match found.is_finite() || unfound.is_finite() {
            true => Some(Bounds {
                lower: found.max(0.0),
                upper: found.max(unfound),
            }),
            false => None,
        }
    }
}

/// The non-zero eigenvalues of `generator` nearest zero, by Arnoldi on its inverse on ker νᵀ.
/// `root` is a root of the graph (a node reaching all others) and `nu` the left null vector
/// (νᵀG = 0, Σν = 1). Arnoldi grows its basis until `enough` accepts the eigenvalues found, the
/// Krylov space is exhausted (then every eigenvalue is known) or the basis reaches its cap
/// (min(n − 1, 400) vectors, fewer for graphs of more than 100,000 nodes); the result's
/// bounds say how far the found eigenvalues settle the rate and factor.
pub(crate) fn near_zero_spectrum(
    generator: &Generator,
    root: usize,
    nu: &[f64],
    enough: impl Fn(&NearZero) -> bool,
) -> Result<NearZero, AnalysisError> {
    let n = generator.size();
    let gershgorin = generator.largest_diagonal();
    let real = generator.has_real_spectrum();
    let dim = n.saturating_sub(1);
    if dim == 0 {
        return Ok(NearZero::complete(Vec::new(), gershgorin));
    }
    let nodes: Vec<usize> = (0..n).filter(|&v| v != root).collect();
    let lu = GroundedLu::new(generator, &nodes)?;
    let project = |x: &mut [f64]| {
        let s: f64 = nu.iter().zip(x.iter()).map(|(a, b)| a * b).sum();
        x.iter_mut().for_each(|v| *v -= s);
    };
    // x = G⁻¹y on ker νᵀ: ground at the root (x_root = 0, B x = −y with B = −G off the root),
    // then move along 1 (G1 = 0) back into ker νᵀ.
    let apply_inverse = |y: &[f64], x: &mut [f64]| {
        let minus_y: Vec<f64> = y.iter().map(|v| -v).collect();
        lu.solve(&minus_y, x);
        x[root] = 0.0;
        project(x);
    };
    let max_steps = dim.min(MAX_KRYLOV).min((KRYLOV_MEMORY / n).max(MIN_KRYLOV));
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(max_steps + 1);
    let mut hessenberg = DMatrix::<f64>::zeros(max_steps + 1, max_steps);
    let mut rng = ChaCha8Rng::seed_from_u64(START_SEED);
    let mut start: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    project(&mut start);
    let norm = norm2(&start);
    start.iter_mut().for_each(|v| *v /= norm);
    basis.push(start);
    let mut w = vec![0.0; n];
    for j in 0..max_steps {
        apply_inverse(&basis[j], &mut w);
        let before = norm2(&w);
        let coefficients = orthogonalize(&mut w, &basis);
        for (i, c) in coefficients.iter().enumerate() {
            hessenberg[(i, j)] = *c;
        }
        let beta = norm2(&w);
        let steps = j + 1;
        // A Krylov space of a generic start vector that closes holds every distinct eigenvalue.
        let exhausted = steps == dim || beta <= 1e-12 * before;
        if !exhausted {
            hessenberg[(steps, j)] = beta;
            basis.push(w.iter().map(|v| v / beta).collect());
        }
        let check = exhausted || steps == max_steps || is_check_point(steps);
        if check {
            let h = hessenberg.view((0, 0), (steps, steps)).into_owned();
            let residual_scale = if exhausted { 0.0 } else { beta };
            let found = converged_ritz_values(&h, residual_scale, exhausted)?;
            let near = NearZero::from_ritz(found, exhausted, gershgorin, real);
            if exhausted || steps == max_steps || enough(&near) {
                return Ok(near);
            }
        }
    }
    // Unreachable in practice: the loop returns at steps == max_steps at the latest.
    Ok(NearZero {
        eigenvalues: Vec::new(),
        radius: 0.0,
        gershgorin,
        real,
    })
}

impl NearZero {
    /// From the converged Ritz values θ of G⁻¹ (largest modulus first): λ = 1/θ. Every
    /// eigenvalue of G lies in the disc |λ + g| ≤ g (it holds each Gershgorin disc
    /// |λ + g_i| ≤ g_i); a Ritz value outside it is an artefact of rounding on a badly
    /// non-normal matrix and is dropped. On a `real` spectrum the imaginary part of λ is
    /// rounding and is dropped too.
    fn from_ritz(ritz: Vec<Complex<f64>>, exhausted: bool, gershgorin: f64, real: bool) -> Self {
        let centre = Complex::new(gershgorin, 0.0);
        let eigenvalues: Vec<Complex<f64>> = ritz
            .iter()
            .map(|t| t.inv())
            .map(|l| match real {
                true => Complex::new(l.re, 0.0),
                false => l,
            })
            .filter(|l| (l + centre).norm() <= gershgorin * (1.0 + GERSHGORIN_SLACK))
            .collect();
        let radius = match (exhausted, eigenvalues.last()) {
            (true, _) => f64::INFINITY,
            (false, Some(l)) => l.norm(),
            (false, None) => 0.0,
        };
        Self {
            eigenvalues,
            radius,
            gershgorin,
            real,
        }
    }

    /// Whether G's spectrum is known to be real (then the certificate needs no margin: see the
    /// module documentation).
    pub(crate) fn is_real(&self) -> bool {
        self.real
    }
}

/// Whether to extract Ritz values at basis size `steps`: every 8 steps up to 64, then at
/// about every 1.5-fold growth, so that the O(m³) extractions cost no more than the steps.
fn is_check_point(steps: usize) -> bool {
    match steps {
        0..=64 => steps.is_multiple_of(8),
        _ => [96, 144, 216, 324].contains(&steps),
    }
}

/// The Ritz values of the m×m Hessenberg matrix `h` by decreasing modulus, up to the first one
/// whose residual β·|e_mᵀy|/‖y‖ (y its eigenvector in `h`) exceeds [`RITZ_TOLERANCE`]·|θ|. With
/// an exhausted Krylov space every Ritz value is an eigenvalue and all are returned.
///
/// The eigenvectors come from the complex Schur form h = Q T Q*: for T's k-th diagonal entry,
/// back substitution in the leading k×k block gives x with T x = T_kk x, and y = Q x has
/// ‖y‖ = ‖x‖ — O(m²) per Ritz value.
fn converged_ritz_values(
    h: &DMatrix<f64>,
    beta: f64,
    exhausted: bool,
) -> Result<Vec<Complex<f64>>, AnalysisError> {
    let m = h.nrows();
    let hc = h.map(|x| Complex::new(x, 0.0));
    let (q, t) = schur(hc)?.unpack();
    let mut order: Vec<usize> = (0..m).filter(|&k| t[(k, k)].norm() > 0.0).collect();
    order.sort_by(|&a, &b| {
        let (ta, tb) = (t[(a, a)], t[(b, b)]);
        tb.norm()
            .total_cmp(&ta.norm())
            .then(tb.im.total_cmp(&ta.im))
    });
    if exhausted {
        return Ok(order.iter().map(|&k| t[(k, k)]).collect());
    }
    let scale = h.abs().max().max(f64::MIN_POSITIVE);
    let mut converged = Vec::new();
    for k in order {
        let theta = t[(k, k)];
        let mut x = vec![Complex::new(0.0, 0.0); k + 1];
        x[k] = Complex::new(1.0, 0.0);
        for i in (0..k).rev() {
            let s: Complex<f64> = (i + 1..=k).map(|j| t[(i, j)] * x[j]).sum();
            let mut gap = t[(i, i)] - theta;
            if gap.norm() < f64::EPSILON * scale {
                gap = Complex::new(f64::EPSILON * scale, 0.0);
            }
            x[i] = -s / gap;
        }
        let last: Complex<f64> = (0..=k).map(|j| q[(m - 1, j)] * x[j]).sum();
        let norm = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let residual = beta * last.norm() / norm;
        if residual.is_nan() || residual > RITZ_TOLERANCE * theta.norm() {
            break;
        }
        converged.push(theta);
    }
    Ok(converged)
}

fn norm2(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Orthogonalises `w` against the orthonormal `basis` by classical Gram–Schmidt, twice (stable
/// to rounding), and returns the coefficients removed.
fn orthogonalize(w: &mut [f64], basis: &[Vec<f64>]) -> Vec<f64> {
    let mut total = vec![0.0; basis.len()];
    for _ in 0..2 {
        let coefficients: Vec<f64> = basis
            .iter()
            .map(|v| v.iter().zip(w.iter()).map(|(a, b)| a * b).sum())
            .collect();
        for (v, c) in basis.iter().zip(&coefficients) {
            for (x, b) in w.iter_mut().zip(v) {
                *x -= c * b;
            }
        }
        for (t, c) in total.iter_mut().zip(&coefficients) {
            *t += c;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Digraph;
    use std::f64::consts::PI;

    fn ring_nu(n: usize) -> Vec<f64> {
        vec![1.0 / n as f64; n]
    }

    #[test]
    fn the_directed_ring_gives_its_closed_form_eigenvalues() {
        let n = 2000;
        let g = Digraph::ring(n, 1.0).unwrap();
        let generator = Generator::continuous(&g);
        let near = near_zero_spectrum(&generator, 0, &ring_nu(n), |z| {
            z.rate_bounds().is_some_and(|b| b.is_exact())
        })
        .unwrap();
        // C = −L with L's eigenvalues 1 − e^{2πik/n}: the nearest zero are k = ±1, ±2, …
        let exact = |k: f64| {
            Complex::new(-(1.0 - (2.0 * PI * k / n as f64).cos()), 0.0)
                + Complex::new(0.0, (2.0 * PI * k / n as f64).sin())
        };
        let found = near.eigenvalues();
        assert!(found.len() >= 4, "{found:?}");
        for l in &found[..4] {
            let nearest = [1.0, -1.0, 2.0, -2.0]
                .map(exact)
                .into_iter()
                .min_by(|a, b| (a - l).norm().total_cmp(&(b - l).norm()))
                .unwrap();
            assert!(
                (l - nearest).norm() < 1e-9 * nearest.norm(),
                "{l} vs {nearest}"
            );
        }
        assert!((found[3].norm() - exact(2.0).norm()).abs() < 1e-9 * exact(2.0).norm());
        let rate = near.rate_bounds().unwrap();
        assert!(rate.is_exact());
        let closed = 1.0 - (2.0 * PI / n as f64).cos();
        assert!(
            (rate.upper - closed).abs() < 1e-6 * closed,
            "{} vs {closed}",
            rate.upper
        );
        // The Euler factor at h = 0.01: |1 − t + t e^{2πi/n}|.
        let t = 0.01;
        let factor = near.factor_bounds(t).unwrap();
        let closed = Complex::new(1.0 - t, 0.0) + Complex::from_polar(t, 2.0 * PI / n as f64);
        assert!(factor.is_exact(), "{factor:?}");
        assert!((factor.upper - closed.norm()).abs() < 1e-13);
    }

    #[test]
    fn an_unconvincing_spectrum_gives_honest_bounds() {
        // Found λ = −1 only, all others of modulus ≥ 1 with g = 2: x ≥ 1/4.
        let near = NearZero {
            eigenvalues: vec![Complex::new(-1.0, 0.0)],
            radius: 1.0,
            gershgorin: 2.0,
            real: false,
        };
        let rate = near.rate_bounds().unwrap();
        assert_eq!((rate.lower, rate.upper), (0.25, 1.0));
        assert!(!rate.is_exact());
        // t = 0.1: found |1 − 0.1| = 0.9; unfound ≤ sqrt(1 − 0.1·1·0.8/2) = sqrt(0.96).
        let factor = near.factor_bounds(0.1).unwrap();
        assert!((factor.lower - 0.9).abs() < 1e-15);
        assert!((factor.upper - 0.96f64.sqrt()).abs() < 1e-15);
        // tg > 1: only the Gershgorin reach 2tg − 1.
        assert!((near.factor_bounds(1.0).unwrap().upper - 3.0).abs() < 1e-15);
    }

    #[test]
    fn a_real_spectrum_needs_no_margin() {
        // Found λ = −1 only, the others real in [−2g, −1] = [−4, −1].
        let near = NearZero {
            eigenvalues: vec![Complex::new(-1.0, 0.0)],
            radius: 1.0,
            gershgorin: 2.0,
            real: true,
        };
        let rate = near.rate_bounds().unwrap();
        assert_eq!((rate.lower, rate.upper), (1.0, 1.0));
        // t = 0.1: found |1 − 0.1| = 0.9, unfound ≤ max(|1 − 0.1|, |1 − 0.4|) = 0.9.
        let factor = near.factor_bounds(0.1).unwrap();
        assert!(factor.is_exact(), "{factor:?}");
        assert!((factor.upper - 0.9).abs() < 1e-15);
        // t = 0.6: found 0.4, the far end |1 − 2.4| = 1.4 may be there.
        let factor = near.factor_bounds(0.6).unwrap();
        assert!((factor.lower - 0.4).abs() < 1e-15);
        assert!((factor.upper - 1.4).abs() < 1e-15);
    }

    #[test]
    fn the_bidirectional_ring_stops_at_its_algebraic_connectivity() {
        let n = 3000;
        let g = Digraph::bidirectional_ring(n, 1.0).unwrap();
        let generator = Generator::continuous(&g);
        assert!(generator.has_real_spectrum());
        let near = near_zero_spectrum(&generator, 0, &ring_nu(n), |z| {
            z.rate_bounds().is_some_and(|b| b.is_exact())
        })
        .unwrap();
        // L's eigenvalues 2 − 2cos(2πk/n); the first check point already settles k = 1.
        let closed = 2.0 - 2.0 * (2.0 * PI / n as f64).cos();
        let rate = near.rate_bounds().unwrap();
        assert!(rate.is_exact());
        assert!(
            (rate.upper - closed).abs() < 1e-8 * closed,
            "{rate:?} vs {closed}"
        );
        assert!(near.eigenvalues().len() < 16, "{:?}", near.eigenvalues());
        assert!(!Generator::continuous(&Digraph::ring(n, 1.0).unwrap()).has_real_spectrum());
    }

    #[test]
    fn a_small_graph_exhausts_its_krylov_space() {
        let g = crate::examples::six_vehicles();
        let generator = Generator::continuous(&g);
        let nu = crate::equilibrium::continuous_nu(&g).unwrap();
        let near = near_zero_spectrum(&generator, 0, nu.as_slice(), |_| false).unwrap();
        assert_eq!(near.radius(), f64::INFINITY);
        assert_eq!(near.eigenvalues().len(), 5);
        let dense = crate::rate::ContinuousSpectrum::dense(&g).unwrap();
        for l in dense.nonzero() {
            assert!(
                near.eigenvalues().iter().any(|m| (m - l).norm() < 1e-10),
                "{l} not found in {:?}",
                near.eigenvalues()
            );
        }
    }
}
