//! `flotilla slurm-script SCENARIO --nodes K [--partition P] [--time T]`: prints a
//! ready-to-submit `sbatch` script that runs `flotilla launch SCENARIO --slurm` on K nodes
//! (`launch::slurm::BatchScript`), once the scenario is valid and its agents fit the nodes.

use std::path::PathBuf;

use anyhow::Context;

use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;

/// The options of `flotilla slurm-script`.
#[derive(Debug, clap::Args)]
pub struct SlurmScriptArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The number of nodes to ask for.
    #[arg(long, value_name = "K", value_parser = crate::args::agent_count)]
    pub nodes: u32,
    /// The partition to submit to (default: the cluster's default).
    #[arg(long, value_name = "P")]
    pub partition: Option<String>,
    /// The time limit, in Slurm's forms (MM, HH:MM:SS, D-HH …; default: the partition's).
    #[arg(long, value_name = "T")]
    pub time: Option<String>,
    /// This many agents on each node (default: as evenly as blocks allow).
    #[arg(long, value_name = "M", value_parser = crate::args::agent_count)]
    pub agents_per_node: Option<u32>,
    /// Where the job's output and run folder go (default: this folder), on a filesystem every
    /// node shares.
    #[arg(long, value_name = "DIR")]
    pub folder: Option<PathBuf>,
}

/// Prints the script.
pub fn run(args: &SlurmScriptArgs) -> Result<Outcome, Failure> {
    let scenario = load::scenario_to_run(&args.scenario)?;
    let nodes: Vec<String> = (1..=args.nodes).map(|k| format!("node-{k}")).collect();
    let agents_per_node = args.agents_per_node.map(|m| m as usize);
    launch::slurm::Placement::new(&nodes, scenario.topology.agents(), agents_per_node)
        .map_err(anyhow::Error::msg)
        .or_usage()?;
    let absolute = |path: &std::path::Path| {
        std::path::absolute(path)
            .with_context(|| format!("cannot make {} absolute", path.display()))
            .or_runtime()
    };
    let folder = match &args.folder {
        Some(folder) => absolute(folder)?,
        None => std::env::current_dir()
            .context("cannot read the current folder")
            .or_runtime()?,
    };
    let script = launch::slurm::BatchScript {
        name: scenario.name.clone(),
        nodes: args.nodes as usize,
        partition: args.partition.clone(),
        time: args.time.clone(),
        executable: std::env::current_exe()
            .context("cannot find the path of this flotilla executable")
            .or_runtime()?,
        scenario: absolute(&args.scenario)?,
        folder,
        agents_per_node,
    };
    crate::out::write(format_args!("{}", script.text()))?;
    Ok(Outcome::Done)
}
