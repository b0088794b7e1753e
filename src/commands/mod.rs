//! One module per subcommand.

mod simulate;
mod topology;
mod validate;

use crate::cli::Command;
use crate::exit::{Failure, Outcome};

/// Runs one subcommand.
pub fn run(command: Command) -> Result<Outcome, Failure> {
    match command {
        Command::Simulate { scenario, out } => simulate::run(&scenario, out.as_deref()),
        Command::Topology { scenario, json } => topology::run(&scenario, json),
        Command::Validate { scenario } => validate::run(&scenario),
    }
}
