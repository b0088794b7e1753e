//! The analysis report of `flotilla topology`: one graph (Sec. 3.3), a switching set
//! (Sec. 3.4), or the double-integrator law on one graph, serializable to JSON and printable as
//! text. Agents are 1-based here.
//!
//! A fixed-graph report leads with [`RunPrediction`]: the prediction for the law the agents run
//! — the sampled law at their step, the discrete law, the asynchronous schedule's hyperperiod
//! map, the delayed law, with the common input — or the reason there is none. Every prediction
//! carries the [`Assumptions`] it rests on: the model, the schedule, the delays, and what the
//! scenario has that it leaves out.

use nalgebra::Complex;
use serde::Serialize;

use crate::asynchronous::{AsynchronousAnalysis, UpdateSchedule};
use crate::delay::{DelayAnalysis, DelayedLaw, SelfDelayMargins};
use crate::double_integrator::DoubleIntegratorAnalysis;
use crate::equilibrium::{check_initial, continuous_nu, discrete_nu, predicted_equilibrium};
use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::laplacian::is_undirected;
use crate::rate::{
    Certainty, ContinuousSpectrum, DiscreteSpectrum, SpectrumMethod, rate_of_factor,
    steps_to_tolerance, time_to_tolerance,
};
use crate::schedule::Schedule;
use crate::scheme::Scheme;
use crate::switching_analysis::{SwitchingVerdict, WindowCheck};

/// One fixed delay of d ticks on every link, and the delayed law the agents run with it
/// ([`DelayAnalysis`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkDelay {
    /// d ≥ 1, ticks.
    pub ticks: usize,
    /// The law the agents run.
    pub law: DelayedLaw,
}

/// The common input u(t) of (3.7) over a run, as the sampled law integrates it and exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct InputIntegral {
    /// h Σ_k u(t_k) over the agents' updates before the end: what forward Euler adds to νᵀξ.
    pub sampled: Vec<f64>,
    /// ∫₀^t_end u(t) dt.
    pub exact: Vec<f64>,
    /// The end of the run t_end, seconds.
    pub end_secs: f64,
}

/// What a fixed-graph report needs besides the graph.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisOptions<'a> {
    /// The law and its parameter.
    pub scheme: Scheme,
    /// The tick dt in seconds: the step of an agent that updates at every tick.
    pub dt: f64,
    /// ξ(0), one row of p components per agent, for the predicted equilibrium.
    pub initial: Option<&'a [Vec<f64>]>,
    /// A disagreement tolerance, for the predicted time to reach it.
    pub tolerance: Option<f64>,
    /// When each agent updates ([`UpdateSchedule`]); `None`: every agent at every tick.
    pub updates: Option<UpdateSchedule>,
    /// One fixed delay on every link and the delayed law the agents run ([`DelayAnalysis`],
    /// [`SelfDelayMargins`]); continuous scheme, every agent at every tick, dense.
    pub delay: Option<LinkDelay>,
    /// The common input of (3.7), for the continuous scheme.
    pub input: Option<InputIntegral>,
    /// What the scenario has that no prediction here models, one plain phrase each (link
    /// dropout, noise, faults, the wall clock's timing).
    pub ignored: Vec<String>,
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
            updates: None,
            delay: None,
            input: None,
            ignored: Vec::new(),
        }
    }
}

/// What a prediction rests on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assumptions {
    /// The law whose numbers these are.
    pub model: String,
    /// When the agents update in it.
    pub schedule: String,
    /// The link delays it has.
    pub delays: String,
    /// What the scenario has that it leaves out.
    pub ignored: Vec<String>,
}

/// The prediction for the law the agents run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunPrediction {
    /// Whether it reaches consensus.
    pub converges: bool,
    /// Where every agent goes, or (with a common input) where it is at `equilibrium_at_secs`;
    /// `None` when it does not converge or no initial state was given.
    pub equilibrium: Option<Vec<f64>>,
    /// How that value is computed.
    pub equilibrium_basis: String,
    /// The time the equilibrium is for (a common input moves it), seconds; `None`: the limit.
    pub equilibrium_at_secs: Option<f64>,
    /// The disagreement factor per `factor_period_secs` (its bound, see `factor_certainty`).
    pub factor: Option<f64>,
    /// The period the factor is per: the step, or the hyperperiod, seconds.
    pub factor_period_secs: f64,
    /// `exact`, or `upper_bound` where the sparse analysis could not certify the factor.
    pub factor_certainty: Certainty,
    /// −ln(factor)/period, 1/s (negative: the disagreement grows).
    pub rate_per_sec: Option<f64>,
    /// ln(d₀/tol)/rate from the first update, seconds (an estimate), when it converges.
    pub time_to_tolerance_secs: Option<f64>,
    /// What it rests on.
    pub assumptions: Assumptions,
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

impl LinkReport {
    /// Every link of `graph`, agents 1-based.
    fn of(graph: &Digraph) -> Vec<Self> {
        graph
            .edges()
            .iter()
            .map(|e| Self {
                from: e.from + 1,
                to: e.to + 1,
                weight: e.weight,
            })
            .collect()
    }
}

