//! `summary.json`: what a run did, in numbers, with its `[expect]` checks (BRIEF §5).

use reference::{Counters, Event, EventKind, Sample};
use scenario::{Mode, Scenario};
use serde::Serialize;

use crate::series::Disagreement;

/// The tolerance `time_to_tolerance` uses when `[expect] consensus_within` is absent.
pub const DEFAULT_TOLERANCE: f64 = 1e-3;

/// Everything a run produced, handed to the recorder at the end.
#[derive(Debug, Clone, Copy)]
pub struct RunData<'a> {
    /// The resolved scenario.
    pub scenario: &'a Scenario,
    /// Every telemetry sample, in any order.
    pub samples: &'a [Sample],
    /// Every event, in time order.
    pub events: &'a [Event],
    /// Message counters.
    pub counters: Counters,
    /// Encoded bytes of `State` messages sent by all agents.
    pub state_bytes_sent: u64,
    /// Wall-clock seconds the run took.
    pub wall_seconds: f64,
}

/// The content of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// "stepped" or "wall".
    pub mode: &'static str,
    /// Number of agents N.
    pub agents: usize,
    /// Agents alive at the end.
    pub agents_alive: usize,
    /// Simulated time of the last sample, seconds.
    pub final_time: f64,
    /// Ticks K of the run.
    pub ticks: u64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Present for information-only scenarios.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub consensus: Option<ConsensusSummary>,
    /// Present for vehicle formations (BRIEF §5).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formation: Option<FormationSummary>,
    /// Present for `[uavs]` scenarios: the UAVs flown in trail on the consensus clock.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uavs: Option<crate::uavs::UavsSummary>,
    /// Present for `[study]` scenarios: the worked example's numbers, figures and claims.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub study: Option<crate::studies::StudySummary>,
    /// Message counters (definitions in docs/PROTOCOL.md).
    pub messages: Counters,
    /// `State` bytes sent per agent per simulated second (the dissertation's bandwidth measure,
    /// Sec. 4.2.2).
    pub bytes_per_agent_per_second: f64,
    /// Each fault with its detection time.
    pub faults: Vec<FaultSummary>,
    /// The `[expect]` checks.
    pub expect: ExpectSummary,
    /// The plots written, or why one was not.
    pub plots: Vec<String>,
}

/// The formation block of the summary (BRIEF §5).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FormationSummary {
    /// Formation patterns (maneuvers) in the run.
    pub patterns_total: usize,
    /// Patterns completed.
    pub patterns_completed: usize,
    /// Largest tracking error of any vehicle (m; for spacecraft `‖X_i − X_i^d‖`, whose
    /// position part in m dominates).
    pub max_tracking_error: f64,
    /// Largest tracking error at the end (same measure).
    pub final_tracking_error: f64,
    /// Largest disagreement between the vehicles' coordination-vector instances.
    pub max_coordination_error: f64,
    /// Spacecraft formations (Sec. 4.2): the numbers of Figs. 4.6–4.9, flattened into the block.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub details: Option<crate::formation::FormationDetails>,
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
    /// The rate measured from the disagreement's decay, 1/s.
    pub measured_rate: Option<f64>,
}

/// One fault of the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultSummary {
    /// "kill", "restart", "kill-supervisor", "restart-supervisor".
    pub kind: &'static str,
    /// The agent, 1-based, where one is concerned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agent: Option<usize>,
    /// Simulated time, seconds.
    pub at: f64,
    /// Tick.
    pub tick: u64,
    /// Wall seconds from a kill to its detection.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detected_after_s: Option<f64>,
}

/// The `[expect]` verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExpectSummary {
    /// Whether every check held.
    pub passed: bool,
    /// Each check.
    pub checks: Vec<Check>,
}

/// One `[expect]` check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The `[expect]` key (`claim:<id>` for a study's claim).
    pub name: String,
    /// The limit in the scenario.
    pub limit: f64,
    /// The measured value (null when it could not be measured).
    pub value: Option<f64>,
    /// Whether it held.
    pub passed: bool,
}

/// Builds the summary of a run.
pub fn summarize(run: &RunData<'_>) -> Summary {
    let scenario = run.scenario;
    let n = scenario.topology.agents;
    let alive = alive_at_end(n, run.events);
    let faults = fault_summaries(run.events);
    let consensus = scenario
        .consensus
        .as_ref()
        .map(|_| consensus_summary(run, &alive));
    let final_time = run.samples.iter().map(|s| s.time).fold(0.0, f64::max);
    let duration = scenario.run.duration;
    let summary_without_checks = Summary {
        scenario: scenario.name.clone(),
        mode: match scenario.run.mode {
            Mode::Stepped => "stepped",
            Mode::Wall => "wall",
        },
        agents: n,
        agents_alive: alive.iter().filter(|a| **a).count(),
        final_time,
        ticks: scenario.run.ticks(),
        wall_seconds: run.wall_seconds,
        consensus,
        formation: scenario
            .formation
            .as_ref()
            .map(|f| crate::formation::summary(run, f, &alive)),
        uavs: scenario
            .uavs
            .as_ref()
            .map(|trail| crate::uavs::summary(scenario, trail, run.samples)),
        study: None,
        messages: run.counters,
        bytes_per_agent_per_second: run.state_bytes_sent as f64 / n as f64 / duration,
        faults,
        expect: ExpectSummary {
            passed: true,
            checks: Vec::new(),
        },
        plots: Vec::new(),
    };
    let mut checks = expect_checks(scenario, &summary_without_checks);
    checks.extend(crate::formation::checks(
        scenario,
        summary_without_checks.formation.as_ref(),
    ));
    Summary {
        expect: ExpectSummary {
            passed: checks.iter().all(|c| c.passed),
            checks,
        },
        ..summary_without_checks
    }
}

