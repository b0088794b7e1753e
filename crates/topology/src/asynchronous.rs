//! The exact prediction of the sampled consensus laws on a periodic asynchronous schedule: the
//! staggered start times and per-agent sample periods of Sec. 4.2.4, run on a tick grid.
//!
//! Time is the tick k = 0, 1, … of dt seconds. Agent i updates at the ticks k ≥ o_i with
//! (k − o_i) mod m_i = 0 (period m_i ≥ 1 ticks, offset o_i ticks), and every agent updating at
//! tick k uses the values from before tick k's updates. Its update is one row of a fixed matrix
//! A: row i of I + h_i γC (the sampled continuous law (3.3), step h_i = m_i·dt) or row i of D
//! (the discrete law (3.1)). So tick k applies the map M_k whose row i is A's row i for the
//! agents that update at k and the identity row for the others: ξ[k+1] = M_k ξ[k].
//!
//! From t₀ = max_i o_i on the set of agents updating at k depends only on k mod T,
//! T = lcm_i m_i (the hyperperiod), so the run is the transient Q = M_{t₀−1}⋯M₀ followed by
//! powers of the hyperperiod map P = M_{t₀+T−1}⋯M_{t₀}. With a spanning tree P is stochastic
//! with a positive diagonal (when every h_i γ Σ_j σ_ij < 1) and its graph has the same roots as
//! the graph, so 1 is a simple eigenvalue with left eigenvector π (Σπ = 1, zero off the roots)
//! and, when every other eigenvalue lies inside the unit circle, P^r → 1πᵀ: every agent
//! converges to
//!
//! πᵀ Q ξ(0) = Σ_j c_j ξ_j(0),   c = Qᵀπ,
//!
//! and the disagreement shrinks by |λ₂(P)| (the second-largest eigenvalue modulus) per
//! hyperperiod: the rate −ln|λ₂(P)|/(T·dt). With one period and one offset for everyone this is
//! the synchronous sampled law: π = ν (Lemma 3.3.2/3.3.5) and |λ₂(P)| its factor per step.
//! Unequal steps h_i and asynchronous updates preserve no average in general: the limit
//! depends on the order of the updates, which this map keeps exactly.

use nalgebra::DMatrix;

use crate::delay::second_largest_modulus;
use crate::equilibrium::{check_initial, left_null_vector_signed_on};
use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::laplacian::WHOLE_SPECTRUM_LIMIT;
use crate::matrices::discrete_matrix;
use crate::scheme::Scheme;

/// The most multiply-adds building the hyperperiod map may take; a longer hyperperiod is
/// refused (about a second of work).
pub const ASYNCHRONOUS_WORK_LIMIT: u64 = 1_000_000_000;

/// When each agent updates, in ticks: agent i at the ticks k ≥ `offset_ticks[i]` with
/// (k − offset_ticks\[i\]) mod `period_ticks[i]` = 0.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UpdateSchedule {
    period_ticks: Vec<u64>,
    offset_ticks: Vec<u64>,
}

impl UpdateSchedule {
    /// The schedule of per-agent periods m_i ≥ 1 and offsets o_i, in ticks.
    ///
    /// ```
    /// use topology::UpdateSchedule;
    /// let s = UpdateSchedule::new(vec![2, 3], vec![0, 1]).unwrap();
    /// assert_eq!((s.hyperperiod_ticks().unwrap(), s.periodic_from_tick()), (6, 1));
    /// assert!(s.updates_at(1, 4) && !s.updates_at(1, 0) && !s.is_synchronous());
    /// ```
    pub fn new(period_ticks: Vec<u64>, offset_ticks: Vec<u64>) -> Result<Self, AnalysisError> {
        if period_ticks.len() != offset_ticks.len() {
            return Err(AnalysisError::ScheduleLengths {
                periods: period_ticks.len(),
                offsets: offset_ticks.len(),
            });
        }
        if let Some(agent) = period_ticks.iter().position(|&m| m == 0) {
            return Err(AnalysisError::ZeroPeriod { agent });
        }
        Ok(Self {
            period_ticks,
            offset_ticks,
        })
    }

