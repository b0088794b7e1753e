//! Why a launch failed.

use std::path::PathBuf;

use transport::TransportError;

/// Everything that can stop [`crate::launch`]. Whatever the error, every child process has
/// been killed and reaped by the time it is returned.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// The run folder could not be created or written.
    #[error("run folder")]
    Folder(#[from] record::RecordError),
    /// A file of the run folder could not be written or read.
    #[error("cannot {action} {path}")]
    Io {
        /// What was being done ("write", "create the folder" …).
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The resolved scenario the launcher wrote does not read back: a bug in the scenario
    /// writer, since every child parses that file.
    #[error("the resolved scenario {path} does not read back; please report this bug")]
    ResolvedScenario {
        /// The file written.
        path: PathBuf,
        /// The parse error.
        #[source]
        source: scenario::ScenarioError,
    },
    /// The resolved scenario, which every child reads, is over the size a scenario may have
    /// (it lists every edge: a complete graph of N agents has N(N − 1)).
    #[error(
        "the resolved scenario every process reads would be {bytes} bytes, more than the {} (4 MiB) a scenario may have (scenario::MAX_SCENARIO_BYTES), with every default filled in and every number written out: make the scenario smaller (fewer agents, a smaller state)",
        scenario::MAX_SCENARIO_BYTES
    )]
    ResolvedTooLarge {
        /// The resolved text's size.
        bytes: usize,
    },
    /// `--slurm` cannot run as asked: outside an allocation, a placement that does not hold
    /// the agents, or options that do not go with it.
    #[error("--slurm: {0}")]
    Slurm(String),
    /// A Slurm command the launcher runs failed.
    #[error("{command} failed: {reason}")]
    SlurmCommand {
        /// The command line.
        command: String,
        /// What it said.
        reason: String,
    },
    /// The run id could not be formed.
    #[error("cannot form a run id")]
    RunId(#[from] wire::keys::RunIdError),
    /// The scenario's agents do not run as processes (a worked example that runs in one
    /// process).
    #[error("{path}: {why}; run it with `flotilla simulate {path}`")]
    OneProcess {
        /// The scenario file given.
        path: PathBuf,
        /// Why, as the law says.
        why: String,
    },
    /// A launched run's folder could not be made from its telemetry.
    #[error("the agents' telemetry does not make the run's folder")]
    Rebuild(#[from] laws::LawError),
    /// The reference a wall-mode run is compared with could not run.
    #[error("the reference run to compare the wall-mode run with failed")]
    Reference(#[source] reference::ReferenceError),
    /// The `--zenoh-config` file is unreadable or invalid.
    #[error("--zenoh-config {path}")]
    ZenohConfig {
        /// The file given.
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: TransportError,
    },
    /// A `--router` endpoint is not valid.
    #[error("--router {endpoints:?}")]
    RouterEndpoints {
        /// The endpoints given.
        endpoints: Vec<String>,
        /// What is wrong.
        #[source]
        source: TransportError,
    },
    /// The routers given with `--router` could not be reached.
    #[error(
        "cannot connect to the router at {endpoints:?}: {source}; is it running and reachable?"
    )]
    Connect {
        /// The endpoints given.
        endpoints: Vec<String>,
        /// The cause.
        #[source]
        source: TransportError,
    },
    /// The embedded router could not be started.
    #[error("cannot start the embedded Zenoh router")]
    Router(#[source] TransportError),
    /// The embedded router of a plain run could not listen on its Unix socket. Nothing falls
    /// back to TCP: the socket's private folder is what keeps other users out.
    #[error(
        "cannot listen on the run's Unix socket {path}: {reason}; nothing else is tried (a plain run is private to you only through that socket); give --listen tcp/127.0.0.1:0 to use TCP loopback, open to every local user"
    )]
    Socket {
        /// The socket's path, or the folder that could not be made for it.
        path: PathBuf,
        /// Why not.
        reason: String,
    },
    /// The launcher's link to the router given with `--router` closed: the router stopped or
    /// its host went away, and the run cannot go on.
    #[error(
        "lost the router at {endpoints}: the launcher's link to it closed (was the router stopped?)"
    )]
    RouterLost {
        /// The router's endpoints.
        endpoints: String,
    },
    /// The launcher's own session failed (subscribing, publishing a command …).
    #[error("the launcher's Zenoh session failed")]
    Transport(#[from] TransportError),
    /// The run's processes do not fit on this machine (nothing was started).
    #[error(transparent)]
    DoesNotFit(#[from] crate::resources::DoesNotFit),
    /// The live view could not start.
    #[error(transparent)]
    Live(#[from] crate::live::LiveError),
    /// A child process could not be started.
    #[error("cannot start {name} ({program}); check that the flotilla executable exists")]
    Spawn {
        /// The child's name ("agent-3", "supervisor").
        name: String,
        /// The executable.
        program: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A child process ended when it should not have.
    #[error("{name} exited unexpectedly ({status}) while {during}{said}; see {log}")]
    ChildExited {
        /// The child's name.
        name: String,
        /// Its exit status, as text.
        status: String,
        /// What the launcher was waiting for.
        during: String,
        /// The last error its log says, after ": " (empty if none).
        said: String,
        /// Its log file.
        log: PathBuf,
    },
    /// Nothing happened for too long while waiting for something.
    #[error(
        "no progress for {secs} s while waiting for {what} ({detail}); the logs in {logs} say what each process was doing"
    )]
    Stalled {
        /// What was awaited.
        what: String,
        /// Who or what was still missing.
        detail: String,
        /// The stall timeout.
        secs: u64,
        /// The log folder.
        logs: PathBuf,
    },
    /// Children still ran long after the run ended; they were killed.
    #[error(
        "{names:?} did not exit within {secs} s after the run ended and were killed (the run folder was written); see their logs in {logs}"
    )]
    Lingered {
        /// The children that did not exit.
        names: Vec<String>,
        /// How long they were given.
        secs: u64,
        /// The log folder.
        logs: PathBuf,
    },
    /// A child ended with a failure after the run ended.
    #[error("{name} ended with {status} after the run (the run folder was written); see {log}")]
    ChildFailed {
        /// The child's name.
        name: String,
        /// Its exit status.
        status: String,
        /// Its log file.
        log: PathBuf,
    },
    /// A restart was due, but no telemetry of the agent had been recorded to resume from.
    #[error(
        "cannot restart agent {agent}: no telemetry of it was recorded before it was killed; kill it later in the run"
    )]
    NothingToResume {
        /// The agent.
        agent: wire::AgentId,
    },
    /// A file of the run folder could not be serialised.
    #[error("cannot serialise {what}: {reason}")]
    Serialise {
        /// What ("a resume file", "pids.json").
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// `--external` names agents the scenario does not have.
    #[error("--external: {detail}")]
    ExternalIds {
        /// What is wrong.
        detail: String,
    },
    /// A `[[fault]]` kills or restarts an external agent, which the launcher cannot do.
    #[error(
        "the fault at {at} s is on agent {agent}, which is external (--external): the launcher cannot start a process on another host or cut its link (a kill or a freeze it can command); remove the fault or run that agent here"
    )]
    ExternalFault {
        /// The agent.
        agent: wire::AgentId,
        /// The fault's time.
        at: f64,
    },
    /// The scenario cuts an agent's link (`kind = "partition"`), which needs the agents in
    /// network namespaces of their own.
    #[error(
        "the scenario has partition faults, which cut an agent's network link: run it with `flotilla launch --netns` (as root, with iproute2's `ip`), or remove the partitions (and partitions_per_minute of [chaos])"
    )]
    PartitionWithoutNetns,
    /// `--netns` goes with options that put processes or routers elsewhere.
    #[error("--netns: {0}")]
    NetnsOptions(String),
    /// The agents' network namespaces could not be made or changed.
    #[error(
        "--netns: {reason}; the agents' namespaces need root (CAP_NET_ADMIN, CAP_SYS_ADMIN) and iproute2's `ip`"
    )]
    Netns {
        /// What failed.
        reason: String,
    },
    /// The external agents did not all show up in time.
    #[error(
        "external agents {missing} did not connect within {secs} s (no liveliness token); start each with the command printed above, on a host that reaches the router at {endpoints}"
    )]
    ExternalMissing {
        /// Who is missing, e.g. "4, 6".
        missing: String,
        /// The timeout.
        secs: u64,
        /// The router's endpoints.
        endpoints: String,
    },
    /// The security options do not fit together.
    #[error("{0}")]
    SecurityOptions(String),
    /// The run's certificates could not be made, or the given ones are incomplete.
    #[error("certificates")]
    Certificates(#[source] transport::tls::TlsError),
    /// The signal handlers could not be installed.
    #[error("cannot install the SIGINT/SIGTERM handlers")]
    Signals(#[source] std::io::Error),
    /// The launcher received SIGINT, SIGTERM or SIGHUP; every child was stopped and the run
    /// folder written from what had arrived.
    #[error(
        "interrupted by {signal}: every child process was stopped; the run up to there is in {folder} (summary.json says \"complete\": false)"
    )]
    Interrupted {
        /// "SIGINT", "SIGTERM" or "SIGHUP".
        signal: &'static str,
        /// The run folder, written up to the last tick recorded.
        folder: PathBuf,
    },
    /// Something stopped the run before its end, and the run folder could not be written
    /// either (a full disk …); every child was stopped.
    #[error("{reason}; writing the run up to there into {folder} failed too")]
    IncompleteUnwritten {
        /// What stopped the run, with its causes.
        reason: String,
        /// The run folder.
        folder: PathBuf,
        /// Why it could not be written.
        #[source]
        source: Box<LaunchError>,
    },
    /// Something stopped the run before its end (a watchdog, the router gone, a child's
    /// crash …); every child was stopped and the run folder written from what had arrived.
    #[error(
        "{reason}; every child process was stopped and the run up to there is in {folder} (summary.json says \"complete\": false)"
    )]
    Incomplete {
        /// What stopped it, with its causes.
        reason: String,
        /// The run folder, written up to the last tick recorded.
        folder: PathBuf,
    },
}

