//! The launch flow: start the processes, apply the fault schedule, wait for the end.
//!
//! Every wait goes through [`Orchestrator::wait_for`], which watches, at the same time, the
//! recorder (the condition), the children and a stall timer (no progress at all for the stall
//! timeout fails the run, saying who is missing). No wait is a fixed sleep.
//!
//! A child that **crashes** (exits by itself before `Finish`) fails the run at once, naming it
//! and its log. A child **killed by a signal outside the fault schedule** (someone ran
//! `kill -9` on it) is a fault injected by hand: the run goes on without it, as the agents do
//! (docs/PROTOCOL.md §9.4, last point), with `kill` and `detection` events at the tick it
//! was last seen — such a run is not reproducible. An agent whose **token vanishes while its
//! process still runs** (frozen by SIGSTOP past the lease, or cut off) is **lost**, and in
//! wall mode rejoins when its token is back, as a partitioned agent does (docs/PROTOCOL.md
//! §9.11, §9.12). The launcher's link to a `--router` closing ends the run.

use std::path::{Path, PathBuf};
use std::time::Duration;

use laws::Scenario;
use record::RunEnd;
use rundata::{Detection, Event, EventKind};
use scenario::Mode;
use tokio::time::Instant;
use transport::{PublishOptions, Publisher, Transport};
use wire::keys::{self, RunId};
use wire::{AgentEvent, AgentId, Command, Header, Message, Sender};

use crate::children::{ChildExit, Children, Role};
use crate::detection::{Detected, PendingDetection};
use crate::error::LaunchError;
use crate::external::{ExternalHook, ExternalPlan};
use crate::netns::AgentNetworks;
use crate::recorder::{RecordState, Recorder};
use crate::router::Network;
use crate::start_window::{STARTING_AT_ONCE, StartWindow};
use crate::timeline::Timeline;

/// How long children get to exit by themselves after `Finish`.
pub const EXIT_GRACE: Duration = Duration::from_secs(30);

/// How long the supervisor gets to send `Finish` once every agent has finished, before the
/// launcher sends it itself.
const SUPERVISOR_FINISH_GRACE: Duration = Duration::from_secs(10);

/// The settings of one launch that every child is started with.
#[derive(Debug, Clone)]
pub struct Settings {
    /// The resolved `scenario.toml` (absolute path), as told to agents started elsewhere.
    pub scenario_file: PathBuf,
    /// The same file through the launcher's handle on the run folder
    /// (`record::FolderDir::held_path`): what the children read.
    pub scenario_for_children: PathBuf,
    /// The run id.
    pub run_id: RunId,
    /// The `--zenoh-config` file passed on to every child.
    pub zenoh_config: Option<PathBuf>,
    /// How long to wait without progress before failing.
    pub stall: Duration,
    /// Agents started elsewhere (`--external`).
    pub external: Vec<AgentId>,
    /// How long to wait for the external agents' tokens.
    pub external_timeout: Duration,
    /// Told how to start the external agents.
    pub on_external: Option<ExternalHook>,
    /// The link lease every child is given.
    pub lease: Option<Duration>,
    /// `--slurm`: where the agents run and the steps that start them.
    pub slurm: Option<SlurmRun>,
}

/// What the flow needs of a `--slurm` launch ([`crate::slurm`]).
#[derive(Debug, Clone)]
pub struct SlurmRun {
    /// Which agent runs on which node.
    pub placement: crate::slurm::Placement,
    /// The folder of the node routers' sockets, on every node.
    pub socket_dir: PathBuf,
    /// The agents' step's host file (`SLURM_HOSTFILE`), in the run folder.
    pub hostfile: PathBuf,
}

/// What the flow needs, borrowed from [`crate::launch`].
pub struct Orchestrator<'a> {
    pub(crate) scenario: &'a Scenario,
    pub(crate) scenario_file: PathBuf,
    scenario_for_children: PathBuf,
    pub(crate) run_id: RunId,
    pub(crate) network: &'a Network,
    pub(crate) zenoh_config: Option<PathBuf>,
    pub(crate) children: &'a mut Children,
    pub(crate) recorder: Recorder,
    pub(crate) timeline: Timeline,
    pub(crate) stall: Duration,
    /// Kills seen outside the fault schedule whose detection is still awaited.
    pending_detections: Vec<PendingDetection>,
    command: Publisher,
    external: Vec<AgentId>,
    external_timeout: Duration,
    on_external: Option<ExternalHook>,
    /// Per agent (by index): how many token losses have been handled.
    losses_handled: Vec<u64>,
    /// Per agent (by index): lost and not back.
    lost: Vec<bool>,
    /// Per agent started here (by index): its token vanished while its process was not known to
    /// have exited; when to look again whether it did ([`EXIT_REPORT_GRACE`]).
    suspects: Vec<Option<Instant>>,
    lease: Option<Duration>,
    /// The ends of the freezes and partitions under way.
    pub(crate) stretch_ends: Vec<crate::faults::StretchEnd>,
    /// `--netns`: the agents' namespaces.
    pub(crate) netns: Option<&'a AgentNetworks>,
    /// `--slurm`: the placement and the steps.
    pub(crate) slurm: Option<SlurmRun>,
}