    /// Every one of `agents` agents at every tick from tick 0.
    pub fn every_tick(agents: usize) -> Self {
        Self {
            period_ticks: vec![1; agents],
            offset_ticks: vec![0; agents],
        }
    }

    /// Number of agents.
    pub fn agents(&self) -> usize {
        self.period_ticks.len()
    }

    /// m_i, ticks.
    pub fn period_ticks(&self) -> &[u64] {
        &self.period_ticks
    }

    /// o_i, ticks.
    pub fn offset_ticks(&self) -> &[u64] {
        &self.offset_ticks
    }

    /// Whether every agent has the same period and the same offset: the synchronous sampled
    /// law at step m·dt (starting at tick o, before which nothing moves).
    pub fn is_synchronous(&self) -> bool {
        let same = |v: &[u64]| v.windows(2).all(|w| w[0] == w[1]);
        same(&self.period_ticks) && same(&self.offset_ticks)
    }

    /// Whether agent `i` (0-based) updates at tick `k`.
    pub fn updates_at(&self, i: usize, k: u64) -> bool {
        let (m, o) = (self.period_ticks[i], self.offset_ticks[i]);
        k >= o && (k - o).is_multiple_of(m)
    }

    /// t₀ = max_i o_i: from this tick on the schedule repeats every hyperperiod.
    pub fn periodic_from_tick(&self) -> u64 {
        self.offset_ticks.iter().copied().max().unwrap_or(0)
    }

