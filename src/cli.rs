//! The command line: one subcommand per job (README.md, "Commands").

use std::path::PathBuf;

use clap::{Parser, Subcommand};

/// Flotilla: multi-vehicle cooperative control as a real distributed system.
#[derive(Debug, Parser)]
#[command(name = "flotilla", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Launch a distributed run: a Zenoh router, the supervisor and one process per agent.
    Launch(crate::commands::launch::LaunchArgs),
    /// Run the centralized reference: the same laws for all agents in one process.
    Simulate {
        /// The scenario file.
        scenario: PathBuf,
        /// The run folder (default: runs/<name>-<timestamp>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Recompute a finished run's summary.json and plots from its run.mcap alone and say
    /// whether they equal the recorded ones (exit 0 equal, 1 not, 2 not a run folder).
    Replay {
        /// The run folder.
        folder: PathBuf,
    },
    /// What theory says of the scenario's law on its graph: spanning tree, roots, ν, predicted
    /// equilibrium and rate where chapter 3 applies; otherwise that no prediction applies.
    Topology {
        /// The scenario file.
        scenario: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Check a scenario file and print the resolved scenario, defaults filled in.
    Validate {
        /// The scenario file.
        scenario: PathBuf,
    },
    /// Print the JSON Schema of a scenario file, for editors (docs/scenario.schema.json).
    Schema,
    /// One agent process, as `launch` starts it; on other hosts, the command `launch --external`
    /// prints.
    Agent {
        /// Where the process finds the scenario and the router.
        #[command(flatten)]
        process: ProcessArgs,
        /// This agent's id, 1…N.
        #[arg(long)]
        id: u32,
        /// Rejoin after a kill from this resume file (JSON: tick, xi, vehicle_state, dead,
        /// join_stamps, decision — as `launch` writes it).
        #[arg(long)]
        resume: Option<PathBuf>,
    },
    /// The supervisor process, as `launch` starts it.
    Supervisor {
        /// Where the process finds the scenario and the router.
        #[command(flatten)]
        process: ProcessArgs,
        /// Restarted after a kill: recover the run's position from the agents.
        #[arg(long)]
        recover: bool,
    },
    /// A standalone Zenoh router for runs spread over several hosts.
    Router(crate::commands::router::RouterArgs),
    /// Measure Flotilla beside a bare-Zenoh baseline on this machine: round rate, CPU, memory,
    /// bytes, kill detection, start-up (prints a table; writes bench.json and bench.png).
    Bench(crate::commands::bench::BenchArgs),
    /// One peer of the bench's bare-Zenoh baseline ring (started by `flotilla bench`).
    #[command(hide = true)]
    BenchPeer(crate::commands::bench::BenchPeerArgs),
    /// Certificates for secure multi-host runs (TLS with mutual authentication).
    Certs {
        /// What to do.
        #[command(subcommand)]
        command: crate::commands::certs::CertsCommand,
    },
}

/// What every agent and supervisor process needs.
#[derive(Debug, clap::Args)]
pub struct ProcessArgs {
    /// The (resolved) scenario file every process of the run reads.
    #[arg(long)]
    pub scenario: PathBuf,
    /// The run id, shared by every process of the run.
    #[arg(long)]
    pub run_id: String,
    /// Zenoh router endpoint(s), e.g. tcp/127.0.0.1:7447.
    #[arg(long = "router", required_unless_present = "zenoh_config")]
    pub router: Vec<String>,
    /// A Zenoh JSON5 configuration file (TLS, access control…).
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Connect over TLS with the certificates of DIR (`flotilla certs make`): ca.pem and this
    /// process's own certificate and key (agent-<i>.pem/.key, supervisor.pem/.key).
    #[arg(long, value_name = "DIR", conflicts_with = "zenoh_config")]
    pub tls_dir: Option<PathBuf>,
    /// The Zenoh link lease in seconds (default: Zenoh's 10): a partitioned process is declared
    /// lost after it. Give the router and every process of a run the same.
    #[arg(long, value_name = "SECS", value_parser = crate::connect::parse_lease)]
    pub lease: Option<std::time::Duration>,
    /// Exit when stdin closes (the launcher keeps a pipe open; its death closes it).
    #[arg(long)]
    pub exit_with_parent: bool,
}