/// Where a child runs, for the arguments it is given ([`Orchestrator::common_args`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Place {
    /// Started here: it reaches the run folder's files through the launcher's handles on it.
    Here,
    /// Started by hand on another host (`--external`): told their paths.
    Elsewhere,
    /// Started by Slurm on a node of the allocation: told their paths, and connected to its
    /// node's router.
    OnNode,
}

/// How often the launcher looks whether the node routers of a `--slurm` run have linked.
const ROUTER_LINK_POLL: Duration = Duration::from_millis(50);

/// How long after a local agent's token vanished its exit may still be on its way: a process
/// that dies closes its links before it is reaped. Still running after this, it is lost (it is
/// frozen or cut off), not dead.
const EXIT_REPORT_GRACE: Duration = Duration::from_secs(1);

/// What woke a wait of the orchestrator.
enum Woke {
    /// Something was recorded, a child exited (and was handled), or a check is due.
    Changed,
    /// The wait's deadline passed.
    Deadline,
}

impl<'a> Orchestrator<'a> {
    /// Prepares the flow; declares the launcher's `command` publisher.
    pub fn new(
        scenario: &'a Scenario,
        settings: Settings,
        network: &'a Network,
        netns: Option<&'a AgentNetworks>,
        children: &'a mut Children,
        recorder: Recorder,
    ) -> Result<Self, LaunchError> {
        let command = network
            .transport()
            .declare_publisher(&keys::command(&settings.run_id), PublishOptions::EXPRESS)?;
        Ok(Self {
            scenario,
            scenario_file: settings.scenario_file,
            scenario_for_children: settings.scenario_for_children,
            run_id: settings.run_id,
            network,
            zenoh_config: settings.zenoh_config,
            children,
            recorder,
            timeline: Timeline::new(scenario),
            stall: settings.stall,
            pending_detections: Vec::new(),
            command,
            losses_handled: vec![0; scenario.topology.agents()],
            lost: vec![false; scenario.topology.agents()],
            suspects: vec![None; scenario.topology.agents()],
            external: settings.external,
            external_timeout: settings.external_timeout,
            on_external: settings.on_external,
            lease: settings.lease,
            stretch_ends: Vec::new(),
            netns,
            slurm: settings.slurm,
        })
    }

    /// The arguments every child shares: scenario, run id, routers, Zenoh config, watchdog.
    /// A `local` child (started here) reaches the run folder's files through the launcher's
    /// handles on it; one started elsewhere is told their paths.
    fn common_args(&self, place: Place) -> Vec<String> {
        let local = place == Place::Here;
        let scenario = if local {
            &self.scenario_for_children
        } else {
            &self.scenario_file
        };
        let mut args = vec![
            "--scenario".to_owned(),
            scenario.display().to_string(),
            "--run-id".to_owned(),
            self.run_id.to_string(),
        ];
        match (&self.slurm, place) {
            (Some(slurm), Place::OnNode) => args.extend([
                "--node-socket-dir".to_owned(),
                slurm.socket_dir.display().to_string(),
            ]),
            _ => {
                for endpoint in self.network.endpoints() {
                    args.extend(["--router".to_owned(), endpoint.clone()]);
                }
            }
        }
        if let Some(config) = &self.zenoh_config {
            args.extend(["--zenoh-config".to_owned(), config.display().to_string()]);
        }
        if let Some(tls) = self.network.tls_dir() {
            let dir = match self.network.tls_dir_for_children() {
                Some(held) if local => held,
                _ => tls.path().to_path_buf(),
            };
            args.extend(["--tls-dir".to_owned(), dir.display().to_string()]);
        }
        if let Some(lease) = self.lease {
            args.extend(["--lease".to_owned(), lease.as_secs_f64().to_string()]);
        }
        args
    }

