//! The analysis report of `flotilla topology`: one graph (Sec. 3.3) or a switching set
//! (Sec. 3.4), serializable to JSON and printable as text. Agents are 1-based here.

use nalgebra::Complex;
use serde::Serialize;

use crate::delay::{DelayAnalysis, DelayedLaw, SelfDelayMargins};
use crate::double_integrator::DoubleIntegratorAnalysis;
use crate::equilibrium::{check_initial, continuous_nu, discrete_nu, predicted_equilibrium};
use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::rate::{
    Certainty, ContinuousSpectrum, DiscreteSpectrum, SpectrumMethod, rate_of_factor,
    steps_to_tolerance, time_to_tolerance,
};
use crate::schedule::Schedule;
use crate::switching_analysis::{SwitchingVerdict, WindowCheck};

/// The consensus scheme a report is for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "scheme", rename_all = "snake_case")]
pub enum Scheme {
    /// The continuous scheme (3.3) with C replaced by γC, run as forward Euler at the tick.
    Continuous {
        /// The gain γ > 0 of Sec. 3.3.1.
        gamma: f64,
    },
    /// The discrete scheme (3.1) with the same self weight α_ii > 0 for every agent.
    Discrete {
        /// α_ii.
        self_weight: f64,
    },
}

/// What a fixed-graph report needs besides the graph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisOptions<'a> {
    /// The scheme and its parameter.
    pub scheme: Scheme,
    /// The tick in seconds: the Euler step h of the continuous scheme, the sampling period T of
    /// the discrete one.
    pub dt: f64,
    /// ξ(0), one row of p components per agent, for the predicted equilibrium.
    pub initial: Option<&'a [Vec<f64>]>,
    /// A disagreement tolerance, for the predicted time to reach it.
    pub tolerance: Option<f64>,
    /// Also analyse the double-integrator law on this graph at step `dt`
    /// ([`DoubleIntegratorAnalysis`]); dense, refused above `WHOLE_SPECTRUM_LIMIT` agents.
    pub double_integrator: Option<DoubleIntegratorOptions>,
    /// Also analyse the sampled continuous law (3.3) with a uniform link delay of this many
    /// ticks ([`DelayAnalysis`], [`SelfDelayMargins`]); continuous scheme only, dense.
    pub delay_ticks: Option<usize>,
}

/// What the double-integrator section of a report is asked for.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DoubleIntegratorOptions {
    /// A velocity gain γ to rate (continuous and sampled); the threshold γ* and the sampled
    /// range need none.
    pub gamma: Option<f64>,
}

impl<'a> AnalysisOptions<'a> {
    /// The options for `scheme` at a tick of `dt` seconds, with nothing else asked for.
    ///
    /// ```
    /// use topology::{AnalysisOptions, Scheme};
    /// let initial = [vec![0.0], vec![1.0]];
    /// let options = AnalysisOptions {
    ///     initial: Some(&initial),
    ///     ..AnalysisOptions::new(Scheme::Continuous { gamma: 1.0 }, 0.01)
    /// };
    /// assert_eq!((options.dt, options.tolerance), (0.01, None));
    /// ```
    pub fn new(scheme: Scheme, dt: f64) -> Self {
        Self {
            scheme,
            dt,
            initial: None,
            tolerance: None,
            double_integrator: None,
            delay_ticks: None,
        }
    }
}

/// One directed link, 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinkReport {
    /// Sending agent, 1-based.
    pub from: usize,
    /// Receiving agent, 1-based.
    pub to: usize,
    /// σ or α.
    pub weight: f64,
}

/// The forward-Euler sampled law `ξ[k+1] = (I + hγC)ξ[k]` that the agents actually run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampledReport {
    /// h, seconds.
    pub step_secs: f64,
    /// max |1 + hγλ| over the non-zero eigenvalues λ of C: the asymptotic disagreement factor
    /// per tick (or an upper bound on it, see `factor_certainty`).
    pub factor_per_tick: f64,
    /// `exact`, or `upper_bound` where the sparse analysis could not certify the factor.
    pub factor_certainty: Certainty,
    /// −ln(factor)/h, 1/s.
    pub rate_per_sec: f64,
    /// ln(d₀/tol)/rate, whole ticks, seconds; with an initial state and a tolerance.
    pub time_to_tolerance_secs: Option<f64>,
}

