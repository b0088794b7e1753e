//! Orchestration of a distributed run (`flotilla launch`): an embedded Zenoh router, the
//! supervisor and one process per agent, the fault schedule, the recorder, the progress
//! display and the run folder.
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
//! `--exit-with-parent` exit by themselves if the launcher is SIGKILLed. After SIGINT/SIGTERM
//! the run folder is written from what had arrived, marked incomplete (docs/RUN-FOLDER.md).
//!
//! Besides the files of docs/RUN-FOLDER.md the run folder holds `logs/`: one log per process life
//! (`agent-3.log`, `agent-3-life-2.log`, `supervisor.log` …), `pids.json` (the launcher's and
//! every child's PID) and the resume file of each restart (`agent-3-resume-<tick>.json`).

pub mod children;
mod detection;
mod error;
pub mod external;
pub mod faults;
pub mod lingering;
pub mod live;
mod orchestrate;
pub mod progress;
pub mod recorder;
pub mod resources;
pub mod router;
pub mod run_id;
mod signals;
pub mod start_window;
pub mod study;
#[cfg(test)]
mod test_frames;
pub mod timeline;
pub mod watch;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use record::{RunData, RunEnd, RunFolder, Summary, Timings};
use scenario::{Agents, Mode, SatisficingStudy, Scenario, StudyKind};
use wire::Counters;

pub use error::LaunchError;
pub use external::{DEFAULT_EXTERNAL_TIMEOUT, ExternalHook, ExternalPlan, parse_agent_ids};
pub use orchestrate::EXIT_GRACE;
pub use progress::ProgressMode;
pub use run_id::new_run_id;

use crate::children::Children;
use crate::orchestrate::{Orchestrator, Settings};
use crate::progress::Progress;
use crate::recorder::{RecordState, Recorder};
use crate::router::Network;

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
    /// Listen endpoints of the embedded router (empty: a free loopback port); not with
    /// `routers`.
    pub listen: Vec<String>,
    /// Agents started by someone else, on other hosts (`--external`): the launcher starts the
    /// others, tells how to start these ([`LaunchOptions::on_external`]) and waits for their
    /// liveliness tokens. Faults on them are refused.
    pub external: Vec<wire::AgentId>,
    /// How long to wait for the external agents' tokens.
    pub external_timeout: Duration,
    /// Called once, before the wait for the external agents, with the commands to run.
    pub on_external: Option<ExternalHook>,
    /// TLS and access control (`--secure`, `--tls-dir`).
    pub security: Security,
    /// The Zenoh link lease of every session of the run (`--lease`; `None`: Zenoh's 10 s): how
    /// long an unreachable process takes to be declared lost (docs/PROTOCOL.md §9.11).
    pub lease: Option<Duration>,
    /// The run id (`--run-id`; `None`: `<name>-<timestamp>-<suffix>`, [`new_run_id`]). External
    /// agents started by hand are given it.
    pub run_id: Option<wire::keys::RunId>,
    /// `--live`: serve the recording over the Foxglove WebSocket protocol on this address
    /// (port 0: a free one); [`LaunchOptions::on_live`] is told the bound address.
    pub live: Option<std::net::SocketAddr>,
    /// Told where the live view listens, once it does (the terminal says what to open).
    pub on_live: Option<live::LiveHook>,
}

