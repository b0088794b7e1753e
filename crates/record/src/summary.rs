//! `summary.json`: what a run did, in numbers, with its `[expect]` checks (docs/RUN-FOLDER.md).

use laws::{LawReport, RunView, Scenario, Simulator};
use rundata::{Check, Claim, Detection, Event, EventKind, Figure, Sample};
use serde::Serialize;
use wire::{AgentId, Counters};

use crate::deviation::ReferenceDeviation;
use crate::timing::{TimingSummary, Timings};

/// Everything a run produced, handed to the recorder at the end.
#[derive(Clone, Copy)]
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
    /// The law's part of the folder when its worked example ran in one process
    /// (`laws::LawSpec::simulate_alone`); otherwise the law reports on the run's telemetry.
    pub alone: Option<&'a LawReport>,
    /// The reference simulator, for claims that compare the run with cases derived from it.
    pub simulate: Simulator<'a>,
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
    /// The law's blocks (`consensus`, `formation`, `uavs`, `study`: docs/RUN-FOLDER.md), as
    /// its module reports them.
    #[serde(flatten)]
    pub law: LawBlocks,
    /// What the terminal summary says of the law's blocks.
    #[serde(skip)]
    pub law_lines: Vec<String>,
    /// The law's figures, drawn into `plots/`.
    #[serde(skip)]
    pub figures: Vec<Figure>,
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

/// The law's blocks of the summary, by key, in the order the law gives them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LawBlocks(pub Vec<(&'static str, serde_json::Value)>);

impl LawBlocks {
    /// The block `key`, if the law reported one.
    pub fn get(&self, key: &str) -> Option<&serde_json::Value> {
        self.0.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }
}

impl Serialize for LawBlocks {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (*k, v)))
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

/// Builds the summary of a run: the run's own numbers and the law's part.
pub fn summarize(run: &RunData<'_>) -> Summary {
    let scenario = run.scenario;
    let n = scenario.topology.agents();
    let alive = alive_at_end(n, run.events);
    let faults = fault_summaries(run.events, run.detections);
    let law = match run.alone {
        Some(report) => report.clone(),
        None => scenario.law.spec().report(&RunView {
            scenario,
            samples: run.samples,
            events: run.events,
            alive: &alive,
            simulate: run.simulate,
        }),
    };
    let final_time = run.samples.iter().map(|s| s.time).fold(0.0, f64::max);
    let duration = scenario.run.duration();
    let mut summary = Summary {
        scenario: scenario.name.clone(),
        mode: scenario.run.mode.name(),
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
        law: LawBlocks(law.blocks),
        law_lines: law.lines,
        figures: law.figures,
        messages: run.counters,
        bytes_per_agent_per_second: run.counters.bytes_sent as f64 / n as f64 / duration,
        faults,
        claims: law.claims,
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
    let mut checks = law.checks;
    checks.extend(run_checks(scenario, &summary));
    summary.expect = ExpectSummary {
        passed: checks.iter().all(|c| c.passed),
        checks,
    };
    summary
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
            EventKind::Freeze { agent } => ("freeze", Some(agent)),
            EventKind::Thaw { agent } => ("thaw", Some(agent)),
            EventKind::Partition { agent } => ("partition", Some(agent)),
            EventKind::Heal { agent } => ("heal", Some(agent)),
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

/// The `[expect]` checks of the run itself (its agents, detections, the reference); the law
/// checks its own measures.
fn run_checks(scenario: &Scenario, summary: &Summary) -> Vec<Check> {
    let e = &scenario.expect;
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
    let alive = summary.agents_alive as f64;
    push(
        "agents_alive",
        e.agents_alive().map(|a| a as f64),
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
        e.reference_within().filter(|_| launched),
        summary.reference.as_ref().map(|r| r.largest),
        |v, l| v <= l,
    );
    push(
        "detection_within",
        e.detection_within_secs(),
        Some(slowest),
        |v, l| v <= l,
    );
    checks
}
