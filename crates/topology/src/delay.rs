//! Link delays in the sampled consensus law — the open question of time delay that Chapter 6
//! names.
//!
//! The agents run the forward-Euler form of (3.3) at step h with gain γ (C replaced by γC as in
//! Sec. 3.3.1). With a uniform delay of d ticks on every link there are two laws:
//!
//! - [`DelayedLaw::NeighboursDelayed`]: own value now, neighbours' values d ticks old,
//!   ξ_i[k+1] = ξ_i[k] + hγ Σ_j σ_ij (ξ_j[k−d] − ξ_i[k]);
//! - [`DelayedLaw::SelfDelayed`] (Olfati-Saber and Murray, IEEE TAC 2004): the whole difference
//!   d ticks old, ξ_i[k+1] = ξ_i[k] + hγ Σ_j σ_ij (ξ_j[k−d] − ξ_i[k−d]).
//!
//! For k < d the delayed values do not exist yet and the links are skipped, so ξ[k] = ξ(0) for
//! k ≤ d. From k = d on, each law is linear and time-invariant on the augmented state
//! X[k] = (ξ[k], ξ[k−1], …, ξ[k−d]) ∈ ℝ^{n(d+1)}, X[k+1] = M X[k], starting from the history
//! X[d] = (ξ(0), …, ξ(0)). With Δ = diag(Σ_j σ_ij) and A = (σ_ij), so that C = A − Δ, M has the
//! shift blocks X_j[k+1] = X_{j−1}[k] (j = 1…d) and the first block row
//! [I − hγΔ, 0, …, 0, hγA] (neighbours delayed) or [I, 0, …, 0, hγC] (self delayed).
//!
//! **The consensus value.** M1 = 1, and with ν the left null vector of C (Lemma 3.3.2) the left
//! eigenvector of M for 1 is w = (ν, hγAᵀν, …, hγAᵀν) (neighbours delayed: block 0 of wᵀM is
//! νᵀ(I − hγΔ) + hγνᵀA = νᵀ + hγνᵀC = νᵀ, blocks 1…d−1 pass w on, block d is hγνᵀA) or
//! w = (ν, 0, …, 0) (self delayed, since νᵀC = 0). When 1 is the only eigenvalue on or outside
//! the unit circle, X[k] → 1 wᵀX[d] / wᵀ1, so every agent converges to
//!
//! Σ_j c_j ξ_j(0),   c = (ν + d·hγ Aᵀν) / (1 + d·hγ νᵀΔ1)   (neighbours delayed),
//!
//! and to νᵀξ(0) (self delayed: νᵀξ[k] is conserved). The neighbour delay moves the equilibrium
//! towards what the roots hear; the self delay does not move it.
//!
//! **The rate** is the second-largest eigenvalue modulus of M per tick (−ln of it per h
//! seconds). For the neighbour-delayed law it comes from the dense n(d+1)×n(d+1) matrix; the
//! self-delayed law splits per eigenvalue ℓ of L = −C into z^{d+1} − z^d + hγℓ = 0.
//!
//! **Margins of the self-delayed law.** Continuous, ξ̇ = −γLξ(t − τ): per ℓ = |ℓ|e^{iψ},
//! s + γℓe^{−sτ} = 0 has a root on the imaginary axis first at τ = (π/2 − |ψ|)/(γ|ℓ|) (s = iω
//! forces |ω| = γ|ℓ| and ωτ = π/2 ± ψ), and the roots of this retarded equation move
//! continuously from those of τ = 0, so consensus holds iff τ < τ* = min_ℓ (π/2 − |ψ|)/(γ|ℓ|):
//! π/(2γλ_max(L)) on undirected graphs. Sampled: z^{d+1} − z^d + κℓ (κ = hγ) has a root
//! z = e^{iφ} iff κℓ = z^d(1 − z); since arg(z^d(1 − z)) = (d + ½)φ − π/2 and |1 − z| = 2 sin(φ/2),
//! the crossings are at φ = (ψ + π/2 + 2πm)/(d + ½), and the smallest one, nearest φ = 0 or 2π,
//! is at κ_ℓ(d) = 2 sin((π/2 − |ψ|)/(2d + 1))/|ℓ|. For κ → 0 every root is inside (z ≈ 1 − κℓ
//! and d roots near 0) and the roots move continuously, so the sampled law converges iff
//! hγ < κ*(d) = min_ℓ κ_ℓ(d) — exact, and decreasing in d (d = 0 gives the forward-Euler bound
//! 2Re ℓ/|ℓ|²; d·h → τ* as h → 0).

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Complex, DMatrix};
use serde::Serialize;

