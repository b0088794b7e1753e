//! Consensus laws of chapter 3: discrete (3.1), continuous (3.3) sampled at the tick, and
//! dynamic consensus (3.7) with a common input u(t).
//!
//! Each function computes one agent's next information state ξ_i ∈ ℝ^p from its own value
//! and the values it received this tick from its in-neighbours, `(weight, ξ_j)` in sender
//! order. The caller decides which neighbours are present (G_ij of (3.1)/(3.3) — a dropped or
//! delayed-past-start message simply leaves that neighbour out). Sums run in the order given,
//! so two callers that pass the same neighbours in the same order get bit-identical results.
//!
//! # Discretization of the continuous laws
//!
//! (3.3) and (3.7) are advanced by one forward-Euler step of the tick length h:
//!
//! ξ_i[k+1] = ξ_i[k] + h·(γ Σ_j σ_ij G_ij (ξ_j[k] − ξ_i[k]) + u(t_k)).
//!
//! In matrix form ξ[k+1] = (I + hγC) ξ[k] + h·1·u(t_k). The matrix I + hγC has the same left
//! eigenvector ν for eigenvalue 1 as C has for 0, so the sampled law reaches exactly the
//! equilibrium νᵀξ(0) of Lemma 3.3.2; it is a stochastic matrix with positive diagonal — hence
//! converges for graphs with a spanning tree, as (3.3) does — when hγ·max_i Σ_j σ_ij < 1, which
//! scenario validation enforces. Its disagreement decays like |1 − hγ|λ||^k ≈ e^{−γ|Re λ| t}.
//! The distributed agents use this very function; in wall mode h is each agent's own period.

mod agent;

pub use agent::{ConsensusAgent, ConsensusScheme, InputSignal};

/// One neighbour's contribution: the link weight (σ_ij or α_ij) and the received ξ_j.
pub type Neighbour<'a> = (f64, &'a [f64]);