    /// The arguments of agent `id`'s `flotilla` command (without the watchdog flag), for a
    /// `local` one or one started elsewhere ([`Orchestrator::common_args`]).
    fn agent_args(&self, id: AgentId, place: Place) -> Vec<String> {
        let mut args = vec!["agent".to_owned(), "--id".to_owned(), id.to_string()];
        args.extend(self.common_args(place));
        args
    }

    /// Starts agent `id`, resuming from `resume` if given.
    pub(crate) fn spawn_agent(
        &mut self,
        id: AgentId,
        resume: Option<&Path>,
    ) -> Result<(), LaunchError> {
        if let Some(slurm) = &self.slurm {
            let mut args = self.common_args(Place::OnNode);
            args.push("--exit-with-parent".to_owned());
            if let Some(file) = resume {
                args.extend(["--resume".to_owned(), file.display().to_string()]);
            }
            let step = slurm
                .placement
                .restart_step(id, self.children.program(), &args);
            return self
                .children
                .spawn_step(Role::Agent(id), &step, &[])
                .map(|_| ());
        }
        let mut args = self.agent_args(id, Place::Here);
        args.push("--exit-with-parent".to_owned());
        if let Some(file) = resume {
            args.extend(["--resume".to_owned(), file.display().to_string()]);
        }
        let wrapper = self.netns.and_then(|n| n.wrapper(id)).unwrap_or_default();
        self.children
            .spawn_wrapped(Role::Agent(id), &wrapper, &args)
            .map(|_| ())
    }

    /// Starts the supervisor, with `--recover` after a kill.
    pub(crate) fn spawn_supervisor(&mut self, recover: bool) -> Result<(), LaunchError> {
        let mut args = vec!["supervisor".to_owned()];
        args.extend(self.common_args(Place::Here));
        args.push("--exit-with-parent".to_owned());
        if recover {
            args.push("--recover".to_owned());
        }
        self.children.spawn(Role::Supervisor, &args)?;
        self.recorder.lock().roster.supervisor = true;
        Ok(())
    }

    /// Starts the supervisor, then agents 1…N but the external ones, at most
    /// [`STARTING_AT_ONCE`] of them started and not yet connected at any time; then says how to
    /// start the external ones and waits for their tokens.
    pub async fn start_processes(&mut self) -> Result<(), LaunchError> {
        self.spawn_supervisor(false)?;
        if self.slurm.is_some() {
            return self.start_steps().await;
        }
        let mut window = StartWindow::new(STARTING_AT_ONCE);
        for id in AgentId::all(self.scenario.topology.agents()) {
            if self.external.contains(&id) {
                continue;
            }
            if window.is_full() {
                self.wait_for("agents to connect before more start", |state| {
                    window.room_after(|a| state.agent(a).is_some_and(|r| r.alive))
                })
                .await?;
            }
            self.spawn_agent(id, None)?;
            window.started(id);
        }
        if self.external.is_empty() {
            return Ok(());
        }
        let plan = ExternalPlan {
            commands: self
                .external
                .iter()
                .map(|&id| (id, self.agent_args(id, Place::Elsewhere)))
                .collect(),
            scenario_file: self.scenario_file.clone(),
            tls_dir: self.network.tls_dir().map(|t| t.path().to_path_buf()),
            timeout: self.external_timeout,
        };
        tracing::info!(
            "waiting for the external agents {:?}",
            plan.commands
                .iter()
                .map(|(id, _)| id.get())
                .collect::<Vec<_>>()
        );
        if let Some(hook) = &self.on_external {
            (hook.0)(&plan);
        }
        self.wait_for_external().await
    }

    /// Whether agent `id` runs where the launcher cannot see or signal its process: placed by
    /// Slurm, or external.
    pub(crate) fn is_remote(&self, id: AgentId) -> bool {
        self.slurm.is_some() || self.external.contains(&id)
    }