use crate::equilibrium::{check_initial, continuous_nu};
use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::laplacian::{WHOLE_SPECTRUM_LIMIT, nonzero_laplacian_eigenvalues};
use crate::rate::complex_eigenvalues;
use crate::schur::schur;

/// Which values a delayed link carries into the sampled law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DelayedLaw {
    /// ξ_i[k+1] = ξ_i[k] + hγ Σ_j σ_ij (ξ_j[k−d] − ξ_i[k]): the agent's own value is current.
    NeighboursDelayed,
    /// ξ_i[k+1] = ξ_i[k] + hγ Σ_j σ_ij (ξ_j[k−d] − ξ_i[k−d]) (Olfati-Saber and Murray 2004).
    SelfDelayed,
}

/// The sampled consensus law with a uniform link delay of d ticks, predicted exactly from its
/// augmented system (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct DelayAnalysis {
    /// The law analysed.
    pub law: DelayedLaw,
    /// The delay d, ticks.
    pub delay_ticks: usize,
    /// The step h, seconds.
    pub step_secs: f64,
    /// The gain γ.
    pub gamma: f64,
    /// c with the consensus value Σ_j c_j ξ_j(0), from the left eigenvector of the augmented
    /// matrix for 1 (sums to 1); `None` without a spanning tree.
    pub consensus_weights: Option<Vec<f64>>,
    /// The second-largest eigenvalue modulus of the augmented matrix: the disagreement factor
    /// per tick; `None` without a spanning tree or for a single agent.
    pub factor_per_tick: Option<f64>,
}

impl DelayAnalysis {
    /// Analyses `law` on `graph` at gain γ, step `h` seconds and delay `delay_ticks`. The
    /// neighbour-delayed rate needs the eigenvalues of an n(d+1)-square matrix and is refused
    /// above [`WHOLE_SPECTRUM_LIMIT`] rows; the self-delayed one needs L's whole spectrum.
    ///
    /// ```
    /// use topology::{DelayAnalysis, DelayedLaw, Digraph};
    /// // Agent 2 follows agent 1 through a link 3 ticks late: consensus on ξ_1(0) either way.
    /// let g = Digraph::line(2, 1.0).unwrap();
    /// let a = DelayAnalysis::new(&g, DelayedLaw::NeighboursDelayed, 1.0, 0.1, 3).unwrap();
    /// assert_eq!(a.predicted(&[vec![1.0], vec![5.0]]).unwrap(), Some(vec![1.0]));
    /// // Agent 2 runs ξ_2[k+1] = 0.9ξ_2[k] + 0.1ξ_1[k−3]: factor 0.9 per tick.
    /// assert!((a.factor_per_tick.unwrap() - 0.9).abs() < 1e-9);
    /// assert!(a.converges());
    /// ```
    pub fn new(
        graph: &Digraph,
        law: DelayedLaw,
        gamma: f64,
        h: f64,
        delay_ticks: usize,
    ) -> Result<Self, AnalysisError> {
        check_law(gamma, h)?;
        let n = graph.agents();
        let d = delay_ticks;
        let kappa = h * gamma;
        let mut analysis = Self {
            law,
            delay_ticks: d,
            step_secs: h,
            gamma,
            consensus_weights: None,
            factor_per_tick: None,
        };
        let Some(nu) = continuous_nu(graph) else {
            return Ok(analysis);
        };
        analysis.consensus_weights = Some(match law {
            DelayedLaw::SelfDelayed => nu.iter().copied().collect(),
            DelayedLaw::NeighboursDelayed => {
                // c ∝ ν + d·hγ·Aᵀν, normalised by wᵀ1 = 1 + d·hγ·νᵀΔ1.
                let mut c: Vec<f64> = nu.iter().copied().collect();
                let mut total = 1.0;
                for e in graph.edges() {
                    let flow = d as f64 * kappa * nu[e.to] * e.weight;
                    c[e.from] += flow;
                    total += flow;
                }
                c.iter().map(|x| x / total).collect()
            }
        });
        if n > 1 {
            analysis.factor_per_tick = Some(match law {
                DelayedLaw::NeighboursDelayed => {
                    second_largest_modulus(&augmented_matrix(graph, law, kappa, d)?)?
                }
                DelayedLaw::SelfDelayed => {
                    let eigenvalues =
                        nonzero_laplacian_eigenvalues(graph, "the self-delayed rate")?
                            .unwrap_or_default();
                    let mut largest: f64 = 0.0;
                    for l in eigenvalues {
                        largest = largest.max(delayed_root_modulus(l * kappa, d)?);
                    }
                    largest
                }
            });
        }
        Ok(analysis)
    }