/// The forward-Euler sampled law `ξ[k+1] = (I + hγC)ξ[k]` with one step h for all.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
    /// What it rests on.
    pub assumptions: Assumptions,
}

/// The sampled law on the agents' periodic asynchronous schedule (see
/// [`AsynchronousAnalysis`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AsynchronousReport {
    /// Each agent's period m_i·dt, seconds.
    pub periods_secs: Vec<f64>,
    /// Each agent's first update o_i·dt, seconds.
    pub offsets_secs: Vec<f64>,
    /// T·dt, T = lcm m_i, seconds.
    pub hyperperiod_secs: f64,
    /// t₀·dt, t₀ = max o_i: the schedule repeats from here, seconds.
    pub periodic_from_secs: f64,
    /// A spanning tree and |λ₂(P)| < 1.
    pub converges: bool,
    /// c = Qᵀπ: the limit is Σ_j c_j ξ_j(0).
    pub consensus_weights: Option<Vec<f64>>,
    /// Σ_j c_j ξ_j(0), with an initial state, when it converges.
    pub predicted: Option<Vec<f64>>,
    /// |λ₂(P)|, per hyperperiod.
    pub factor_per_hyperperiod: Option<f64>,
    /// −ln|λ₂(P)|/(T·dt), 1/s.
    pub rate_per_sec: Option<f64>,
    /// What it rests on.
    pub assumptions: Assumptions,
}

/// The common input of (3.7): what Thm 3.3.3 predicts and what the sampling makes of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputReport {
    /// ζ(0) = νᵀξ(0) of Thm 3.3.3.
    pub zeta_0: Vec<f64>,
    /// h Σ_k u(t_k): forward Euler's integral of u, first order in h.
    pub sampled_integral: Vec<f64>,
    /// ∫₀^t_end u(t) dt.
    pub exact_integral: Vec<f64>,
    /// sampled − exact.
    pub difference: Vec<f64>,
    /// t_end, seconds.
    pub end_secs: f64,
    /// ζ(0) + h Σ_k u(t_k): where the sampled law's agents are at t_end.
    pub predicted_sampled: Vec<f64>,
    /// ζ(t_end) = ζ(0) + ∫u: Thm 3.3.3's trajectory for the continuous law.
    pub predicted_continuous: Vec<f64>,
    /// What it rests on.
    pub assumptions: Assumptions,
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
    /// The velocity gain rated below.
    pub gamma: f64,
    /// Whether the continuous law reaches consensus at `gamma`.
    pub continuous_converges: bool,
    /// min over the roots s of s² + γℓs + ℓ of −Re s, 1/s (negative: diverges).
    pub continuous_rate: Option<f64>,
    /// Whether the sampled law reaches consensus at `gamma`.
    pub sampled_converges: bool,
    /// The largest |1 + hs|: the disagreement factor per tick of the sampled law.
    pub sampled_factor_per_tick: Option<f64>,
    /// −ln(factor)/h, 1/s.
    pub sampled_rate_per_sec: Option<f64>,
}

impl DoubleIntegratorReport {
    fn new(graph: &Digraph, h: f64, gamma: f64) -> Result<Self, AnalysisError> {
        let analysis = DoubleIntegratorAnalysis::new(graph, h)?;
        Ok(Self {
            continuous_threshold: analysis.continuous_threshold,
            threshold_eigenvalue: analysis.threshold_eigenvalue.map(pair),
            step_secs: h,
            sampled_range: analysis.sampled_range.map(|(lo, hi)| [lo, hi]),
            gamma,
            continuous_converges: analysis.continuous_converges(gamma),
            continuous_rate: analysis.continuous_rate(gamma)?,
            sampled_converges: analysis.sampled_converges(gamma),
            sampled_factor_per_tick: analysis.sampled_factor(gamma)?,
            sampled_rate_per_sec: analysis.sampled_rate(gamma)?,
        })
    }
}

/// One delayed law: whether and how fast it converges, and to what.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayedLawReport {
    /// Whether the agents run this law.
    pub run_by_agents: bool,
    /// A spanning tree and every eigenvalue of the augmented matrix but 1 inside the unit circle.
    pub converges: bool,
    /// The second-largest eigenvalue modulus of the augmented matrix, per tick.
    pub factor_per_tick: Option<f64>,
    /// −ln(factor)/h, 1/s.
    pub rate_per_sec: Option<f64>,
    /// c with the consensus value Σ_j c_j ξ_j(0) (1-based agents in order).
    pub consensus_weights: Option<Vec<f64>>,
    /// Σ_j c_j ξ_j(0), with an initial state, when it converges.
    pub predicted: Option<Vec<f64>>,
    /// What it rests on.
    pub assumptions: Assumptions,
}

