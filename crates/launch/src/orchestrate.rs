//! The launch flow: start the processes, apply the fault schedule, wait for the end.
//!
//! Every wait goes through [`Orchestrator::wait_for`], which watches, at the same time, the
//! recorder (the condition), the children (an unexpected exit fails the run at once, naming
//! the child and its log) and a stall timer (no progress at all for the stall timeout fails
//! the run, saying who is missing). No wait is a fixed sleep.

use std::path::{Path, PathBuf};
use std::time::Duration;

use scenario::{Mode, Scenario};
use tokio::time::Instant;
use transport::{PublishOptions, Publisher, Transport};
use wire::keys::{self, RunId};
use wire::{Command, Header, Message, Sender};

use crate::children::{ChildExit, Children, Role};
use crate::error::LaunchError;
use crate::recorder::{RecordState, Recorder};
use crate::router::Network;
use crate::timeline::Timeline;

/// How long children get to exit by themselves after `Finish`.
pub const EXIT_GRACE: Duration = Duration::from_secs(30);

/// How long the supervisor gets to send `Finish` once every agent has finished, before the
/// launcher sends it itself.
const SUPERVISOR_FINISH_GRACE: Duration = Duration::from_secs(10);

/// The settings of one launch that every child is started with.
#[derive(Debug, Clone)]
pub struct Settings {
    /// The resolved `scenario.toml` every child reads (absolute path).
    pub scenario_file: PathBuf,
    /// The run id.
    pub run_id: RunId,
    /// The `--zenoh-config` file passed on to every child.
    pub zenoh_config: Option<PathBuf>,
    /// How long to wait without progress before failing.
    pub stall: Duration,
}

/// What the flow needs, borrowed from [`crate::launch`].
pub struct Orchestrator<'a> {
    pub(crate) scenario: &'a Scenario,
    pub(crate) scenario_file: PathBuf,
    pub(crate) run_id: RunId,
    pub(crate) network: &'a Network,
    pub(crate) zenoh_config: Option<PathBuf>,
    pub(crate) children: &'a mut Children,
    pub(crate) recorder: Recorder,
    pub(crate) timeline: Timeline,
    pub(crate) stall: Duration,
    /// The launcher's view of who lives (0-based): false from a kill to a restart.
    pub(crate) alive: Vec<bool>,
    /// The first tick of each agent's current life (0, or its restart tick), 0-based.
    pub(crate) join_tick: Vec<u64>,
    /// Whether the supervisor should be running.
    pub(crate) supervisor_up: bool,
    command: Publisher,
}

impl<'a> Orchestrator<'a> {
    /// Prepares the flow; declares the launcher's `command` publisher.
    pub fn new(
        scenario: &'a Scenario,
        settings: Settings,
        network: &'a Network,
        children: &'a mut Children,
        recorder: Recorder,
    ) -> Result<Self, LaunchError> {
        let command = network.transport().declare_publisher(
            &keys::command(&settings.run_id),
            PublishOptions { express: true },
        )?;
        let n = scenario.topology.agents;
        Ok(Self {
            scenario,
            scenario_file: settings.scenario_file,
            run_id: settings.run_id,
            network,
            zenoh_config: settings.zenoh_config,
            children,
            recorder,
            timeline: Timeline::new(scenario),
            stall: settings.stall,
            alive: vec![true; n],
            join_tick: vec![0; n],
            supervisor_up: false,
            command,
        })
    }

    /// The arguments every child shares: scenario, run id, routers, Zenoh config, watchdog.
    fn common_args(&self) -> Vec<String> {
        let mut args = vec![
            "--scenario".to_owned(),
            self.scenario_file.display().to_string(),
            "--run-id".to_owned(),
            self.run_id.to_string(),
        ];
        for endpoint in self.network.endpoints() {
            args.extend(["--router".to_owned(), endpoint.clone()]);
        }
        if let Some(config) = &self.zenoh_config {
            args.extend(["--zenoh-config".to_owned(), config.display().to_string()]);
        }
        args.push("--exit-with-parent".to_owned());
        args
    }

    /// Starts agent `id` (1-based), resuming from `resume` if given.
    pub(crate) fn spawn_agent(
        &mut self,
        id: u32,
        resume: Option<&Path>,
    ) -> Result<(), LaunchError> {
        let mut args = vec!["agent".to_owned(), "--id".to_owned(), id.to_string()];
        args.extend(self.common_args());
        if let Some(file) = resume {
            args.extend(["--resume".to_owned(), file.display().to_string()]);
        }
        self.children.spawn(Role::Agent(id), &args).map(|_| ())
    }

    /// Starts the supervisor, with `--recover` after a kill.
    pub(crate) fn spawn_supervisor(&mut self, recover: bool) -> Result<(), LaunchError> {
        let mut args = vec!["supervisor".to_owned()];
        args.extend(self.common_args());
        if recover {
            args.push("--recover".to_owned());
        }
        self.children.spawn(Role::Supervisor, &args)?;
        self.supervisor_up = true;
        Ok(())
    }

    /// Starts the supervisor, then agents 1…N.
    pub async fn start_processes(&mut self) -> Result<(), LaunchError> {
        self.spawn_supervisor(false)?;
        for id in 1..=self.scenario.topology.agents as u32 {
            self.spawn_agent(id, None)?;
        }
        Ok(())
    }

    /// Publishes `command` as the launcher, stamped `tick`.
    pub(crate) fn publish(&self, command: Command, tick: u64) -> Result<(), LaunchError> {
        let header = Header::new(
            self.run_id.as_str(),
            Sender::Launcher,
            tick,
            tick as f64 * self.scenario.run.dt,
        );
        self.command
            .put(wire::encode(&Message::Command { header, command }))?;
        Ok(())
    }