    /// `--slurm`: starts the routers' step, waits until every node's router has linked to the
    /// launcher's, then starts the agents' step (each agent connects to its node's router).
    async fn start_steps(&mut self) -> Result<(), LaunchError> {
        let Some(slurm) = self.slurm.clone() else {
            return Ok(());
        };
        let program = self.children.program().to_path_buf();
        let mut router_args = vec![
            "--node-socket-dir".to_owned(),
            slurm.socket_dir.display().to_string(),
            "--exit-with-parent".to_owned(),
        ];
        for endpoint in self.network.endpoints() {
            router_args.extend(["--connect".to_owned(), endpoint.clone()]);
        }
        if let Some(lease) = self.lease {
            router_args.extend(["--lease".to_owned(), lease.as_secs_f64().to_string()]);
        }
        let routers = slurm.placement.router_step(&program, &router_args);
        self.children.spawn_step(Role::Routers, &routers, &[])?;
        let nodes = slurm.placement.nodes().len();
        let deadline = Instant::now() + self.stall;
        loop {
            let linked = self.network.linked_routers().await;
            if linked >= nodes {
                tracing::info!("every node's router ({linked}) is linked to the launcher's");
                break;
            }
            let poll = (Instant::now() + ROUTER_LINK_POLL).min(deadline);
            if let Woke::Deadline = self.watch_until(poll, "the node routers to link").await?
                && Instant::now() >= deadline
            {
                return Err(LaunchError::Stalled {
                    what: "the node routers to link to the launcher's router".to_owned(),
                    detail: format!("{linked} of {nodes} linked"),
                    secs: self.stall.as_secs(),
                    logs: self.children.log_dir().to_path_buf(),
                });
            }
        }
        let mut args = self.common_args(Place::OnNode);
        args.push("--exit-with-parent".to_owned());
        let agents = slurm.placement.agent_step(&program, &args);
        let hostfile = (
            "SLURM_HOSTFILE".to_owned(),
            slurm.hostfile.display().to_string(),
        );
        self.children
            .spawn_step(Role::Agents, &agents, &[hostfile])?;
        Ok(())
    }

    /// Waits until every external agent's token exists, at most the external timeout (not
    /// the stall timer: nothing moves until they come).
    async fn wait_for_external(&mut self) -> Result<(), LaunchError> {
        let deadline = Instant::now() + self.external_timeout;
        loop {
            self.recorder.mark_seen();
            let missing: Vec<String> = {
                let state = self.recorder.lock();
                self.external
                    .iter()
                    .filter(|&&id| !state.agent(id).is_some_and(|a| a.alive))
                    .map(|id| id.to_string())
                    .collect()
            };
            if missing.is_empty() {
                tracing::info!("every external agent is connected");
                return Ok(());
            }
            if let Woke::Deadline = self
                .watch_until(deadline, "waiting for the external agents")
                .await?
            {
                return Err(LaunchError::ExternalMissing {
                    missing: missing.join(", "),
                    secs: self.external_timeout.as_secs(),
                    endpoints: self.network.endpoints().join(", "),
                });
            }
        }
    }

    /// Waits for the next thing that may change a wait's outcome: something recorded, a
    /// child's exit (handled by [`Orchestrator::on_exit`]), a due check of a vanished token,
    /// or `deadline`. Fails if a child crashed or the link to the router closed. Cancel-safe.
    async fn watch_until(&mut self, deadline: Instant, what: &str) -> Result<Woke, LaunchError> {
        let check = self
            .suspects
            .iter()
            .flatten()
            .copied()
            .chain(self.next_stretch_end())
            .min();
        tokio::select! {
            () = self.recorder.changed() => Ok(Woke::Changed),
            exit = self.children.next_exit() => {
                self.on_exit(&exit, what)?;
                Ok(Woke::Changed)
            }
            () = self.network.router_lost() => Err(LaunchError::RouterLost {
                endpoints: self.network.endpoints().join(", "),
            }),
            () = sleep_until_if(check) => Ok(Woke::Changed),
            () = tokio::time::sleep_until(deadline) => Ok(Woke::Deadline),
        }
    }

    /// What every wait does before it looks at the recorded state again: end the freezes and
    /// partitions that are due, settle the detections of kills by hand, and handle vanished
    /// and returned tokens.
    fn look_around(&mut self) -> Result<(), LaunchError> {
        self.end_due_stretches()?;
        self.recorder.mark_seen();
        self.settle_detections();
        self.watch_losses();
        Ok(())
    }

