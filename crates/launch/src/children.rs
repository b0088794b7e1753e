//! The child processes of a launch: spawning, logs, SIGKILL, reaping, and the guarantee that
//! none outlives the launcher.
//!
//! Every child gets:
//! - a **stdin pipe** whose write end the launcher holds for the child's whole life; with
//!   `--exit-with-parent` the child exits when it reads end-of-file, so even a SIGKILLed
//!   launcher leaves nothing behind (docs/PROTOCOL.md §8);
//! - its stdout and stderr in `<run>/logs/<name>.log`, created through the run folder's handle
//!   (`record::FolderDir`);
//! - its **own process group**, so that a Ctrl-C at the terminal reaches only the launcher,
//!   which then stops the children itself (a child dying of the terminal's SIGINT would look
//!   like a crash);
//! - `kill_on_drop`: dropping [`Children`] (an error path, a panic, a cancelled future) sends
//!   SIGKILL to every child still running.
//!
//! A watcher task per child owns its `tokio::process::Child`, reaps it, and reports its exit on
//! one channel. `<run>/logs/pids.json` lists the launcher's and every child's PID (rewritten
//! after each spawn, on a thread of its own), so that tests can check that no process is left.

use std::path::{Path, PathBuf};
use std::process::{ExitStatus, Stdio};
use std::time::{Duration, Instant};

use serde::Serialize;
use tokio::process::{ChildStdin, Command};
use tokio::sync::{mpsc, oneshot};

use crate::error::LaunchError;
use record::{Access, FolderDir};
use wire::AgentId;

/// A child still running this long after its SIGKILL has its threads logged
/// ([`crate::lingering`]): a process normally ends within milliseconds, and one that does not
/// sits in an uninterruptible sleep the log then names.
const LINGER_REPORTED_AFTER: Duration = Duration::from_millis(200);

/// Zenoh's internal runtimes for a child process: one worker that every other runtime hands
/// over to (Zenoh reads `ZENOH_RUNTIME`, RON, once; the default starts five runtimes).
pub const SMALL_ZENOH_RUNTIME: &str = "(app:(worker_threads:1),rx:(handover:app),tx:(handover:app),acc:(handover:app),net:(handover:app))";

/// What `launch` puts into a child's environment unless its own environment sets it.
pub const CHILD_ENVIRONMENT: [(&str, &str); 2] = [
    ("ZENOH_RUNTIME", SMALL_ZENOH_RUNTIME),
    // No backtraces in library errors. Zenoh makes an `anyhow` error at every closed link,
    // which, under `RUST_BACKTRACE=1`, walked the whole stack through the unwind tables at each
    // process's end (about 1 MiB more of the executable mapped, measured). Panics still print
    // theirs.
    ("RUST_LIB_BACKTRACE", "0"),
];

/// What a child process is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// An agent (with `--slurm`, after a restart: the `srun` of its own step).
    Agent(AgentId),
    /// The supervisor.
    Supervisor,
    /// `--slurm`: the `srun` of the routers' step, one router per node.
    Routers,
    /// `--slurm`: the `srun` of the agents' step, every agent's first life.
    Agents,
}

impl Role {
    /// The name used in logs and messages: `agent-3`, `supervisor`, `routers`, `agents`.
    pub fn name(self) -> String {
        match self {
            Role::Agent(i) => format!("agent-{i}"),
            Role::Supervisor => "supervisor".to_owned(),
            Role::Routers => "routers".to_owned(),
            Role::Agents => "agents".to_owned(),
        }
    }
}

/// How the launcher ends a child.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// SIGKILL: a process of this host.
    Kill,
    /// SIGTERM, which `srun` forwards to every task of its step (a SIGKILL would end `srun`
    /// alone and leave the tasks running on their nodes); SIGKILL if it still runs
    /// [`STEP_STOP_GRACE`] later.
    Terminate,
}

