//! `flotilla simulate SCENARIO [--out DIR]`: the centralized reference, written to a run folder.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Context;
use record::{RunData, Summary};
use reference::{Collect, Observer, Sample, simulate_consensus, simulate_formation};
use scenario::Scenario;
use wire::{Header, Message, Sender};

use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;

/// Runs the reference and writes the run folder; exit 1 if an `[expect]` check failed.
pub fn run(path: &Path, out: Option<&Path>) -> Result<Outcome, Failure> {
    let scenario = load::scenario_file(path)?;
    let folder = out.map_or_else(|| load::default_run_folder(&scenario), Path::to_path_buf);
    let started = Instant::now();
    let mut collect = Progress {
        inner: Collect::default(),
        started,
        last_print: started,
    };
    if scenario.study.is_some() {
        return run_study(&scenario, &folder, started, collect);
    }
    // Spacecraft in formation (Sec. 4.2), or information-only agents (chapter 3).
    let counters = if scenario.formation.is_some() {
        simulate_formation(&scenario, &mut collect)
            .or_usage()?
            .counters
    } else {
        simulate_consensus(&scenario, &mut collect)
            .or_usage()?
            .counters
    };
    let wall_seconds = started.elapsed().as_secs_f64();
    let run = RunData {
        scenario: &scenario,
        samples: &collect.inner.samples,
        events: &collect.inner.events,
        counters,
        state_bytes_sent: state_bytes(&scenario, counters.sent),
        wall_seconds,
    };
    let summary = record::write_run_folder(&folder, &run)
        .with_context(|| format!("cannot write the run folder {}", folder.display()))
        .or_runtime()?;
    print_summary(&summary, &folder);
    Ok(Outcome::from_checks(summary.expect.passed))
}

/// A `[study]` (Sec. 4.3.3, 5.2.4, 5.3): its runner, and the run folder with the study's
/// summary block, claims and figures.
fn run_study(
    scenario: &Scenario,
    folder: &Path,
    started: Instant,
    mut collect: Progress,
) -> Result<Outcome, Failure> {
    let outcome = reference::studies::simulate_study(scenario, &mut collect).or_usage()?;
    let run = RunData {
        scenario,
        samples: &collect.inner.samples,
        events: &collect.inner.events,
        counters: reference::Counters::default(),
        state_bytes_sent: 0,
        wall_seconds: started.elapsed().as_secs_f64(),
    };
    let summary = record::studies::write_study_run_folder(folder, &run, &outcome)
        .with_context(|| format!("cannot write the run folder {}", folder.display()))
        .or_runtime()?;
    print_summary(&summary, folder);
    Ok(Outcome::from_checks(summary.expect.passed))
}

/// The encoded bytes of the `State` messages a launch of this scenario sends, for the
/// bandwidth figure: `sent` messages whose headers carry a run id of the launcher's form
/// (`<name>-<timestamp>-<hex>`), agent ids 1…N and stamps 0…K−1 (postcard varints: their
/// length grows with the value), the mean taken over agents and stamps.
fn state_bytes(scenario: &Scenario, sent: u64) -> u64 {
    let p = match (&scenario.consensus, &scenario.formation) {
        (Some(c), _) => c.components(),
        (None, Some(_)) => control::virtual_structure::XI_LEN,
        (None, None) => 0,
    };
    let run_id = launch::run_id::run_id_from_parts(&scenario.name, "20260101T000000Z", 0)
        .map_or_else(|_| scenario.name.clone(), |r| r.as_str().to_string());
    let header = Header::new(run_id, Sender::Agent(1), 0, 0.0);
    let base = wire::encode(&Message::State {
        header,
        xi: vec![0.5; p],
    })
    .len() as f64;
    let varint_extra = |x: u64| ((64 - x.leading_zeros()).max(1) as f64 / 7.0).ceil() - 1.0;
    let n = scenario.topology.agents as u64;
    let ticks = scenario.run.ticks().max(1);
    let mean_agent = (1..=n).map(varint_extra).sum::<f64>() / n as f64;
    let mean_stamp = (0..ticks).map(varint_extra).sum::<f64>() / ticks as f64;
    (sent as f64 * (base + mean_agent + mean_stamp)).round() as u64
}

/// How often a long simulation reports progress on stderr.
const PROGRESS_EVERY: Duration = Duration::from_secs(2);

