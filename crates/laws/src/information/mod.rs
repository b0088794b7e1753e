//! What every law of information-only agents reports (chapter 3's measures): the `consensus`
//! block of `summary.json` — final values, the prediction beside them, the disagreement, its
//! decay — its `[expect]` checks, its terminal lines, its figures (the information states
//! over time, the disagreement on a log scale with the predicted rate) and the measures a
//! sweep tabulates ([`measures`]). A law of such agents hands [`report`] its [`Predictions`],
//! or none.

mod disagreement;
mod prediction;

pub use disagreement::{Disagreement, median};
pub use prediction::{DelayMargins, DelayPrediction, Prediction};

use rundata::figure::{BLACK, Line, Panel, RED, color};
use rundata::{Figure, Sample};
use serde::Serialize;
use wire::AgentId;

use crate::{LawReport, RunView};

/// The tolerance `time_to_tolerance` uses when `[expect] consensus_within` is absent.
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// At most this many agents get a line of their own in state plots.
pub const MAX_AGENT_LINES: usize = 12;

/// What theory predicts for the run, where it predicts anything.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Predictions {
    /// The value every live agent approaches, and the result it rests on.
    pub equilibrium: Option<Prediction>,
    /// The asymptotic decay rate of the continuous law, 1/s.
    pub rate: Option<f64>,
    /// The rate of the sampled law the agents run, 1/s.
    pub sampled_rate: Option<f64>,
    /// With one fixed delay of d ≥ 1 ticks on every link: what the delayed law predicts.
    pub delay: Option<DelayPrediction>,
    /// Whether the run reaches consensus, where theory says so and the sign of
    /// [`Predictions::sampled_rate`] does not (a switching set: the union-over-windows
    /// verdict, [`windows_verdict`]).
    pub converges: Option<bool>,
}

/// The consensus block of the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConsensusSummary {
    /// ξᵢ at the end, one row per agent (a dead agent: its last value).
    pub r#final: Vec<Vec<f64>>,
    /// Whether each agent is alive at the end.
    pub alive: Vec<bool>,
    /// The predicted final value, where theory gives one; null otherwise.
    pub predicted: Option<Vec<f64>>,
    /// Which result the prediction comes from.
    pub prediction_basis: Option<String>,
    /// max ‖final_i − predicted‖_∞ over live agents.
    pub prediction_error: Option<f64>,
    /// Disagreement among live agents at the end.
    pub max_disagreement: f64,
    /// The tolerance `time_to_tolerance` refers to.
    pub tolerance: f64,
    /// First time from which the disagreement stays within `tolerance`.
    pub time_to_tolerance: Option<f64>,
    /// The asymptotic rate theory predicts, 1/s.
    pub predicted_rate: Option<f64>,
    /// The rate of the sampled law the agents run (forward Euler at their step), 1/s.
    pub predicted_sampled_rate: Option<f64>,
    /// The rate measured from the disagreement's decay, 1/s (negative when it grows), fitted
    /// to its upper envelope ([`Disagreement::measured_rate`]).
    pub measured_rate: Option<f64>,
    /// With one fixed delay of d ≥ 1 ticks on every link: what the delayed law predicts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delay: Option<DelaySummary>,
}

/// The consensus block's `delay`: the delayed law's prediction beside what the run measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelaySummary {
    /// "neighbours-delayed" (own value now) or "self-delayed" (own value d ticks old).
    pub law: &'static str,
    /// d, ticks.
    pub delay_ticks: u64,
    /// d·dt, seconds.
    pub delay_secs: f64,
    /// hγ.
    pub gain_per_tick: f64,
    /// Whether the delayed law reaches consensus, as predicted.
    pub predicted_converges: bool,
    /// The delayed law's consensus value (also `predicted` above when it converges).
    pub predicted: Option<Vec<f64>>,
    /// The value without delay, νᵀξ(0) (Lemma 3.3.2).
    pub undelayed: Option<Vec<f64>>,
    /// The delayed law's disagreement factor per tick.
    pub predicted_factor_per_tick: Option<f64>,
    /// Its rate, 1/s (also `predicted_sampled_rate` above).
    pub predicted_rate: Option<f64>,
    /// The rate of the same sampled law without delay, 1/s.
    pub undelayed_rate: Option<f64>,
    /// The self-delayed law: τ* (s) of the continuous law ξ̇ = −γLξ(t − τ).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuous_margin_secs: Option<f64>,
    /// The self-delayed law: κ*(d), it converges iff hγ < κ*(d).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sampled_gain_margin: Option<f64>,
    /// The self-delayed law: the largest delay (ticks) that still converges at this hγ.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub largest_delay_ticks: Option<usize>,
}