    /// Whether the law reaches consensus: a spanning tree and every eigenvalue of the augmented
    /// matrix but the simple 1 strictly inside the unit circle.
    ///
    /// ```
    /// use topology::{DelayAnalysis, DelayedLaw, Digraph};
    /// // Undirected ring of 4 at hγ = 0.3: the self-delayed law stands d = 0 (κ* = 0.5) but not
    /// // d = 1 (κ* = 0.25); with only the neighbours delayed it still converges.
    /// let g = Digraph::bidirectional_ring(4, 1.0).unwrap();
    /// let at = |law, d| DelayAnalysis::new(&g, law, 3.0, 0.1, d).unwrap().converges();
    /// assert!(at(DelayedLaw::SelfDelayed, 0) && !at(DelayedLaw::SelfDelayed, 1));
    /// assert!(at(DelayedLaw::NeighboursDelayed, 1));
    /// ```
    pub fn converges(&self) -> bool {
        self.factor_per_tick.is_some_and(|f| f < 1.0)
    }

    /// −ln(factor)/h, 1/s (negative: the disagreement grows).
    ///
    /// ```
    /// use topology::{DelayAnalysis, DelayedLaw, Digraph};
    /// let g = Digraph::line(2, 1.0).unwrap();
    /// let a = DelayAnalysis::new(&g, DelayedLaw::SelfDelayed, 1.0, 0.1, 0).unwrap();
    /// assert!((a.rate_per_sec().unwrap() - 0.9f64.ln() / -0.1).abs() < 1e-12);
    /// ```
    pub fn rate_per_sec(&self) -> Option<f64> {
        self.factor_per_tick.map(|f| -f.ln() / self.step_secs)
    }