/// The double-integrator law ξ̇_i = ζ_i, ζ̇_i = −Σ_j σ_ij[(ξ_i − ξ_j) + γ(ζ_i − ζ_j)] on the
/// graph (see [`DoubleIntegratorAnalysis`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DoubleIntegratorReport {
    /// γ*: the continuous law reaches consensus iff γ > γ* (`None` without a spanning tree).
    pub continuous_threshold: Option<f64>,
    /// The eigenvalue ℓ of L = −C that sets γ*, [re, im].
    pub threshold_eigenvalue: Option<[f64; 2]>,
    /// The step h of the sampled law, seconds.
    pub step_secs: f64,
    /// [γ_low, γ_high]: the sampled law reaches consensus iff γ_low < γ < γ_high; `None` if
    /// no γ does.
    pub sampled_range: Option<[f64; 2]>,
    /// The velocity gain rated below, if one was given.
    pub gamma: Option<f64>,
    /// Whether the continuous law reaches consensus at `gamma`.
    pub continuous_converges: Option<bool>,
    /// min over the roots s of s² + γℓs + ℓ of −Re s, 1/s (negative: diverges).
    pub continuous_rate: Option<f64>,
    /// Whether the sampled law reaches consensus at `gamma`.
    pub sampled_converges: Option<bool>,
    /// The largest |1 + hs|: the disagreement factor per tick of the sampled law.
    pub sampled_factor_per_tick: Option<f64>,
    /// −ln(factor)/h, 1/s.
    pub sampled_rate_per_sec: Option<f64>,
}

impl DoubleIntegratorReport {
    fn new(
        graph: &Digraph,
        h: f64,
        options: &DoubleIntegratorOptions,
    ) -> Result<Self, AnalysisError> {
        let analysis = DoubleIntegratorAnalysis::new(graph, h)?;
        let mut report = Self {
            continuous_threshold: analysis.continuous_threshold,
            threshold_eigenvalue: analysis.threshold_eigenvalue.map(pair),
            step_secs: h,
            sampled_range: analysis.sampled_range.map(|(lo, hi)| [lo, hi]),
            gamma: options.gamma,
            continuous_converges: None,
            continuous_rate: None,
            sampled_converges: None,
            sampled_factor_per_tick: None,
            sampled_rate_per_sec: None,
        };
        if let Some(gamma) = options.gamma {
            report.continuous_rate = analysis.continuous_rate(gamma)?;
            report.continuous_converges = Some(analysis.continuous_converges(gamma));
            report.sampled_factor_per_tick = analysis.sampled_factor(gamma)?;
            report.sampled_rate_per_sec = analysis.sampled_rate(gamma)?;
            report.sampled_converges = Some(analysis.sampled_converges(gamma));
        }
        Ok(report)
    }
}

/// One delayed law: whether and how fast it converges, and to what.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayedLawReport {
    /// A spanning tree and every eigenvalue of the augmented matrix but 1 inside the unit circle.
    pub converges: bool,
    /// The second-largest eigenvalue modulus of the augmented matrix, per tick.
    pub factor_per_tick: Option<f64>,
    /// −ln(factor)/h, 1/s.
    pub rate_per_sec: Option<f64>,
    /// c with the consensus value Σ_j c_j ξ_j(0) (1-based agents in order).
    pub consensus_weights: Option<Vec<f64>>,
    /// Σ_j c_j ξ_j(0), with an initial state.
    pub predicted: Option<Vec<f64>>,
}

impl DelayedLawReport {
    fn new(analysis: &DelayAnalysis, initial: Option<&[Vec<f64>]>) -> Result<Self, AnalysisError> {
        Ok(Self {
            converges: analysis.converges(),
            factor_per_tick: analysis.factor_per_tick,
            rate_per_sec: analysis.rate_per_sec(),
            consensus_weights: analysis.consensus_weights.clone(),
            predicted: initial
                .map(|x| analysis.predicted(x))
                .transpose()?
                .flatten(),
        })
    }
}

