//! `flotilla launch SCENARIO`: the distributed run — an embedded Zenoh router (or `--router`),
//! the supervisor and one process per agent — written to a run folder.

use std::path::PathBuf;

use anyhow::Context;
use launch::{LaunchOptions, ProgressMode};

use super::simulate::print_summary;
use crate::connect;
use crate::exit::{Failure, Outcome, RuntimeContext};
use crate::load;

/// The options of `flotilla launch`.
#[derive(Debug, clap::Args)]
pub struct LaunchArgs {
    /// The scenario file; without one, the built-in default: the nine-spacecraft formation of
    /// Sec. 4.2.4 (`scenarios/spacecraft-nine.toml`).
    pub scenario: Option<PathBuf>,
    /// The run folder (default: runs/<name>-<timestamp>).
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
}

/// How the built-in default scenario is named in messages.
const DEFAULT_SCENARIO_NAME: &str = "built-in scenarios/spacecraft-nine.toml";

/// The built-in default scenario: the nine-spacecraft formation, compiled into the binary.
const DEFAULT_SCENARIO: &str = include_str!("../../scenarios/spacecraft-nine.toml");

fn default_scenario() -> Result<scenario::Scenario, Failure> {
    scenario::Scenario::from_toml_str(DEFAULT_SCENARIO, DEFAULT_SCENARIO_NAME)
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
        Some(path) => (path.clone(), load::scenario_file(path)?),
        None => (PathBuf::from(DEFAULT_SCENARIO_NAME), default_scenario()?),
    };
    if scenario.formation.is_some() && scenario.run.mode == scenario::Mode::Wall {
        return Err(Failure::Usage(anyhow::anyhow!(
            "{}: vehicle formations launch in stepped mode only; set [run] mode = \"stepped\" (or run `flotilla simulate`)",
            path.display()
        )));
    }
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
    let outcome = connect::runtime()?.block_on(launch::launch(options));
    match outcome {
        Ok(report) => {
            print_summary(&report.summary, &report.run_folder);
            println!("  run id: {}", report.run_id);
            if let (Some(secs), Some(rate)) = (report.run_seconds, report.messages_per_second()) {
                println!(
                    "  distributed run: {secs:.2} s wall, {rate:.0} state messages per second"
                );
            }
            for fault in &report.summary.faults {
                if let Some(after) = fault.detected_after_s {
                    let agent = fault
                        .agent
                        .map_or(String::new(), |a| format!(" of agent {a}"));
                    println!(
                        "  {}{agent} at {} s: detected by every survivor after {:.1} ms",
                        fault.kind,
                        fault.at,
                        after * 1000.0
                    );
                }
            }
            Ok(Outcome::from_checks(report.summary.expect.passed))
        }
        Err(error) if error.is_usage() => Err(Failure::Usage(error.into())),
        Err(error) => Err(Failure::Runtime(error.into())),
    }
}