impl DelaySummary {
    fn of(p: &DelayPrediction, dt: f64) -> Self {
        let m = p.margins;
        Self {
            law: match p.law {
                topology::DelayedLaw::NeighboursDelayed => "neighbours-delayed",
                topology::DelayedLaw::SelfDelayed => "self-delayed",
            },
            delay_ticks: p.delay_ticks,
            delay_secs: p.delay_ticks as f64 * dt,
            gain_per_tick: p.gain_per_tick,
            predicted_converges: p.converges,
            predicted: p.predicted.clone(),
            undelayed: p.undelayed.clone(),
            predicted_factor_per_tick: p.factor_per_tick,
            predicted_rate: p.rate_per_sec,
            undelayed_rate: p.undelayed_rate_per_sec,
            continuous_margin_secs: m.map(|m| m.continuous_secs),
            sampled_gain_margin: m.map(|m| m.sampled_gain),
            largest_delay_ticks: m.and_then(|m| m.largest_delay_ticks),
        }
    }
}

/// The consensus block of a run of information-only agents, with its checks, lines and
/// figures, into `report`.
pub fn report(run: &RunView<'_>, predictions: &Predictions, report: &mut LawReport) {
    let scenario = run.scenario;
    let n = scenario.topology.agents();
    let mut last: Vec<Option<&Sample>> = vec![None; n];
    for s in run.samples {
        let i = s.agent.index();
        if i < n && last[i].is_none_or(|l| l.tick <= s.tick) {
            last[i] = Some(s);
        }
    }
    let r#final: Vec<Vec<f64>> = last
        .iter()
        .map(|s| s.map(|s| s.xi.clone()).unwrap_or_default())
        .collect();
    let live_finals: Vec<&[f64]> = r#final
        .iter()
        .zip(run.alive)
        .filter(|(_, a)| **a)
        .map(|(x, _)| x.as_slice())
        .collect();
    let prediction = predictions.equilibrium.as_ref();
    let prediction_error = prediction.map(|p| {
        live_finals
            .iter()
            .flat_map(|x| x.iter().zip(&p.equilibrium).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max)
    });
    let live_samples: Vec<Sample> = run
        .samples
        .iter()
        .filter(|s| run.alive.get(s.agent.index()).copied().unwrap_or(false))
        .cloned()
        .collect();
    let series = Disagreement::of_run(&live_samples, scenario.run.mode, scenario.run.dt());
    let tolerance = scenario
        .expect
        .consensus_within()
        .unwrap_or(DEFAULT_TOLERANCE);
    let summary = ConsensusSummary {
        max_disagreement: control::consensus::disagreement(live_finals.iter().copied()),
        alive: run.alive.to_vec(),
        predicted: prediction.map(|p| p.equilibrium.clone()),
        prediction_basis: prediction.map(|p| p.basis.clone()),
        prediction_error,
        tolerance,
        time_to_tolerance: series.time_to_tolerance(tolerance),
        predicted_rate: predictions.rate,
        predicted_sampled_rate: predictions.sampled_rate,
        measured_rate: series.measured_rate(),
        delay: predictions
            .delay
            .as_ref()
            .map(|p| DelaySummary::of(p, scenario.run.dt())),
        r#final,
    };
    let e = &scenario.expect;
    report.check(
        "consensus_within",
        e.consensus_within(),
        Some(summary.max_disagreement),
        |v, l| v <= l,
    );
    report.check(
        "equilibrium_within",
        e.equilibrium_within(),
        summary.prediction_error,
        |v, l| v <= l,
    );
    report.check(
        "disagreement_above",
        e.disagreement_above(),
        Some(summary.max_disagreement),
        |v, l| v >= l,
    );
    report.lines.extend(lines(&summary));
    report.figures.push(information_states(
        &format!("{}: information states ξᵢ(t)", scenario.name),
        run.samples,
    ));
    report
        .figures
        .push(disagreement_figure(&series, summary.predicted_rate));
    report.block("consensus", &summary);
    measures(&summary, &series, predictions, report);
}