impl DelayedLawReport {
    fn new(
        analysis: &DelayAnalysis,
        initial: Option<&[Vec<f64>]>,
        run_by_agents: bool,
        assumptions: Assumptions,
    ) -> Result<Self, AnalysisError> {
        let predicted = initial
            .map(|x| analysis.predicted(x))
            .transpose()?
            .flatten();
        Ok(Self {
            run_by_agents,
            converges: analysis.converges(),
            factor_per_tick: analysis.factor_per_tick,
            rate_per_sec: analysis.rate_per_sec(),
            consensus_weights: analysis.consensus_weights.clone(),
            predicted: predicted.filter(|_| analysis.converges()),
            assumptions,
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
    /// Where τ* comes from: π/(2γλ_max(L)) on an undirected graph; on a directed one its
    /// per-eigenvalue extension min_ℓ (π/2 − |arg ℓ|)/(γ|ℓ|).
    pub self_delayed_continuous_margin_basis: &'static str,
}

/// τ* on an undirected graph.
const TAU_UNDIRECTED: &str = "π/(2γλ_max(L)), the undirected result";
/// τ* on a directed graph.
const TAU_DIRECTED: &str = "min over the eigenvalues ℓ of L of (π/2 − |arg ℓ|)/(γ|ℓ|): the \
     per-eigenvalue extension of the undirected π/(2γλ_max) to a directed graph";

/// The rule of the delayed laws before the first delayed value exists.
const SKIPPED_LINKS: &str = "links skipped while k < d, so ξ[k] = ξ(0) for k ≤ d (the \
     neighbour-delayed limit depends on this start)";

impl DelayReport {
    fn new(
        graph: &Digraph,
        gamma: f64,
        h: f64,
        delay: LinkDelay,
        initial: Option<&[Vec<f64>]>,
        ignored: &[String],
    ) -> Result<Self, AnalysisError> {
        let ticks = delay.ticks;
        let law = |law| DelayAnalysis::new(graph, law, gamma, h, ticks);
        let margins = SelfDelayMargins::new(graph)?;
        let assumptions = |law: DelayedLaw| Assumptions {
            model: format!(
                "the sampled law (3.3) at h = {h} s, hγ = {}, {}",
                h * gamma,
                match law {
                    DelayedLaw::NeighboursDelayed => "own value now, neighbours' d ticks old",
                    DelayedLaw::SelfDelayed => "own value as old as the neighbours' (self-delayed)",
                }
            ),
            schedule: every_tick(h),
            delays: format!(
                "every link {ticks} ticks ({} s) late; {SKIPPED_LINKS}",
                ticks as f64 * h
            ),
            ignored: ignored.to_vec(),
        };
        let report = |l| -> Result<DelayedLawReport, AnalysisError> {
            DelayedLawReport::new(&law(l)?, initial, delay.law == l, assumptions(l))
        };
        Ok(Self {
            delay_ticks: ticks,
            delay_secs: ticks as f64 * h,
            gain_per_tick: h * gamma,
            neighbours_delayed: report(DelayedLaw::NeighboursDelayed)?,
            self_delayed: report(DelayedLaw::SelfDelayed)?,
            self_delayed_gain_margin: margins.as_ref().map(|m| m.sampled_gain(ticks)),
            self_delayed_largest_delay_ticks: margins
                .as_ref()
                .map(|m| m.largest_delay_ticks(gamma, h))
                .transpose()?
                .flatten(),
            self_delayed_continuous_margin_secs: margins.as_ref().map(|m| m.continuous_secs(gamma)),
            self_delayed_continuous_margin_basis: match is_undirected(graph) {
                true => TAU_UNDIRECTED,
                false => TAU_DIRECTED,
            },
        })
    }

    /// The law the agents run.
    fn run(&self) -> &DelayedLawReport {
        match self.neighbours_delayed.run_by_agents {
            true => &self.neighbours_delayed,
            false => &self.self_delayed,
        }
    }
}

/// What a continuous-time prediction leaves out of the law the agents run.
const SAMPLING: &str = "the sampling: the agents run forward Euler at their step";

fn every_tick(h: f64) -> String {
    format!("synchronous: every agent at every tick of {h} s")
}

/// The analysis of one fixed graph (Sec. 3.3) for the consensus laws (3.1)/(3.3)/(3.7).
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
    /// The law the agents run, in words.
    pub runs: String,
    /// The prediction for the law the agents run; `None` with the reason in `no_prediction`.
    pub prediction: Option<RunPrediction>,
    /// Why there is no prediction for the law the agents run.
    pub no_prediction: Option<String>,
    /// Asymptotic rate, 1/s, of the law in `assumptions`: γ·min|Re λ| of the continuous law
    /// (3.3) ξ̇ = γCξ, or −ln(SLEM)/T of the discrete law (3.1) synchronous at T; or a lower
    /// bound on it (see `convergence_rate_certainty`).
    pub convergence_rate: Option<f64>,
    /// `exact`, or `lower_bound` where the sparse analysis could not certify the rate.
    pub convergence_rate_certainty: Option<Certainty>,
    /// The eigenvalue setting that rate, [re, im]: of γC (continuous) or of D (discrete).
    pub slowest_eigenvalue: Option<[f64; 2]>,
    /// Second-largest eigenvalue modulus of D (discrete scheme only), or an upper bound on it
    /// when the rate is a lower bound.
    pub slem: Option<f64>,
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
    /// Time to that tolerance at `convergence_rate` (an estimate: transients and Jordan
    /// blocks can delay it); discrete: whole steps of T.
    pub time_to_tolerance_secs: Option<f64>,
    /// What `convergence_rate` and `time_to_tolerance_secs` rest on.
    pub assumptions: Assumptions,
    /// The sampled law with one step for all (continuous scheme, one clock for all).
    pub sampled: Option<SampledReport>,
    /// The agents' periodic asynchronous schedule (absent from JSON with one clock for all).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub asynchronous: Option<Box<AsynchronousReport>>,
    /// The delayed laws (absent from JSON without a link delay).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delay: Option<Box<DelayReport>>,
    /// The common input of (3.7) (absent from JSON without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub input: Option<Box<InputReport>>,
}

/// The clock the agents run on, as the report needs it.
enum Clock {
    /// One period h (seconds) and one first update (seconds) for all.
    Synchronous { step_secs: f64, start_secs: f64 },
    /// Periods or offsets that differ.
    Periodic,
}

impl GraphReport {
    /// Analyses `graph` for the given consensus scheme.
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
    /// let run = report.prediction.unwrap();
    /// assert!((run.equilibrium.unwrap()[0] - 1.3 / 7.0).abs() < 1e-15);
    /// ```
    pub fn new(graph: &Digraph, options: &AnalysisOptions<'_>) -> Result<Self, AnalysisError> {
        let dt = options.dt;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(AnalysisError::BadStep { secs: dt });
        }
        let n = graph.agents();
        let every = UpdateSchedule::every_tick(n);
        let updates = options.updates.as_ref().unwrap_or(&every);
        if updates.agents() != n {
            return Err(AnalysisError::ScheduleAgents {
                schedule: updates.agents(),
                agents: n,
            });
        }
        let clock = match updates.is_synchronous() {
            true => Clock::Synchronous {
                step_secs: updates.period_ticks().first().copied().unwrap_or(1) as f64 * dt,
                start_secs: updates.periodic_from_tick() as f64 * dt,
            },
            false => Clock::Periodic,
        };
        let verdict = graph.spanning_verdict();
        let initial_disagreement = options.initial.map(|x| disagreement(x, n)).transpose()?;
        let to_tolerance = |rate: f64| match (initial_disagreement, options.tolerance) {
            (Some(d0), Some(tol)) => time_to_tolerance(rate, d0, tol).map(Some),
            _ => Ok(None),
        };
        // What the predictions of a law without the delay or the schedule leave out.
        let mut left_out: Vec<String> = Vec::new();
        if let Some(d) = options.delay {
            left_out.push(format!("the link delay of {} ticks", d.ticks));
        }
        if matches!(clock, Clock::Periodic) {
            left_out.push("the agents' different periods and offsets".into());
        }
        left_out.extend(options.ignored.iter().cloned());
        let step = match clock {
            Clock::Synchronous { step_secs, .. } => step_secs,
            Clock::Periodic => dt,
        };
        let mut report = Self {
            agents: n,
            links: LinkReport::of(graph),
            scheme: options.scheme,
            has_spanning_tree: verdict.has_spanning_tree,
            roots: verdict.roots.iter().map(|r| r + 1).collect(),
            nu: None,
            runs: String::new(),
            prediction: None,
            no_prediction: None,
            convergence_rate: None,
            convergence_rate_certainty: None,
            slowest_eigenvalue: None,
            slem: None,
            spectrum_method: SpectrumMethod::Dense,
            eigenvalues: Vec::new(),
            eigenvalues_complete: false,
            initial_disagreement,
            tolerance: options.tolerance,
            time_to_tolerance_secs: None,
            assumptions: Assumptions {
                model: String::new(),
                schedule: String::new(),
                delays: "none".into(),
                ignored: Vec::new(),
            },
            sampled: None,
            asynchronous: None,
            delay: None,
            input: None,
        };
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
                report.assumptions = Assumptions {
                    model: format!(
                        "the continuous law (3.3), ξ̇ = γCξ with γ = {gamma}, not sampled"
                    ),
                    schedule: "continuous time, every agent at every instant".into(),
                    delays: "none".into(),
                    ignored: [SAMPLING.to_string()]
                        .into_iter()
                        .chain(left_out.iter().cloned())
                        .collect(),
                };
                if let Clock::Synchronous {
                    step_secs: h,
                    start_secs,
                } = clock
                    && let Some(estimate) = spectrum.euler_factor_estimate(gamma, h)
                {
                    let factor = estimate.value;
                    let rate = rate_of_factor(factor, h);
                    let time = if rate > 0.0 {
                        to_tolerance(rate)?.map(|t| whole_ticks(t, h))
                    } else {
                        None
                    };
                    report.sampled = Some(SampledReport {
                        step_secs: h,
                        factor_per_tick: factor,
                        factor_certainty: estimate.certainty,
                        rate_per_sec: rate,
                        time_to_tolerance_secs: time,
                        assumptions: Assumptions {
                            model: format!(
                                "the sampled law (3.3): ξ[k+1] = (I + hγC)ξ[k], forward Euler at h = {h} s"
                            ),
                            schedule: synchronous(h, start_secs),
                            delays: "none".into(),
                            ignored: left_out.clone(),
                        },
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
                    report.convergence_rate = Some(rate_of_factor(slem, step));
                    report.convergence_rate_certainty = Some(match estimate.certainty {
                        Certainty::Exact => Certainty::Exact,
                        _ => Certainty::LowerBound,
                    });
                    if let (Some(d0), Some(tol)) = (initial_disagreement, options.tolerance) {
                        let steps = steps_to_tolerance(slem, d0, tol)?;
                        report.time_to_tolerance_secs = Some(steps.ceil() * step);
                    }
                }
                report.assumptions = Assumptions {
                    model: format!("the discrete law (3.1): ξ[k+1] = Dξ[k], α_ii = {self_weight}"),
                    schedule: match clock {
                        Clock::Synchronous { start_secs, .. } => synchronous(step, start_secs),
                        Clock::Periodic => format!("synchronous, at every tick of {dt} s"),
                    },
                    delays: "none".into(),
                    ignored: left_out.clone(),
                };
                discrete_nu(graph, &weights)?
            }
            Scheme::DoubleIntegrator { .. } => return Err(AnalysisError::NotAConsensusScheme),
        };
        if let Some(nu) = &nu {
            report.nu = Some(nu.iter().copied().collect());
        }
        report.predict(
            graph,
            options,
            (updates, &clock),
            nu.as_ref().map(|v| v.as_slice()),
        )?;
        Ok(report)
    }

    /// Fills `runs`, `prediction` or `no_prediction`, and the sections of the law that runs.
    fn predict(
        &mut self,
        graph: &Digraph,
        options: &AnalysisOptions<'_>,
        (updates, clock): (&UpdateSchedule, &Clock),
        nu: Option<&[f64]>,
    ) -> Result<(), AnalysisError> {
        let dt = options.dt;
        let ignored = options.ignored.as_slice();
        let initial = options.initial;
        let law = match options.scheme {
            Scheme::Continuous { .. } if options.input.is_some() => {
                "the sampled law (3.7) with its common input"
            }
            Scheme::Continuous { .. } => "the sampled law (3.3)",
            _ => "the discrete law (3.1)",
        };
        let d0 = self.initial_disagreement;
        let tolerance_from =
            |rate: Option<f64>, start: f64| -> Result<Option<f64>, AnalysisError> {
                match (rate, d0, options.tolerance) {
                    (Some(r), Some(d0), Some(tol)) if r > 0.0 => {
                        Ok(Some(start + time_to_tolerance(r, d0, tol)?))
                    }
                    _ => Ok(None),
                }
            };
        // A link delay: the delayed law, every agent at every tick.
        if let Some(delay) = options.delay {
            self.runs = format!(
                "{law} with every link {} ticks late, {}",
                delay.ticks,
                match delay.law {
                    DelayedLaw::NeighboursDelayed => "neighbours' values delayed",
                    DelayedLaw::SelfDelayed => "own value delayed as much (self-delayed)",
                }
            );
            let Scheme::Continuous { gamma } = options.scheme else {
                return Err(AnalysisError::DelayNeedsContinuousScheme);
            };
            let one_tick = matches!(clock, Clock::Synchronous { step_secs, start_secs }
                if (step_secs / dt - 1.0).abs() < 1e-9 && *start_secs == 0.0);
            if !one_tick {
                self.no_prediction = Some(
                    "the delayed laws are analysed with every agent updating at every tick from \
                     tick 0; these agents have longer periods or offsets"
                        .into(),
                );
                return Ok(());
            }
            if options.input.is_some() {
                self.no_prediction =
                    Some("the delayed law with a common input is not analysed".into());
                return Ok(());
            }
            let section = DelayReport::new(graph, gamma, dt, delay, initial, ignored)?;
            let run = section.run();
            self.prediction = Some(RunPrediction {
                converges: run.converges,
                equilibrium: run.predicted.clone(),
                equilibrium_basis: format!(
                    "Σ_j c_j ξ_j(0), c from the left eigenvector for 1 of the {}-state augmented \
                     system",
                    self.agents * (delay.ticks + 1)
                ),
                equilibrium_at_secs: None,
                factor: run.factor_per_tick,
                factor_period_secs: dt,
                factor_certainty: Certainty::Exact,
                rate_per_sec: run.rate_per_sec,
                time_to_tolerance_secs: tolerance_from(
                    run.rate_per_sec.filter(|_| run.converges),
                    0.0,
                )?,
                assumptions: run.assumptions.clone(),
            });
            self.delay = Some(Box::new(section));
            return Ok(());
        }
        match *clock {
            Clock::Periodic => {
                self.runs = format!("{law}, each agent on its own period and offset");
                if options.input.is_some() {
                    self.no_prediction = Some(
                        "a common input on an asynchronous schedule: each agent adds its own \
                         h_i Σ u over its own updates, so the agents end apart from any one \
                         predicted value"
                            .into(),
                    );
                    return Ok(());
                }
                let analysis = match AsynchronousAnalysis::new(graph, options.scheme, dt, updates) {
                    Ok(analysis) => analysis,
                    Err(
                        too_large @ (AnalysisError::WholeSpectrumTooLarge { .. }
                        | AnalysisError::HyperperiodTooLong { .. }),
                    ) => {
                        self.no_prediction = Some(too_large.to_string());
                        return Ok(());
                    }
                    Err(e) => return Err(e),
                };
                let secs =
                    |ticks: &[u64]| -> Vec<f64> { ticks.iter().map(|&k| k as f64 * dt).collect() };
                let (periods, offsets) =
                    (secs(updates.period_ticks()), secs(updates.offset_ticks()));
                let assumptions = Assumptions {
                    model: match options.scheme {
                        Scheme::Continuous { gamma } => format!(
                            "the sampled law (3.3) at γ = {gamma}, agent i stepping by its own \
                             period h_i: the product P of the update maps over one hyperperiod"
                        ),
                        _ => "the discrete law (3.1), agent i updating on its own period: the \
                              product P of the update maps over one hyperperiod"
                            .into(),
                    },
                    schedule: format!(
                        "periodic, asynchronous: periods {} s, first updates {} s, on ticks of \
                         {dt} s; agents updating at the same tick use the values from before it",
                        join(&periods),
                        join(&offsets)
                    ),
                    delays: "none".into(),
                    ignored: ignored.to_vec(),
                };
                let converges = analysis.converges();
                let predicted = initial
                    .map(|x| analysis.predicted(x))
                    .transpose()?
                    .flatten()
                    .filter(|_| converges);
                let rate = analysis.rate_per_sec();
                let start = analysis.periodic_from_tick as f64 * dt;
                self.prediction = Some(RunPrediction {
                    converges,
                    equilibrium: predicted.clone(),
                    equilibrium_basis: "1πᵀ(M_{t₀−1}⋯M₀)ξ(0), π the left eigenvector for 1 of \
                                        the hyperperiod map P"
                        .into(),
                    equilibrium_at_secs: None,
                    factor: analysis.factor_per_hyperperiod,
                    factor_period_secs: analysis.hyperperiod_secs(),
                    factor_certainty: Certainty::Exact,
                    rate_per_sec: rate,
                    time_to_tolerance_secs: tolerance_from(rate.filter(|_| converges), start)?,
                    assumptions: assumptions.clone(),
                });
                self.asynchronous = Some(Box::new(AsynchronousReport {
                    periods_secs: periods,
                    offsets_secs: offsets,
                    hyperperiod_secs: analysis.hyperperiod_secs(),
                    periodic_from_secs: start,
                    converges,
                    consensus_weights: analysis.consensus_weights.clone(),
                    predicted,
                    factor_per_hyperperiod: analysis.factor_per_hyperperiod,
                    rate_per_sec: rate,
                    assumptions,
                }));
            }
            Clock::Synchronous {
                step_secs: h,
                start_secs,
            } => {
                let value = match (nu, initial) {
                    (Some(nu), Some(x)) => Some(predicted_equilibrium(
                        &nalgebra::DVector::from_column_slice(nu),
                        x,
                    )?),
                    _ => None,
                };
                let (converges, factor, certainty, rate, time, assumptions, basis) = match options
                    .scheme
                {
                    Scheme::Continuous { .. } => {
                        self.runs =
                            format!("{law}, forward Euler at h = {h} s, every agent at once");
                        match &self.sampled {
                            Some(s) => (
                                s.factor_per_tick < 1.0 && self.has_spanning_tree,
                                Some(s.factor_per_tick),
                                s.factor_certainty,
                                Some(s.rate_per_sec),
                                s.time_to_tolerance_secs.map(|t| t + start_secs),
                                s.assumptions.clone(),
                                "νᵀξ(0), ν of C (Lemma 3.3.2), kept by the sampling: νᵀ(I + hγC) = νᵀ",
                            ),
                            None => (
                                false,
                                None,
                                Certainty::Exact,
                                None,
                                None,
                                Assumptions {
                                    model: format!("the sampled law (3.3) at h = {h} s"),
                                    schedule: synchronous(h, start_secs),
                                    delays: "none".into(),
                                    ignored: ignored.to_vec(),
                                },
                                "νᵀξ(0)",
                            ),
                        }
                    }
                    _ => {
                        self.runs = format!("{law}, every agent at once every {h} s");
                        let slem = self.slem;
                        (
                            slem.is_some_and(|s| s < 1.0) && self.has_spanning_tree,
                            slem,
                            match self.convergence_rate_certainty {
                                Some(Certainty::LowerBound) => Certainty::UpperBound,
                                _ => Certainty::Exact,
                            },
                            self.convergence_rate,
                            self.time_to_tolerance_secs.map(|t| t + start_secs),
                            self.assumptions.clone(),
                            "νᵀξ(0), ν of D (Lemma 3.3.5)",
                        )
                    }
                };
                let mut prediction = RunPrediction {
                    converges,
                    equilibrium: value.clone().filter(|_| converges),
                    equilibrium_basis: basis.into(),
                    equilibrium_at_secs: None,
                    factor,
                    factor_period_secs: h,
                    factor_certainty: certainty,
                    rate_per_sec: rate,
                    time_to_tolerance_secs: time.filter(|_| converges),
                    assumptions,
                };
                if let (Some(input), Some(zeta_0)) = (&options.input, value) {
                    let section = InputReport::new(zeta_0, input, &prediction.assumptions);
                    prediction.equilibrium =
                        Some(section.predicted_sampled.clone()).filter(|_| converges);
                    prediction.equilibrium_basis = "ζ(0) + h Σ_k u(t_k): ζ(0) = νᵀξ(0) of Thm \
                                                    3.3.3 plus the input as forward Euler sums it \
                                                    (νᵀ(I + hγC) = νᵀ)"
                        .into();
                    prediction.equilibrium_at_secs = Some(input.end_secs);
                    prediction.assumptions = section.assumptions.clone();
                    self.input = Some(Box::new(section));
                }
                self.prediction = Some(prediction);
            }
        }
        Ok(())
    }
}

impl InputReport {
    fn new(zeta_0: Vec<f64>, input: &InputIntegral, sampled: &Assumptions) -> Self {
        let add =
            |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x + y).collect() };
        Self {
            predicted_sampled: add(&zeta_0, &input.sampled),
            predicted_continuous: add(&zeta_0, &input.exact),
            difference: input
                .sampled
                .iter()
                .zip(&input.exact)
                .map(|(s, e)| s - e)
                .collect(),
            sampled_integral: input.sampled.clone(),
            exact_integral: input.exact.clone(),
            end_secs: input.end_secs,
            zeta_0,
            assumptions: Assumptions {
                model: format!(
                    "{}, with the common input u(t) of (3.7) added as h·u(t_k) at each update \
                     (forward Euler: first order in h)",
                    sampled.model
                ),
                ..sampled.clone()
            },
        }
    }
}