/// The sampled continuous law with a uniform link delay of d ticks (see [`DelayAnalysis`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayReport {
    /// d, ticks.
    pub delay_ticks: usize,
    /// d·h, seconds.
    pub delay_secs: f64,
    /// hγ, the gain per tick.
    pub gain_per_tick: f64,
    /// Own value now, neighbours' values d ticks old.
    pub neighbours_delayed: DelayedLawReport,
    /// The whole difference d ticks old (Olfati-Saber and Murray 2004).
    pub self_delayed: DelayedLawReport,
    /// κ*(d): the self-delayed law converges iff hγ < κ*(d).
    pub self_delayed_gain_margin: Option<f64>,
    /// The largest delay, ticks, at which the self-delayed law still converges at this hγ.
    pub self_delayed_largest_delay_ticks: Option<usize>,
    /// τ*, seconds: the continuous self-delayed law ξ̇ = −γLξ(t − τ) converges iff τ < τ*.
    pub self_delayed_continuous_margin_secs: Option<f64>,
}

impl DelayReport {
    fn new(
        graph: &Digraph,
        gamma: f64,
        h: f64,
        delay_ticks: usize,
        initial: Option<&[Vec<f64>]>,
    ) -> Result<Self, AnalysisError> {
        let law = |law| DelayAnalysis::new(graph, law, gamma, h, delay_ticks);
        let margins = SelfDelayMargins::new(graph)?;
        Ok(Self {
            delay_ticks,
            delay_secs: delay_ticks as f64 * h,
            gain_per_tick: h * gamma,
            neighbours_delayed: DelayedLawReport::new(
                &law(DelayedLaw::NeighboursDelayed)?,
                initial,
            )?,
            self_delayed: DelayedLawReport::new(&law(DelayedLaw::SelfDelayed)?, initial)?,
            self_delayed_gain_margin: margins.as_ref().map(|m| m.sampled_gain(delay_ticks)),
            self_delayed_largest_delay_ticks: margins
                .as_ref()
                .map(|m| m.largest_delay_ticks(gamma, h))
                .transpose()?
                .flatten(),
            self_delayed_continuous_margin_secs: margins.as_ref().map(|m| m.continuous_secs(gamma)),
        })
    }
}

/// The analysis of one fixed graph (Sec. 3.3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraphReport {
    /// Number of agents.
    pub agents: usize,
    /// The links, 1-based, sorted by (receiver, sender).
    pub links: Vec<LinkReport>,
    /// The scheme analysed.
    #[serde(flatten)]
    pub scheme: Scheme,
    /// Thm 3.3.2/3.3.5: consensus iff the graph has a spanning tree.
    pub has_spanning_tree: bool,
    /// The agents with a directed path to every other agent, 1-based.
    pub roots: Vec<usize>,
    /// ν of the scheme (Lemma 3.3.2 or 3.3.5); zero off the roots; `None` without a spanning tree.
    pub nu: Option<Vec<f64>>,
    /// νᵀξ(0), with an initial state and a spanning tree.
    pub predicted: Option<Vec<f64>>,
    /// Asymptotic rate, 1/s: γ·min|Re λ| (continuous) or −ln(SLEM)/T (discrete), or a lower
    /// bound on it (see `convergence_rate_certainty`).
    pub convergence_rate: Option<f64>,
    /// `exact`, or `lower_bound` where the sparse analysis could not certify the rate.
    pub convergence_rate_certainty: Option<Certainty>,
    /// The eigenvalue setting that rate, [re, im]: of γC (continuous) or of D (discrete).
    pub slowest_eigenvalue: Option<[f64; 2]>,
    /// Second-largest eigenvalue modulus of D (discrete scheme only), or an upper bound on it
    /// when the rate is a lower bound.
    pub slem: Option<f64>,
    /// The sampled law's exact factor (continuous scheme only).
    pub sampled: Option<SampledReport>,
    /// `dense` (every eigenvalue, for at most `DENSE_LIMIT` agents) or `sparse` (the
    /// eigenvalues nearest zero of γC, or nearest 1 of D, by shift-invert Arnoldi).
    pub spectrum_method: SpectrumMethod,
    /// The eigenvalues [re, im] computed of γC (continuous) or D (discrete), the zero/one ones
    /// first: all of them when `eigenvalues_complete`.
    pub eigenvalues: Vec<[f64; 2]>,
    /// Whether `eigenvalues` lists the whole spectrum.
    pub eigenvalues_complete: bool,
    /// max_{i,j} |ξ_i(0) − ξ_j(0)| over components, with an initial state.
    pub initial_disagreement: Option<f64>,
    /// The tolerance asked for.
    pub tolerance: Option<f64>,
    /// Predicted time to that tolerance at the asymptotic rate (an estimate: transients and
    /// Jordan blocks can delay it); discrete: whole steps of T.
    pub time_to_tolerance_secs: Option<f64>,
    /// The double-integrator law on this graph, when asked for (absent from JSON otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub double_integrator: Option<Box<DoubleIntegratorReport>>,
    /// The delayed laws, when asked for (absent from JSON otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delay: Option<Box<DelayReport>>,
}

