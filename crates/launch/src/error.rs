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
        "the resolved scenario every process reads would be {bytes} bytes, more than the {} (4 MiB) a scenario may have (scenario::MAX_SCENARIO_BYTES): it lists every link, so use a graph with fewer links or fewer agents",
        scenario::MAX_SCENARIO_BYTES
    )]
    ResolvedTooLarge {
        /// The resolved text's size.
        bytes: usize,
    },
    /// The run id could not be formed.
    #[error("cannot form a run id")]
    RunId(#[from] wire::keys::RunIdError),
    /// The scenario is a tracking `[study]` (a single-vehicle worked example of Sec. 5.2.4 or
    /// 5.3, with its baselines and sweeps), which has no agent processes to launch.
    #[error(
        "{path} is a single-vehicle tracking [study] (Sec. 5.2.4 or 5.3, with its baseline and sweeps), which runs in one process; run it with `flotilla simulate {path}` (of the studies, [study.satisficing] launches, one process per robot)"
    )]
    Study {
        /// The scenario file given.
        path: PathBuf,
    },
    /// A satisficing spiral with overhead-vision noise: one camera sees both robots, so it runs
    /// in one process.
    #[error(
        "{path} is a satisficing spiral with [study.satisficing.noise] (one overhead camera sees both robots), which runs in one process; run it with `flotilla simulate {path}`"
    )]
    NoisySpiral {
        /// The scenario file given.
        path: PathBuf,
    },
    /// A launched satisficing spiral's telemetry does not make the study's run.
    #[error("the robots' telemetry does not make the satisficing study's run")]
    Rebuild(#[from] reference::studies::rebuild::RebuildError),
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
    #[error("{name} exited unexpectedly ({status}) while {during}; see {log}")]
    ChildExited {
        /// The child's name.
        name: String,
        /// Its exit status, as text.
        status: String,
        /// What the launcher was waiting for.
        during: String,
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
        "the fault at {at} s is on agent {agent}, which is external (--external): the launcher cannot kill or restart a process on another host; remove the fault or run that agent here"
    )]
    ExternalFault {
        /// The agent.
        agent: wire::AgentId,
        /// The fault's time.
        at: f64,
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
    /// The launcher received SIGINT or SIGTERM; every child was stopped and the run folder
    /// written from what had arrived.
    #[error(
        "interrupted by {signal}: every child process was stopped; the run up to there is in {folder} (summary.json says \"complete\": false)"
    )]
    Interrupted {
        /// "SIGINT" or "SIGTERM".
        signal: &'static str,
        /// The run folder, written up to the last tick recorded.
        folder: PathBuf,
    },
}

impl LaunchError {
    /// Whether the error is the user's input (exit code 2) rather than a runtime failure
    /// (exit code 3): a `[study]` scenario, a bad `--router` endpoint or `--zenoh-config`
    /// file, or a run folder that already holds another run.
    pub fn is_usage(&self) -> bool {
        matches!(
            self,
            LaunchError::Study { .. }
                | LaunchError::NoisySpiral { .. }
                | LaunchError::ZenohConfig { .. }
                | LaunchError::RouterEndpoints { .. }
                | LaunchError::ExternalIds { .. }
                | LaunchError::ExternalFault { .. }
                | LaunchError::SecurityOptions(_)
                | LaunchError::Certificates(transport::tls::TlsError::Missing { .. })
                | LaunchError::Folder(record::RecordError::NotEmpty(_))
                | LaunchError::Live(_)
                | LaunchError::DoesNotFit(_)
                | LaunchError::ResolvedTooLarge { .. }
        )
    }
}