    /// Agents whose token vanished outside the fault schedule while their process runs are
    /// lost: an external agent partitioned (or its host or process died: the launcher cannot
    /// tell), a local one frozen (SIGSTOP) or cut off past the lease. In wall mode one whose
    /// token comes back rejoins (docs/PROTOCOL.md §9.11, §9.12). Both are events of the run.
    /// A local agent's vanished token is a loss only once its process is seen running
    /// [`EXIT_REPORT_GRACE`] later: a killed one's exit comes by then and makes it a kill by
    /// hand ([`Orchestrator::on_exit`]). An agent that had finished and delivered every
    /// telemetry record it announced is not lost: nothing of the run depends on it any more
    /// (its link can still drop on a busy host while it waits for `Finish`).
    fn watch_losses(&mut self) {
        let now = Instant::now();
        let mut events = Vec::new();
        {
            let mut state = self.recorder.lock();
            let started = state.started;
            for id in AgentId::all(self.scenario.topology.agents()) {
                let i = id.index();
                let Some(record) = state.agent(id) else {
                    continue;
                };
                let (alive, losses, returned_at) =
                    (record.alive, record.losses, record.returned_at);
                let lost_at = record.life().lost_at;
                let latest = record.life().latest_stamp.unwrap_or(0);
                let delivered = record.life().delivered();
                if losses > self.losses_handled[i] {
                    let external = self.is_remote(id);
                    let role = Role::Agent(id);
                    if delivered {
                        self.losses_handled[i] = losses;
                        self.suspects[i] = None;
                        tracing::info!(
                            "agent {id}'s token vanished after it finished and delivered all its telemetry: not a loss"
                        );
                    } else if !state.roster.is_live(id) {
                        // Killed by the schedule or by hand, or lost already.
                        self.losses_handled[i] = losses;
                        self.suspects[i] = None;
                    } else if !external && self.suspects[i].is_none_or(|check| now < check) {
                        self.suspects[i].get_or_insert(now + EXIT_REPORT_GRACE);
                    } else if !external && !self.children.process_runs(role) {
                        // Dead, its exit not handled yet: look again later.
                        self.suspects[i] = Some(now + EXIT_REPORT_GRACE);
                    } else {
                        self.losses_handled[i] = losses;
                        self.suspects[i] = None;
                        state.roster.set_live(id, false);
                        state.mark_interrupted(id);
                        self.lost[i] = true;
                        let tick = self.tick_of(lost_at, started, latest);
                        if external {
                            tracing::warn!(
                                "external agent {id}'s token vanished outside the fault schedule: it is lost (partitioned, or its process died)"
                            );
                        } else {
                            tracing::warn!(
                                "agent {id}'s token vanished outside the fault schedule while its process runs: it is lost (frozen or cut off past the lease)"
                            );
                        }
                        events.push((tick, EventKind::Lost { agent: id }));
                    }
                }
                if alive && self.lost[i] && self.scenario.run.mode == Mode::Wall {
                    self.lost[i] = false;
                    state.roster.set_live(id, true);
                    let tick = self.tick_of(returned_at, started, latest);
                    tracing::info!("agent {id}'s token is back: it rejoins the run");
                    events.push((tick, EventKind::Rejoin { agent: id }));
                }
            }
        }
        for (tick, kind) in events {
            self.timeline.fault(tick, kind);
        }
    }

    /// The tick an instant of the run stands for: in wall mode from the wall time since
    /// `Start`, in stepped mode the agent's latest stamp.
    fn tick_of(
        &self,
        at: Option<std::time::Instant>,
        started: Option<std::time::Instant>,
        latest: u64,
    ) -> u64 {
        match (self.scenario.run.mode, at, started) {
            (Mode::Wall, Some(at), Some(started)) => {
                let secs = at.saturating_duration_since(started).as_secs_f64()
                    * self.scenario.run.time_scale();
                ((secs / self.scenario.run.dt()).round() as u64).min(self.scenario.run.ticks())
            }
            _ => latest,
        }
    }

    /// Publishes `command` as the launcher, stamped `tick`.
    pub(crate) fn publish(&self, command: Command, tick: u64) -> Result<(), LaunchError> {
        let header = Header::new(
            self.run_id.as_str(),
            Sender::Launcher,
            tick,
            tick as f64 * self.scenario.run.dt(),
        );
        self.command
            .put(wire::encode(&Message::Command { header, command }))?;
        Ok(())
    }

    /// Waits until `condition` gives `Ok`. It gets the recorder's state (with the roster) and
    /// returns `Err` with what is still missing. Fails at once if a child crashes, and after
    /// [`Orchestrator::stall`] without progress.
    pub(crate) async fn wait_for<T>(
        &mut self,
        what: &str,
        mut condition: impl FnMut(&RecordState) -> Result<T, String>,
    ) -> Result<T, LaunchError> {
        let mut fingerprint = None;
        let mut deadline = Instant::now() + self.stall;
        loop {
            self.look_around()?;
            let detail = {
                let mut state = self.recorder.lock();
                if let Some(failure) = state.recording.take_failure() {
                    return Err(LaunchError::Folder(failure.into()));
                }
                match condition(&state) {
                    Ok(value) => return Ok(value),
                    Err(detail) => {
                        let now = state.progress;
                        if fingerprint != Some(now) {
                            fingerprint = Some(now);
                            deadline = Instant::now() + self.stall;
                        }
                        detail
                    }
                }
            };
            if let Woke::Deadline = self.watch_until(deadline, what).await? {
                return Err(LaunchError::Stalled {
                    what: what.to_owned(),
                    detail,
                    secs: self.stall.as_secs(),
                    logs: self.children.log_dir().to_path_buf(),
                });
            }
        }
    }