impl GraphReport {
    /// Analyses `graph` for the given scheme.
    ///
    /// ```
    /// use topology::{AnalysisOptions, GraphReport, Scheme, examples};
    /// let initial = examples::six_vehicles_initial();
    /// let options = AnalysisOptions {
    ///     initial: Some(&initial),
    ///     tolerance: Some(1e-3),
    ///     ..AnalysisOptions::new(Scheme::Continuous { gamma: 1.0 }, 0.01)
    /// };
    /// let report = GraphReport::new(&examples::six_vehicles(), &options).unwrap();
    /// assert_eq!(report.roots, vec![1, 2]);
    /// assert!((report.predicted.unwrap()[0] - 1.3 / 7.0).abs() < 1e-15);
    /// ```
    pub fn new(graph: &Digraph, options: &AnalysisOptions<'_>) -> Result<Self, AnalysisError> {
        let dt = options.dt;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(AnalysisError::BadStep { secs: dt });
        }
        let n = graph.agents();
        let verdict = graph.spanning_verdict();
        let initial_disagreement = options.initial.map(|x| disagreement(x, n)).transpose()?;
        let to_tolerance = |rate: f64| match (initial_disagreement, options.tolerance) {
            (Some(d0), Some(tol)) => time_to_tolerance(rate, d0, tol).map(Some),
            _ => Ok(None),
        };
        let mut report = Self {
            agents: n,
            links: graph
                .edges()
                .iter()
                .map(|e| LinkReport {
                    from: e.from + 1,
                    to: e.to + 1,
                    weight: e.weight,
                })
                .collect(),
            scheme: options.scheme,
            has_spanning_tree: verdict.has_spanning_tree,
            roots: verdict.roots.iter().map(|r| r + 1).collect(),
            nu: None,
            predicted: None,
            convergence_rate: None,
            convergence_rate_certainty: None,
            slowest_eigenvalue: None,
            slem: None,
            sampled: None,
            spectrum_method: SpectrumMethod::Dense,
            eigenvalues: Vec::new(),
            eigenvalues_complete: false,
            initial_disagreement,
            tolerance: options.tolerance,
            time_to_tolerance_secs: None,
            double_integrator: options
                .double_integrator
                .map(|d| DoubleIntegratorReport::new(graph, dt, &d).map(Box::new))
                .transpose()?,
            delay: None,
        };
        if let Some(ticks) = options.delay_ticks {
            let Scheme::Continuous { gamma } = options.scheme else {
                return Err(AnalysisError::DelayNeedsContinuousScheme);
            };
            if !(gamma.is_finite() && gamma > 0.0) {
                return Err(AnalysisError::BadGain { gamma });
            }
            report.delay = Some(Box::new(DelayReport::new(
                graph,
                gamma,
                dt,
                ticks,
                options.initial,
            )?));
        }
        let nu = match options.scheme {
            Scheme::Continuous { gamma } => {
                if !(gamma.is_finite() && gamma > 0.0) {
                    return Err(AnalysisError::BadGain { gamma });
                }
                let spectrum = ContinuousSpectrum::of(graph)?;
                report.spectrum_method = spectrum.method();
                report.eigenvalues_complete = spectrum.is_complete();
                report.eigenvalues = spectrum
                    .eigenvalues()
                    .iter()
                    .map(|l| pair(l * gamma))
                    .collect();
                report.slowest_eigenvalue = spectrum.slowest().map(|l| pair(l * gamma));
                if let Some(rate) = spectrum.rate_estimate(gamma) {
                    report.convergence_rate = Some(rate.value);
                    report.convergence_rate_certainty = Some(rate.certainty);
                    report.time_to_tolerance_secs = to_tolerance(rate.value)?;
                }
                if let Some(estimate) = spectrum.euler_factor_estimate(gamma, dt) {
                    let factor = estimate.value;
                    let rate = rate_of_factor(factor, dt);
                    let time = if rate > 0.0 {
                        to_tolerance(rate)?.map(|t| whole_ticks(t, dt))
                    } else {
                        None
                    };
                    report.sampled = Some(SampledReport {
                        step_secs: dt,
                        factor_per_tick: factor,
                        factor_certainty: estimate.certainty,
                        rate_per_sec: rate,
                        time_to_tolerance_secs: time,
                    });
                }
                continuous_nu(graph)
            }
            Scheme::Discrete { self_weight } => {
                let weights = vec![self_weight; n];
                let spectrum = DiscreteSpectrum::of(graph, &weights)?;
                report.spectrum_method = spectrum.method();
                report.eigenvalues_complete = spectrum.complete_below() == f64::INFINITY;
                report.eigenvalues = spectrum.eigenvalues().iter().map(|l| pair(*l)).collect();
                report.slowest_eigenvalue = spectrum.slowest().map(pair);
                let slem_estimate = spectrum.slem_estimate();
                report.slem = slem_estimate.map(|e| e.value);
                if let Some(estimate) = slem_estimate {
                    let slem = estimate.value;
                    report.convergence_rate = Some(rate_of_factor(slem, dt));
                    report.convergence_rate_certainty = Some(match estimate.certainty {
                        Certainty::Exact => Certainty::Exact,
                        _ => Certainty::LowerBound,
                    });
                    if let (Some(d0), Some(tol)) = (initial_disagreement, options.tolerance) {
                        let steps = steps_to_tolerance(slem, d0, tol)?;
                        report.time_to_tolerance_secs = Some(steps.ceil() * dt);
                    }
                }
                discrete_nu(graph, &weights)?
            }
        };
        if let Some(nu) = nu {
            if let Some(initial) = options.initial {
                report.predicted = Some(predicted_equilibrium(&nu, initial)?);
            }
            report.nu = Some(nu.iter().copied().collect());
        }
        Ok(report)
    }
}