    /// T = lcm_i m_i, ticks.
    pub fn hyperperiod_ticks(&self) -> Result<u64, AnalysisError> {
        self.period_ticks.iter().try_fold(1u64, |t, &m| {
            (t / gcd(t, m))
                .checked_mul(m)
                .ok_or(AnalysisError::HyperperiodTooLong {
                    work: u64::MAX,
                    limit: ASYNCHRONOUS_WORK_LIMIT,
                })
        })
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The sampled law on a periodic schedule, predicted from its hyperperiod map (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct AsynchronousAnalysis {
    /// T, ticks.
    pub hyperperiod_ticks: u64,
    /// t₀ = max_i o_i, ticks.
    pub periodic_from_tick: u64,
    /// The tick dt, seconds.
    pub dt: f64,
    /// c = Qᵀπ (sums to 1): every agent converges to Σ_j c_j ξ_j(0); `None` without a spanning
    /// tree.
    pub consensus_weights: Option<Vec<f64>>,
    /// |λ₂(P)|: the disagreement factor per hyperperiod; `None` without a spanning tree.
    pub factor_per_hyperperiod: Option<f64>,
}

impl AsynchronousAnalysis {
    /// Analyses the law of `scheme` on `graph` at tick `dt` seconds with `schedule`. Dense:
    /// refused above [`WHOLE_SPECTRUM_LIMIT`] agents, and when building P takes more than
    /// [`ASYNCHRONOUS_WORK_LIMIT`] multiply-adds.
    ///
    /// ```
    /// use topology::{AsynchronousAnalysis, Digraph, Scheme, UpdateSchedule};
    /// // Two agents listening to each other, hγ = 0.5 per update; agent 2 starts one tick late.
    /// let g = Digraph::bidirectional_ring(2, 1.0).unwrap();
    /// let s = UpdateSchedule::new(vec![1, 1], vec![0, 1]).unwrap();
    /// let a = AsynchronousAnalysis::new(&g, Scheme::Continuous { gamma: 5.0 }, 0.1, &s).unwrap();
    /// // Tick 0: agent 1 moves half-way, to 0.5; from tick 1 on both average: they meet at 0.75.
    /// let limit = a.predicted(&[vec![0.0], vec![1.0]]).unwrap().unwrap();
    /// assert!((limit[0] - 0.75).abs() < 1e-15 && a.factor_per_hyperperiod.unwrap() < 1e-15);
    /// ```
    pub fn new(
        graph: &Digraph,
        scheme: Scheme,
        dt: f64,
        schedule: &UpdateSchedule,
    ) -> Result<Self, AnalysisError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(AnalysisError::BadStep { secs: dt });
        }
        let n = graph.agents();
        if schedule.agents() != n {
            return Err(AnalysisError::ScheduleAgents {
                schedule: schedule.agents(),
                agents: n,
            });
        }
        if n > WHOLE_SPECTRUM_LIMIT {
            return Err(AnalysisError::WholeSpectrumTooLarge {
                what: "the asynchronous prediction (the hyperperiod map's eigenvalues)",
                agents: n,
                limit: WHOLE_SPECTRUM_LIMIT,
            });
        }
        let rows = update_rows(graph, scheme, dt, schedule)?;
        let period = schedule.hyperperiod_ticks()?;
        let start = schedule.periodic_from_tick();
        // Each tick of the hyperperiod and of the transient asks every agent whether it
        // updates; each update is a sparse row times P.
        let work = (0..n)
            .map(|i| {
                let updates = period / schedule.period_ticks[i];
                updates.saturating_mul(rows[i].len() as u64 * n as u64)
            })
            .fold(
                period.saturating_add(start).saturating_mul(n as u64),
                u64::saturating_add,
            );
        if work > ASYNCHRONOUS_WORK_LIMIT {
            return Err(AnalysisError::HyperperiodTooLong {
                work,
                limit: ASYNCHRONOUS_WORK_LIMIT,
            });
        }
        let mut analysis = Self {
            hyperperiod_ticks: period,
            periodic_from_tick: start,
            dt,
            consensus_weights: None,
            factor_per_hyperperiod: None,
        };
        let roots = graph.roots();
        if roots.is_empty() {
            return Ok(analysis);
        }
        // P = M_{t₀+T−1}⋯M_{t₀}, built by applying each tick's map to the rows of I.
        let mut p = DMatrix::<f64>::identity(n, n);
        let mut updated: Vec<(usize, Vec<f64>)> = Vec::new();
        for k in start..start + period {
            updated.clear();
            for i in (0..n).filter(|&i| schedule.updates_at(i, k)) {
                let mut row = vec![0.0; n];
                for &(j, a) in &rows[i] {
                    for (r, x) in row.iter_mut().zip(p.row(j).iter()) {
                        *r += a * x;
                    }
                }
                updated.push((i, row));
            }
            for (i, row) in &updated {
                for (c, x) in row.iter().enumerate() {
                    p[(*i, c)] = *x;
                }
            }
        }
        let Some(pi) = left_null_vector_signed_on(&(&p - DMatrix::identity(n, n)), &roots) else {
            return Ok(analysis);
        };
        // cᵀ = πᵀ M_{t₀−1}⋯M₀, from the last map of the transient back to the first.
        let mut c: Vec<f64> = pi.iter().copied().collect();
        for k in (0..start).rev() {
            let mut next = c.clone();
            for i in (0..n).filter(|&i| schedule.updates_at(i, k)) {
                next[i] -= c[i];
                for &(j, a) in &rows[i] {
                    next[j] += c[i] * a;
                }
            }
            c = next;
        }
        analysis.consensus_weights = Some(c);
        analysis.factor_per_hyperperiod = Some(match n {
            1 => 0.0,
            _ => second_largest_modulus(&p)?,
        });
        Ok(analysis)
    }

    /// Whether the law reaches consensus: a spanning tree and every eigenvalue of P but the
    /// simple 1 strictly inside the unit circle.
    pub fn converges(&self) -> bool {
        self.factor_per_hyperperiod.is_some_and(|f| f < 1.0)
    }

    /// T·dt, seconds.
    pub fn hyperperiod_secs(&self) -> f64 {
        self.hyperperiod_ticks as f64 * self.dt
    }

    /// −ln|λ₂(P)|/(T·dt), 1/s (negative: the disagreement grows; infinite when P reaches
    /// consensus in one hyperperiod).
    pub fn rate_per_sec(&self) -> Option<f64> {
        self.factor_per_hyperperiod
            .map(|f| -f.ln() / self.hyperperiod_secs())
    }

    /// The limit Σ_j c_j ξ_j(0) for vector-valued states (one row per agent); `Ok(None)`
    /// without a spanning tree. Meaningful when [`converges`](Self::converges).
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

/// Row i of A as (column, entry) pairs: of I + h_i γC, or of D.
fn update_rows(
    graph: &Digraph,
    scheme: Scheme,
    dt: f64,
    schedule: &UpdateSchedule,
) -> Result<Vec<Vec<(usize, f64)>>, AnalysisError> {
    let n = graph.agents();
    match scheme {
        Scheme::Continuous { gamma } => {
            if !(gamma.is_finite() && gamma > 0.0) {
                return Err(AnalysisError::BadGain { gamma });
            }
            Ok((0..n)
                .map(|i| {
                    let h_gamma = schedule.period_ticks[i] as f64 * dt * gamma;
                    let edges = graph.in_neighbours(i);
                    let total: f64 = edges.iter().map(|e| e.weight).sum();
                    let mut row = vec![(i, 1.0 - h_gamma * total)];
                    row.extend(edges.iter().map(|e| (e.from, h_gamma * e.weight)));
                    row
                })
                .collect())
        }
        Scheme::Discrete { self_weight } => {
            let d = discrete_matrix(graph, &vec![self_weight; n])?;
            Ok((0..n)
                .map(|i| {
                    let mut row = vec![(i, d[(i, i)])];
                    row.extend(
                        graph
                            .in_neighbours(i)
                            .iter()
                            .map(|e| (e.from, d[(i, e.from)])),
                    );
                    row
                })
                .collect())
        }
        Scheme::DoubleIntegrator { .. } => Err(AnalysisError::NotAConsensusScheme),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::equilibrium::continuous_nu;
    use crate::examples;
    use crate::rate::ContinuousSpectrum;

    /// The law as the agents run it, one tick at a time, written apart from the analysis: the
    /// agents that update at tick k read the values from before tick k's updates.
    pub(crate) fn iterate(
        graph: &Digraph,
        scheme: Scheme,
        dt: f64,
        schedule: &UpdateSchedule,
        initial: &[f64],
        ticks: u64,
    ) -> Vec<f64> {
        let n = graph.agents();
        let mut x = initial.to_vec();
        for k in 0..ticks {
            let before = x.clone();
            for i in (0..n).filter(|&i| schedule.updates_at(i, k)) {
                let edges = graph.in_neighbours(i);
                x[i] = match scheme {
                    Scheme::Continuous { gamma } => {
                        let h = schedule.period_ticks()[i] as f64 * dt;
                        before[i]
                            + h * gamma
                                * edges
                                    .iter()
                                    .map(|e| e.weight * (before[e.from] - before[i]))
                                    .sum::<f64>()
                    }
                    Scheme::Discrete { self_weight } => {
                        let total: f64 = self_weight + edges.iter().map(|e| e.weight).sum::<f64>();
                        (self_weight * before[i]
                            + edges.iter().map(|e| e.weight * before[e.from]).sum::<f64>())
                            / total
                    }
                    Scheme::DoubleIntegrator { .. } => unreachable!("not a consensus law"),
                };
            }
        }
        x
    }

    /// The ring of `scenarios/consensus-ring-wall.toml`.
    fn wall_ring() -> (Digraph, UpdateSchedule) {
        let s = |a: f64, b: f64| vec![0.0, a, 0.0, 0.0, 0.0, b];
        let rows = [
            s(0.8, 0.6),
            vec![0.8, 0.0, 0.6, 0.0, 0.0, 0.0],
            vec![0.0, 0.6, 0.0, 0.6, 0.0, 0.0],
            vec![0.0, 0.0, 0.6, 0.0, 0.8, 0.0],
            vec![0.0, 0.0, 0.0, 0.8, 0.0, 0.6],
            vec![0.6, 0.0, 0.0, 0.0, 0.6, 0.0],
        ];
        let graph = Digraph::from_adjacency(&rows).unwrap();
        let schedule =
            UpdateSchedule::new(vec![40, 50, 60, 40, 50, 60], vec![50, 65, 70, 55, 60, 75])
                .unwrap();
        (graph, schedule)
    }

    #[test]
    fn the_wall_ring_converges_to_the_value_of_its_update_order() {
        let (graph, schedule) = wall_ring();
        let scheme = Scheme::Continuous { gamma: 1.0 };
        let a = AsynchronousAnalysis::new(&graph, scheme, 0.01, &schedule).unwrap();
        assert_eq!((a.hyperperiod_ticks, a.periodic_from_tick), (600, 75));
        let initial: Vec<f64> = (0..6).map(f64::from).collect();
        let rows: Vec<Vec<f64>> = initial.iter().map(|x| vec![*x]).collect();
        let limit = a.predicted(&rows).unwrap().unwrap()[0];
        // Neither the mean nor νᵀξ(0) = 2.5: the order of the updates decides.
        assert!((limit - 2.5).abs() > 0.1, "{limit}");
        let run = iterate(&graph, scheme, 0.01, &schedule, &initial, 75 + 600 * 40);
        for x in run {
            assert!((x - limit).abs() < 1e-12, "{x} vs {limit}");
        }
        let rate = a.rate_per_sec().unwrap();
        assert!(rate > 0.8 && rate < 0.95, "{rate}");
        let weights: f64 = a.consensus_weights.as_ref().unwrap().iter().sum();
        assert!((weights - 1.0).abs() < 1e-12);
    }

    #[test]
    fn one_clock_for_all_is_the_synchronous_sampled_law() {
        let graph = examples::six_vehicles();
        let (gamma, dt, m) = (5.0, 0.01, 2);
        let schedule = UpdateSchedule::new(vec![m; 6], vec![3; 6]).unwrap();
        assert!(schedule.is_synchronous());
        let a =
            AsynchronousAnalysis::new(&graph, Scheme::Continuous { gamma }, dt, &schedule).unwrap();
        assert_eq!(a.hyperperiod_ticks, m);
        let nu = continuous_nu(&graph).unwrap();
        for (c, v) in a.consensus_weights.as_ref().unwrap().iter().zip(nu.iter()) {
            assert!((c - v).abs() < 1e-12, "{c} vs {v}");
        }
        let h = m as f64 * dt;
        let factor = ContinuousSpectrum::of(&graph)
            .unwrap()
            .euler_factor(gamma, h)
            .unwrap();
        assert!((a.factor_per_hyperperiod.unwrap() - factor).abs() < 1e-9);
    }

    #[test]
    fn what_cannot_be_analysed_is_refused_with_the_reason() {
        assert_eq!(
            UpdateSchedule::new(vec![1, 0], vec![0, 0]),
            Err(AnalysisError::ZeroPeriod { agent: 1 })
        );
        let g = Digraph::ring(3, 1.0).unwrap();
        // Periods 997, 991 and 983 ticks: a hyperperiod of about 10⁹ ticks.
        let long = UpdateSchedule::new(vec![997, 991, 983], vec![0, 0, 0]).unwrap();
        let refused = AsynchronousAnalysis::new(&g, Scheme::Continuous { gamma: 1.0 }, 1e-4, &long);
        assert!(
            matches!(refused, Err(AnalysisError::HyperperiodTooLong { .. })),
            "{refused:?}"
        );
        let none = Digraph::new(3, []).unwrap();
        let s = UpdateSchedule::new(vec![1, 2, 3], vec![0, 1, 2]).unwrap();
        let a = AsynchronousAnalysis::new(&none, Scheme::Discrete { self_weight: 1.0 }, 0.1, &s)
            .unwrap();
        assert!(!a.converges() && a.consensus_weights.is_none());
    }
}
