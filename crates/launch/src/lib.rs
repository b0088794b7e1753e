//! Orchestration of a distributed run (`flotilla launch`, BRIEF §2 and §4): an embedded Zenoh
//! router, the supervisor and one process per agent, the fault schedule, the recorder, the
//! progress display and the run folder.
//!
//! | concept | module |
//! |---|---|
//! | the router (embedded, or `--router`) | [`router`] |
//! | child processes, logs, SIGKILL, reaping, no orphans | [`children`] |
//! | what the processes publish, who is alive | [`recorder`] |
//! | the fault schedule, stepped holds (docs/PROTOCOL.md §9) | [`faults`] |
//! | `events.jsonl`: start, switches, faults, end | [`timeline`] |
//! | terminal progress | [`progress`] |
//! | run ids | [`run_id`] |
//!
//! The flow of [`launch`]: create the run folder and write the resolved `scenario.toml` that
//! every child reads (so all processes parse identical text); open the router; subscribe the
//! recorder; start the supervisor, then agents 1…N (the supervisor sends `Start` once all N
//! tokens exist); apply the faults; wait until every live agent has finished and all its
//! telemetry has arrived; have `Finish` sent; wait for every child to exit; write the run
//! folder. Whatever ends the launch — the end, an error, SIGINT/SIGTERM — every child is
//! killed and reaped before [`launch`] returns, and children started with
//! `--exit-with-parent` exit by themselves if the launcher is SIGKILLed.
//!
//! Besides the files of BRIEF §5 the run folder holds `logs/`: one log per process life
//! (`agent-3.log`, `agent-3-life-2.log`, `supervisor.log` …), `pids.json` (the launcher's and
//! every child's PID) and the resume file of each restart (`agent-3-resume-<tick>.json`).

pub mod children;
mod error;
pub mod faults;
mod orchestrate;
pub mod progress;
pub mod recorder;
pub mod router;
pub mod run_id;
mod signals;
pub mod study;
pub mod timeline;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use record::{RunData, RunFolder, Summary};
use reference::Counters;
use scenario::Scenario;

pub use error::LaunchError;
pub use orchestrate::EXIT_GRACE;
pub use progress::ProgressMode;
pub use run_id::new_run_id;

use crate::children::Children;
use crate::orchestrate::{Orchestrator, Settings};
use crate::progress::Progress;
use crate::recorder::{RecordState, Recorder};
use crate::router::Network;
use crate::study::satisficing_study;

/// The default stall timeout: how long a launch waits without any progress before failing.
pub const DEFAULT_STALL_TIMEOUT: Duration = Duration::from_secs(60);

/// What [`launch`] needs.
#[derive(Debug, Clone)]
pub struct LaunchOptions {
    /// The scenario file given by the user (for messages; children read the resolved copy in
    /// the run folder).
    pub scenario_path: PathBuf,
    /// The scenario, parsed and validated.
    pub scenario: Scenario,
    /// The run folder to create (must not exist or be empty).
    pub run_folder: PathBuf,
    /// Existing routers to use instead of the embedded one (`--router`).
    pub routers: Vec<String>,
    /// A Zenoh JSON5 configuration for every client session (`--zenoh-config`).
    pub zenoh_config: Option<PathBuf>,
    /// The `flotilla` executable the children run.
    pub executable: PathBuf,
    /// How progress is shown.
    pub progress: ProgressMode,
    /// How long to wait without any progress before failing.
    pub stall_timeout: Duration,
}

impl LaunchOptions {
    /// Options with the embedded router, no Zenoh file, automatic progress and the default
    /// stall timeout.
    ///
    /// ```
    /// # let text = "name = \"two\"\n[run]\nduration = 1.0\n[topology]\nadjacency = [[0.0, 1.0], [1.0, 0.0]]\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let scenario = scenario::Scenario::from_toml_str(text, "two.toml")?;
    /// let options = launch::LaunchOptions::new("two.toml", scenario, "runs/two", "/usr/bin/flotilla");
    /// assert!(options.routers.is_empty());
    /// assert_eq!(options.stall_timeout, launch::DEFAULT_STALL_TIMEOUT);
    /// # Ok::<(), scenario::ScenarioError>(())
    /// ```
    pub fn new(
        scenario_path: impl Into<PathBuf>,
        scenario: Scenario,
        run_folder: impl Into<PathBuf>,
        executable: impl Into<PathBuf>,
    ) -> Self {
        Self {
            scenario_path: scenario_path.into(),
            scenario,
            run_folder: run_folder.into(),
            routers: Vec::new(),
            zenoh_config: None,
            executable: executable.into(),
            progress: ProgressMode::Auto,
            stall_timeout: DEFAULT_STALL_TIMEOUT,
        }
    }
}

/// What a finished launch produced.
#[derive(Debug, Clone)]
pub struct LaunchReport {
    /// The summary written to `summary.json`.
    pub summary: Summary,
    /// The run folder.
    pub run_folder: PathBuf,
    /// The run id (the `<run-id>` of every key).
    pub run_id: String,
    /// Wall seconds from the `Start` command to the `Finish` command, when both were seen:
    /// the distributed run itself, without process start-up and shut-down.
    pub run_seconds: Option<f64>,
}

impl LaunchReport {
    /// `State` messages per wall second of the run itself.
    pub fn messages_per_second(&self) -> Option<f64> {
        self.run_seconds
            .filter(|s| *s > 0.0)
            .map(|s| self.summary.messages.sent as f64 / s)
    }
}