    /// Sleeps until `until`, failing if a child exits unexpectedly or the router is lost
    /// meanwhile, and handling losses and returns as they come.
    pub(crate) async fn sleep_until(
        &mut self,
        until: Instant,
        what: &str,
    ) -> Result<(), LaunchError> {
        loop {
            self.look_around()?;
            if let Woke::Deadline = self.watch_until(until, what).await? {
                return Ok(());
            }
        }
    }

    /// An exit the launcher asked for, or a clean exit, is fine; a kill by someone else takes
    /// the child off the roster; any other exit fails the run.
    ///
    /// A child exits 0 only once its part of the run is done (the supervisor after sending
    /// `Finish`, an agent after receiving it), and its exit can be reaped before the `Finish`
    /// it sent reaches the recorder: the exit code, not the order of arrival, says it is fine.
    fn on_exit(&mut self, exit: &ChildExit, during: &str) -> Result<(), LaunchError> {
        if exit.expected() || exit.success() {
            return Ok(());
        }
        let agent_or_supervisor = matches!(exit.role, Role::Agent(_) | Role::Supervisor);
        if agent_or_supervisor
            && self.slurm.is_none()
            && exit.signal().is_some()
            && exit.life == self.children.current_life(exit.role)
        {
            tracing::warn!(
                "{} was killed outside the fault schedule ({}); the run goes on without it and is not reproducible",
                exit.role.name(),
                exit.status_text()
            );
            self.unscheduled_kill(exit.role);
            return Ok(());
        }
        let log = self.children.log_of(exit.role);
        Err(LaunchError::ChildExited {
            name: exit.role.name(),
            status: exit.status_text(),
            during: during.to_owned(),
            said: last_error(&log).map_or_else(String::new, |e| format!(": {e}")),
            log,
        })
    }

    /// Records a kill nobody scheduled, at the tick its victim was last seen at.
    fn unscheduled_kill(&mut self, role: Role) {
        let mut state = self.recorder.lock();
        let tick = match role {
            Role::Agent(id) => state
                .agent(id)
                .and_then(|a| a.life().latest_stamp)
                .unwrap_or(0),
            Role::Supervisor | Role::Routers | Role::Agents => {
                crate::progress::Snapshot::of(&state).ticks_done
            }
        };
        match role {
            Role::Agent(id) if state.roster.is_live(id) => {
                state.roster.set_live(id, false);
                // Nobody knows when a hand ran `kill`: the loss is dated by the first sign of it
                // the launcher saw — the exit, the vanished token, or a survivor's report of this
                // life's loss, which may all have come before the exit was reaped.
                let now = std::time::Instant::now();
                let (mark, killed) = state.agent(id).map_or((state.reports.len(), now), |a| {
                    let life = a.life();
                    let first_report = state
                        .reports_since(life.reports_at_start)
                        .iter()
                        .filter(|r| r.event == AgentEvent::NeighbourLost { agent: id.get() })
                        .map(|r| r.received)
                        .min();
                    let killed = [Some(now), life.lost_at, first_report]
                        .into_iter()
                        .flatten()
                        .min()
                        .unwrap_or(now);
                    (life.reports_at_start, killed)
                });
                drop(state);
                self.timeline.fault(tick, EventKind::Kill { agent: id });
                self.pending_detections.push(PendingDetection {
                    agent: id,
                    tick,
                    killed,
                    mark,
                    watchers: rules::Graphs::of(self.scenario).watchers_of(id),
                });
            }
            Role::Supervisor if state.roster.supervisor => {
                state.roster.supervisor = false;
                drop(state);
                self.timeline.fault(tick, EventKind::KillSupervisor);
            }
            Role::Agent(_) | Role::Supervisor | Role::Routers | Role::Agents => {}
        }
    }

    /// Records the detection of every pending kill that every survivor has reported.
    fn settle_detections(&mut self) {
        if self.pending_detections.is_empty() {
            return;
        }
        let state = self.recorder.lock();
        let mut settled = Vec::new();
        self.pending_detections
            .retain(|pending| match pending.settled(&state) {
                Ok(detected) => {
                    settled.push((pending.clone(), detected));
                    false
                }
                Err(_) => true,
            });
        drop(state);
        for (pending, detected) in settled {
            self.record_detection(pending.tick, pending.agent, pending.killed, &detected);
        }
    }