    /// The consensus value Σ_j c_j ξ_j(0) for vector-valued states (one row per agent);
    /// `Ok(None)` without a spanning tree. Meaningful when [`converges`](Self::converges).
    ///
    /// ```
    /// use topology::{DelayAnalysis, DelayedLaw, Digraph};
    /// // Two agents listening to each other, h·γ = 0.1, delay 2: c = (ν + 2·0.1·Aᵀν)/(1 + 0.2)
    /// // with ν = (½, ½) — still the average, by symmetry.
    /// let g = Digraph::bidirectional_ring(2, 1.0).unwrap();
    /// let a = DelayAnalysis::new(&g, DelayedLaw::NeighboursDelayed, 1.0, 0.1, 2).unwrap();
    /// let value = a.predicted(&[vec![0.0], vec![1.0]]).unwrap().unwrap();
    /// assert!((value[0] - 0.5).abs() < 1e-15);
    /// ```
    pub fn predicted(&self, initial: &[Vec<f64>]) -> Result<Option<Vec<f64>>, AnalysisError> {
        let Some(c) = &self.consensus_weights else {
            return Ok(None);
        };
        let p = check_initial(initial, c.len())?;
        let mut value = vec![0.0; p];
        for (weight, row) in c.iter().zip(initial) {
            for (v, x) in value.iter_mut().zip(row) {
                *v += weight * x;
            }
        }
        Ok(Some(value))
    }
}

/// The delay margins of the self-delayed law (see the module documentation), from every
/// non-zero eigenvalue of L.
#[derive(Debug, Clone, PartialEq)]
pub struct SelfDelayMargins {
    /// The non-zero eigenvalues ℓ of L = −C.
    eigenvalues: Vec<Complex<f64>>,
}

impl SelfDelayMargins {
    /// The margins of `graph`; `Ok(None)` without a spanning tree (no delay gives consensus).
    /// Dense: refused above [`WHOLE_SPECTRUM_LIMIT`] agents.
    ///
    /// ```
    /// use topology::{Digraph, SelfDelayMargins};
    /// // Undirected ring of 4: λ_max(L) = 4, τ* = π/(2γ·4).
    /// let m = SelfDelayMargins::new(&Digraph::bidirectional_ring(4, 1.0).unwrap()).unwrap().unwrap();
    /// assert!((m.continuous_secs(2.0) - std::f64::consts::PI / 16.0).abs() < 1e-12);
    /// ```
    pub fn new(graph: &Digraph) -> Result<Option<Self>, AnalysisError> {
        Ok(nonzero_laplacian_eigenvalues(graph, "the delay margin")?
            .map(|eigenvalues| Self { eigenvalues }))
    }

    /// τ*, seconds: the continuous law ξ̇ = −γLξ(t − τ) reaches consensus iff τ < τ*;
    /// min over ℓ of (π/2 − |arg ℓ|)/(γ|ℓ|), π/(2γλ_max(L)) on undirected graphs. Infinite for a
    /// single agent.
    ///
    /// ```
    /// use topology::{Digraph, SelfDelayMargins};
    /// // Directed ring of 4: ℓ = 1 − e^{iπk/2}; ℓ = 1 ± i gives (π/2 − π/4)/(γ√2).
    /// let m = SelfDelayMargins::new(&Digraph::ring(4, 1.0).unwrap()).unwrap().unwrap();
    /// let expected = std::f64::consts::FRAC_PI_4 / 2f64.sqrt();
    /// assert!((m.continuous_secs(1.0) - expected).abs() < 1e-12);
    /// ```
    pub fn continuous_secs(&self, gamma: f64) -> f64 {
        self.eigenvalues
            .iter()
            .map(|l| (FRAC_PI_2 - l.arg().abs()) / (gamma * l.norm()))
            .fold(f64::INFINITY, f64::min)
    }

    /// κ*(d): the sampled law with delay `delay_ticks` reaches consensus iff hγ < κ*(d) =
    /// min over ℓ of 2 sin((π/2 − |arg ℓ|)/(2d + 1))/|ℓ|. Infinite for a single agent.
    ///
    /// ```
    /// use topology::{Digraph, SelfDelayMargins};
    /// let m = SelfDelayMargins::new(&Digraph::bidirectional_ring(4, 1.0).unwrap()).unwrap().unwrap();
    /// // d = 0 is forward Euler: hγ < 2/λ_max = 1/2; d = 1: 2 sin(π/6)/4 = 1/4.
    /// assert!((m.sampled_gain(0) - 0.5).abs() < 1e-15 && (m.sampled_gain(1) - 0.25).abs() < 1e-15);
    /// ```
    pub fn sampled_gain(&self, delay_ticks: usize) -> f64 {
        let odd = (2 * delay_ticks + 1) as f64;
        self.eigenvalues
            .iter()
            .map(|l| 2.0 * ((FRAC_PI_2 - l.arg().abs()) / odd).sin() / l.norm())
            .fold(f64::INFINITY, f64::min)
    }