/// The sampled continuous-time consensus step (3.3); with `input` it is (3.7).
///
/// `h` is the step in seconds, `gamma` the gain γ of Sec. 3.3.1 (C replaced by γC), `input` the
/// common input u(t_k) of (3.7), one value per component. Writes ξ_i[k+1] into `next`.
///
/// ```
/// use control::consensus::continuous_step;
/// // ξ̇₁ = 1.5(ξ₂ − ξ₁) with ξ₁ = 0.1, ξ₂ = 0.3, one step of 0.01 s:
/// let mut next = [0.0];
/// continuous_step(&[0.1], &[(1.5, &[0.3][..])], 1.0, 0.01, None, &mut next);
/// assert!((next[0] - (0.1 + 0.01 * 1.5 * 0.2)).abs() < 1e-15);
/// ```
pub fn continuous_step(
    own: &[f64],
    neighbours: &[Neighbour<'_>],
    gamma: f64,
    h: f64,
    input: Option<&[f64]>,
    next: &mut [f64],
) {
    self_delayed_step(own, own, neighbours, gamma, h, input, next);
}

/// The sampled law with the agent's own value in the differences taken from `own_then`,
/// as old as the neighbour values: ξ_i[k+1] = ξ_i[k] + h(γ Σ_j σ_ij (ξ_j[k−d] − ξ_i[k−d]) + u)
/// — the delayed consensus protocol of Olfati-Saber and Murray (IEEE TAC 2004), the time
/// delay Chapter 6 names as open. With `own_then = own` it is [`continuous_step`], bit for bit.
///
/// ```
/// use control::consensus::self_delayed_step;
/// let mut next = [0.0];
/// // own value now 0.5, 0.1 when the neighbour's 0.3 was sent: 0.5 + 0.1 · 1 · (0.3 − 0.1)
/// self_delayed_step(&[0.5], &[0.1], &[(1.0, &[0.3][..])], 1.0, 0.1, None, &mut next);
/// assert!((next[0] - 0.52).abs() < 1e-15);
/// ```
pub fn self_delayed_step(
    own: &[f64],
    own_then: &[f64],
    neighbours: &[Neighbour<'_>],
    gamma: f64,
    h: f64,
    input: Option<&[f64]>,
    next: &mut [f64],
) {
    for (c, out) in next.iter_mut().enumerate() {
        let mut pull = 0.0;
        for (weight, xi_j) in neighbours {
            pull += weight * (xi_j[c] - own_then[c]);
        }
        let u = input.map_or(0.0, |u| u[c]);
        *out = own[c] + h * (gamma * pull + u);
    }
}

/// The discrete-time consensus step (3.1): the weighted average of the agent's own value
/// (weight α_ii = `self_weight` > 0, with G_ii = 1) and its present neighbours' values.
///
/// ```
/// use control::consensus::discrete_step;
/// let mut next = [0.0];
/// discrete_step(&[1.0], &[(1.0, &[4.0][..])], 2.0, &mut next);
/// assert_eq!(next[0], 2.0); // (2·1 + 1·4) / 3
/// ```
pub fn discrete_step(
    own: &[f64],
    neighbours: &[Neighbour<'_>],
    self_weight: f64,
    next: &mut [f64],
) {
    let total: f64 = self_weight + neighbours.iter().map(|(w, _)| w).sum::<f64>();
    for (c, out) in next.iter_mut().enumerate() {
        let mut sum = self_weight * own[c];
        for (weight, xi_j) in neighbours {
            sum += weight * xi_j[c];
        }
        *out = sum / total;
    }
}

/// The largest step h for which the sampled continuous law stays a stochastic matrix with a
/// positive diagonal: h < 1 / (γ · max_i Σ_j σ_ij). `max_in_weight` is that maximum row sum.
///
/// ```
/// assert_eq!(control::consensus::max_stable_step(2.0, 2.5), 0.2);
/// ```
pub fn max_stable_step(gamma: f64, max_in_weight: f64) -> f64 {
    1.0 / (gamma * max_in_weight)
}

/// The disagreement max_{i,j} ‖ξ_i − ξ_j‖_∞ of a set of information states: the largest spread
/// of any component across agents. Zero exactly at consensus.
///
/// ```
/// let d = control::consensus::disagreement([&[0.0, 1.0][..], &[0.5, 3.0][..]]);
/// assert_eq!(d, 2.0);
/// ```
pub fn disagreement<'a>(states: impl IntoIterator<Item = &'a [f64]>) -> f64 {
    let mut lo: Vec<f64> = Vec::new();
    let mut hi: Vec<f64> = Vec::new();
    for xi in states {
        if lo.is_empty() {
            lo = xi.to_vec();
            hi = xi.to_vec();
            continue;
        }
        for c in 0..xi.len().min(lo.len()) {
            lo[c] = lo[c].min(xi[c]);
            hi[c] = hi[c].max(xi[c]);
        }
    }
    lo.iter().zip(&hi).map(|(l, h)| h - l).fold(0.0, f64::max)
}

/// `max_j max_c |ξᵢ,c − ξⱼ,c|` over the neighbour values an update used (0 with none): the
/// synchronisation error a consensus agent reports, the reference and the agents alike.
///
/// ```
/// let e = control::consensus::sync_error(&[1.0, 2.0], &[(1.0, &[1.5, 2.0][..]), (2.0, &[0.0, 2.25][..])]);
/// assert_eq!(e, 1.0);
/// assert_eq!(control::consensus::sync_error(&[1.0], &[]), 0.0);
/// ```
pub fn sync_error(own: &[f64], neighbours: &[Neighbour]) -> f64 {
    neighbours
        .iter()
        .flat_map(|(_, v)| own.iter().zip(v.iter()).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max)
}

/// The weighted mean `Σ σ_ij ξ_j / Σ σ_ij` of neighbour values, component by component: how a
/// rejoining agent seeds its state from the neighbours it hears (docs/PROTOCOL.md §9.9). `None`
/// when it hears no one (or the weights sum to zero).
///
/// ```
/// let seed = control::consensus::weighted_mean(&[(1.0, &[2.0][..]), (3.0, &[6.0][..])]);
/// assert_eq!(seed, Some(vec![5.0]));
/// assert_eq!(control::consensus::weighted_mean(&[]), None);
/// ```
pub fn weighted_mean(neighbours: &[Neighbour]) -> Option<Vec<f64>> {
    let (_, first) = neighbours.first()?;
    let total: f64 = neighbours.iter().map(|(w, _)| w).sum();
    if total <= 0.0 {
        return None;
    }
    let mut sum = vec![0.0; first.len()];
    for (w, v) in neighbours {
        for (s, x) in sum.iter_mut().zip(v.iter()) {
            *s += w * x;
        }
    }
    Some(sum.into_iter().map(|s| s / total).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn dynamic_consensus_adds_the_common_input() {
        let mut with = [0.0; 2];
        let mut without = [0.0; 2];
        let nb: [Neighbour; 1] = [(1.0, &[1.0, 1.0])];
        continuous_step(&[0.0, 0.0], &nb, 1.0, 0.1, Some(&[2.0, -1.0]), &mut with);
        continuous_step(&[0.0, 0.0], &nb, 1.0, 0.1, None, &mut without);
        assert!((with[0] - without[0] - 0.2).abs() < 1e-15);
        assert!((with[1] - without[1] + 0.1).abs() < 1e-15);
    }

    #[test]
    fn an_agent_without_neighbours_keeps_its_value() {
        let mut next = [0.0; 2];
        continuous_step(&[0.3, 0.4], &[], 5.0, 0.01, None, &mut next);
        assert_eq!(next, [0.3, 0.4]);
        discrete_step(&[0.3, 0.4], &[], 1.0, &mut next);
        assert_eq!(next, [0.3, 0.4]);
    }

    proptest! {
        /// A stable continuous step and every discrete step is a convex combination: the new
        /// value lies within the hull of the old values (the stochastic-matrix property that
        /// Lemma 3.3.2 and Thm 3.3.5 rest on).
        #[test]
        fn steps_stay_in_the_convex_hull(
            own in -10.0..10.0f64,
            nbrs in proptest::collection::vec((0.1..3.0f64, -10.0..10.0f64), 0..6),
            gamma in 0.1..5.0f64,
            self_weight in 0.1..3.0f64,
        ) {
            let vals: Vec<[f64; 1]> = nbrs.iter().map(|(_, x)| [*x]).collect();
            let list: Vec<Neighbour> =
                nbrs.iter().zip(&vals).map(|((w, _), v)| (*w, &v[..])).collect();
            let total: f64 = nbrs.iter().map(|(w, _)| w).sum();
            let h = 0.99 * max_stable_step(gamma, total.max(1e-9));
            let lo = nbrs.iter().map(|(_, x)| *x).fold(own, f64::min);
            let hi = nbrs.iter().map(|(_, x)| *x).fold(own, f64::max);
            let mut next = [0.0];
            continuous_step(&[own], &list, gamma, h, None, &mut next);
            prop_assert!(next[0] >= lo - 1e-12 && next[0] <= hi + 1e-12);
            discrete_step(&[own], &list, self_weight, &mut next);
            prop_assert!(next[0] >= lo - 1e-12 && next[0] <= hi + 1e-12);
        }
    }
}