/// How long a Slurm step gets to end after its SIGTERM before the SIGKILL of its `srun`.
const STEP_STOP_GRACE: Duration = Duration::from_secs(10);

/// A child's exit, as its watcher reports it.
#[derive(Debug)]
pub struct ChildExit {
    /// Who exited.
    pub role: Role,
    /// Which life of that role (1 = first start, 2 = first restart …).
    pub life: u32,
    /// How it ended (an error if it could not be waited for).
    pub status: Result<ExitStatus, String>,
    /// Whether the launcher had a hand in it.
    pub ending: Ending,
}

/// Whether a child's life ended by the launcher's hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ending {
    /// On its own, or by someone else's hand.
    Unasked,
    /// On its own, after the launcher had commanded its end (an agent told to kill itself,
    /// the step such an agent was in): whatever its status, an end the launcher asked for.
    Commanded,
    /// By the launcher's SIGKILL (of the fault schedule or of the clean-up): how long after the
    /// request the signal went out, and how long after it the child had been reaped.
    Killed {
        signalled_after: Duration,
        reaped_after: Duration,
    },
}

impl ChildExit {
    /// Whether the launcher asked for this exit (it killed the child).
    pub fn expected(&self) -> bool {
        matches!(self.ending, Ending::Killed { .. } | Ending::Commanded)
    }

    /// The exit status as text ("exit code 1", "signal 9" …).
    pub fn status_text(&self) -> String {
        match &self.status {
            Ok(status) => describe(*status),
            Err(e) => format!("unknown status: {e}"),
        }
    }

    /// The signal that killed it, if one did.
    pub fn signal(&self) -> Option<i32> {
        #[cfg(unix)]
        {
            use std::os::unix::process::ExitStatusExt;
            self.status.as_ref().ok().and_then(|s| s.signal())
        }
        #[cfg(not(unix))]
        {
            None
        }
    }

    /// Whether it ended with exit code 0.
    pub fn success(&self) -> bool {
        matches!(&self.status, Ok(s) if s.success())
    }
}

/// Whether process `pid` exists and is not a zombie, from `/proc/<pid>/stat` (true where
/// there is no `/proc` to ask).
fn process_exists(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state follows the command name, which is in parentheses.
        Ok(stat) => !stat
            .rsplit(')')
            .next()
            .is_some_and(|rest| matches!(rest.trim_start().chars().next(), Some('Z' | 'X'))),
        Err(_) => !Path::new("/proc/self/stat").exists(),
    }
}

/// Sends SIGTERM to `pid`; whether it went out.
fn terminate(pid: Option<u32>) -> bool {
    use rustix::process::{Pid, Signal, kill_process};
    pid.and_then(|p| Pid::from_raw(i32::try_from(p).ok()?))
        .is_some_and(|pid| kill_process(pid, Signal::TERM).is_ok())
}

fn describe(status: ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(signal) = status.signal() {
            return format!("killed by signal {signal}");
        }
    }
    match status.code() {
        Some(code) => format!("exit code {code}"),
        None => "no exit code".to_owned(),
    }
}

struct Entry {
    role: Role,
    life: u32,
    name: String,
    pid: Option<u32>,
    log: PathBuf,
    /// The write end of the child's stdin: dropping it tells a `--exit-with-parent` child to go.
    stdin: Option<ChildStdin>,
    /// Sending the request's instant (or dropping it) asks the watcher to SIGKILL the child.
    kill: Option<oneshot::Sender<Instant>>,
    running: bool,
    /// The launcher commanded this life's end ([`Children::expect_end`]).
    end_commanded: bool,
}

impl Entry {
    /// Asks the child's watcher to SIGKILL it (once; later requests do nothing).
    fn request_kill(&mut self) {
        if let Some(kill) = self.kill.take() {
            let _ = kill.send(Instant::now());
        }
    }
}