/// Collects everything; on runs longer than a couple of seconds, prints a progress line every
/// [`PROGRESS_EVERY`].
struct Progress {
    inner: Collect,
    started: Instant,
    last_print: Instant,
}

impl Observer for Progress {
    fn sample(&mut self, sample: &Sample) {
        self.inner.sample(sample);
    }
    fn event(&mut self, event: &reference::Event) {
        self.inner.event(event);
    }
    fn progress(&mut self, tick: u64, total: u64) {
        if self.last_print.elapsed() >= PROGRESS_EVERY {
            self.last_print = Instant::now();
            let percent = (tick + 1) * 100 / total.max(1);
            let secs = self.started.elapsed().as_secs();
            eprintln!(
                "simulate: {percent:>3} % ({} of {total} ticks, {secs} s)",
                tick + 1
            );
        }
    }
}

/// The short report on the terminal.
pub fn print_summary(summary: &Summary, folder: &Path) {
    println!(
        "{}: {} agents ({} alive), {} ticks, {} s simulated, {:.2} s wall",
        summary.scenario,
        summary.agents,
        summary.agents_alive,
        summary.ticks,
        summary.final_time,
        summary.wall_seconds
    );
    if let Some(c) = &summary.consensus {
        let first_live = c.alive.iter().position(|a| *a).unwrap_or(0);
        if let Some(xi) = c.r#final.get(first_live) {
            println!(
                "  final ξ of agent {}: {}",
                first_live + 1,
                format_vector(xi)
            );
        }
        println!("  max disagreement at the end: {:.3e}", c.max_disagreement);
        match (&c.predicted, &c.prediction_basis, c.prediction_error) {
            (Some(p), Some(basis), Some(err)) => {
                println!(
                    "  predicted: {} ({basis}); largest error {err:.3e}",
                    format_vector(p)
                );
            }
            _ => println!("  predicted: none (no single value follows from theory here)"),
        }
        let rate = |r: Option<f64>| r.map_or("—".to_string(), |r| format!("{r:.5}"));
        println!(
            "  decay rate [1/s]: predicted {}, sampled law {}, measured {}",
            rate(c.predicted_rate),
            rate(c.predicted_sampled_rate),
            rate(c.measured_rate)
        );
        if let Some(t) = c.time_to_tolerance {
            println!("  within {:.1e} from t = {t:.2} s", c.tolerance);
        }
    }
    if let (Some(f), None) = (&summary.formation, &summary.study) {
        println!(
            "  patterns completed: {} of {}; max coordination error {:.3e}; tracking error max {:.3}, final {:.3e}",
            f.patterns_completed,
            f.patterns_total,
            f.max_coordination_error,
            f.max_tracking_error,
            f.final_tracking_error
        );
        if let Some(d) = &f.details {
            for p in &d.patterns {
                let done = p.completed_at.map_or("not completed".to_string(), |t| {
                    format!("completed at {t:.1} s")
                });
                println!(
                    "  pattern {}: from {:.1} s, {done}",
                    p.pattern, p.started_at
                );
            }
            println!(
                "  position error max {:.3} m, final {:.3e} m; attitude error max {:.4}, final {:.3e}",
                d.max_position_error_m,
                d.final_position_error_m,
                d.max_attitude_error,
                d.final_attitude_error
            );
        }
    }
    // A study prints its numbers and its claims (which are also its checks).
    for line in record::studies::report_lines(summary) {
        println!("{line}");
    }
    if summary.study.is_none() {
        println!(
            "  messages: sent {}, received {}, dropped {}, rejected {}; {:.1} B per agent per simulated second",
            summary.messages.sent,
            summary.messages.received,
            summary.messages.dropped,
            summary.messages.rejected,
            summary.bytes_per_agent_per_second
        );
    }
    for check in summary
        .expect
        .checks
        .iter()
        .filter(|c| !c.name.starts_with("claim:"))
    {
        let value = check
            .value
            .map_or("unmeasured".to_string(), |v| format!("{v:.3e}"));
        let verdict = if check.passed { "ok" } else { "FAILED" };
        println!(
            "  expect {} (limit {:.3e}): {value} {verdict}",
            check.name, check.limit
        );
    }
    println!("  run folder: {}", folder.display());
}

fn format_vector(x: &[f64]) -> String {
    let parts: Vec<String> = x.iter().map(|v| format!("{v:.6}")).collect();
    format!("[{}]", parts.join(", "))
}