    /// Adds the `detection` event of a kill.
    pub(crate) fn record_detection(
        &mut self,
        tick: u64,
        agent: AgentId,
        killed: std::time::Instant,
        detected: &Detected,
    ) {
        let after_s = detected
            .last_report
            .saturating_duration_since(killed)
            .as_secs_f64();
        // Where the time went: the router drops the victim's token when its session ends (the
        // recorder notes when it sees that), the survivors report after they see it too.
        let token_gone = self
            .recorder
            .lock()
            .agent(agent)
            .and_then(|a| a.life().lost_at)
            .map_or_else(
                || "unseen".to_owned(),
                |at| {
                    format!(
                        "after {:.4} s",
                        at.saturating_duration_since(killed).as_secs_f64()
                    )
                },
            );
        let seen_at: Vec<String> = detected
            .seen_at
            .iter()
            .map(|(reporter, stamp)| format!("{reporter} at tick {stamp}"))
            .collect();
        tracing::info!(
            "the loss of agent {agent} at tick {tick} was detected by every survivor after {after_s:.4} s (the launcher saw its token vanish {token_gone}; seen by {})",
            seen_at.join(", ")
        );
        self.timeline.detection(tick, agent, after_s);
    }

    /// Runs the fault schedule in the scenario's mode.
    pub async fn run_faults(&mut self) -> Result<(), LaunchError> {
        match self.scenario.run.mode {
            Mode::Stepped => self.run_stepped_faults().await,
            Mode::Wall => self.run_wall_faults().await,
        }
    }

    /// The run from the start of the processes to the exit of the last one: the problem, if
    /// any, a child's exit after `Finish` showed (reported once the run folder is written).
    pub async fn run_to_the_end(&mut self) -> Result<Option<LaunchError>, LaunchError> {
        self.start_processes().await?;
        self.run_faults().await?;
        self.finish().await?;
        Ok(self.reap().await.err())
    }

    /// The events of the run (pattern events from the supervisor's decisions among them; for
    /// a run that did not reach its end those up to the last tick recorded) and the detection
    /// times of its kills.
    pub fn record_of_events(&mut self, end: RunEnd<'_>) -> (Vec<Event>, Vec<Detection>) {
        let (decisions, last) = {
            let state = self.recorder.lock();
            let last = state.samples.iter().map(|s| s.tick).max().unwrap_or(0);
            (state.decisions.clone(), last)
        };
        self.timeline.patterns(&decisions);
        let events = match end {
            RunEnd::Complete => self.timeline.events(),
            RunEnd::Interrupted { .. } | RunEnd::Stopped { .. } => self.timeline.events_up_to(last),
        };
        (events, self.timeline.detections().to_vec())
    }

    /// The end of the run (docs/PROTOCOL.md §9.3): every live agent finished and its
    /// telemetry complete; `Finish` sent (by the supervisor, or by the launcher when there is
    /// none). [`Orchestrator::reap`] then waits for the children to exit.
    pub async fn finish(&mut self) -> Result<(), LaunchError> {
        self.wait_for(
            "every live agent to finish and its telemetry to arrive",
            end_of_run,
        )
        .await?;
        let grace = Instant::now() + SUPERVISOR_FINISH_GRACE;
        let supervisor_sent = tokio::select! {
            result = self.wait_for("the supervisor to send Finish", |s| {
                match (s.finish_seen, s.roster.supervisor) {
                    (Some(_), _) => Ok(true),
                    (None, false) => Ok(false),
                    (None, true) => Err("no Finish yet".to_owned()),
                }
            }) => result?,
            () = tokio::time::sleep_until(grace) => {
                tracing::warn!(
                    "the supervisor has not sent Finish {} s after every agent finished; the launcher sends it",
                    SUPERVISOR_FINISH_GRACE.as_secs()
                );
                false
            }
        };
        if !supervisor_sent {
            self.publish(Command::Finish, self.scenario.run.ticks())?;
        }
        Ok(())
    }