/// The measures a sweep tabulates of a run of information-only agents, in this order:
///
/// - `converged`: whether the disagreement ends, and stays from some time on, within
///   [`DEFAULT_TOLERANCE`] (10⁻³);
/// - `final_disagreement`: the disagreement among live agents at the end;
/// - `time_to_1e-3`: the time from which it stays within 10⁻³, s (null if it never does);
/// - `rate_measured`: the rate fitted to the disagreement's envelope, 1/s;
/// - `rate_predicted`: the rate of the law the agents run (the sampled law at their step,
///   the delayed law, the expected graph under dropout), 1/s (null where theory has none);
/// - `converged_predicted`: whether theory says it converges (a positive predicted rate; for
///   a switching set the union-over-windows verdict; null where theory says nothing).
pub fn measures(
    summary: &ConsensusSummary,
    series: &Disagreement,
    predictions: &Predictions,
    report: &mut LawReport,
) {
    let within = series.time_to_tolerance(DEFAULT_TOLERANCE);
    report.measure("converged", within.is_some());
    report.measure("final_disagreement", summary.max_disagreement);
    report.measure(format!("time_to_{DEFAULT_TOLERANCE:e}"), within);
    report.measure("rate_measured", summary.measured_rate);
    report.measure("rate_predicted", summary.predicted_sampled_rate);
    let converges = predictions
        .converges
        .or(predictions.sampled_rate.map(|r| r > 0.0));
    report.measure("converged_predicted", converges);
}

/// The union-over-windows verdict of a switching run (Thm 3.4.1/3.4.2): whether, on the
/// schedule the run realises, the union of the graphs over consecutive windows has a spanning
/// tree frequently enough (`topology::WindowCheck::frequently_enough`, a finite-horizon
/// heuristic); `None` for a fixed graph.
pub fn windows_verdict(scenario: &crate::Scenario) -> Option<bool> {
    let topology = &scenario.topology;
    if !topology.is_switching() {
        return None;
    }
    let schedule = topology.schedule(&scenario.run);
    topology::WindowCheck::of(topology.graphs(), &schedule, scenario.run.dt())
        .ok()
        .map(|check| check.frequently_enough())
}

/// The terminal's lines about the consensus block.
fn lines(c: &ConsensusSummary) -> Vec<String> {
    let mut out = Vec::new();
    let first_live = c.alive.iter().position(|a| *a).unwrap_or(0);
    if let Some(xi) = c.r#final.get(first_live) {
        out.push(format!(
            "  final ξ of agent {}: {}",
            AgentId::from_index(first_live),
            vector(xi)
        ));
    }
    out.push(format!(
        "  max disagreement at the end: {:.3e}",
        c.max_disagreement
    ));
    out.push(
        match (&c.predicted, &c.prediction_basis, c.prediction_error) {
            (Some(p), Some(basis), Some(err)) => format!(
                "  predicted: {} ({basis}); largest error {err:.3e}",
                vector(p)
            ),
            _ => "  predicted: none (no single value follows from theory here)".to_string(),
        },
    );
    let rate = |r: Option<f64>| r.map_or("—".to_string(), |r| format!("{r:.5}"));
    out.push(format!(
        "  decay rate [1/s]: predicted {}, sampled law {}, measured {}",
        rate(c.predicted_rate),
        rate(c.predicted_sampled_rate),
        rate(c.measured_rate)
    ));
    if let Some(t) = c.time_to_tolerance {
        out.push(format!("  within {:.1e} from t = {t:.2} s", c.tolerance));
    }
    if let Some(d) = &c.delay {
        out.extend(delay_lines(d, c));
    }
    out
}