/// Every child of a launch. Kills the ones still running when dropped.
pub struct Children {
    program: PathBuf,
    logs: FolderDir,
    entries: Vec<Entry>,
    exits_tx: mpsc::UnboundedSender<ChildExit>,
    exits_rx: mpsc::UnboundedReceiver<ChildExit>,
    pid_file: PidFileWriter,
}

/// Replaces `<logs>/pids.json` on a thread of its own, atomically (a temporary file created
/// exclusively, renamed over it: [`FolderDir::replace`]) and in order, the newest text last. Not on the launcher's loop: replacing a file
/// frees the old one's blocks, which on a filesystem mounted with `discard` waits for the disk
/// (ext4 here: about a millisecond, over 100 ms on a loaded host), at every spawn.
struct PidFileWriter {
    texts: Option<std::sync::mpsc::Sender<String>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl PidFileWriter {
    fn start(logs: FolderDir) -> std::io::Result<Self> {
        let (texts, received) = std::sync::mpsc::channel::<String>();
        let thread = std::thread::Builder::new()
            .name("pid-file".into())
            .spawn(move || {
                while let Ok(mut text) = received.recv() {
                    // Only the newest list matters.
                    while let Ok(newer) = received.try_recv() {
                        text = newer;
                    }
                    if let Err(e) = logs.replace(PID_FILE, text.as_bytes()) {
                        tracing::warn!("{e}");
                    }
                }
            })?;
        Ok(Self {
            texts: Some(texts),
            thread: Some(thread),
        })
    }

    fn replace(&self, text: String) {
        if let Some(texts) = &self.texts {
            let _ = texts.send(text);
        }
    }
}

impl Drop for PidFileWriter {
    /// Waits until the newest text is written.
    fn drop(&mut self) {
        self.texts = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The file that lists the launcher's and every child's PID.
const PID_FILE: &str = "pids.json";

#[derive(Serialize)]
struct PidFile<'a> {
    launcher: u32,
    children: Vec<PidEntry<'a>>,
}

#[derive(Serialize)]
struct PidEntry<'a> {
    name: &'a str,
    pid: Option<u32>,
}

impl Children {
    /// No children yet; they will run `program` and log into `logs`.
    pub fn new(program: &Path, logs: FolderDir) -> Result<Self, LaunchError> {
        let (exits_tx, exits_rx) = mpsc::unbounded_channel();
        let pid_file = PidFileWriter::start(logs.clone()).map_err(|source| LaunchError::Io {
            action: "start the writer of",
            path: logs.join(PID_FILE),
            source,
        })?;
        Ok(Self {
            program: program.to_path_buf(),
            logs,
            entries: Vec::new(),
            exits_tx,
            exits_rx,
            pid_file,
        })
    }

    /// The program the children run (the `flotilla` executable).
    pub fn program(&self) -> &Path {
        &self.program
    }

    /// The log folder.
    pub fn log_dir(&self) -> &Path {
        self.logs.path()
    }

    /// The log folder's handle (resume files go there too).
    pub fn logs(&self) -> &FolderDir {
        &self.logs
    }

    /// The log file of `role`'s current (latest) life.
    pub fn log_of(&self, role: Role) -> PathBuf {
        self.entries
            .iter()
            .rev()
            .find(|e| e.role == role)
            .map_or_else(
                || self.logs.join(&format!("{}.log", role.name())),
                |e| e.log.clone(),
            )
    }

    /// The name with life of `role`'s current life (`agent-3`, `agent-3-life-2`).
    fn life_name(role: Role, life: u32) -> String {
        if life == 1 {
            role.name()
        } else {
            format!("{}-life-{life}", role.name())
        }
    }

    /// Starts `program args…` as `role`; its output goes to `<logs>/<name>.log`. Returns its
    /// PID. Its environment has [`CHILD_ENVIRONMENT`] where the launcher's own does not set
    /// those keys: Zenoh on one worker thread, no backtraces in library errors.
    pub fn spawn(&mut self, role: Role, args: &[String]) -> Result<u32, LaunchError> {
        self.spawn_wrapped(role, &[], args)
    }