fn synchronous(h: f64, start_secs: f64) -> String {
    match start_secs {
        0.0 => format!("synchronous: every agent every {h} s"),
        _ => format!("synchronous: every agent every {h} s from {start_secs} s"),
    }
}

/// `a/b/c`, each to nine decimals without trailing zeros (times that are whole ticks).
fn join(values: &[f64]) -> String {
    let parts: Vec<String> = values
        .iter()
        .map(|v| {
            let text = format!("{v:.9}");
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        })
        .collect();
    parts.join("/")
}

/// The double-integrator law on one fixed graph: its own report, led by the law the agents
/// run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DoubleIntegratorGraphReport {
    /// Number of agents.
    pub agents: usize,
    /// The links, 1-based, sorted by (receiver, sender).
    pub links: Vec<LinkReport>,
    /// The law analysed.
    #[serde(flatten)]
    pub scheme: Scheme,
    /// Whether the graph has a spanning tree (needed for consensus at any γ).
    pub has_spanning_tree: bool,
    /// The agents with a directed path to every other agent, 1-based.
    pub roots: Vec<usize>,
    /// The law the agents run, in words.
    pub runs: String,
    /// The prediction for the law the agents run; `None` with the reason in `no_prediction`.
    pub prediction: Option<RunPrediction>,
    /// Why there is no prediction.
    pub no_prediction: Option<String>,
    /// The thresholds and rates; `None` without one clock for all.
    pub analysis: Option<DoubleIntegratorReport>,
    /// What the continuous law's threshold and rate rest on.
    pub continuous_assumptions: Assumptions,
}

