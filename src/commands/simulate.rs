//! `flotilla simulate SCENARIO [--out DIR]`: the centralized reference, written to a run folder.

use std::path::Path;
use std::time::{Duration, Instant};

use laws::Scenario;
use record::{RunData, Summary};
use reference::Outcome as Simulated;
use rundata::{Collect, Observer, Sample};
use wire::{AgentId, Counters, Header, Message, Sender};

use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;
use crate::out::say;

/// Runs the reference and writes the run folder; exit 1 if an `[expect]` check failed.
pub fn run(path: &Path, out: Option<&Path>) -> Result<Outcome, Failure> {
    let scenario = load::scenario_to_run(path)?;
    let dir = out.map_or_else(|| load::default_run_folder(&scenario), Path::to_path_buf);
    let Written { summary, stopped } = write_run(&scenario, &dir, true)?;
    print_summary(&summary, &dir)?;
    if let Some(reason) = stopped {
        return Err(Failure::Runtime(anyhow::anyhow!(
            "{reason}; the run folder {} holds the run up to that tick",
            dir.display()
        )));
    }
    Ok(Outcome::from_checks(summary.expect.passed))
}

/// A reference run written to its folder.
pub struct Written {
    /// The folder's summary.
    pub summary: Summary,
    /// Why the run stopped before its end (a law that could not go on), if it did; the folder
    /// holds the run up to that tick.
    pub stopped: Option<String>,
}

/// Runs the reference of `scenario` into the new run folder `dir`; with `progress`, a line on
/// stderr every [`PROGRESS_EVERY`] of a long run.
pub fn write_run(scenario: &Scenario, dir: &Path, progress: bool) -> Result<Written, Failure> {
    // The folder first, so that an occupied or unwritable one is said before the run.
    let folder = match record::RunFolder::create(dir) {
        Ok(folder) => folder,
        Err(e) if e.is_usage() => return Err(Failure::Usage(e.into())),
        Err(e) => return Err(Failure::Runtime(e.into())),
    };
    let started = Instant::now();
    let mut collect = Progress {
        inner: Collect::default(),
        recording: record::Live::Writing(Box::new(folder.recording(scenario).or_runtime()?)),
        started,
        last_print: started,
        print: progress,
    };
    let simulated = reference::simulate(scenario, &mut collect).or_usage()?;
    let counters = match &simulated {
        Simulated::Agents(end) => Counters {
            bytes_sent: state_bytes(scenario, end.counters.sent),
            ..end.counters
        },
        Simulated::Alone(_) => Counters::default(),
    };
    // A law that could not go on stopped the run: the folder holds it up to that tick.
    let stopped = match &simulated {
        Simulated::Agents(end) => end.stopped.as_ref().map(ToString::to_string),
        Simulated::Alone(_) => None,
    };
    let alone = match &simulated {
        Simulated::Agents(_) => None,
        Simulated::Alone(report) => Some(&**report),
    };
    let run = RunData {
        scenario,
        samples: &collect.inner.samples,
        events: &collect.inner.events,
        detections: &collect.inner.detections,
        counters,
        wall_seconds: started.elapsed().as_secs_f64(),
        timings: record::Timings::Reference,
        reference: None,
        end: stopped
            .as_deref()
            .map_or(record::RunEnd::Complete, |reason| record::RunEnd::Stopped {
                reason,
            }),
        alone,
        simulate: &reference::collect,
    };
    collect.recording.finish(Some(&run)).or_runtime()?;
    let summary = folder.write(&run).or_runtime()?;
    Ok(Written { summary, stopped })
}

/// The encoded bytes of the `State` messages a launch of this scenario sends, for the
/// bandwidth figure: `sent` messages whose headers carry a run id of the launcher's form
/// (`<name>-<timestamp>-<hex>`), agent ids 1…N and stamps 0…K−1 (postcard varints: their
/// length grows with the value), the mean taken over agents and stamps.
fn state_bytes(scenario: &Scenario, sent: u64) -> u64 {
    let p = laws::state_len(scenario).unwrap_or(0);
    let run_id = launch::run_id::run_id_from_parts(&scenario.name, "20260101T000000Z", 0)
        .map_or_else(|_| scenario.name.clone(), |r| r.as_str().to_string());
    let header = Header::new(run_id, Sender::Agent(AgentId::from_index(0).get()), 0, 0.0);
    let base = wire::encode(&Message::State {
        header,
        xi: vec![0.5; p],
    })
    .len() as f64;
    let varint_extra = |x: u64| ((64 - x.leading_zeros()).max(1) as f64 / 7.0).ceil() - 1.0;
    let n = scenario.topology.agents() as u64;
    let ticks = scenario.run.ticks().max(1);
    let mean_agent = (1..=n).map(varint_extra).sum::<f64>() / n as f64;
    let mean_stamp = (0..ticks).map(varint_extra).sum::<f64>() / ticks as f64;
    (sent as f64 * (base + mean_agent + mean_stamp)).round() as u64
}

/// How often a long simulation reports progress on stderr.
const PROGRESS_EVERY: Duration = Duration::from_secs(2);

/// Collects everything and records it in `run.mcap` as it comes; on runs longer than a couple
/// of seconds, prints a progress line every [`PROGRESS_EVERY`] if `print`.
struct Progress {
    inner: Collect,
    recording: record::Live,
    started: Instant,
    last_print: Instant,
    print: bool,
}

impl Observer for Progress {
    fn sample(&mut self, sample: &Sample) {
        self.recording.write(|r| r.telemetry(sample, None));
        self.inner.sample(sample);
    }
    fn event(&mut self, event: &rundata::Event) {
        self.recording.write(|r| r.event(event));
        self.inner.event(event);
    }
    fn detection(&mut self, detection: &rundata::Detection) {
        self.inner.detection(detection);
    }
    fn progress(&mut self, tick: u64, total: u64) {
        if self.print && self.last_print.elapsed() >= PROGRESS_EVERY {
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
pub fn print_summary(summary: &Summary, folder: &Path) -> Result<(), Failure> {
    say!(
        "{}: {} agents ({} alive), {} ticks, {} s simulated, {:.2} s wall",
        summary.scenario,
        summary.agents,
        summary.agents_alive,
        summary.ticks,
        summary.final_time,
        summary.wall_seconds
    )?;
    for line in &summary.law_lines {
        say!("{line}")?;
    }
    for line in record::claim_lines(summary) {
        say!("{line}")?;
    }
    if summary.messages.sent > 0 {
        say!(
            "  messages: sent {}, received {}, dropped {}, rejected {}; {:.1} B per agent per simulated second",
            summary.messages.sent,
            summary.messages.received,
            summary.messages.dropped,
            summary.messages.rejected,
            summary.bytes_per_agent_per_second
        )?;
    }
    super::timing_report::print(summary)?;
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
        say!(
            "  expect {} (limit {:.3e}): {value} {verdict}",
            check.name,
            check.limit
        )?;
    }
    say!("  run folder: {}", folder.display())?;
    Ok(())
}