    /// The largest delay d (ticks) at which the sampled law at gain γ and step h still reaches
    /// consensus (hγ < κ*(d)); `None` if even d = 0 does not, `Some(usize::MAX)` for a single
    /// agent. γ and h must be finite and positive.
    ///
    /// ```
    /// use topology::{Digraph, SelfDelayMargins};
    /// let m = SelfDelayMargins::new(&Digraph::bidirectional_ring(4, 1.0).unwrap()).unwrap().unwrap();
    /// // hγ = 0.01: 2 sin(π/(2(2d+1)))/4 > 0.01 up to d = 38.
    /// assert_eq!(m.largest_delay_ticks(1.0, 0.01).unwrap(), Some(38));
    /// assert_eq!(m.largest_delay_ticks(1.0, 0.6).unwrap(), None);
    /// ```
    pub fn largest_delay_ticks(&self, gamma: f64, h: f64) -> Result<Option<usize>, AnalysisError> {
        check_law(gamma, h)?;
        let kappa = h * gamma;
        if self.eigenvalues.is_empty() {
            return Ok(Some(usize::MAX));
        }
        if kappa >= self.sampled_gain(0) {
            return Ok(None);
        }
        // Per ℓ: hγ < 2 sin(θ/(2d+1))/|ℓ| ⇔ 2d + 1 < θ / asin(hγ|ℓ|/2), θ = π/2 − |arg ℓ|.
        let estimate = self
            .eigenvalues
            .iter()
            .map(|l| {
                let theta = FRAC_PI_2 - l.arg().abs();
                let x = theta / (kappa * l.norm() / 2.0).min(1.0).asin();
                ((x - 1.0) / 2.0).max(0.0)
            })
            .fold(f64::INFINITY, f64::min);
        // Settle the rounding of the estimate on the exact test, κ*(d) decreasing in d.
        let mut d = estimate.floor().min(usize::MAX as f64 / 4.0) as usize;
        while d > 0 && kappa >= self.sampled_gain(d) {
            d -= 1;
        }
        while kappa < self.sampled_gain(d + 1) {
            d += 1;
        }
        Ok(Some(d))
    }

    /// The disagreement factor per tick of the sampled self-delayed law: the largest root
    /// modulus of z^{d+1} − z^d + hγℓ over the non-zero ℓ (0 for a single agent).
    ///
    /// ```
    /// use topology::{Digraph, SelfDelayMargins};
    /// let m = SelfDelayMargins::new(&Digraph::bidirectional_ring(4, 1.0).unwrap()).unwrap().unwrap();
    /// // hγ just under κ*(1) = 1/4: barely inside; just over: outside.
    /// assert!(m.factor_per_tick(1.0, 0.249, 1).unwrap() < 1.0);
    /// assert!(m.factor_per_tick(1.0, 0.251, 1).unwrap() > 1.0);
    /// ```
    pub fn factor_per_tick(
        &self,
        gamma: f64,
        h: f64,
        delay_ticks: usize,
    ) -> Result<f64, AnalysisError> {
        check_law(gamma, h)?;
        let mut largest: f64 = 0.0;
        for &l in &self.eigenvalues {
            largest = largest.max(delayed_root_modulus(l * (h * gamma), delay_ticks)?);
        }
        Ok(largest)
    }
}

fn check_law(gamma: f64, h: f64) -> Result<(), AnalysisError> {
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(AnalysisError::BadGain { gamma });
    }
    if !(h.is_finite() && h > 0.0) {
        return Err(AnalysisError::BadStep { secs: h });
    }
    Ok(())
}