impl DoubleIntegratorGraphReport {
    /// Analyses the double-integrator law at the agents' step (one clock for all).
    ///
    /// ```
    /// use topology::{AnalysisOptions, Digraph, DoubleIntegratorGraphReport, Scheme};
    /// let ring = Digraph::ring(5, 1.0).unwrap();
    /// let options = AnalysisOptions::new(Scheme::DoubleIntegrator { gamma: 0.5 }, 0.01);
    /// let report = DoubleIntegratorGraphReport::new(&ring, &options).unwrap();
    /// assert!(!report.prediction.unwrap().converges); // γ = 0.5 < γ* = 0.973
    /// ```
    pub fn new(graph: &Digraph, options: &AnalysisOptions<'_>) -> Result<Self, AnalysisError> {
        let Scheme::DoubleIntegrator { gamma } = options.scheme else {
            return Err(AnalysisError::NotAConsensusScheme);
        };
        let dt = options.dt;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(AnalysisError::BadStep { secs: dt });
        }
        let n = graph.agents();
        let verdict = graph.spanning_verdict();
        let mut report = Self {
            agents: n,
            links: LinkReport::of(graph),
            scheme: options.scheme,
            has_spanning_tree: verdict.has_spanning_tree,
            roots: verdict.roots.iter().map(|r| r + 1).collect(),
            runs: String::new(),
            prediction: None,
            no_prediction: None,
            analysis: None,
            continuous_assumptions: Assumptions {
                model: format!(
                    "the continuous double-integrator law at γ = {gamma}: ξ̇ = ζ, ζ̇ = −L(ξ + γζ)"
                ),
                schedule: "continuous time, every agent at every instant".into(),
                delays: "none".into(),
                ignored: [SAMPLING.to_string()]
                    .into_iter()
                    .chain(options.ignored.iter().cloned())
                    .collect(),
            },
        };
        let every = UpdateSchedule::every_tick(n);
        let updates = options.updates.as_ref().unwrap_or(&every);
        if !updates.is_synchronous() {
            report.runs = format!(
                "the sampled double-integrator law at γ = {gamma}, each agent on its own period and offset"
            );
            report.no_prediction = Some(
                "the double-integrator analysis is of one step for all agents at once; these \
                 agents have different periods or offsets"
                    .into(),
            );
            return Ok(report);
        }
        let h = updates.period_ticks().first().copied().unwrap_or(1) as f64 * dt;
        let start = updates.periodic_from_tick() as f64 * dt;
        report.runs = format!(
            "the sampled double-integrator law at γ = {gamma}: forward Euler at h = {h} s, every \
             agent at once"
        );
        let analysis = DoubleIntegratorReport::new(graph, h, gamma)?;
        report.prediction = Some(RunPrediction {
            converges: analysis.sampled_converges,
            equilibrium: None,
            equilibrium_basis: "none: positions and rates agree while every ξ_i follows the \
                                same ramp, so there is no fixed value"
                .into(),
            equilibrium_at_secs: None,
            factor: analysis.sampled_factor_per_tick,
            factor_period_secs: h,
            factor_certainty: Certainty::Exact,
            rate_per_sec: analysis.sampled_rate_per_sec,
            time_to_tolerance_secs: None,
            assumptions: Assumptions {
                model: format!(
                    "the sampled double-integrator law at γ = {gamma}: ξ[k+1] = ξ + hζ, \
                     ζ[k+1] = ζ − hL(ξ + γζ), h = {h} s"
                ),
                schedule: synchronous(h, start),
                delays: "none".into(),
                ignored: options.ignored.to_vec(),
            },
        });
        report.analysis = Some(analysis);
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

/// What [`WindowReport::frequently_enough`] is.
const WINDOW_HEURISTIC: &str = "a heuristic on this finite run, not the theorems' condition: at \
     least one complete window and a tail no longer than the longest window (Thm 3.4.1/3.4.2 \
     ask for an infinite sequence of uniformly bounded windows)";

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
    /// At least one window and a tail no longer than the longest window: a heuristic on the
    /// finite run (see `frequently_enough_is`).
    pub frequently_enough: bool,
    /// What `frequently_enough` is.
    pub frequently_enough_is: &'static str,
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
            frequently_enough_is: WINDOW_HEURISTIC,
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
    /// What `predicted` rests on, when there is one.
    pub assumptions: Option<Assumptions>,
    /// Always `None`: no single rate applies to a switching set.
    pub convergence_rate: Option<f64>,
    /// The window check of the realised schedule, when one is given.
    pub windows: Option<WindowReport>,
}

