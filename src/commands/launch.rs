//! `flotilla launch SCENARIO`: the distributed run — an embedded Zenoh router (or `--router`),
//! the supervisor and one process per agent — written to a run folder.

use std::path::PathBuf;

use anyhow::Context;
use std::sync::Arc;

use launch::external::shell_word;
use launch::{ExternalHook, ExternalPlan, LaunchOptions, ProgressMode, Security};

use super::simulate::print_summary;
use crate::args::Seconds;
use crate::connect;
use crate::exit::{Failure, Outcome, RuntimeContext};
use crate::load;
use crate::out::say;

/// The options of `flotilla launch`.
#[derive(Debug, clap::Args)]
pub struct LaunchArgs {
    /// The scenario file; without one, the built-in default: the nine-spacecraft formation of
    /// Sec. 4.2.4 (`scenarios/spacecraft-nine.toml`).
    pub scenario: Option<PathBuf>,
    /// The run folder (default: runs/<name>-<timestamp>): a new folder, or an empty one of
    /// yours that group and others cannot write to.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Use this Zenoh router (repeatable) instead of the embedded one, e.g. one started with
    /// `flotilla router` or `zenohd` on another host.
    #[arg(long = "router", value_name = "ENDPOINT")]
    pub router: Vec<String>,
    /// A Zenoh JSON5 configuration file for every process's client session (TLS, access
    /// control …); its connect/endpoints are replaced by the router's.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// How to show progress.
    #[arg(long, value_enum, default_value_t = ProgressArg::Auto)]
    pub progress: ProgressArg,
    /// Where the embedded router listens (repeatable), e.g. tcp/192.168.1.10:0 for agents on
    /// other hosts (port 0: a free one). Default: a Unix socket in the run folder's `zenoh/`,
    /// which only you may enter (TLS on a free port of 127.0.0.1 in a secure run).
    #[arg(long = "listen", value_name = "ENDPOINT", conflicts_with = "router")]
    pub listen: Vec<String>,
    /// Agents started elsewhere, e.g. 4-6 or 4,5,6: the launcher prints the `flotilla agent`
    /// command for each and waits for them (kills and freezes of them are commands they obey;
    /// restarts and partitions of them are refused).
    #[arg(long, value_name = "IDS", value_parser = parse_agent_list)]
    pub external: Option<AgentList>,
    /// How long to wait for the external agents, in seconds (0.1 s to a day).
    #[arg(long, value_name = "SECS", value_parser = Seconds::parse,
          default_value_t = Seconds::clamped(launch::DEFAULT_EXTERNAL_TIMEOUT))]
    pub external_timeout: Seconds,
    /// TLS with mutual authentication and per-process access control: a throwaway certificate
    /// authority for this run (in <run>/tls), the embedded router on TLS only.
    #[arg(long, conflicts_with_all = ["tls_dir", "zenoh_config", "router"])]
    pub secure: bool,
    /// TLS with the certificates of DIR (`flotilla certs make`), for a secure `--router`
    /// started with the same folder (`flotilla router --tls-dir`), or the embedded router.
    #[arg(long, value_name = "DIR", conflicts_with = "zenoh_config")]
    pub tls_dir: Option<PathBuf>,
    /// The Zenoh link lease of every process in seconds (default: Zenoh's 10): how long an
    /// unreachable agent takes to be declared lost. Under about 3 s busy hosts risk false
    /// losses; at most a day.
    #[arg(long, value_name = "SECS", value_parser = Seconds::parse)]
    pub lease: Option<Seconds>,
    /// The run id (default: `<name>-<UTC timestamp>-<4 hex digits>`): the key prefix every
    /// process of the run uses (docs/PROTOCOL.md §2).
    #[arg(long, value_name = "ID", value_parser = parse_run_id)]
    pub run_id: Option<wire::keys::RunId>,
    /// Serve the run live over the Foxglove WebSocket protocol on ADDR (default
    /// 127.0.0.1:8765; port 0: a free one): open it in Foxglove or Lichtblick with
    /// docs/foxglove-layout.json.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = launch::live::DEFAULT_LIVE_ADDR)]
    pub live: Option<std::net::SocketAddr>,
    /// Every agent in a network namespace of its own, joined to the router by a veth pair, so
    /// that `partition` faults cut its link (root and iproute2's `ip`; docs/PROTOCOL.md §9.13).
    #[arg(long, conflicts_with_all = ["router", "listen", "external"])]
    pub netns: bool,
    /// Run inside a Slurm allocation (an sbatch script, which `flotilla slurm-script` writes,
    /// or salloc): the launcher's router on the first node, a router per node and the agents
    /// started by srun; the run folder must be on a filesystem every node shares.
    #[arg(long, conflicts_with_all = ["router", "external", "netns", "secure", "tls_dir"])]
    pub slurm: bool,
    /// With --slurm: this many agents on each node, in order (default: the agents over the
    /// allocation's nodes, as evenly as blocks allow).
    #[arg(long, value_name = "M", requires = "slurm", value_parser = crate::args::agent_count)]
    pub agents_per_node: Option<u32>,
}

fn parse_run_id(text: &str) -> Result<wire::keys::RunId, String> {
    wire::keys::RunId::new(text).map_err(|e| e.to_string())
}

/// The agents of `--external`.
#[derive(Debug, Clone)]
pub struct AgentList(pub Vec<wire::AgentId>);