/// The augmented matrix M on (ξ[k], …, ξ[k−d]) with κ = hγ.
pub(crate) fn augmented_matrix(
    graph: &Digraph,
    law: DelayedLaw,
    kappa: f64,
    d: usize,
) -> Result<DMatrix<f64>, AnalysisError> {
    let n = graph.agents();
    let size = n * (d + 1);
    if size > WHOLE_SPECTRUM_LIMIT {
        return Err(AnalysisError::WholeSpectrumTooLarge {
            what: "the neighbour-delayed rate (the augmented n(d+1)-square matrix)",
            agents: size,
            limit: WHOLE_SPECTRUM_LIMIT,
        });
    }
    let mut m = DMatrix::zeros(size, size);
    let last = d * n;
    for i in 0..n {
        m[(i, i)] += 1.0;
        for e in graph.in_neighbours(i) {
            let own = match law {
                DelayedLaw::NeighboursDelayed => i,
                DelayedLaw::SelfDelayed => last + i,
            };
            m[(i, own)] -= kappa * e.weight;
            m[(i, last + e.from)] += kappa * e.weight;
        }
    }
    for j in 1..=d {
        for i in 0..n {
            m[(j * n + i, (j - 1) * n + i)] = 1.0;
        }
    }
    Ok(m)
}

/// The largest modulus among the eigenvalues of `m` other than the one nearest 1.
pub(crate) fn second_largest_modulus(m: &DMatrix<f64>) -> Result<f64, AnalysisError> {
    let one = Complex::new(1.0, 0.0);
    let mut values = complex_eigenvalues(m)?;
    values.sort_by(|a, b| (a - one).norm().total_cmp(&(b - one).norm()));
    Ok(values.iter().skip(1).map(|z| z.norm()).fold(0.0, f64::max))
}