    /// [`Children::spawn`] through `wrapper`, a command that runs the program it is given
    /// (`ip netns exec NS`, which enters a namespace and then executes it: the same PID).
    pub fn spawn_wrapped(
        &mut self,
        role: Role,
        wrapper: &[String],
        args: &[String],
    ) -> Result<u32, LaunchError> {
        let mut command = match wrapper.split_first() {
            Some((wrapper, wrapper_args)) => {
                let mut command = Command::new(wrapper);
                command.args(wrapper_args).arg(&self.program);
                command
            }
            None => Command::new(&self.program),
        };
        command.args(args);
        let shown = format!(
            "{}{} {}",
            wrapper.iter().map(|w| format!("{w} ")).collect::<String>(),
            self.program.display(),
            args.join(" ")
        );
        self.start(role, command, &shown, Stop::Kill)
    }

    /// Starts a Slurm step as `role`: `srun_args` (`srun …`, the program among them), with
    /// `env` added; ended by [`Stop::Terminate`].
    pub fn spawn_step(
        &mut self,
        role: Role,
        srun_args: &[String],
        env: &[(String, String)],
    ) -> Result<u32, LaunchError> {
        let Some((srun, args)) = srun_args.split_first() else {
            return Err(LaunchError::Spawn {
                name: role.name(),
                program: PathBuf::from("srun"),
                source: std::io::Error::other("an empty command line"),
            });
        };
        let mut command = Command::new(srun);
        command.args(args);
        for (key, value) in env {
            command.env(key, value);
        }
        let shown = format!(
            "{}{}",
            env.iter()
                .map(|(k, v)| format!("{k}={v} "))
                .collect::<String>(),
            srun_args.join(" ")
        );
        self.start(role, command, &shown, Stop::Terminate)
    }

