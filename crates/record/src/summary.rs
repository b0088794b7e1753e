//! `summary.json`: what a run did, in numbers, with its `[expect]` checks (docs/RUN-FOLDER.md).

use reference::claims::Claim;
use reference::{Detection, Event, EventKind, Sample};
use scenario::{Agents, Mode, Scenario};
use serde::Serialize;
use wire::{AgentId, Counters};

use crate::deviation::ReferenceDeviation;
use crate::series::Disagreement;
use crate::timing::{TimingSummary, Timings};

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
    /// How long each kill took to be detected.
    pub detections: &'a [Detection],
    /// Message counters; `bytes_sent` is the encoded bytes of every `State` published.
    pub counters: Counters,
    /// Wall-clock seconds the run took.
    pub wall_seconds: f64,
    /// What the run's clocks reported.
    pub timings: Timings<'a>,
    /// Launched wall-mode runs: the reference's samples of the same scenario, to compare with.
    pub reference: Option<&'a [Sample]>,
    /// Whether the run reached its end.
    pub end: RunEnd<'a>,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunEnd<'a> {
    /// It ran to its last tick.
    Complete,
    /// A signal stopped it: the record holds what had arrived by then.
    Interrupted {
        /// "SIGINT", "SIGTERM" or "SIGHUP".
        signal: &'static str,
    },
    /// Something else stopped it (a watchdog, the router gone, a child's crash …): the record
    /// holds what had arrived by then.
    Stopped {
        /// What stopped it, as the launcher said.
        reason: &'a str,
    },
}

impl RunEnd<'_> {
    /// Why the run did not reach its end; `None` when it did.
    pub fn reason(&self) -> Option<String> {
        match self {
            RunEnd::Complete => None,
            RunEnd::Interrupted { signal } => Some(format!("interrupted by {signal}")),
            RunEnd::Stopped { reason } => Some((*reason).to_owned()),
        }
    }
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
    /// Whether the run reached its end; `false`: something stopped it ([`Summary::reason`]) and
    /// every number below is of the ticks recorded until then.
    pub complete: bool,
    /// The signal that stopped an incomplete run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interrupted_by: Option<&'static str>,
    /// Why an incomplete run ended: the signal, the watchdog and what it waited for, the lost
    /// router, the child that crashed …
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The highest tick of which telemetry was recorded (K − 1 for a complete run, or less when
    /// the last rows fall off the `[record] every` grid).
    pub last_tick_recorded: u64,
    /// Present for information-only scenarios.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub consensus: Option<ConsensusSummary>,
    /// Present for vehicle formations.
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
    /// The dissertation's claims about the passage the scenario reproduces, checked on this run
    /// (`[claims]`, or a study's own): statement, verdict, the numbers behind it, and the
    /// verdict the scenario expects.
    pub claims: Vec<Claim>,
    /// How well the run kept time.
    pub timing: TimingSummary,
    /// Launched wall-mode runs: how far the trajectories lie from the reference's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<ReferenceDeviation>,
    /// The `[expect]` checks.
    pub expect: ExpectSummary,
    /// The plots written, or why one was not.
    pub plots: Vec<String>,
}

/// The formation block of the summary.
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
    /// With one fixed delay of d ≥ 1 ticks on every link: what the delayed law predicts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delay: Option<DelaySummary>,
}

/// The consensus block's `delay`: the prediction of `reference::predicted_delay` beside what
/// the run measured.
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
    fn of(p: reference::DelayPrediction, dt: f64) -> Self {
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
            predicted: p.predicted,
            undelayed: p.undelayed,
            predicted_factor_per_tick: p.factor_per_tick,
            predicted_rate: p.rate_per_sec,
            undelayed_rate: p.undelayed_rate_per_sec,
            continuous_margin_secs: m.map(|m| m.continuous_secs),
            sampled_gain_margin: m.map(|m| m.sampled_gain),
            largest_delay_ticks: m.and_then(|m| m.largest_delay_ticks),
        }
    }
}

/// One fault of the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultSummary {
    /// "kill", "restart", "kill-supervisor", "restart-supervisor".
    pub kind: &'static str,
    /// The agent, where one is concerned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agent: Option<AgentId>,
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
    let faults = fault_summaries(run.events, run.detections);
    let (consensus, formation, uavs) = match &scenario.agents {
        Agents::Consensus { uavs, .. } => (
            Some(consensus_summary(run, &alive)),
            None,
            uavs.as_ref()
                .map(|trail| crate::uavs::summary(scenario, trail, run.samples)),
        ),
        Agents::Formation(f) => (None, Some(crate::formation::summary(run, f, &alive)), None),
        // A study's block comes from its own outcome (`crate::studies`).
        Agents::Study(_) => (None, None, None),
    };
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
        complete: run.end == RunEnd::Complete,
        interrupted_by: match run.end {
            RunEnd::Complete | RunEnd::Stopped { .. } => None,
            RunEnd::Interrupted { signal } => Some(signal),
        },
        reason: run.end.reason(),
        last_tick_recorded: run.samples.iter().map(|s| s.tick).max().unwrap_or(0),
        consensus,
        formation,
        uavs,
        study: None,
        messages: run.counters,
        bytes_per_agent_per_second: run.counters.bytes_sent as f64 / n as f64 / duration,
        faults,
        claims: claims(run),
        timing: TimingSummary::of(scenario, run.wall_seconds, run.timings),
        reference: run
            .reference
            .map(|r| crate::deviation::reference_deviation(scenario, run.samples, r)),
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
    checks.extend(claim_checks(&summary_without_checks.claims));
    Summary {
        expect: ExpectSummary {
            passed: checks.iter().all(|c| c.passed),
            checks,
        },
        ..summary_without_checks
    }
}