/// How the run's processes authenticate (docs/SECURITY.md).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Security {
    /// Plain TCP, no authentication.
    #[default]
    Plain,
    /// `--secure`: a throwaway certificate authority for this run, one certificate per process
    /// in `<run>/tls/`, the embedded router on TLS only with access control.
    Throwaway,
    /// `--tls-dir DIR`: the certificates of DIR (`flotilla certs make`); the embedded router
    /// serves with them, or the launcher connects to `--router` as `launcher`.
    Certificates(PathBuf),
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
            listen: Vec::new(),
            external: Vec::new(),
            external_timeout: DEFAULT_EXTERNAL_TIMEOUT,
            on_external: None,
            security: Security::Plain,
            lease: None,
            run_id: None,
            live: None,
            on_live: None,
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
    // What the run folder is made of: the telemetry as it is, or a launched study's rebuild.
    let spiral: Option<SatisficingStudy> = match &options.scenario.agents {
        Agents::Consensus { .. } | Agents::Formation(_) => None,
        Agents::Study(study) => match &study.kind {
            StudyKind::Satisficing(s) if s.noise.is_some() => {
                return Err(LaunchError::NoisySpiral {
                    path: options.scenario_path.clone(),
                });
            }
            StudyKind::Satisficing(s) => Some(s.clone()),
            StudyKind::Uav(_) | StudyKind::Robot(_) => {
                return Err(LaunchError::Study {
                    path: options.scenario_path.clone(),
                });
            }
        },
    };
    Network::check(
        &options.routers,
        &options.listen,
        options.zenoh_config.as_deref(),
        &options.security,
    )?;
    external::check(&options.scenario, &options.external)?;
    let local = options
        .scenario
        .topology
        .agents
        .saturating_sub(options.external.len())
        + 1;
    let needs = resources::Needs {
        processes: local as u64,
    };
    if let Some(refused) = resources::Limits::of_this_machine(needs.descriptors()).refuse(needs) {
        return Err(LaunchError::DoesNotFit(refused));
    }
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
    let run_id = match &options.run_id {
        Some(id) => id.clone(),
        None => new_run_id(&scenario.name)?,
    };
    tracing::info!(
        "launching {} ({}) as run {run_id} into {}",
        scenario.name,
        options.scenario_path.display(),
        folder.path().display()
    );
    let network = Network::open(
        &options.routers,
        &options.listen,
        options.zenoh_config.as_deref(),
        &options.security,
        folder.path(),
        scenario.topology.agents,
        options.lease,
    )
    .await?;
    let mut children = Children::new(&options.executable, &folder.path().join("logs"))?;
    let recorder = Recorder::start(
        network.transport(),
        &run_id,
        scenario.topology.agents,
        scenario.record.states,
    )?;
    let state = recorder.shared();
    let mut recording = folder.recording(&scenario)?;
    recording.add_tap(Box::new(watch::WatchTap::declare(
        network.transport(),
        &run_id,
    )?));
    let live_view = match options.live {
        Some(addr) => {
            let view = live::LiveView::start(addr, run_id.as_str()).await?;
            if let Some(hook) = &options.on_live {
                (hook.0)(std::net::SocketAddr::new(addr.ip(), view.port()));
            }
            recording.add_tap(Box::new(view.tap()));
            Some(view)
        }
        None => None,
    };
    recorder::lock(&state).recording = record::Live::Writing(Box::new(recording));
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
        external: options.external.clone(),
        external_timeout: options.external_timeout,
        on_external: options.on_external.clone(),
        lease: options.lease,
    };
    let orchestrator = Orchestrator::new(&scenario, settings, &network, &mut children, recorder);
    // The run to its end, or until a signal; either way the orchestrator's record of events is
    // kept for the run folder.
    let outcome = match orchestrator {
        Err(e) => Err(e),
        Ok(mut orchestrator) => {
            let ended = tokio::select! {
                reaped = orchestrator.run_to_the_end() => reaped.map(|problem| (RunEnd::Complete, problem)),
                signal = signals.recv() => Ok((RunEnd::Interrupted { signal }, None)),
            };
            ended.map(|(end, problem)| {
                let (events, detections) = orchestrator.record_of_events(end);
                (end, events, detections, problem)
            })
        }
    };
    progress.finish().await;
    children.kill_all(EXIT_GRACE).await;
    // The launcher's events go into the recording, and so out on the watch keys, while the
    // session is still open: a put on a closed session fails.
    if let Ok((_, events, _, _)) = &outcome {
        let mut state = recorder::lock(&state);
        for event in events {
            state.recording.write(|r| r.event(event));
        }
    }
    network.close();
    let (end, events, detections, exit_problem) = outcome?;
    let mut state = recorder::lock(&state);
    let mut recording = std::mem::replace(&mut state.recording, record::Live::Closed);
    let counters = sum_counters(&state);
    let wall_seconds = started.elapsed().as_secs_f64();
    let run_seconds = match (state.started, state.finish_seen) {
        (Some(start), Some(finish)) => Some(finish.saturating_duration_since(start).as_secs_f64()),
        _ => None,
    };
    let lives = agent_timings(&state);
    // A wall run is compared with the reference, which runs its periods, offsets and delays in
    // ticks (docs/PROTOCOL.md §9.6); an interrupted one is not (it would wait for the whole
    // reference run after the signal).
    let reference = match (scenario.run.mode, end) {
        (Mode::Wall, RunEnd::Complete) => {
            let mut collect = reference::Collect::default();
            reference::simulate(&scenario, &mut collect).map_err(LaunchError::Reference)?;
            Some(collect.samples)
        }
        (Mode::Stepped, _) | (Mode::Wall, RunEnd::Interrupted { .. }) => None,
    };
    let timings = Timings::Launched {
        lives: &lives,
        run_seconds: run_seconds.unwrap_or(wall_seconds),
    };
    let run = RunData {
        scenario: &scenario,
        samples: &state.samples,
        events: &events,
        detections: &detections,
        counters,
        wall_seconds,
        timings,
        reference: reference.as_deref(),
        end,
    };
    recording
        .finish(Some(&run))
        .map_err(|e| LaunchError::Folder(e.into()))?;
    if let Some(view) = live_view {
        view.stop();
    }
    // A launched study's folder is rebuilt from every tick's telemetry; an interrupted one
    // keeps the telemetry as it arrived.
    let summary = match (&spiral, end) {
        (Some(study), RunEnd::Complete) => {
            let spiral =
                study::SpiralRun::rebuild(&scenario, study, &state.samples, events.clone())?;
            let run = RunData {
                samples: &spiral.samples,
                events: &spiral.events,
                ..run
            };
            record::studies::write_study(&folder, &run, &spiral.outcome)?
        }
        (None, _) | (Some(_), RunEnd::Interrupted { .. }) => folder.write(&run)?,
    };
    if let RunEnd::Interrupted { signal } = end {
        return Err(LaunchError::Interrupted {
            signal,
            folder: folder.path().to_path_buf(),
        });
    }
    if let Some(problem) = exit_problem {
        return Err(problem);
    }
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

/// Each agent's lives' last timing reports, by agent index.
fn agent_timings(state: &RecordState) -> Vec<Vec<wire::AgentTiming>> {
    state
        .agents
        .iter()
        .map(|a| a.lives.iter().filter_map(|l| l.timing.clone()).collect())
        .collect()
}

/// The run's counters: for each agent life, its last status's counters, summed.
fn sum_counters(state: &RecordState) -> Counters {
    state
        .agents
        .iter()
        .flat_map(|a| a.lives.iter())
        .filter_map(|life| life.status)
        .fold(Counters::default(), |sum, status| {
            sum.plus(&status.counters)
        })
}