    /// The live agents' ids (1-based), by the launcher's view.
    pub(crate) fn live_ids(&self) -> Vec<u32> {
        (0..self.alive.len())
            .filter(|&i| self.alive[i])
            .map(|i| i as u32 + 1)
            .collect()
    }

    /// Waits until `condition` gives `Ok`. It gets the recorder's state and returns `Err` with
    /// what is still missing. Fails at once if a child exits unexpectedly, and after
    /// [`Orchestrator::stall`] without progress.
    pub(crate) async fn wait_for<T>(
        &mut self,
        what: &str,
        mut condition: impl FnMut(&RecordState) -> Result<T, String>,
    ) -> Result<T, LaunchError> {
        let mut fingerprint = None;
        let mut deadline = Instant::now() + self.stall;
        loop {
            self.recorder.mark_seen();
            let detail = {
                let state = self.recorder.lock();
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
            tokio::select! {
                () = self.recorder.changed() => {}
                exit = self.children.next_exit() => self.check_exit(&exit, what)?,
                () = tokio::time::sleep_until(deadline) => {
                    return Err(LaunchError::Stalled {
                        what: what.to_owned(),
                        detail,
                        secs: self.stall.as_secs(),
                        logs: self.children.log_dir().to_path_buf(),
                    });
                }
            }
        }
    }

    /// Sleeps until `until`, failing if a child exits unexpectedly meanwhile.
    pub(crate) async fn sleep_until(
        &mut self,
        until: Instant,
        what: &str,
    ) -> Result<(), LaunchError> {
        loop {
            tokio::select! {
                () = tokio::time::sleep_until(until) => return Ok(()),
                exit = self.children.next_exit() => self.check_exit(&exit, what)?,
            }
        }
    }

    /// An exit the launcher asked for, or a clean exit after `Finish`, is fine; any other
    /// fails the run.
    fn check_exit(&self, exit: &ChildExit, during: &str) -> Result<(), LaunchError> {
        let finishing = self.recorder.lock().finish_seen.is_some();
        if exit.expected || (finishing && exit.success()) {
            return Ok(());
        }
        Err(LaunchError::ChildExited {
            name: exit.role.name(),
            status: exit.status_text(),
            during: during.to_owned(),
            log: self.children.log_of(exit.role),
        })
    }

    /// Runs the fault schedule in the scenario's mode.
    pub async fn run_faults(&mut self) -> Result<(), LaunchError> {
        match self.scenario.run.mode {
            Mode::Stepped => self.run_stepped_faults().await,
            Mode::Wall => self.run_wall_faults().await,
        }
    }

    /// The end of the run (docs/PROTOCOL.md §9.3): every live agent finished and its
    /// telemetry complete; `Finish` sent (by the supervisor, or by the launcher when there is
    /// none); every child exited.
    pub async fn finish(&mut self) -> Result<(), LaunchError> {
        let live = self.live_ids();
        let dead: Vec<u32> = (1..=self.alive.len() as u32)
            .filter(|id| !live.contains(id))
            .collect();
        self.wait_for(
            "every live agent to finish and its telemetry to arrive",
            |s| {
                let mut missing = Vec::new();
                for &id in &live {
                    let Some(record) = s.agent(id) else { continue };
                    let life = record.life();
                    match life.status {
                        _ if life.finished() && life.telemetry_complete() => {}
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
                // Lives that ended (killed) must have delivered their telemetry too.
                for &id in &dead {
                    if let Some(record) = s.agent(id)
                        && !record.life().telemetry_complete()
                    {
                        let life = record.life();
                        missing.push(format!(
                            "killed agent {id}: telemetry {}/{}",
                            life.telemetry_received,
                            life.status.map_or(0, |st| st.telemetry_sent)
                        ));
                    }
                }
                for (i, record) in s.agents.iter().enumerate() {
                    let ended = &record.lives[..record.lives.len() - 1];
                    for life in ended.iter().filter(|l| !l.telemetry_complete()) {
                        missing.push(format!(
                            "an earlier life of agent {}: telemetry {}/{}",
                            i + 1,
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
            },
        )
        .await?;
        if self.supervisor_up {
            let grace = Instant::now() + SUPERVISOR_FINISH_GRACE;
            let sent = tokio::select! {
                result = self.wait_for("the supervisor to send Finish", |s| {
                    s.finish_seen.map(|_| ()).ok_or_else(|| "no Finish yet".to_owned())
                }) => result.map(|()| true)?,
                () = tokio::time::sleep_until(grace) => false,
            };
            if !sent {
                tracing::warn!(
                    "the supervisor has not sent Finish {} s after every agent finished; the launcher sends it",
                    SUPERVISOR_FINISH_GRACE.as_secs()
                );
                self.publish(Command::Finish, self.scenario.run.ticks())?;
            }
        } else {
            self.publish(Command::Finish, self.scenario.run.ticks())?;
        }
        let (exits, left) = self.children.wait_all(EXIT_GRACE).await;
        if !left.is_empty() {
            return Err(LaunchError::Lingered {
                names: left,
                secs: EXIT_GRACE.as_secs(),
                logs: self.children.log_dir().to_path_buf(),
            });
        }
        if let Some(failed) = exits.iter().find(|e| !e.expected && !e.success()) {
            return Err(LaunchError::ChildFailed {
                name: failed.role.name(),
                status: failed.status_text(),
                log: self.children.log_of(failed.role),
            });
        }
        Ok(())
    }
}