/// The largest root modulus of z^{d+1} − z^d + c, from its companion matrix.
fn delayed_root_modulus(c: Complex<f64>, d: usize) -> Result<f64, AnalysisError> {
    if d == 0 {
        return Ok((Complex::new(1.0, 0.0) - c).norm());
    }
    let size = d + 1;
    // z^{d+1} = z^d − c: first row (1, 0, …, 0, −c), ones below the diagonal.
    let mut companion = DMatrix::<Complex<f64>>::zeros(size, size);
    companion[(0, 0)] = Complex::new(1.0, 0.0);
    companion[(0, size - 1)] = -c;
    for i in 1..size {
        companion[(i, i - 1)] = Complex::new(1.0, 0.0);
    }
    let (_, t) = schur(companion)?.unpack();
    Ok((0..size).map(|k| t[(k, k)].norm()).fold(0.0, f64::max))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::examples;
    use std::f64::consts::PI;

    /// One tick of the law as written: ξ[k+1] from `now` = ξ[k] and `old` = ξ[k − d]; while
    /// `before_delay` (k < d) no link has delivered yet and ξ stays.
    pub(crate) fn step(
        graph: &Digraph,
        law: DelayedLaw,
        kappa: f64,
        before_delay: bool,
        now: &[f64],
        old: &[f64],
    ) -> Vec<f64> {
        (0..graph.agents())
            .map(|i| {
                if before_delay {
                    return now[i];
                }
                let own = match law {
                    DelayedLaw::NeighboursDelayed => now[i],
                    DelayedLaw::SelfDelayed => old[i],
                };
                let input: f64 = graph
                    .in_neighbours(i)
                    .iter()
                    .map(|e| e.weight * (old[e.from] - own))
                    .sum();
                now[i] + kappa * input
            })
            .collect()
    }

    /// The law run as written, from neighbour lists: links skipped while k < d, then the
    /// recurrence with a history buffer. Returns ξ after `steps` updates.
    pub(crate) fn simulate(
        graph: &Digraph,
        law: DelayedLaw,
        kappa: f64,
        d: usize,
        initial: &[f64],
        steps: usize,
    ) -> Vec<Vec<f64>> {
        let mut history: Vec<Vec<f64>> = vec![initial.to_vec()];
        for k in 0..steps {
            let old = &history[k.saturating_sub(d)];
            let next = step(graph, law, kappa, k < d, &history[k], old);
            history.push(next);
        }
        history
    }

    fn spread(x: &[f64]) -> f64 {
        x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min)
    }

    #[test]
    fn the_consensus_weights_are_the_left_eigenvector_of_the_augmented_matrix() {
        let g = examples::six_vehicles();
        let (kappa, d) = (0.05, 3);
        for law in [DelayedLaw::NeighboursDelayed, DelayedLaw::SelfDelayed] {
            let a = DelayAnalysis::new(&g, law, 5.0, 0.01, d).unwrap();
            let c = a.consensus_weights.clone().unwrap();
            assert!((c.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            // wᵀM = wᵀ for w built from ν as the module says, and c its block sum over wᵀ1.
            let m = augmented_matrix(&g, law, kappa, d).unwrap();
            let nu = continuous_nu(&g).unwrap();
            let n = 6;
            let mut w = nalgebra::DVector::zeros(n * (d + 1));
            for i in 0..n {
                w[i] = nu[i];
            }
            if law == DelayedLaw::NeighboursDelayed {
                for e in g.edges() {
                    for j in 1..=d {
                        w[j * n + e.from] += kappa * nu[e.to] * e.weight;
                    }
                }
            }
            let residual = (w.transpose() * &m - w.transpose()).abs().max();
            assert!(residual < 1e-15, "{law:?}: {residual}");
            let total = w.sum();
            for i in 0..n {
                let block: f64 = (0..=d).map(|j| w[j * n + i]).sum();
                assert!(
                    (block / total - c[i]).abs() < 1e-15,
                    "{law:?} agent {}",
                    i + 1
                );
            }
        }
    }

    #[test]
    fn the_neighbour_delay_moves_the_equilibrium_and_the_self_delay_does_not() {
        let g = examples::six_vehicles();
        let initial: Vec<f64> = examples::six_vehicles_initial()
            .iter()
            .map(|r| r[0])
            .collect();
        // hγ = 0.05 is below κ*(4) ≈ 0.099 of the self-delayed law.
        let (gamma, h, d) = (5.0, 0.01, 4);
        for law in [DelayedLaw::NeighboursDelayed, DelayedLaw::SelfDelayed] {
            let a = DelayAnalysis::new(&g, law, gamma, h, d).unwrap();
            assert!(a.converges(), "{law:?}");
            let rows: Vec<Vec<f64>> = initial.iter().map(|&x| vec![x]).collect();
            let predicted = a.predicted(&rows).unwrap().unwrap()[0];
            let run = simulate(&g, law, h * gamma, d, &initial, 30_000);
            let last = run.last().unwrap();
            assert!(spread(last) < 1e-12, "{law:?}: spread {}", spread(last));
            assert!(
                (last[0] - predicted).abs() < 1e-12,
                "{law:?}: {} vs {predicted}",
                last[0]
            );
            let undelayed = 1.3 / 7.0;
            match law {
                DelayedLaw::SelfDelayed => assert!((predicted - undelayed).abs() < 1e-15),
                DelayedLaw::NeighboursDelayed => assert!((predicted - undelayed).abs() > 1e-3),
            }
        }
    }

    #[test]
    fn continuous_and_sampled_margins_on_an_undirected_ring() {
        // Bidirectional ring of 6: λ_max(L) = 4, so τ* = π/(8γ).
        let g = Digraph::bidirectional_ring(6, 1.0).unwrap();
        let m = SelfDelayMargins::new(&g).unwrap().unwrap();
        let gamma = 2.0;
        let tau = m.continuous_secs(gamma);
        assert!((tau - PI / 16.0).abs() < 1e-12);
        for d in 0..20 {
            let exact = 2.0 * (PI / (2.0 * (2 * d + 1) as f64)).sin() / 4.0;
            assert!((m.sampled_gain(d) - exact).abs() < 1e-14, "d = {d}");
        }
        // As h → 0 the largest delay in seconds tends to τ*.
        for h in [1e-3, 1e-4] {
            let d = m.largest_delay_ticks(gamma, h).unwrap().unwrap();
            assert!(
                ((d as f64 * h) - tau).abs() < 2e-2 * tau,
                "h {h}: d·h = {}",
                d as f64 * h
            );
        }
        // A fine step simulates the continuous law: 10 % below τ* decays, 10 % above grows.
        let h = 1e-3;
        let initial: Vec<f64> = (0..6).map(|i| (i as f64 * 1.3).sin()).collect();
        for (factor, decays) in [(0.9, true), (1.1, false)] {
            let d = (factor * tau / h).round() as usize;
            let run = simulate(&g, DelayedLaw::SelfDelayed, h * gamma, d, &initial, 40_000);
            let (early, late) = (spread(&run[5_000]), spread(&run[40_000]));
            assert_eq!(late < early, decays, "τ = {factor}τ*: {early} → {late}");
        }
    }

    #[test]
    fn the_sampled_margin_is_exact_against_simulation() {
        for g in [
            Digraph::ring(5, 1.0).unwrap(),
            Digraph::bidirectional_ring(5, 1.0).unwrap(),
            examples::six_vehicles(),
        ] {
            let m = SelfDelayMargins::new(&g).unwrap().unwrap();
            let initial: Vec<f64> = (0..g.agents()).map(|i| (i as f64 * 0.7).cos()).collect();
            for d in [1, 4] {
                let margin = m.sampled_gain(d);
                for (factor, decays) in [(0.98, true), (1.02, false)] {
                    let kappa = margin * factor;
                    let f = m.factor_per_tick(kappa, 1.0, d).unwrap();
                    assert_eq!(f < 1.0, decays, "d {d}, hγ = {factor}κ*: factor {f}");
                    let steps = ((40.0 / f.ln().abs()).ceil() as usize + 200).min(400_000);
                    let run = simulate(&g, DelayedLaw::SelfDelayed, kappa, d, &initial, steps);
                    let (early, late) = (spread(&run[100]), spread(&run[steps]));
                    assert_eq!(late < early, decays, "d {d}, {factor}κ*: {early} → {late}");
                }
                let gamma = margin * 0.5 / 0.01;
                let largest = m.largest_delay_ticks(gamma, 0.01).unwrap().unwrap();
                assert!(largest >= d && m.sampled_gain(largest + 1) <= 0.01 * gamma);
            }
        }
    }

    #[test]
    fn bad_inputs_and_missing_trees() {
        let g = Digraph::new(3, []).unwrap();
        assert_eq!(SelfDelayMargins::new(&g), Ok(None));
        let a = DelayAnalysis::new(&g, DelayedLaw::NeighboursDelayed, 1.0, 0.01, 2).unwrap();
        assert!(!a.converges() && a.consensus_weights.is_none());
        assert_eq!(a.predicted(&[vec![1.0], vec![2.0], vec![3.0]]), Ok(None));
        let ring = Digraph::ring(3, 1.0).unwrap();
        assert_eq!(
            DelayAnalysis::new(&ring, DelayedLaw::SelfDelayed, 0.0, 0.01, 1),
            Err(AnalysisError::BadGain { gamma: 0.0 })
        );
        let e =
            DelayAnalysis::new(&ring, DelayedLaw::NeighboursDelayed, 1.0, 0.01, 700).unwrap_err();
        assert!(
            matches!(e, AnalysisError::WholeSpectrumTooLarge { agents: 2103, .. }),
            "{e}"
        );
    }
}
