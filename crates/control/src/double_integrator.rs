//! Double-integrator consensus: the extension the dissertation's final chapter names ("It is
//! possible to extend the results to double integrator dynamics"), in the form of Ren, "On
//! consensus algorithms for double-integrator dynamics" (IEEE TAC, 2008).
//!
//! Each agent holds a position-like ξᵢ ∈ ℝᵖ and its rate ζᵢ ∈ ℝᵖ:
//!
//! ξ̇ᵢ = ζᵢ,  ζ̇ᵢ = −Σⱼ aᵢⱼ [(ξᵢ − ξⱼ) + γ (ζᵢ − ζⱼ)],
//!
//! with aᵢⱼ = σᵢⱼ the weights of the graph in force (row = receiver, as C of (3.4)). With
//! L = −C the closed loop has, per eigenvalue ℓ of L, the roots of s² + γℓs + ℓ = 0: on a
//! digraph with a spanning tree the agents agree (ξᵢ − ξⱼ → 0, ζᵢ − ζⱼ → 0) exactly when
//! γ exceeds the threshold `topology::DoubleIntegratorAnalysis` computes.
//!
//! The agents run the law sampled by forward Euler at their own step h, every right-hand side
//! taken at tick k — the sampled system whose γ range the same analysis gives:
//!
//! ξᵢ[k+1] = ξᵢ[k] + h ζᵢ[k],
//! ζᵢ[k+1] = ζᵢ[k] − h Σⱼ aᵢⱼ [(ξᵢ[k] − ξⱼ[k]) + γ (ζᵢ[k] − ζⱼ[k])].
//!
//! An agent publishes `[ξᵢ, ζᵢ]` (2p numbers); neighbours' values are received in that layout.

use crate::law::{Heard, Law, Snapshot, Step};
use wire::Measures;

/// One sampled step of the double-integrator law for one agent: `own` and every neighbour's
/// value are `[ξ, ζ]` (2p numbers); `neighbours` are `(a_ij, value)` in sender order. Writes
/// `[ξᵢ[k+1], ζᵢ[k+1]]` into `next`.
///
/// ```
/// use control::double_integrator::step;
/// // One agent at rest at 0, hearing a neighbour at 1 moving at 0: it is pulled towards it.
/// let mut next = [0.0; 2];
/// step(&[0.0, 0.0], &[(2.0, &[1.0, 0.0][..])], 1.5, 0.1, &mut next);
/// assert_eq!(next[0], 0.0); // ξ moves with the old ζ
/// assert!((next[1] - 0.1 * 2.0 * 1.0).abs() < 1e-15); // ζ gains h·a·(ξⱼ − ξᵢ)
/// ```
pub fn step(own: &[f64], neighbours: &[(f64, &[f64])], gamma: f64, h: f64, next: &mut [f64]) {
    let p = own.len() / 2;
    let (xi, zeta) = own.split_at(p);
    for c in 0..p {
        let mut pull = 0.0;
        for (weight, value) in neighbours {
            let (xi_j, zeta_j) = value.split_at(p);
            pull += weight * ((xi[c] - xi_j[c]) + gamma * (zeta[c] - zeta_j[c]));
        }
        next[c] = xi[c] + h * zeta[c];
        next[p + c] = zeta[c] - h * pull;
    }
}

/// One double-integrator agent (module doc).
///
/// ```
/// use control::double_integrator::DoubleIntegratorAgent;
/// use control::law::{Law, Step};
/// let mut agent = DoubleIntegratorAgent::new(vec![0.5], vec![1.0], 2.0);
/// assert_eq!(agent.state(), [0.5, 1.0]);
/// agent.update(&Step { tick: 0, time: 0.0, h: 0.1, pattern: 0 }, &[]);
/// assert_eq!(agent.state(), [0.6, 1.0]); // alone: it keeps its rate
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DoubleIntegratorAgent {
    /// `[ξᵢ, ζᵢ]`.
    state: Vec<f64>,
    next: Vec<f64>,
    gamma: f64,
    /// `max_j max_c |[ξᵢ, ζᵢ] − [ξⱼ, ζⱼ]|` over the values of the latest update.
    sync_error: f64,
}