/// One graph's verdict in a switching set, 1-based.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct VerdictReport {
    /// Whether this graph alone has a spanning tree.
    pub has_spanning_tree: bool,
    /// Its roots, 1-based.
    pub roots: Vec<usize>,
}

/// The union-over-window check of a realised schedule (Thm 3.4.1/3.4.2), in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowReport {
    /// Complete windows: consecutive stretches whose union has a spanning tree.
    pub window_count: u64,
    /// The longest window, seconds.
    pub longest_window_secs: Option<f64>,
    /// Where it starts, seconds.
    pub longest_window_start_secs: Option<f64>,
    /// The time after the last complete window (its union has no spanning tree), seconds.
    pub tail_secs: f64,
    /// Where the tail starts, seconds.
    pub tail_start_secs: Option<f64>,
    /// At least one window and a tail no longer than the longest window.
    pub frequently_enough: bool,
}

impl From<&WindowCheck> for WindowReport {
    fn from(check: &WindowCheck) -> Self {
        Self {
            window_count: check.windows,
            longest_window_secs: check.longest_window_secs(),
            longest_window_start_secs: check.longest.map(|w| w.start_tick as f64 * check.dt),
            tail_secs: check.tail_secs(),
            tail_start_secs: check.tail.map(|t| t.start_tick as f64 * check.dt),
            frequently_enough: check.frequently_enough(),
        }
    }
}