fn alive_at_end(n: usize, events: &[Event]) -> Vec<bool> {
    let mut alive = vec![true; n];
    for e in events {
        match e.kind {
            EventKind::Kill { agent } if agent >= 1 && agent <= n => alive[agent - 1] = false,
            EventKind::Restart { agent } if agent >= 1 && agent <= n => alive[agent - 1] = true,
            _ => {}
        }
    }
    alive
}

fn fault_summaries(events: &[Event]) -> Vec<FaultSummary> {
    let mut faults: Vec<FaultSummary> = Vec::new();
    for e in events {
        let (kind, agent) = match e.kind {
            EventKind::Kill { agent } => ("kill", Some(agent)),
            EventKind::Restart { agent } => ("restart", Some(agent)),
            EventKind::KillSupervisor => ("kill-supervisor", None),
            EventKind::RestartSupervisor => ("restart-supervisor", None),
            EventKind::Detection { agent, after_s } => {
                let kill = faults
                    .iter_mut()
                    .rev()
                    .find(|f| f.kind == "kill" && f.agent == Some(agent));
                if let Some(f) = kill.filter(|f| f.detected_after_s.is_none()) {
                    f.detected_after_s = Some(after_s);
                }
                continue;
            }
            _ => continue,
        };
        faults.push(FaultSummary {
            kind,
            agent,
            at: e.time,
            tick: e.tick,
            detected_after_s: None,
        });
    }
    faults
}

fn consensus_summary(run: &RunData<'_>, alive: &[bool]) -> ConsensusSummary {
    let scenario = run.scenario;
    let n = scenario.topology.agents;
    let mut last: Vec<Option<&Sample>> = vec![None; n];
    for s in run.samples {
        if s.agent < n && last[s.agent].is_none_or(|l| l.tick <= s.tick) {
            last[s.agent] = Some(s);
        }
    }
    let r#final: Vec<Vec<f64>> = last
        .iter()
        .map(|s| s.map(|s| s.xi.clone()).unwrap_or_default())
        .collect();
    let live_finals: Vec<&[f64]> = r#final
        .iter()
        .zip(alive)
        .filter(|(_, a)| **a)
        .map(|(x, _)| x.as_slice())
        .collect();
    let prediction = reference::predicted_final(scenario);
    let prediction_error = prediction.as_ref().map(|p| {
        live_finals
            .iter()
            .flat_map(|x| x.iter().zip(&p.equilibrium).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max)
    });
    let live_samples: Vec<Sample> = run
        .samples
        .iter()
        .filter(|s| alive.get(s.agent).copied().unwrap_or(false))
        .cloned()
        .collect();
    let series = Disagreement::of_run(&live_samples, scenario.run.mode, scenario.run.dt);
    let tolerance = scenario
        .expect
        .consensus_within
        .unwrap_or(DEFAULT_TOLERANCE);
    ConsensusSummary {
        max_disagreement: control::consensus::disagreement(live_finals.iter().copied()),
        alive: alive.to_vec(),
        predicted: prediction.as_ref().map(|p| p.equilibrium.clone()),
        prediction_basis: prediction.map(|p| p.basis),
        prediction_error,
        tolerance,
        time_to_tolerance: series.time_to_tolerance(tolerance),
        predicted_rate: reference::predicted_rate(scenario),
        predicted_sampled_rate: reference::predicted_sampled_rate(scenario),
        measured_rate: series.measured_rate(),
        r#final,
    }
}

fn expect_checks(scenario: &Scenario, summary: &Summary) -> Vec<Check> {
    let e = &scenario.expect;
    let c = summary.consensus.as_ref();
    let mut checks = Vec::new();
    let mut push = |name, limit: Option<f64>, value: Option<f64>, ok: fn(f64, f64) -> bool| {
        if let Some(limit) = limit {
            let passed = value.is_some_and(|v| ok(v, limit));
            checks.push(Check {
                name: String::from(name),
                limit,
                value,
                passed,
            });
        }
    };
    push(
        "consensus_within",
        e.consensus_within,
        c.map(|c| c.max_disagreement),
        |v, l| v <= l,
    );
    push(
        "equilibrium_within",
        e.equilibrium_within,
        c.and_then(|c| c.prediction_error),
        |v, l| v <= l,
    );
    push(
        "disagreement_above",
        e.disagreement_above,
        c.map(|c| c.max_disagreement),
        |v, l| v >= l,
    );
    let alive = summary.agents_alive as f64;
    push(
        "agents_alive",
        e.agents_alive.map(|a| a as f64),
        Some(alive),
        |v, l| v == l,
    );
    let slowest = summary
        .faults
        .iter()
        .filter(|f| f.kind == "kill")
        .map(|f| f.detected_after_s.unwrap_or(f64::INFINITY))
        .fold(0.0, f64::max);
    push(
        "detection_within",
        e.detection_within_secs,
        Some(slowest),
        |v, l| v <= l,
    );
    checks
}
