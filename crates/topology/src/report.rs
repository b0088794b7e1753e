//! The analysis report of `flotilla topology`: one graph (Sec. 3.3) or a switching set
//! (Sec. 3.4), serializable to JSON and printable as text. Agents are 1-based here.

use nalgebra::Complex;
use serde::Serialize;

use crate::equilibrium::{check_initial, continuous_nu, discrete_nu, predicted_equilibrium};
use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::rate::{
    ContinuousSpectrum, DiscreteSpectrum, rate_of_factor, steps_to_tolerance, time_to_tolerance,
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
    /// per tick.
    pub factor_per_tick: f64,
    /// −ln(factor)/h, 1/s.
    pub rate_per_sec: f64,
    /// ln(d₀/tol)/rate, whole ticks, seconds; with an initial state and a tolerance.
    pub time_to_tolerance_secs: Option<f64>,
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
    /// Asymptotic rate, 1/s: γ·min|Re λ| (continuous) or −ln(SLEM)/T (discrete).
    pub convergence_rate: Option<f64>,
    /// The eigenvalue setting that rate, [re, im]: of γC (continuous) or of D (discrete).
    pub slowest_eigenvalue: Option<[f64; 2]>,
    /// Second-largest eigenvalue modulus of D (discrete scheme only).
    pub slem: Option<f64>,
    /// The sampled law's exact factor (continuous scheme only).
    pub sampled: Option<SampledReport>,
    /// All eigenvalues [re, im] of γC (continuous) or D (discrete), the zero/one ones first.
    pub eigenvalues: Vec<[f64; 2]>,
    /// max_{i,j} |ξ_i(0) − ξ_j(0)| over components, with an initial state.
    pub initial_disagreement: Option<f64>,
    /// The tolerance asked for.
    pub tolerance: Option<f64>,
    /// Predicted time to that tolerance at the asymptotic rate (an estimate: transients and
    /// Jordan blocks can delay it); discrete: whole steps of T.
    pub time_to_tolerance_secs: Option<f64>,
}