fn parse_agent_list(text: &str) -> Result<AgentList, String> {
    launch::parse_agent_ids(text).map(AgentList)
}

/// How the built-in default scenario is named in messages.
const DEFAULT_SCENARIO_NAME: &str = "built-in scenarios/spacecraft-nine.toml";

/// The built-in default scenario: the nine-spacecraft formation, compiled into the binary.
const DEFAULT_SCENARIO: &str = include_str!("../../scenarios/spacecraft-nine.toml");

fn default_scenario() -> Result<laws::Scenario, Failure> {
    laws::Scenario::from_toml_str(DEFAULT_SCENARIO, DEFAULT_SCENARIO_NAME)
        .context("the built-in default scenario is invalid")
        .or_runtime()
}

/// `--progress`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressArg {
    /// A bar on a terminal, plain lines otherwise.
    Auto,
    /// A progress bar.
    Bar,
    /// A plain line every few seconds.
    Lines,
    /// No progress output.
    None,
}

impl From<ProgressArg> for ProgressMode {
    fn from(arg: ProgressArg) -> Self {
        match arg {
            ProgressArg::Auto => ProgressMode::Auto,
            ProgressArg::Bar => ProgressMode::Bar,
            ProgressArg::Lines => ProgressMode::Lines,
            ProgressArg::None => ProgressMode::Quiet,
        }
    }
}

/// Launches the run; exit 1 if an `[expect]` check failed, 2 for bad input, 3 if the run
/// failed (every child process is stopped in every case).
pub fn run(args: &LaunchArgs) -> Result<Outcome, Failure> {
    let (path, scenario) = match &args.scenario {
        Some(path) => (path.clone(), load::scenario_to_run(path)?),
        None => (PathBuf::from(DEFAULT_SCENARIO_NAME), default_scenario()?),
    };
    let folder = args
        .out
        .clone()
        .unwrap_or_else(|| load::default_run_folder(&scenario));
    let executable = std::env::current_exe()
        .context("cannot find the path of this flotilla executable to start the children")
        .or_runtime()?;
    let mut options = LaunchOptions::new(&path, scenario, folder, executable);
    options.routers.clone_from(&args.router);
    options.zenoh_config.clone_from(&args.zenoh_config);
    options.progress = args.progress.into();
    options.listen.clone_from(&args.listen);
    options.external = args.external.clone().map(|list| list.0).unwrap_or_default();
    options.external_timeout = args.external_timeout.get();
    options.on_external = Some(ExternalHook(Arc::new(print_external_plan)));
    options.lease = args.lease.map(Seconds::get);
    options.run_id = args.run_id.clone();
    options.live = args.live;
    options.netns = args.netns;
    options.slurm = args.slurm.then(|| launch::SlurmRequest {
        agents_per_node: args.agents_per_node.map(|m| m as usize),
    });
    options.on_live = Some(launch::live::LiveHook(Arc::new(|addr| {
        let _ = say!(
            "live view: ws://{addr} (in Foxglove: Open connection → Foxglove WebSocket; layout docs/foxglove-layout.json)"
        );
    })));
    options.security = match (&args.tls_dir, args.secure) {
        (Some(dir), _) => Security::Certificates(dir.clone()),
        (None, true) => Security::Throwaway,
        (None, false) => Security::Plain,
    };
    let outcome = connect::runtime()?.block_on(launch::launch(options));
    match outcome {
        Ok(report) => {
            print_summary(&report.summary, &report.run_folder)?;
            say!("  run id: {}", report.run_id)?;
            if let (Some(secs), Some(rate)) = (report.run_seconds, report.messages_per_second()) {
                say!("  distributed run: {secs:.2} s wall, {rate:.0} state messages per second")?;
            }
            for fault in &report.summary.faults {
                if let Some(after) = fault.detected_after_s {
                    let agent = fault
                        .agent
                        .map_or(String::new(), |a| format!(" of agent {a}"));
                    say!(
                        "  {}{agent} at {:.3} s: detected by every survivor after {:.1} ms",
                        fault.kind,
                        fault.at,
                        after * 1000.0
                    )?;
                }
            }
            Ok(Outcome::from_checks(report.summary.expect.passed))
        }
        Err(error) if error.is_usage() => Err(Failure::Usage(error.into())),
        Err(error) => Err(Failure::Runtime(error.into())),
    }
}

/// Prints, for each external agent, the command to run on its host.
fn print_external_plan(plan: &ExternalPlan) {
    let ids: Vec<String> = plan.commands.iter().map(|(id, _)| id.to_string()).collect();
    // What is printed here is the only way the user learns the commands; a closed stdout
    // leaves them in the launcher's log (the run id and scenario are logged too).
    let _ = say!(
        "waiting up to {} s for the external agents {}; on each agent's host run:",
        plan.timeout.as_secs_f64(),
        ids.join(", ")
    );
    for (_, args) in &plan.commands {
        let words: Vec<String> = args.iter().map(|a| shell_word(a)).collect();
        let _ = say!("  flotilla {}", words.join(" "));
    }
    let _ = say!(
        "  (each host needs the resolved scenario {}, at that path or with --scenario changed{})",
        plan.scenario_file.display(),
        plan.tls_dir.as_ref().map_or(String::new(), |dir| format!(
            ", and from {}: ca.pem and its own agent-<i>.pem and agent-<i>.key",
            dir.display()
        ))
    );
}
