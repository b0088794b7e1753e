//! One module per subcommand.

mod agent;
pub mod bench;
pub mod certs;
pub mod launch;
mod rejoin;
mod replay;
pub mod router;
mod schema;
mod simulate;
mod supervisor;
pub mod sweep;
mod timing_report;
mod topology;
mod validate;

use crate::cli::Command;
use crate::exit::{Failure, Outcome};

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
        } => agent::run(&process, id, resume.as_deref()),
        Command::Supervisor { process, recover } => supervisor::run(&process, recover),
        Command::Launch(args) => launch::run(&args),
        Command::Router(args) => router::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::BenchPeer(args) => bench::run_peer(&args),
        Command::Certs { command } => certs::run(&command),
        Command::Sweep(args) => sweep::run(&args),
    }
}