    /// Waits for every child to exit after `Finish`. The run's data is complete by then, so
    /// an error here (a child that lingers or ends badly) is reported after the run folder is
    /// written.
    pub async fn reap(&mut self) -> Result<(), LaunchError> {
        // The node routers carry the agents' last messages: stopped once the agents are gone.
        let (mut exits, left) = self
            .children
            .wait_all_but(Some(Role::Routers), EXIT_GRACE)
            .await;
        if left.is_empty() && self.slurm.is_some() {
            // Their stdin closed, `srun` closes theirs: they close and exit 0 (a signal to
            // `srun` would end the step by SIGKILL, the sockets left behind).
            self.children.close_stdin(Role::Routers);
            let (routers, _) = self.children.wait_all(EXIT_GRACE).await;
            exits.extend(routers);
        }
        if !left.is_empty() {
            return Err(LaunchError::Lingered {
                names: left,
                secs: EXIT_GRACE.as_secs(),
                logs: self.children.log_dir().to_path_buf(),
            });
        }
        if let Some(failed) = exits.iter().find(|e| !e.expected() && !e.success()) {
            return Err(LaunchError::ChildFailed {
                name: failed.role.name(),
                status: failed.status_text(),
                log: self.children.log_of(failed.role),
            });
        }
        Ok(())
    }
}

/// Sleeps until `at`, or for ever without one.
async fn sleep_until_if(at: Option<Instant>) {
    match at {
        Some(at) => tokio::time::sleep_until(at).await,
        None => std::future::pending().await,
    }
}

/// The end-of-run condition: every agent on the roster finished with all its telemetry
/// received, and every ended life delivered what its last status announced.
fn end_of_run(s: &RecordState) -> Result<(), String> {
    let mut missing = Vec::new();
    for id in s.roster.live_ids() {
        let Some(record) = s.agent(id) else { continue };
        let life = record.life();
        match life.status {
            _ if life.delivered() => {}
            Some(status) if life.finished() => missing.push(format!(
                "agent {id}: telemetry {}/{}",
                life.telemetry_received, status.telemetry_sent
            )),
            Some(status) => missing.push(format!(
                "agent {id}: {:?} at tick {}",
                status.phase, status.stamp
            )),
            None => missing.push(format!("agent {id}: no status yet")),
        }
    }
    for (i, record) in s.agents.iter().enumerate() {
        let id = AgentId::from_index(i);
        let current_ended = !s.roster.is_live(id);
        let ended = if current_ended {
            &record.lives[..]
        } else {
            &record.lives[..record.lives.len() - 1]
        };
        for life in ended.iter().filter(|l| !l.ended_life_complete()) {
            missing.push(format!(
                "a killed life of agent {id}: telemetry {}/{}",
                life.telemetry_received,
                life.status.map_or(0, |st| st.telemetry_sent)
            ));
        }
    }
    if missing.is_empty() {
        Ok(())
    } else {
        Err(missing.join(", "))
    }
}

/// The last error a child's log says (the line its `main` ends with, `error: …`, without the
/// prefix), so that the launcher's own message says why — a law's file, line and message.
fn last_error(log: &std::path::Path) -> Option<String> {
    let text = std::fs::read(log).ok()?;
    String::from_utf8_lossy(&text)
        .lines()
        .rev()
        .find_map(|line| {
            let line = line.trim();
            let lower = line.get(..6)?.to_ascii_lowercase();
            (lower == "error:").then(|| line[6..].trim().to_owned())
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_frames::{id, run, status, telemetry};
    use wire::Phase;

    #[test]
    fn the_run_ends_when_every_live_agent_finished_with_all_its_telemetry() {
        let mut state = RecordState::new(run(), 2);
        assert!(end_of_run(&state).is_err());
        telemetry(&mut state, 1, 0);
        status(&mut state, 1, Phase::Finished, 10, 2);
        status(&mut state, 2, Phase::Running, 7, 0);
        let missing = end_of_run(&state).expect_err("not finished");
        assert!(missing.contains("agent 1: telemetry 1/2"), "{missing}");
        assert!(missing.contains("agent 2: Running at tick 7"), "{missing}");
        telemetry(&mut state, 1, 10);
        // Agent 2 killed: off the roster, and its life announced nothing it has not sent.
        state.roster.set_live(id(2), false);
        assert_eq!(end_of_run(&state), Ok(()));
    }

    #[test]
    fn a_killed_life_must_deliver_what_its_hold_announced() {
        let mut state = RecordState::new(run(), 1);
        status(&mut state, 1, Phase::Holding, 5, 1);
        state.roster.set_live(id(1), false);
        let missing = end_of_run(&state).expect_err("telemetry missing");
        assert!(
            missing.contains("a killed life of agent 1: telemetry 0/1"),
            "{missing}"
        );
        telemetry(&mut state, 1, 5);
        assert_eq!(end_of_run(&state), Ok(()));
        // Restarted: the old life is checked as ended, the new one as live.
        state.begin_life(id(1));
        state.roster.set_live(id(1), true);
        assert!(end_of_run(&state).is_err());
        status(&mut state, 1, Phase::Finished, 9, 0);
        assert_eq!(end_of_run(&state), Ok(()));
    }
}
