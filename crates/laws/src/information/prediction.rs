//! What theory predicts of an information-only run, as the report shows it: the final value
//! and the result it rests on, and what a uniform link delay does to it. Each law computes its
//! own; these are the shapes [`super::report`] reads.

use topology::DelayedLaw;

/// A predicted final value and the result it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// The value every live agent approaches.
    pub equilibrium: Vec<f64>,
    /// Which result gives it.
    pub basis: String,
}

/// What theory says of a run whose links all carry one fixed delay of d ≥ 1 ticks (the delay
/// Chapter 6 names as open work): the sampled law on the augmented N·(d+1)-state system
/// (`topology::DelayAnalysis`), and for the self-delayed law its delay margins.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayPrediction {
    /// The law the agents run: own value now (`[consensus] self_delay = false`) or d ticks old.
    pub law: DelayedLaw,
    /// d, ticks.
    pub delay_ticks: u64,
    /// The step h = dt, seconds.
    pub step_secs: f64,
    /// hγ.
    pub gain_per_tick: f64,
    /// Whether the delayed law reaches consensus (spanning tree, every other eigenvalue of the
    /// augmented matrix inside the unit circle).
    pub converges: bool,
    /// The consensus value of the delayed law, Σ_j c_j ξ_j(0).
    pub predicted: Option<Vec<f64>>,
    /// The value without delay, νᵀξ(0) (Lemma 3.3.2): what the delay moves it from.
    pub undelayed: Option<Vec<f64>>,
    /// The disagreement factor per tick (second-largest eigenvalue modulus).
    pub factor_per_tick: Option<f64>,
    /// −ln(factor)/h, 1/s.
    pub rate_per_sec: Option<f64>,
    /// The same law without delay, 1/s.
    pub undelayed_rate_per_sec: Option<f64>,
    /// The self-delayed law's margins (absent for the neighbour-delayed law, which has none
    /// while h·γ·Σ_j σ_ij ≤ 1: every update is then a convex combination of past values).
    pub margins: Option<DelayMargins>,
}

impl DelayPrediction {
    /// "own value now" or "own value d ticks old (self-delayed)".
    pub fn law_label(&self) -> &'static str {
        match self.law {
            DelayedLaw::NeighboursDelayed => "own value now, neighbours' d ticks old",
            DelayedLaw::SelfDelayed => {
                "own value as old as the neighbours' (self-delayed, Olfati-Saber and Murray 2004)"
            }
        }
    }
}

/// The delay margins of the self-delayed law on the scenario's graph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayMargins {
    /// τ* (s): the continuous law ξ̇ = −γLξ(t − τ) converges iff τ < τ*; π/(2γλ_max(L)) on an
    /// undirected graph.
    pub continuous_secs: f64,
    /// κ*(d): the sampled law with this delay converges iff hγ < κ*(d).
    pub sampled_gain: f64,
    /// The largest delay (ticks) at which the sampled law at this hγ converges.
    pub largest_delay_ticks: Option<usize>,
}
