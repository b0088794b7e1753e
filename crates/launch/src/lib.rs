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
//! The flow of [`launch`]: create the run folder (one directory handle, `record::RunFolder`)
//! and write the resolved `scenario.toml` that every child reads (so all processes parse
//! identical text); open the router; subscribe the recorder; start the supervisor, then agents
//! 1…N (the supervisor sends `Start` once all N tokens exist); apply the faults; wait until
//! every live agent has finished and all its telemetry has arrived; have `Finish` sent; wait
//! for every child to exit; write the run folder. Whatever ends the launch once the folder
//! exists — the end, a watchdog, a child's crash, the `--router` link closing, an internal
//! error, SIGINT/SIGTERM/SIGHUP — every child is killed and reaped, and the run folder written
//! from what had arrived (marked incomplete, with the reason, when the run did not reach its
//! end: docs/RUN-FOLDER.md), before [`launch`] returns; children started with
//! `--exit-with-parent` exit by themselves if the launcher is SIGKILLed.
//!
//! Besides the files of docs/RUN-FOLDER.md the run folder holds `logs/`: one log per process life
//! (`agent-3.log`, `agent-3-life-2.log`, `supervisor.log` …), `pids.json` (the launcher's and
//! every child's PID) and the resume file of each restart (`agent-3-resume-<tick>.json`); the
//! socket's folder `zenoh/` while a plain run runs; `tls/` in a `--secure` run; with `--slurm`,
//! `logs/slurm-hostfile` (the agents' nodes, [`slurm`]) and one log per Slurm step (`routers`,
//! `agents`, each line labelled by task).

pub mod children;
mod detection;
mod error;
pub mod external;
pub mod faults;
pub mod lingering;
pub mod live;
pub mod netns;
mod orchestrate;
pub mod progress;
pub mod recorder;
pub mod resources;
pub mod router;
pub mod run_id;
mod signals;
pub mod slurm;
pub mod start_window;
#[cfg(test)]
mod test_frames;
pub mod timeline;
pub mod watch;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use laws::Processes;
use laws::Scenario;
use record::{RunData, RunEnd, RunFolder, Summary, Timings};
use rundata::{Detection, Event};
use scenario::Mode;
use wire::{AgentId, Counters};

pub use error::LaunchError;
use error::error_text;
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
    /// The run folder to create (docs/RUN-FOLDER.md: a new folder, or an empty one of the
    /// caller's that group and others cannot write to).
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
    /// Listen endpoints of the embedded router (empty: a Unix socket in the run folder's
    /// `zenoh/`, docs/SECURITY.md); not with `routers`.
    pub listen: Vec<String>,
    /// Agents started by someone else, on other hosts (`--external`): the launcher starts the
    /// others, tells how to start these ([`LaunchOptions::on_external`]) and waits for their
    /// liveliness tokens. Kills and freezes of them are commands they obey (`wire::Command::Fault`);
    /// restarts and partitions are refused.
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
    /// `--netns`: every agent in a network namespace of its own, joined to the router by a
    /// veth pair, so that `partition` faults can cut its link ([`netns`]).
    pub netns: bool,
    /// `--slurm`: the run inside the Slurm allocation this process runs in, a router per node,
    /// the agents placed by Slurm ([`slurm`]).
    pub slurm: Option<SlurmRequest>,
}

/// What `--slurm` asks for.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SlurmRequest {
    /// `--agents-per-node` (default: ⌈N / nodes⌉).
    pub agents_per_node: Option<usize>,
}