    /// Starts `command` as `role` (the log, the pipes, the watcher: the module doc).
    fn start(
        &mut self,
        role: Role,
        mut command: Command,
        shown: &str,
        stop: Stop,
    ) -> Result<u32, LaunchError> {
        let life = self.entries.iter().filter(|e| e.role == role).count() as u32 + 1;
        let name = Self::life_name(role, life);
        let log_name = format!("{name}.log");
        let log = self.logs.join(&log_name);
        let stdout = self.logs.create(&log_name, Access::Shared)?;
        let stderr = stdout.try_clone().map_err(|source| LaunchError::Io {
            action: "open the log file",
            path: log.clone(),
            source,
        })?;
        command
            .stdin(Stdio::piped())
            .stdout(stdout)
            .stderr(stderr)
            .kill_on_drop(true);
        for (key, value) in CHILD_ENVIRONMENT {
            // A router forwards from link to link: on one worker, a forward waiting for room
            // in a full queue would block the task that empties it. Zenoh's own runtimes.
            let forwards = role == Role::Routers && key == "ZENOH_RUNTIME";
            if std::env::var_os(key).is_none() && !forwards {
                command.env(key, value);
            }
        }
        #[cfg(unix)]
        command.process_group(0);
        let mut child = command.spawn().map_err(|source| LaunchError::Spawn {
            name: name.clone(),
            program: PathBuf::from(command.as_std().get_program()),
            source,
        })?;
        let pid = child.id();
        let stdin = child.stdin.take();
        let (kill_tx, kill_rx) = oneshot::channel::<Instant>();
        let exits = self.exits_tx.clone();
        let watched = name.clone();
        tokio::spawn(async move {
            let (status, ending) = tokio::select! {
                status = child.wait() => (status, Ending::Unasked),
                // A kill request, or the launcher dropping its handle: SIGKILL (a step: SIGTERM
                // first), then reap.
                requested = kill_rx => {
                    let requested = requested.unwrap_or_else(|_| Instant::now());
                    let terminated = stop == Stop::Terminate && terminate(pid);
                    let status = match terminated {
                        true => match tokio::time::timeout(STEP_STOP_GRACE, child.wait()).await {
                            Ok(status) => Some(status),
                            Err(_) => {
                                tracing::warn!("{watched} still runs {} s after its SIGTERM: SIGKILL", STEP_STOP_GRACE.as_secs());
                                None
                            }
                        },
                        false => None,
                    };
                    let signalled_after = requested.elapsed();
                    let status = match status {
                        Some(status) => status,
                        None => {
                            if let Err(e) = child.start_kill() {
                                tracing::debug!("SIGKILL of a child that already ended: {e}");
                            }
                            match tokio::time::timeout(LINGER_REPORTED_AFTER, child.wait()).await {
                                Ok(status) => status,
                                Err(_) => {
                                    if let Some(pid) = pid {
                                        tracing::warn!(
                                            "{watched} still runs {} ms after its SIGKILL; its threads (tid, name, state, kernel wait):\n{}",
                                            LINGER_REPORTED_AFTER.as_millis(),
                                            crate::lingering::threads_of(pid)
                                        );
                                    }
                                    child.wait().await
                                }
                            }
                        }
                    };
                    let ending = Ending::Killed {
                        signalled_after,
                        reaped_after: requested.elapsed(),
                    };
                    (status, ending)
                }
            };
            let _ = exits.send(ChildExit {
                role,
                life,
                status: status.map_err(|e| e.to_string()),
                ending,
            });
        });
        tracing::info!("started {name} (pid {pid:?}): {shown}");
        self.entries.push(Entry {
            role,
            life,
            name,
            pid,
            log,
            stdin,
            kill: Some(kill_tx),
            running: true,
            end_commanded: false,
        });
        self.write_pid_file()?;
        pid.ok_or_else(|| LaunchError::Spawn {
            name: Self::life_name(role, life),
            program: self.program.clone(),
            source: std::io::Error::other("the child ended before its PID could be read"),
        })
    }

    /// Closes the stdin pipe of `role`'s running life (a `--exit-with-parent` child then ends
    /// by itself).
    pub fn close_stdin(&mut self, role: Role) {
        for entry in self
            .entries
            .iter_mut()
            .filter(|e| e.role == role && e.running)
        {
            entry.stdin = None;
        }
    }

    /// Notes that the launcher commanded the end of `role`'s running life (an agent told to
    /// kill itself, or the step it runs in): its exit, whatever its status, is then expected.
    pub fn expect_end(&mut self, role: Role) {
        for entry in self
            .entries
            .iter_mut()
            .filter(|e| e.role == role && e.running)
        {
            entry.end_commanded = true;
        }
    }

    /// Has `<logs>/pids.json` rewritten with every child so far ([`PidFileWriter`]).
    fn write_pid_file(&self) -> Result<(), LaunchError> {
        let file = PidFile {
            launcher: std::process::id(),
            children: self
                .entries
                .iter()
                .map(|e| PidEntry {
                    name: &e.name,
                    pid: e.pid,
                })
                .collect(),
        };
        let text = serde_json::to_string_pretty(&file).map_err(|e| LaunchError::Serialise {
            what: "pids.json",
            reason: e.to_string(),
        })?;
        self.pid_file.replace(text + "\n");
        Ok(())
    }

    /// The number of `role`'s latest life (0 if it never started).
    pub fn current_life(&self, role: Role) -> u32 {
        self.entries
            .iter()
            .filter(|e| e.role == role)
            .map(|e| e.life)
            .max()
            .unwrap_or(0)
    }

    /// Whether `role`'s current life is running (started and not yet reported exited).
    pub fn is_running(&self, role: Role) -> bool {
        self.entries.iter().any(|e| e.role == role && e.running)
    }