impl SwitchingReport {
    /// Analyses a graph set, and the realised `schedule` over it (ticks of `dt` seconds) if
    /// given; `ignored` is what the scenario has that the leader's prediction leaves out.
    ///
    /// ```
    /// use topology::{Digraph, Edge, SwitchingReport};
    /// let a = Digraph::new(3, [Edge { from: 0, to: 1, weight: 1.0 }]).unwrap();
    /// let b = Digraph::new(3, [Edge { from: 1, to: 2, weight: 1.0 }]).unwrap();
    /// let x = [vec![1.0], vec![2.0], vec![3.0]];
    /// let r = SwitchingReport::new(&[a, b], None, 0.01, Some(&x), &[]).unwrap();
    /// assert!(r.has_spanning_tree && r.graphs.iter().all(|g| !g.has_spanning_tree));
    /// assert_eq!((r.leader, r.predicted), (Some(1), Some(vec![1.0])));
    /// ```
    pub fn new(
        graphs: &[Digraph],
        schedule: Option<&Schedule>,
        dt: f64,
        initial: Option<&[Vec<f64>]>,
        ignored: &[String],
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
        let assumptions = verdict.leader.filter(|_| predicted.is_some()).map(|k| Assumptions {
            model: format!(
                "the leader case of Sec. 3.4.3: agent {} listens to nobody and every other agent \
                 follows it, under any of the laws (3.1)/(3.3)",
                k + 1
            ),
            schedule: "any switching and any update times, as long as spanning trees keep \
                       recurring in bounded windows"
                .into(),
            delays: "any: the leader's value never changes".into(),
            ignored: ignored.to_vec(),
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
            assumptions,
            convergence_rate: None,
            windows: windows.as_ref().map(WindowReport::from),
        })
    }
}

/// Any report, tagged `"kind": "fixed"`, `"switching"` or `"double_integrator"` in JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TopologyReport {
    /// One fixed graph, a consensus law.
    Fixed(GraphReport),
    /// A switching set.
    Switching(SwitchingReport),
    /// One fixed graph, the double-integrator law.
    DoubleIntegrator(DoubleIntegratorGraphReport),
}

impl TopologyReport {
    /// The report of the law of `options` on one fixed graph.
    pub fn fixed(graph: &Digraph, options: &AnalysisOptions<'_>) -> Result<Self, AnalysisError> {
        Ok(match options.scheme {
            Scheme::DoubleIntegrator { .. } => {
                Self::DoubleIntegrator(DoubleIntegratorGraphReport::new(graph, options)?)
            }
            _ => Self::Fixed(GraphReport::new(graph, options)?),
        })
    }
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