impl DoubleIntegratorAgent {
    /// An agent at position `xi` with rate `zeta` (the same length p), velocity gain γ =
    /// `gamma`.
    pub fn new(xi: Vec<f64>, zeta: Vec<f64>, gamma: f64) -> Self {
        let state: Vec<f64> = xi.into_iter().chain(zeta).collect();
        Self::from_state(state, gamma)
    }

    /// An agent from its published form `[ξᵢ, ζᵢ]` (a resumed agent's last record).
    pub fn from_state(state: Vec<f64>, gamma: f64) -> Self {
        Self {
            next: state.clone(),
            state,
            gamma,
            sync_error: 0.0,
        }
    }
}

impl Law for DoubleIntegratorAgent {
    fn state(&self) -> &[f64] {
        &self.state
    }

    fn update(&mut self, step: &Step, heard: &[Heard<'_>]) {
        let neighbours: Vec<(f64, &[f64])> = heard
            .iter()
            .filter(|n| n.value.len() == self.state.len())
            .map(|n| (n.weight, n.value))
            .collect();
        self.sync_error = crate::consensus::sync_error(&self.state, &neighbours);
        self::step(&self.state, &neighbours, self.gamma, step.h, &mut self.next);
        std::mem::swap(&mut self.state, &mut self.next);
    }

    fn snapshot(&self, _pattern: usize) -> Snapshot {
        Snapshot {
            xi: self.state.clone(),
            vehicle: None,
            measures: Measures {
                sync_error: self.sync_error,
                ..Measures::default()
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wire::AgentId;

    /// Agents on a directed ring of unit weights, all updating every step of `h`.
    fn ring_run(n: usize, gamma: f64, h: f64, steps: usize) -> Vec<Vec<f64>> {
        let mut agents: Vec<DoubleIntegratorAgent> = (0..n)
            .map(|i| DoubleIntegratorAgent::new(vec![i as f64], vec![0.1 * i as f64], gamma))
            .collect();
        for k in 0..steps {
            let published: Vec<Vec<f64>> = agents.iter().map(|a| a.state().to_vec()).collect();
            for (i, agent) in agents.iter_mut().enumerate() {
                let from = (i + n - 1) % n;
                let heard = [Heard {
                    sender: AgentId::from_index(from),
                    weight: 1.0,
                    value: &published[from],
                }];
                let step = Step {
                    tick: k as u64,
                    time: k as f64 * h,
                    h,
                    pattern: 0,
                };
                agent.update(&step, &heard);
            }
        }
        agents.iter().map(|a| a.state().to_vec()).collect()
    }

    fn spread(states: &[Vec<f64>], component: usize) -> f64 {
        let values = states.iter().map(|s| s[component]);
        values.clone().fold(f64::MIN, f64::max) - values.fold(f64::MAX, f64::min)
    }

    #[test]
    fn above_the_threshold_positions_and_rates_agree_below_they_do_not() {
        // Directed ring of 5: γ* = 0.9732 (continuous); the sampled law at h = 0.01 agrees for
        // γ in (0.988, 99.99) (`topology::DoubleIntegratorAnalysis`).
        let above = ring_run(5, 2.0, 0.01, 6_000);
        assert!(
            spread(&above, 0) < 1e-6 && spread(&above, 1) < 1e-6,
            "{above:?}"
        );
        let below = ring_run(5, 0.5, 0.01, 6_000);
        assert!(spread(&below, 0) > 1.0, "{below:?}");
    }

    #[test]
    fn the_step_is_forward_euler_of_the_law() {
        let own = [1.0, 2.0, 0.5, -0.5]; // ξ = [1, 2], ζ = [0.5, −0.5]
        let neighbour = [0.0, 2.0, 0.5, 0.5];
        let mut next = [0.0; 4];
        step(&own, &[(3.0, &neighbour[..])], 2.0, 0.1, &mut next);
        assert_eq!(next[0], 1.0 + 0.1 * 0.5);
        assert_eq!(next[1], 2.0 - 0.1 * 0.5);
        // ζ: −h·a·[(ξᵢ − ξⱼ) + γ(ζᵢ − ζⱼ)] per component: [(1 − 0) + 2·0], [(2 − 2) + 2·(−1)].
        assert!((next[2] - (0.5 - 0.1 * 3.0 * 1.0)).abs() < 1e-15);
        assert!((next[3] - (-0.5 + 0.1 * 3.0 * 2.0)).abs() < 1e-15);
    }
}
