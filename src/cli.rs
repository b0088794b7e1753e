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
}