/// The analysis of a switching set (Sec. 3.4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwitchingReport {
    /// Number of agents.
    pub agents: usize,
    /// Each graph's own verdict.
    pub graphs: Vec<VerdictReport>,
    /// Whether the union of all graphs has a spanning tree (necessary for consensus).
    pub has_spanning_tree: bool,
    /// The union's roots, 1-based.
    pub roots: Vec<usize>,
    /// The union's only root, which no graph links into (Sec. 3.4.3), 1-based.
    pub leader: Option<usize>,
    /// With a leader, ν = e_leader; otherwise `None` (the equilibrium depends on the sequence).
    pub nu: Option<Vec<f64>>,
    /// With a leader and an initial state, the leader's ξ(0).
    pub predicted: Option<Vec<f64>>,
    /// Always `None`: no single rate applies to a switching set.
    pub convergence_rate: Option<f64>,
    /// The window check of the realised schedule, when one is given.
    pub windows: Option<WindowReport>,
}

impl SwitchingReport {
    /// Analyses a graph set, and the realised `schedule` over it (ticks of `dt` seconds) if
    /// given.
    ///
    /// ```
    /// use topology::{Digraph, Edge, SwitchingReport};
    /// let a = Digraph::new(3, [Edge { from: 0, to: 1, weight: 1.0 }]).unwrap();
    /// let b = Digraph::new(3, [Edge { from: 1, to: 2, weight: 1.0 }]).unwrap();
    /// let r = SwitchingReport::new(&[a, b], None, 0.01, Some(&[vec![1.0], vec![2.0], vec![3.0]]))
    ///     .unwrap();
    /// assert!(r.has_spanning_tree && r.graphs.iter().all(|g| !g.has_spanning_tree));
    /// assert_eq!((r.leader, r.predicted), (Some(1), Some(vec![1.0])));
    /// ```
    pub fn new(
        graphs: &[Digraph],
        schedule: Option<&Schedule>,
        dt: f64,
        initial: Option<&[Vec<f64>]>,
    ) -> Result<Self, AnalysisError> {
        let verdict = SwitchingVerdict::of(graphs)?;
        let windows = schedule
            .map(|s| WindowCheck::of(graphs, s, dt))
            .transpose()?;
        let predicted = initial.map(|x| verdict.predicted(x)).transpose()?.flatten();
        let nu = verdict.leader.map(|k| {
            (0..verdict.agents)
                .map(|i| if i == k { 1.0 } else { 0.0 })
                .collect()
        });
        Ok(Self {
            agents: verdict.agents,
            graphs: verdict
                .graphs
                .iter()
                .map(|g| VerdictReport {
                    has_spanning_tree: g.has_spanning_tree,
                    roots: one_based(&g.roots),
                })
                .collect(),
            has_spanning_tree: verdict.union.has_spanning_tree,
            roots: one_based(&verdict.union.roots),
            leader: verdict.leader.map(|k| k + 1),
            nu,
            predicted,
            convergence_rate: None,
            windows: windows.as_ref().map(WindowReport::from),
        })
    }
}

/// Either report, tagged `"kind": "fixed"` or `"kind": "switching"` in JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TopologyReport {
    /// One fixed graph.
    Fixed(GraphReport),
    /// A switching set.
    Switching(SwitchingReport),
}

fn pair(l: Complex<f64>) -> [f64; 2] {
    [l.re, l.im]
}

fn one_based(nodes: &[usize]) -> Vec<usize> {
    nodes.iter().map(|i| i + 1).collect()
}

/// Rounds a time up to whole ticks of `dt` (the sampled law only has states at ticks).
fn whole_ticks(secs: f64, dt: f64) -> f64 {
    (secs / dt - 1e-9).ceil().max(0.0) * dt
}

/// max over components of (max_i ξ_i − min_i ξ_i).
fn disagreement(initial: &[Vec<f64>], agents: usize) -> Result<f64, AnalysisError> {
    let p = check_initial(initial, agents)?;
    Ok((0..p)
        .map(|c| {
            let (lo, hi) = initial
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), row| {
                    (lo.min(row[c]), hi.max(row[c]))
                });
            hi - lo
        })
        .fold(0.0, f64::max))
}

#[cfg(test)]
mod tests;
