//! The command line (BRIEF §4).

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
    /// Analyse the scenario's graph: spanning tree, roots, ν, predicted equilibrium and rate.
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
    /// One agent process, as `launch` starts it (usable by hand on other hosts).
    Agent {
        /// Where the process finds the scenario and the router.
        #[command(flatten)]
        process: ProcessArgs,
        /// This agent's id, 1…N.
        #[arg(long)]
        id: u32,
        /// Rejoin after a kill from this resume file (JSON: tick, xi, dead, join_stamps).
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
    /// Exit when stdin closes (the launcher keeps a pipe open; its death closes it).
    #[arg(long)]
    pub exit_with_parent: bool,
}