    /// Whether `role`'s current life still runs as far as the kernel tells: its exit not
    /// reported yet, and its process neither gone nor a zombie. A process that died has closed
    /// its links before its exit is reaped; a frozen one (SIGSTOP) still runs.
    pub fn process_runs(&self, role: Role) -> bool {
        self.entries
            .iter()
            .rev()
            .find(|e| e.role == role)
            .is_some_and(|e| e.running && e.pid.is_none_or(process_exists))
    }

    /// Names of the children still running.
    pub fn running(&self) -> Vec<String> {
        self.entries
            .iter()
            .filter(|e| e.running)
            .map(|e| e.name.clone())
            .collect()
    }

    /// Asks for SIGKILL of `role`'s running life; its exit arrives through
    /// [`Children::next_exit`] marked `expected`.
    pub fn kill(&mut self, role: Role) {
        for entry in self
            .entries
            .iter_mut()
            .filter(|e| e.role == role && e.running)
        {
            entry.request_kill();
        }
    }

    /// Stops `role`'s running life (SIGSTOP) and continues it (SIGCONT) `stretch` later, from
    /// a thread of its own: a frozen client can hold up the router that the launcher's tasks
    /// wait on (congestion control *block*), so the thaw must not wait for them. The process is
    /// held by a pidfd, so the SIGCONT reaches it or nobody (never a recycled PID). `false`
    /// if it does not run.
    pub fn freeze(&self, role: Role, stretch: std::time::Duration) -> bool {
        use rustix::process::{PidfdFlags, Signal, pidfd_open, pidfd_send_signal};
        let Some(pid) = self
            .entries
            .iter()
            .rev()
            .find(|e| e.role == role && e.running)
            .and_then(|e| e.pid)
            .and_then(|pid| rustix::process::Pid::from_raw(i32::try_from(pid).ok()?))
        else {
            return false;
        };
        let name = role.name();
        let stopped = pidfd_open(pid, PidfdFlags::empty()).and_then(|pidfd| {
            pidfd_send_signal(&pidfd, Signal::STOP)?;
            Ok(pidfd)
        });
        let pidfd = match stopped {
            Ok(pidfd) => pidfd,
            Err(e) => {
                tracing::warn!("cannot freeze {name}: {e}");
                return false;
            }
        };
        let thawed = name.clone();
        let thaw = std::thread::Builder::new()
            .name(format!("thaw-{name}"))
            .spawn(move || {
                std::thread::sleep(stretch);
                if let Err(e) = pidfd_send_signal(&pidfd, Signal::CONT) {
                    tracing::warn!("cannot thaw {thawed} (SIGCONT): {e}");
                }
            });
        if let Err(e) = thaw {
            tracing::warn!("cannot start the thaw of {name}, continuing it now: {e}");
            // The pidfd went with the closure that could not run: signal by PID, still running.
            let _ = rustix::process::kill_process(pid, Signal::CONT);
        }
        true
    }

    /// The next child exit. Also closes the child's stdin pipe. Cancel-safe.
    pub async fn next_exit(&mut self) -> ChildExit {
        // The channel cannot close: `self` holds a sender.
        let mut exit = match self.exits_rx.recv().await {
            Some(exit) => exit,
            None => std::future::pending().await,
        };
        self.note_exit(&mut exit);
        exit
    }

    fn note_exit(&mut self, exit: &mut ChildExit) {
        if let Some(entry) = self
            .entries
            .iter_mut()
            .find(|e| e.role == exit.role && e.life == exit.life)
        {
            if entry.end_commanded && exit.ending == Ending::Unasked {
                exit.ending = Ending::Commanded;
            }
            entry.running = false;
            entry.stdin = None;
            entry.kill = None;
            let how = match exit.ending {
                Ending::Unasked => exit.status_text(),
                Ending::Commanded => format!("{}, as commanded", exit.status_text()),
                Ending::Killed {
                    signalled_after,
                    reaped_after,
                } => format!(
                    "{}; the signal went out {:.2} ms after the request, the child was reaped after {:.2} ms",
                    exit.status_text(),
                    signalled_after.as_secs_f64() * 1e3,
                    reaped_after.as_secs_f64() * 1e3
                ),
            };
            if exit.expected() || exit.success() {
                tracing::info!("{} ended ({how})", entry.name);
            } else {
                tracing::warn!("{} ended ({how}); see {}", entry.name, entry.log.display());
            }
        }
    }