impl LaunchError {
    /// Whether the error is the user's input (exit code 2) rather than a runtime failure
    /// (exit code 3): a `[study]` scenario, a bad `--router` endpoint or `--zenoh-config`
    /// file, or a run folder that cannot be one (docs/RUN-FOLDER.md).
    pub fn is_usage(&self) -> bool {
        if let LaunchError::Folder(e) = self {
            return e.is_usage();
        }
        matches!(
            self,
            LaunchError::OneProcess { .. }
                | LaunchError::ZenohConfig { .. }
                | LaunchError::RouterEndpoints { .. }
                | LaunchError::ExternalIds { .. }
                | LaunchError::ExternalFault { .. }
                | LaunchError::PartitionWithoutNetns
                | LaunchError::NetnsOptions(_)
                | LaunchError::Slurm(_)
                | LaunchError::SecurityOptions(_)
                | LaunchError::Certificates(transport::tls::TlsError::Missing { .. })
                | LaunchError::Live(_)
                | LaunchError::DoesNotFit(_)
                | LaunchError::ResolvedTooLarge { .. }
        )
    }
}

/// An error with its causes, on one line (each cause once): what `summary.json` gives as the
/// reason a run stopped.
pub(crate) fn error_text(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let cause_text = cause.to_string();
        if !text.contains(&cause_text) {
            text.push_str(": ");
            text.push_str(&cause_text);
        }
        source = cause.source();
    }
    text
}