/// How the run's processes authenticate (docs/SECURITY.md).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Security {
    /// No authentication: the embedded router on a Unix socket in a folder only the caller may
    /// enter, or on the `--listen` endpoints (docs/SECURITY.md).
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
    /// let scenario = laws::Scenario::from_toml_str(text, "two.toml")?;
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
            netns: false,
            slurm: None,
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
pub async fn launch(mut options: LaunchOptions) -> Result<LaunchReport, LaunchError> {
    let started = Instant::now();
    let mut signals = signals::Signals::install().map_err(LaunchError::Signals)?;
    if let Processes::OneProcess { why } = options.scenario.law.spec().processes() {
        return Err(LaunchError::OneProcess {
            path: options.scenario_path.clone(),
            why,
        });
    }
    Network::check(
        &options.routers,
        &options.listen,
        options.zenoh_config.as_deref(),
        &options.security,
    )?;
    external::check(&options.scenario, &options.external)?;
    let partitions = options
        .scenario
        .faults
        .iter()
        .any(|f| matches!(f.kind(), scenario::FaultKind::Partition(_)));
    if partitions && !options.netns {
        return Err(LaunchError::PartitionWithoutNetns);
    }
    if options.netns {
        let clash = [
            (!options.routers.is_empty(), "--router"),
            (!options.listen.is_empty(), "--listen"),
            (!options.external.is_empty(), "--external"),
        ];
        if let Some((_, flag)) = clash.iter().find(|(given, _)| *given) {
            return Err(LaunchError::NetnsOptions(format!(
                "{flag} cannot go with it: the launcher's router listens on the agents' bridge, and every agent runs here; leave one of them out"
            )));
        }
    }
    let allocation = match options.slurm.clone() {
        Some(request) => Some(slurm_allocation(&mut options, &request)?),
        None => None,
    };
    // With --slurm this host runs the supervisor and the two steps' `srun`s.
    let local = match &allocation {
        Some(_) => 3,
        None => {
            options
                .scenario
                .topology
                .agents()
                .saturating_sub(options.external.len())
                + 1
        }
    };
    let needs = resources::Needs {
        processes: local as u64,
    };
    if let Some(refused) = resources::Limits::of_this_machine(needs.descriptors()).refuse(needs) {
        return Err(LaunchError::DoesNotFit(refused));
    }
    // Every child reads this text: refused before anything exists if a child would refuse it.
    let resolved = options.scenario.to_resolved_toml();
    if resolved.len() > scenario::MAX_SCENARIO_BYTES {
        return Err(LaunchError::ResolvedTooLarge {
            bytes: resolved.len(),
        });
    }
    let run_id = match &options.run_id {
        Some(id) => id.clone(),
        None => new_run_id(&options.scenario.name)?,
    };
    // The live view before the folder: an address in use is the user's to fix.
    let live_view = match options.live {
        Some(addr) => {
            let view = live::LiveView::start(addr, run_id.as_str()).await?;
            if let Some(hook) = &options.on_live {
                (hook.0)(std::net::SocketAddr::new(addr.ip(), view.port()));
            }
            Some(view)
        }
        None => None,
    };
    // The agents' namespaces before the folder: a machine that cannot make them is told so
    // before anything exists. Dropped after the children (declared before them): deleted last.
    let agent_networks = match options.netns {
        true => Some(netns::AgentNetworks::create(
            &AgentId::all(options.scenario.topology.agents()).collect::<Vec<_>>(),
        )?),
        false => None,
    };
    let folder = RunFolder::create(&options.run_folder)?;
    let scenario_file =
        std::path::absolute(folder.path().join("scenario.toml")).map_err(|source| {
            LaunchError::Io {
                action: "resolve the path of",
                path: folder.path().join("scenario.toml"),
                source,
            }
        })?;
    let scenario = write_resolved_scenario(&folder, &options.scenario, &resolved, &scenario_file)?;
    tracing::info!(
        "launching {} ({}) as run {run_id} into {}",
        scenario.name,
        options.scenario_path.display(),
        folder.path().display()
    );
    // From here on, however the run ends, the folder is written from what was recorded.
    let state = Arc::new(Mutex::new(RecordState::new(
        run_id.clone(),
        scenario.topology.agents(),
    )));
    let mut recording = folder.recording(&scenario)?;
    if let Some(view) = &live_view {
        recording.add_tap(Box::new(view.tap()));
    }
    recorder::lock(&state).recording = record::Live::Writing(Box::new(recording));
    let progress = Progress::start(options.progress, Arc::clone(&state), &scenario);
    let mut network = None;
    let mut children = None;
    let run = Run {
        netns: agent_networks.as_ref(),
        allocation: allocation.as_ref(),
        options: &options,
        scenario: &scenario,
        scenario_file: &scenario_file,
        scenario_for_children: folder.dir().held_path().join("scenario.toml"),
        run_id: &run_id,
        folder: &folder,
        state: &state,
    };
    let ended = run
        .processes(&mut network, &mut children, &mut signals)
        .await;
    progress.finish().await;
    if let Some(children) = &mut children {
        children.kill_all(EXIT_GRACE).await;
    }
    drop(children);
    drop(agent_networks);
    let Ended {
        end,
        events,
        detections,
        problem: exit_problem,
    } = ended;
    // The events go into the recording while the session is open: its taps send them to the
    // watchers too.
    {
        let mut state = recorder::lock(&state);
        for event in &events {
            state.recording.write(|r| r.event(event));
        }
    }
    if let Some(network) = &mut network {
        network.close();
    }
    let reason = match &end {
        End::Failed(e) => {
            // The reason is said once, by the error this returns.
            tracing::info!(
                "the run stopped before its end; the run folder is written from what arrived"
            );
            Some(error_text(e))
        }
        End::Complete | End::Interrupted(_) => None,
    };
    let end = match (&end, &reason) {
        (End::Complete, _) => RunEnd::Complete,
        (End::Interrupted(signal), _) => RunEnd::Interrupted { signal },
        (End::Failed(_), reason) => RunEnd::Stopped {
            reason: reason.as_deref().unwrap_or_default(),
        },
    };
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
    // ticks (docs/PROTOCOL.md §9.6); one that did not reach its end is not (it would wait for
    // the whole reference run after the end).
    let reference = match (scenario.run.mode, end) {
        (Mode::Wall, RunEnd::Complete) => {
            let mut collect = rundata::Collect::default();
            reference::simulate(&scenario, &mut collect).map_err(LaunchError::Reference)?;
            Some(collect.samples)
        }
        (Mode::Stepped, _) | (Mode::Wall, RunEnd::Interrupted { .. } | RunEnd::Stopped { .. }) => {
            None
        }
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
        alone: None,
        simulate: &reference::collect,
    };
    // The run record goes into run.mcap first: the files below are what it recomputes.
    let recorded = recording.finish(Some(&run));
    if let Some(view) = live_view {
        view.stop();
    }
    let written = write_folder(&folder, &run).and_then(|summary| {
        recorded.map_err(|e| LaunchError::Folder(e.into()))?;
        Ok(summary)
    });
    let summary = match (written, end) {
        (Ok(summary), _) => summary,
        (Err(e), RunEnd::Stopped { reason }) => {
            return Err(LaunchError::IncompleteUnwritten {
                reason: reason.to_owned(),
                folder: folder.path().to_path_buf(),
                source: Box::new(e),
            });
        }
        (Err(e), RunEnd::Complete | RunEnd::Interrupted { .. }) => return Err(e),
    };
    match end {
        RunEnd::Complete => {}
        RunEnd::Interrupted { signal } => {
            return Err(LaunchError::Interrupted {
                signal,
                folder: folder.path().to_path_buf(),
            });
        }
        RunEnd::Stopped { reason } => {
            return Err(LaunchError::Incomplete {
                reason: reason.to_owned(),
                folder: folder.path().to_path_buf(),
            });
        }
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

/// Writes the run folder of `run` and returns its summary. A launched study's folder is
/// rebuilt from every tick's telemetry; one that did not reach its end keeps the telemetry as
/// it arrived.
fn write_folder(folder: &RunFolder, run: &RunData<'_>) -> Result<Summary, LaunchError> {
    // A law may make a completed launch's folder from every tick's telemetry (a worked
    // example rebuilt); an incomplete one keeps the telemetry as it arrived.
    let rebuilt = match run.end {
        RunEnd::Complete => run
            .scenario
            .law
            .spec()
            .rebuild_launched(run.scenario, run.samples, run.events)
            .transpose()?,
        RunEnd::Interrupted { .. } | RunEnd::Stopped { .. } => None,
    };
    Ok(match &rebuilt {
        Some(r) => folder.write(&RunData {
            samples: &r.samples,
            events: &r.events,
            alone: Some(&r.report),
            ..*run
        })?,
        None => folder.write(run)?,
    })
}

/// How the part of a launch that runs processes ended.
enum End {
    /// The run reached its end.
    Complete,
    /// A signal stopped it.
    Interrupted(&'static str),
    /// Something else stopped it: a watchdog, the router gone, a child's crash …
    Failed(LaunchError),
}

/// What the part of a launch that runs processes left: how it ended, the orchestrator's
/// record of events, and a problem a child's exit after `Finish` showed (reported once the
/// run folder is written).
struct Ended {
    end: End,
    events: Vec<Event>,
    detections: Vec<Detection>,
    problem: Option<LaunchError>,
}

impl Ended {
    /// Stopped by `error` before the orchestrator had recorded anything.
    fn early(error: LaunchError) -> Self {
        Self {
            end: End::Failed(error),
            events: Vec::new(),
            detections: Vec::new(),
            problem: None,
        }
    }
}

/// What the part of a launch that runs processes works with.
struct Run<'a> {
    options: &'a LaunchOptions,
    allocation: Option<&'a (slurm::Allocation, slurm::Placement)>,
    netns: Option<&'a netns::AgentNetworks>,
    scenario: &'a Scenario,
    scenario_file: &'a Path,
    scenario_for_children: PathBuf,
    run_id: &'a wire::keys::RunId,
    folder: &'a RunFolder,
    state: &'a Arc<Mutex<RecordState>>,
}

impl Run<'_> {
    /// Opens the network, starts the recorder and the processes, and runs to the end, until
    /// a signal, or until something fails; never returns an error, so that the launch writes
    /// the run folder whatever happened. The network and the children are left in the slots
    /// given, for the launch to stop.
    async fn processes(
        &self,
        network: &mut Option<Network>,
        children: &mut Option<Children>,
        signals: &mut signals::Signals,
    ) -> Ended {
        let options = self.options;
        // With --netns the router listens on the agents' bridge only.
        let listen = match self.netns {
            Some(networks) => {
                let scheme = if options.security == Security::Plain {
                    "tcp"
                } else {
                    "tls"
                };
                vec![format!("{scheme}/{}:0", networks.router_address())]
            }
            None => options.listen.clone(),
        };
        let opened = Network::open(
            &options.routers,
            &listen,
            options.zenoh_config.as_deref(),
            &options.security,
            self.folder,
            self.scenario.topology.agents(),
            options.lease,
        )
        .await;
        let network = match opened {
            Ok(opened) => network.insert(opened),
            Err(e) => return Ended::early(e),
        };
        match watch::WatchTap::declare(network.transport(), self.run_id) {
            Ok(tap) => recorder::lock(self.state).recording.write(|r| {
                r.add_tap(Box::new(tap));
                Ok(())
            }),
            Err(e) => return Ended::early(e.into()),
        }
        let logs = match self.folder.dir().folder("logs", record::Access::Shared) {
            Ok(logs) => logs,
            Err(e) => return Ended::early(e.into()),
        };
        let slurm = match self.allocation {
            Some((allocation, placement)) => match slurm_run(allocation, placement, &logs) {
                Ok(run) => Some(run),
                Err(e) => return Ended::early(e),
            },
            None => None,
        };
        let children = match Children::new(&options.executable, logs) {
            Ok(made) => children.insert(made),
            Err(e) => return Ended::early(e),
        };
        let recorder = match Recorder::start(
            network.transport(),
            self.run_id,
            Arc::clone(self.state),
            self.scenario.record.states,
        ) {
            Ok(recorder) => recorder,
            Err(e) => return Ended::early(e.into()),
        };
        let settings = Settings {
            scenario_file: self.scenario_file.to_path_buf(),
            scenario_for_children: self.scenario_for_children.clone(),
            run_id: self.run_id.clone(),
            zenoh_config: options.zenoh_config.clone(),
            stall: options.stall_timeout,
            external: options.external.clone(),
            external_timeout: options.external_timeout,
            on_external: options.on_external.clone(),
            lease: options.lease,
            slurm,
        };
        let mut orchestrator = match Orchestrator::new(
            self.scenario,
            settings,
            network,
            self.netns,
            children,
            recorder,
        ) {
            Ok(orchestrator) => orchestrator,
            Err(e) => return Ended::early(e),
        };
        // The run to its end, until a signal, or until it fails; in every case the
        // orchestrator's record of events is kept for the run folder.
        let (end, problem) = tokio::select! {
            reaped = orchestrator.run_to_the_end() => match reaped {
                Ok(problem) => (End::Complete, problem),
                Err(e) => (End::Failed(e), None),
            },
            signal = signals.recv() => (End::Interrupted(signal), None),
        };
        let run_end = match &end {
            End::Complete => RunEnd::Complete,
            End::Interrupted(signal) => RunEnd::Interrupted { signal },
            End::Failed(_) => RunEnd::Stopped { reason: "" },
        };
        let (events, detections) = orchestrator.record_of_events(run_end);
        Ended {
            end,
            events,
            detections,
            problem,
        }
    }
}

/// `--slurm`: the allocation this process runs in and the agents' placement on it, checked
/// against the other options before anything exists; the embedded router listens on the first
/// node's address unless `--listen` says where.
fn slurm_allocation(
    options: &mut LaunchOptions,
    request: &SlurmRequest,
) -> Result<(slurm::Allocation, slurm::Placement), LaunchError> {
    let clash = [
        (
            !options.routers.is_empty(),
            "--router (the launcher's router is embedded: every node's router links to it)",
        ),
        (
            !options.external.is_empty(),
            "--external (Slurm starts every agent)",
        ),
        (options.netns, "--netns"),
        (
            options.security != Security::Plain,
            "--secure and --tls-dir (not yet: a node router's Unix socket carries no certificate for the access control)",
        ),
    ];
    if let Some((_, flag)) = clash.iter().find(|(given, _)| *given) {
        return Err(LaunchError::Slurm(format!(
            "{flag} cannot go with it; leave it out"
        )));
    }
    let allocation = slurm::Allocation::from_environment()?;
    let placement = slurm::Placement::new(
        &allocation.nodes,
        options.scenario.topology.agents(),
        request.agents_per_node,
    )
    .map_err(LaunchError::Slurm)?;
    if options.listen.is_empty() {
        options.listen = vec![format!("tcp/{}:0", allocation.first_address)];
    }
    tracing::info!(
        "Slurm job {}: {} nodes ({}), the launcher's router on {}",
        allocation.job_id,
        allocation.nodes.len(),
        allocation.nodes.join(", "),
        options.listen.join(", ")
    );
    Ok((allocation, placement))
}

/// What the orchestrator of a `--slurm` launch needs: the placement, the node routers' socket
/// folder and the agents' host file, written into `logs`.
fn slurm_run(
    allocation: &slurm::Allocation,
    placement: &slurm::Placement,
    logs: &record::FolderDir,
) -> Result<orchestrate::SlurmRun, LaunchError> {
    const HOSTFILE: &str = "slurm-hostfile";
    logs.write_new(
        HOSTFILE,
        placement.hostfile().as_bytes(),
        record::Access::Shared,
    )?;
    let hostfile =
        std::path::absolute(logs.path().join(HOSTFILE)).map_err(|source| LaunchError::Io {
            action: "resolve the path of",
            path: logs.path().join(HOSTFILE),
            source,
        })?;
    Ok(orchestrate::SlurmRun {
        placement: placement.clone(),
        socket_dir: allocation.socket_dir(),
        hostfile,
    })
}

/// Writes the resolved scenario and reads it back: that text is what every child parses.
fn write_resolved_scenario(
    folder: &RunFolder,
    scenario: &Scenario,
    text: &str,
    path: &Path,
) -> Result<Scenario, LaunchError> {
    folder.write_scenario(text)?;
    let read_back =
        Scenario::from_toml_str(text, &path.display().to_string()).map_err(|source| {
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