/// Runs `options.scenario` as a distributed run and writes its run folder. See the crate
/// documentation for the flow; every child process is gone when this returns, whatever the
/// outcome. Must run on a multi-thread tokio runtime (Zenoh's requirement).
pub async fn launch(options: LaunchOptions) -> Result<LaunchReport, LaunchError> {
    let started = Instant::now();
    let mut signals = signals::Signals::install().map_err(LaunchError::Signals)?;
    if options.scenario.study.is_some() && satisficing_study(&options.scenario).is_none() {
        return Err(LaunchError::Study {
            path: options.scenario_path.clone(),
        });
    }
    Network::check(&options.routers, options.zenoh_config.as_deref())?;
    let folder = RunFolder::create(&options.run_folder)?;
    let scenario_file =
        std::path::absolute(folder.path().join("scenario.toml")).map_err(|source| {
            LaunchError::Io {
                action: "resolve the path of",
                path: folder.path().join("scenario.toml"),
                source,
            }
        })?;
    let scenario = write_resolved_scenario(&options.scenario, &scenario_file)?;
    let run_id = new_run_id(&scenario.name)?;
    tracing::info!(
        "launching {} ({}) as run {run_id} into {}",
        scenario.name,
        options.scenario_path.display(),
        folder.path().display()
    );
    let network = Network::open(&options.routers, options.zenoh_config.as_deref()).await?;
    let mut children = Children::new(&options.executable, &folder.path().join("logs"))?;
    let recorder = Recorder::start(network.transport(), &run_id, scenario.topology.agents)?;
    let state = recorder.shared();
    let progress = Progress::start(
        options.progress,
        recorder.shared(),
        scenario.run.ticks(),
        scenario.topology.agents,
    );
    let settings = Settings {
        scenario_file: scenario_file.clone(),
        run_id: run_id.clone(),
        zenoh_config: options.zenoh_config.clone(),
        stall: options.stall_timeout,
    };
    let orchestrator = Orchestrator::new(&scenario, settings, &network, &mut children, recorder);
    let flow = async move {
        let mut orchestrator = orchestrator?;
        orchestrator.start_processes().await?;
        orchestrator.run_faults().await?;
        orchestrator.finish().await?;
        let reaped = orchestrator.reap().await;
        let decisions = orchestrator.recorder.lock().decisions.clone();
        orchestrator.timeline.patterns(&decisions);
        Ok::<_, LaunchError>((orchestrator.timeline.events(), reaped.err()))
    };
    let outcome = tokio::select! {
        outcome = flow => outcome,
        signal = signals.recv() => Err(LaunchError::Interrupted {
            signal,
            folder: folder.path().to_path_buf(),
        }),
    };
    progress.finish().await;
    children.kill_all(EXIT_GRACE).await;
    network.close();
    let (events, exit_problem) = outcome?;
    let state = recorder::lock(&state);
    let (counters, state_bytes_sent) = sum_counters(&state);
    let wall_seconds = started.elapsed().as_secs_f64();
    let summary = match satisficing_study(&scenario) {
        None => folder.write(&RunData {
            scenario: &scenario,
            samples: &state.samples,
            events: &events,
            counters,
            state_bytes_sent,
            wall_seconds,
        })?,
        Some(study) => {
            let spiral = study::SpiralRun::rebuild(&scenario, study, &state.samples, events)?;
            let run = RunData {
                scenario: &scenario,
                samples: &spiral.samples,
                events: &spiral.events,
                counters,
                state_bytes_sent,
                wall_seconds,
            };
            record::studies::write_study(&folder, &run, &spiral.outcome)?
        }
    };
    if let Some(problem) = exit_problem {
        return Err(problem);
    }
    let run_seconds = match (state.started, state.finish_seen) {
        (Some(start), Some(finish)) => Some(finish.saturating_duration_since(start).as_secs_f64()),
        _ => None,
    };
    Ok(LaunchReport {
        summary,
        run_folder: folder.path().to_path_buf(),
        run_id: run_id.to_string(),
        run_seconds,
    })
}

/// Writes the resolved scenario and reads it back: that text is what every child parses.
fn write_resolved_scenario(scenario: &Scenario, path: &Path) -> Result<Scenario, LaunchError> {
    let text = scenario.to_resolved_toml();
    std::fs::write(path, &text).map_err(|source| LaunchError::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    })?;
    let read_back =
        Scenario::from_toml_str(&text, &path.display().to_string()).map_err(|source| {
            LaunchError::ResolvedScenario {
                path: path.to_path_buf(),
                source,
            }
        })?;
    if &read_back != scenario {
        tracing::warn!(
            "the resolved scenario {} differs from the one given; the run uses the resolved one, as every child does",
            path.display()
        );
    }
    Ok(read_back)
}

/// The run's counters: for each agent life, its last status's counters, summed; and the
/// `State` bytes sent.
fn sum_counters(state: &RecordState) -> (Counters, u64) {
    let mut counters = Counters::default();
    let mut bytes = 0;
    for life in state.agents.iter().flat_map(|a| a.lives.iter()) {
        if let Some(status) = life.status {
            counters.sent += status.counters.sent;
            counters.received += status.counters.received;
            counters.dropped += status.counters.dropped;
            counters.rejected += status.counters.rejected;
            bytes += status.counters.bytes_sent;
        }
    }
    (counters, bytes)
}
