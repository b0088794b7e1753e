//! The command line, one subcommand per job (README.md, "Commands"), and one module per
//! subcommand.

mod agent;
pub mod bench;
pub mod certs;
pub mod launch;
mod rejoin;
mod replay;
pub mod router;
mod schema;
mod simulate;
mod slurm_script;
mod supervisor;
pub mod sweep;
mod timing_report;
mod topology;
mod validate;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::args::{ProcessArgs, agent_count};
use crate::exit::{Failure, Outcome};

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
    Launch(launch::LaunchArgs),
    /// Run the centralized reference: the same laws for all agents in one process.
    Simulate {
        /// The scenario file.
        scenario: PathBuf,
        /// The run folder (default: runs/<name>-<timestamp>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a grid of a scenario's keys (--set KEY=V1,V2,…, --seeds N) as run folders under
    /// DIR/runs/ and tabulate their measures: points.csv, sweep.json, plots/.
    Sweep(sweep::SweepArgs),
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
        /// This agent's id, 1…N (N at most `scenario::MAX_AGENTS`).
        #[arg(long, value_parser = agent_count, required_unless_present = "slurm_task")]
        id: Option<u32>,
        /// A task of the agents' Slurm step (`flotilla launch --slurm`): the id is
        /// SLURM_PROCID + 1.
        #[arg(long, conflicts_with = "id")]
        slurm_task: bool,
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
    Router(router::RouterArgs),
    /// Measure Flotilla beside a bare-Zenoh baseline on this machine: round rate, CPU, memory,
    /// bytes, kill detection, start-up (prints a table; writes bench.json and bench.png).
    Bench(bench::BenchArgs),
    /// One peer of the bench's bare-Zenoh baseline ring (started by `flotilla bench`).
    #[command(hide = true)]
    BenchPeer(bench::BenchPeerArgs),
    /// Print an sbatch script that runs the scenario on a Slurm cluster (`launch --slurm`):
    /// submit it with `sbatch`.
    SlurmScript(slurm_script::SlurmScriptArgs),
    /// Certificates for secure multi-host runs (TLS with mutual authentication).
    Certs {
        /// What to do.
        #[command(subcommand)]
        command: certs::CertsCommand,
    },
}

/// Runs one subcommand.
pub fn run(command: Command) -> Result<Outcome, Failure> {
    match command {
        Command::Simulate { scenario, out } => simulate::run(&scenario, out.as_deref()),
        Command::Replay { folder } => replay::run(&folder),
        Command::Topology { scenario, json } => topology::run(&scenario, json),
        Command::Validate { scenario } => validate::run(&scenario),
        Command::Schema => schema::run(),
        Command::Agent {
            process,
            id,
            resume,
            slurm_task: _,
        } => agent::run(&process, id, resume.as_deref()),
        Command::Supervisor { process, recover } => supervisor::run(&process, recover),
        Command::Launch(args) => launch::run(&args),
        Command::Router(args) => router::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::BenchPeer(args) => bench::run_peer(&args),
        Command::Certs { command } => certs::run(&command),
        Command::Sweep(args) => sweep::run(&args),
        Command::SlurmScript(args) => slurm_script::run(&args),
    }
}