impl GraphReport {
    /// Analyses `graph` for the given scheme.
    ///
    /// ```
    /// use topology::{AnalysisOptions, GraphReport, Scheme, examples};
    /// let initial = examples::six_vehicles_initial();
    /// let options = AnalysisOptions {
    ///     scheme: Scheme::Continuous { gamma: 1.0 },
    ///     dt: 0.01,
    ///     initial: Some(&initial),
    ///     tolerance: Some(1e-3),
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
            slowest_eigenvalue: None,
            slem: None,
            sampled: None,
            eigenvalues: Vec::new(),
            initial_disagreement,
            tolerance: options.tolerance,
            time_to_tolerance_secs: None,
        };
        let nu = match options.scheme {
            Scheme::Continuous { gamma } => {
                if !(gamma.is_finite() && gamma > 0.0) {
                    return Err(AnalysisError::BadGain { gamma });
                }
                let spectrum = ContinuousSpectrum::of(graph)?;
                report.eigenvalues = spectrum
                    .eigenvalues()
                    .iter()
                    .map(|l| pair(l * gamma))
                    .collect();
                report.slowest_eigenvalue = spectrum.slowest().map(|l| pair(l * gamma));
                if let Some(rate) = spectrum.rate(gamma) {
                    report.convergence_rate = Some(rate);
                    report.time_to_tolerance_secs = to_tolerance(rate)?;
                }
                if let Some(factor) = spectrum.euler_factor(gamma, dt) {
                    let rate = rate_of_factor(factor, dt);
                    let time = if rate > 0.0 {
                        to_tolerance(rate)?.map(|t| whole_ticks(t, dt))
                    } else {
                        None
                    };
                    report.sampled = Some(SampledReport {
                        step_secs: dt,
                        factor_per_tick: factor,
                        rate_per_sec: rate,
                        time_to_tolerance_secs: time,
                    });
                }
                continuous_nu(graph)
            }
            Scheme::Discrete { self_weight } => {
                let weights = vec![self_weight; n];
                let spectrum = DiscreteSpectrum::of(graph, &weights)?;
                report.eigenvalues = spectrum.eigenvalues().iter().map(|l| pair(*l)).collect();
                report.slowest_eigenvalue = spectrum.slowest().map(pair);
                report.slem = spectrum.slem();
                if let Some(slem) = report.slem {
                    report.convergence_rate = Some(rate_of_factor(slem, dt));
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
mod tests {
    use super::*;
    use crate::examples;
    use crate::graph::Edge;
    use crate::schedule::Switching;

    fn six_vehicle_report(scheme: Scheme) -> GraphReport {
        let initial = examples::six_vehicles_initial();
        let options = AnalysisOptions {
            scheme,
            dt: 0.01,
            initial: Some(&initial),
            tolerance: Some(1e-3),
        };
        GraphReport::new(&examples::six_vehicles(), &options).unwrap()
    }

    #[test]
    fn the_fixed_report_serializes_the_promised_keys() {
        let report = six_vehicle_report(Scheme::Continuous { gamma: 5.0 });
        let json = serde_json::to_value(TopologyReport::Fixed(report.clone())).unwrap();
        assert_eq!(json["kind"], "fixed");
        assert_eq!(json["scheme"], "continuous");
        assert_eq!(json["gamma"], 5.0);
        assert_eq!(json["has_spanning_tree"], true);
        assert_eq!(json["roots"], serde_json::json!([1, 2]));
        let predicted = json["predicted"].as_array().unwrap();
        assert!((predicted[0].as_f64().unwrap() - 1.3 / 7.0).abs() < 1e-15);
        assert!((predicted[1].as_f64().unwrap() - 2.0 / 7.0).abs() < 1e-15);
        assert_eq!(json["nu"].as_array().unwrap().len(), 6);
        let rate = json["convergence_rate"].as_f64().unwrap();
        assert!(
            (rate
                - 5.0
                    * six_vehicle_report(Scheme::Continuous { gamma: 1.0 })
                        .convergence_rate
                        .unwrap())
            .abs()
                < 1e-12
        );
        assert!(json["sampled"]["factor_per_tick"].as_f64().unwrap() < 1.0);
        // Time to 1e-3 from the initial disagreement 1.0 at the continuous rate.
        let d0 = report.initial_disagreement.unwrap();
        assert!((d0 - 1.0).abs() < 1e-12);
        let t = report.time_to_tolerance_secs.unwrap();
        assert!((t - (d0 / 1e-3).ln() / rate).abs() < 1e-9);
        let text = report.to_string();
        assert!(
            text.contains("roots (agents reaching all others): 1, 2"),
            "{text}"
        );
        assert!(
            text.contains("predicted equilibrium νᵀξ(0) = [0.185714, 0.285714]"),
            "{text}"
        );
    }

    #[test]
    fn the_discrete_report_uses_nu_of_d() {
        let report = six_vehicle_report(Scheme::Discrete { self_weight: 1.0 });
        let nu_d = discrete_nu(&examples::six_vehicles(), &[1.0; 6])
            .unwrap()
            .unwrap();
        assert_eq!(report.nu.as_deref(), Some(nu_d.as_slice()));
        let slem = report.slem.unwrap();
        assert!((report.convergence_rate.unwrap() - (-slem.ln() / 0.01)).abs() < 1e-9);
        assert_eq!(report.sampled, None);
        let json = serde_json::to_value(&report).unwrap();
        assert_eq!(
            (json["scheme"].as_str(), json["self_weight"].as_f64()),
            (Some("discrete"), Some(1.0))
        );
        assert!(report.to_string().contains("SLEM of D"));
    }

    #[test]
    fn without_a_spanning_tree_the_report_predicts_nothing() {
        let g = Digraph::new(
            3,
            [Edge {
                from: 0,
                to: 1,
                weight: 1.0,
            }],
        )
        .unwrap();
        let initial = vec![vec![0.0], vec![1.0], vec![2.0]];
        let options = AnalysisOptions {
            scheme: Scheme::Continuous { gamma: 1.0 },
            dt: 0.01,
            initial: Some(&initial),
            tolerance: Some(1e-3),
        };
        let report = GraphReport::new(&g, &options).unwrap();
        let json = serde_json::to_value(&report).unwrap();
        assert_eq!(json["has_spanning_tree"], false);
        assert_eq!(json["roots"], serde_json::json!([]));
        for key in [
            "nu",
            "predicted",
            "convergence_rate",
            "time_to_tolerance_secs",
        ] {
            assert!(json[key].is_null(), "{key} = {}", json[key]);
        }
        assert!(report.to_string().contains("spanning tree: no"));
        let bad = AnalysisOptions {
            scheme: Scheme::Continuous { gamma: -1.0 },
            ..options
        };
        assert_eq!(
            GraphReport::new(&g, &bad),
            Err(AnalysisError::BadGain { gamma: -1.0 })
        );
        let bad = AnalysisOptions {
            initial: Some(&initial[..2]),
            ..options
        };
        assert!(GraphReport::new(&g, &bad).is_err());
    }

    #[test]
    fn the_switching_report_has_per_graph_and_union_verdicts() {
        let edge = |from, to| Edge {
            from,
            to,
            weight: 1.0,
        };
        let graphs = vec![
            Digraph::new(4, [edge(0, 1)]).unwrap(),
            Digraph::new(4, [edge(1, 2), edge(1, 3)]).unwrap(),
        ];
        let schedule = Schedule::realise(
            &Switching::Random {
                dwell: vec![0.5, 1.0],
            },
            2,
            0.1,
            200,
            9,
        );
        let initial: Vec<Vec<f64>> = (1..=4).map(|i| vec![i as f64, -(i as f64)]).collect();
        let report = SwitchingReport::new(&graphs, Some(&schedule), 0.1, Some(&initial)).unwrap();
        let json = serde_json::to_value(TopologyReport::Switching(report.clone())).unwrap();
        assert_eq!(json["kind"], "switching");
        assert_eq!(json["graphs"][0]["has_spanning_tree"], false);
        assert_eq!(json["graphs"][1]["roots"], serde_json::json!([]));
        assert_eq!(json["has_spanning_tree"], true);
        assert_eq!(json["roots"], serde_json::json!([1]));
        assert_eq!(json["leader"], 1);
        assert_eq!(json["nu"], serde_json::json!([1.0, 0.0, 0.0, 0.0]));
        assert_eq!(json["predicted"], serde_json::json!([1.0, -1.0]));
        assert!(json["convergence_rate"].is_null());
        let check = WindowCheck::of(&graphs, &schedule, 0.1).unwrap();
        assert_eq!(json["windows"]["window_count"], check.windows);
        assert!(check.windows > 0);
        let text = report.to_string();
        assert!(
            text.contains("graph 1: no spanning tree") && text.contains("leader: agent 1"),
            "{text}"
        );
    }
}