    /// Waits until every child has exited by itself, at most `timeout`; returns the exits
    /// seen, and the names of those still running at the deadline.
    pub async fn wait_all(&mut self, timeout: Duration) -> (Vec<ChildExit>, Vec<String>) {
        self.wait_all_but(None, timeout).await
    }

    /// [`Children::wait_all`], but for `but` (which may still run at the end).
    pub async fn wait_all_but(
        &mut self,
        but: Option<Role>,
        timeout: Duration,
    ) -> (Vec<ChildExit>, Vec<String>) {
        let deadline = tokio::time::Instant::now() + timeout;
        let mut exits = Vec::new();
        while self
            .entries
            .iter()
            .any(|e| e.running && Some(e.role) != but)
        {
            match tokio::time::timeout_at(deadline, self.next_exit()).await {
                Ok(exit) => exits.push(exit),
                Err(_) => break,
            }
        }
        let left = self
            .entries
            .iter()
            .filter(|e| e.running && Some(e.role) != but)
            .map(|e| e.name.clone())
            .collect();
        (exits, left)
    }

    /// SIGKILLs every child still running and reaps them (waiting at most `timeout`).
    pub async fn kill_all(&mut self, timeout: Duration) {
        for entry in self.entries.iter_mut().filter(|e| e.running) {
            entry.request_kill();
        }
        let (_, left) = self.wait_all(timeout).await;
        if !left.is_empty() {
            tracing::warn!("{left:?} could not be reaped within {timeout:?}");
        }
    }
}

impl Drop for Children {
    fn drop(&mut self) {
        // Dropping the kill senders makes every watcher SIGKILL its child; `kill_on_drop`
        // covers watchers that never get to run (runtime shutting down).
        for entry in &mut self.entries {
            entry.kill = None;
            entry.stdin = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder for the children's logs, removed at the end of the test, and its handle.
    fn temp_dir(name: &str) -> (tempfile::TempDir, FolderDir) {
        let temp = tempfile::Builder::new()
            .prefix(&format!("flotilla-launch-children-{name}-"))
            .tempdir()
            .expect("temp dir");
        let run = record::RunFolder::create(&temp.path().join("run")).expect("run folder");
        let logs = run.dir().folder("logs", Access::Shared).expect("logs");
        (temp, logs)
    }

    fn alive(pid: u32) -> bool {
        // A reaped process has no /proc entry; a zombie counts as gone.
        process_exists(pid)
    }

    const GUARD: Duration = Duration::from_secs(20);

    #[tokio::test(flavor = "multi_thread")]
    async fn output_goes_to_the_log_and_the_exit_is_reported() {
        let (_temp, logs) = temp_dir("log");
        let dir = logs.path().to_path_buf();
        let mut children = Children::new(Path::new("/bin/sh"), logs).expect("children");
        children
            .spawn(
                Role::Agent(AgentId::from_index(0)),
                &["-c".into(), "echo hello; echo oops >&2; exit 3".into()],
            )
            .expect("spawn");
        let exit = tokio::time::timeout(GUARD, children.next_exit())
            .await
            .expect("exit");
        assert_eq!(exit.role, Role::Agent(AgentId::from_index(0)));
        assert_eq!(exit.ending, Ending::Unasked);
        assert_eq!(exit.status_text(), "exit code 3");
        let log = std::fs::read_to_string(dir.join("agent-1.log")).expect("log");
        assert!(log.contains("hello") && log.contains("oops"), "{log}");
        assert!(!children.is_running(Role::Agent(AgentId::from_index(0))));
        // Dropped, the children have their pid file written.
        drop(children);
        let pids: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("pids.json")).expect("pids"))
                .expect("json");
        assert_eq!(pids["children"][0]["name"], "agent-1");
        assert_eq!(pids["launcher"], std::process::id());
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn kill_is_expected_and_lives_get_their_own_logs() {
        let (_temp, logs) = temp_dir("kill");
        let dir = logs.path().to_path_buf();
        let mut children = Children::new(Path::new("/bin/sh"), logs).expect("children");
        let first = children
            .spawn(Role::Supervisor, &["-c".into(), "sleep 60".into()])
            .expect("spawn");
        assert!(alive(first));
        children.kill(Role::Supervisor);
        let exit = tokio::time::timeout(GUARD, children.next_exit())
            .await
            .expect("exit");
        assert!(exit.expected());
        let Ending::Killed {
            signalled_after,
            reaped_after,
        } = exit.ending
        else {
            panic!("killed by the launcher: {exit:?}");
        };
        assert!(signalled_after <= reaped_after, "{exit:?}");
        assert_eq!(exit.status_text(), "killed by signal 9");
        assert!(!alive(first));
        children
            .spawn(Role::Supervisor, &["-c".into(), "exit 0".into()])
            .expect("respawn");
        assert!(dir.join("supervisor-life-2.log").exists());
        let (exits, left) = children.wait_all(GUARD).await;
        assert!(left.is_empty());
        assert_eq!(exits.len(), 1);
        assert_eq!(exits[0].life, 2);
        assert!(exits[0].success());
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_frozen_child_still_runs_a_dead_one_does_not() {
        let (_temp, logs) = temp_dir("frozen");
        let mut children = Children::new(Path::new("/bin/sh"), logs).expect("children");
        let role = Role::Agent(AgentId::from_index(0));
        let pid = children
            .spawn(role, &["-c".into(), "exec sleep 60".into()])
            .expect("spawn");
        let stop = std::process::Command::new("kill")
            .args(["-STOP", &pid.to_string()])
            .status()
            .expect("kill -STOP");
        assert!(stop.success());
        assert!(children.process_runs(role), "a stopped process still runs");
        children.kill(role);
        let exit = tokio::time::timeout(GUARD, children.next_exit())
            .await
            .expect("exit");
        assert!(exit.expected());
        assert!(!children.process_runs(role));
        assert!(!children.process_runs(Role::Supervisor), "never started");
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn closing_stdin_and_dropping_kill_every_child() {
        let (_temp, logs) = temp_dir("drop");
        let mut children = Children::new(Path::new("/bin/sh"), logs).expect("children");
        // `cat` ends at end-of-file on stdin: what `--exit-with-parent` does.
        let reader = children
            .spawn(
                Role::Agent(AgentId::from_index(0)),
                &["-c".into(), "cat >/dev/null".into()],
            )
            .expect("spawn");
        let sleeper = children
            .spawn(
                Role::Agent(AgentId::from_index(1)),
                &["-c".into(), "exec sleep 60".into()],
            )
            .expect("spawn");
        assert!(alive(reader) && alive(sleeper));
        children.kill_all(GUARD).await;
        assert!(!alive(reader) && !alive(sleeper));
        assert!(children.running().is_empty());

        let orphan = children
            .spawn(
                Role::Agent(AgentId::from_index(2)),
                &["-c".into(), "exec sleep 60".into()],
            )
            .expect("spawn");
        drop(children);
        let deadline = std::time::Instant::now() + GUARD;
        while alive(orphan) && std::time::Instant::now() < deadline {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        assert!(!alive(orphan), "dropping Children must kill its children");
    }
}