/// A number for the terminal: six significant figures, in scientific form when small or large.
fn number(x: f64) -> String {
    let magnitude = x.abs();
    if x == 0.0 || (1e-3..1e6).contains(&magnitude) {
        format!("{}", (x * 1e6).round() / 1e6)
    } else {
        format!("{x:.5e}")
    }
}

/// The claims of `[claims]` on this run; a claim that could not be evaluated is reported as
/// not held, with the reason.
fn claims(run: &RunData<'_>) -> Vec<Claim> {
    match reference::claims::evaluate(run.scenario, run.samples, run.events) {
        Ok(claims) => claims,
        Err(e) => run
            .scenario
            .claims
            .iter()
            .map(|c| {
                Claim::new(
                    c.id.key(),
                    format!("{}: could not be evaluated: {e}", c.id.passage()),
                    false,
                    None,
                    None,
                )
                .expecting(Some(c.held))
            })
            .collect(),
    }
}

/// One `claim:<id>` check per claim with an expected verdict: it passes when the run gives
/// that verdict (value 1 held, 0 not held; limit the expected one).
pub(crate) fn claim_checks(claims: &[Claim]) -> Vec<Check> {
    claims
        .iter()
        .filter_map(|c| {
            c.expected.map(|expected| Check {
                name: format!("claim:{}", c.id),
                limit: f64::from(u8::from(expected)),
                value: Some(f64::from(u8::from(c.holds))),
                passed: c.as_expected(),
            })
        })
        .collect()
}

/// The lines the terminal summary prints for the run's claims: verdict (and whether it is the
/// one the scenario expects), statement, value and limit, and the numbers behind it.
pub fn claim_lines(summary: &Summary) -> Vec<String> {
    let mut lines = Vec::new();
    for c in &summary.claims {
        let verdict = if c.holds { "held" } else { "NOT HELD" };
        let expectation = match c.expected {
            Some(e) if e == c.holds => " (as the scenario states)",
            Some(_) => " (UNEXPECTED: the scenario states the opposite)",
            None => " (reported)",
        };
        let value = match (c.value, c.limit) {
            (Some(v), Some(l)) => format!(" [{}; limit {}]", number(v), number(l)),
            (Some(v), None) => format!(" [{}]", number(v)),
            _ => String::new(),
        };
        lines.push(format!(
            "  claim {}: {verdict}{expectation}: {}{value}",
            c.id, c.statement
        ));
        for n in &c.numbers {
            lines.push(format!("      {} = {}", n.name, number(n.value)));
        }
    }
    lines
}

fn alive_at_end(n: usize, events: &[Event]) -> Vec<bool> {
    let mut alive = vec![true; n];
    for e in events {
        match e.kind {
            EventKind::Kill { agent } | EventKind::Lost { agent } if agent.index() < n => {
                alive[agent.index()] = false;
            }
            EventKind::Restart { agent } | EventKind::Rejoin { agent } if agent.index() < n => {
                alive[agent.index()] = true;
            }
            _ => {}
        }
    }
    alive
}

/// The faults of the run's events, each kill with the delay of its detection.
fn fault_summaries(events: &[Event], detections: &[Detection]) -> Vec<FaultSummary> {
    let mut faults: Vec<FaultSummary> = Vec::new();
    for e in events {
        let (kind, agent) = match e.kind {
            EventKind::Kill { agent } => ("kill", Some(agent)),
            EventKind::Restart { agent } => ("restart", Some(agent)),
            EventKind::KillSupervisor => ("kill-supervisor", None),
            EventKind::RestartSupervisor => ("restart-supervisor", None),
            EventKind::Lost { agent } => ("lost", Some(agent)),
            EventKind::Rejoin { agent } => ("rejoin", Some(agent)),
            EventKind::Start { .. }
            | EventKind::Switch { .. }
            | EventKind::Detection { .. }
            | EventKind::PatternStart { .. }
            | EventKind::PatternComplete { .. }
            | EventKind::End => continue,
        };
        let detected_after_s = match (kind, agent) {
            ("kill", Some(agent)) => detections
                .iter()
                .find(|d| d.agent == agent && d.tick == e.tick)
                .map(|d| d.after_s),
            _ => None,
        };
        faults.push(FaultSummary {
            kind,
            agent,
            at: e.time,
            tick: e.tick,
            detected_after_s,
        });
    }
    faults
}

fn consensus_summary(run: &RunData<'_>, alive: &[bool]) -> ConsensusSummary {
    let scenario = run.scenario;
    let n = scenario.topology.agents;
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
        .filter(|s| alive.get(s.agent.index()).copied().unwrap_or(false))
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
        delay: reference::predicted_delay(scenario).map(|p| DelaySummary::of(p, scenario.run.dt)),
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
    // The reference itself (`simulate`) has nothing to be compared with.
    let launched = summary.timing.clock != "reference";
    push(
        "reference_within",
        e.reference_within.filter(|_| launched),
        summary.reference.as_ref().map(|r| r.largest),
        |v, l| v <= l,
    );
    push(
        "detection_within",
        e.detection_within_secs,
        Some(slowest),
        |v, l| v <= l,
    );
    checks
}