/// The delayed law's prediction beside the measurement.
fn delay_lines(d: &DelaySummary, c: &ConsensusSummary) -> Vec<String> {
    let optional = |x: &Option<Vec<f64>>| x.as_deref().map_or("—".to_string(), vector);
    let rate = |r: Option<f64>| r.map_or("—".to_string(), |r| format!("{r:.6}"));
    let mut out = vec![format!(
        "  link delay {} ticks ({} s), {} law, hγ = {}: predicted {} (without delay νᵀξ(0) = {})",
        d.delay_ticks,
        d.delay_secs,
        d.law,
        d.gain_per_tick,
        if d.predicted_converges {
            "consensus"
        } else {
            "no consensus"
        },
        optional(&d.undelayed)
    )];
    let measured_final = c
        .alive
        .iter()
        .position(|a| *a)
        .and_then(|i| c.r#final.get(i));
    out.push(format!(
        "    equilibrium: predicted {}, measured {} (error {})",
        optional(&d.predicted),
        measured_final.map_or("—".to_string(), |x| vector(x)),
        c.prediction_error
            .map_or("—".to_string(), |e| format!("{e:.3e}"))
    ));
    let relative = match (d.predicted_rate, c.measured_rate) {
        (Some(p), Some(m)) if p != 0.0 => format!(" ({:+.3} %)", 100.0 * (m - p) / p),
        _ => String::new(),
    };
    out.push(format!(
        "    rate [1/s]: predicted {} (factor {} per tick; {} without delay), measured {}{relative}",
        rate(d.predicted_rate),
        d.predicted_factor_per_tick
            .map_or("—".to_string(), |f| format!("{f:.9}")),
        rate(d.undelayed_rate),
        rate(c.measured_rate)
    ));
    if let (Some(tau), Some(kappa)) = (d.continuous_margin_secs, d.sampled_gain_margin) {
        let largest = d
            .largest_delay_ticks
            .map_or("none".to_string(), |t| format!("{t} ticks"));
        out.push(format!(
            "    self-delay margins: continuous τ* = {tau:.6} s; sampled, converges iff hγ < κ*({}) = {kappa:.6} (here {}); largest delay at this hγ: {largest}",
            d.delay_ticks, d.gain_per_tick
        ));
    }
    out
}

/// `[a, b, …]` with six decimals.
pub fn vector(x: &[f64]) -> String {
    let parts: Vec<String> = x.iter().map(|v| format!("{v:.6}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Information states over time, one panel per component (at most four), one line per agent
/// (at most [`MAX_AGENT_LINES`]).
pub fn information_states(title: &str, samples: &[Sample]) -> Figure {
    let p = samples.first().map_or(0, |s| s.xi.len()).min(4);
    let mut by_agent: std::collections::BTreeMap<usize, Vec<&Sample>> = Default::default();
    for s in samples.iter().filter(|s| s.agent.index() < MAX_AGENT_LINES) {
        by_agent.entry(s.agent.index()).or_default().push(s);
    }
    for series in by_agent.values_mut() {
        series.sort_by(|a, b| a.time.total_cmp(&b.time));
    }
    let panels = (0..p)
        .map(|c| Panel {
            y_label: format!("ξ component {}", c + 1),
            lines: by_agent
                .iter()
                .map(|(&i, series)| {
                    Line::solid(
                        format!("agent {}", AgentId::from_index(i)),
                        color(i),
                        series.iter().map(|s| (s.time, s.xi[c])).collect(),
                    )
                })
                .collect(),
            ..Panel::default()
        })
        .collect();
    Figure::TimePanels {
        file: "information-states.png".into(),
        title: title.into(),
        panels,
    }
}

/// The disagreement on a log scale, with the predicted rate drawn as a dashed line through
/// the first point of the asymptotic stretch.
fn disagreement_figure(series: &Disagreement, predicted_rate: Option<f64>) -> Figure {
    let points = series.points.clone();
    let mut lines = vec![Line::solid("measured", BLACK, points.clone())];
    let d0 = series.initial().unwrap_or(0.0);
    let t_end = points.last().map_or(0.0, |p| p.0);
    if let (Some(rate), Some(&(ta, da))) = (predicted_rate, points.iter().find(|p| p.1 <= 0.1 * d0))
    {
        let line = (0..=200)
            .map(|k| {
                let t = ta + (t_end - ta) * k as f64 / 200.0;
                (t, da * (-rate * (t - ta)).exp())
            })
            .collect();
        let mut predicted = Line::dashed(format!("predicted rate {rate:.4} 1/s"), RED, line);
        predicted.color = RED;
        lines.push(predicted);
    }
    Figure::TimePanels {
        file: "disagreement.png".into(),
        title: "Disagreement max‖ξᵢ − ξⱼ‖ (log scale)".into(),
        panels: vec![Panel {
            y_label: "disagreement".into(),
            lines,
            log_scale: true,
            ..Panel::default()
        }],
    }
}
