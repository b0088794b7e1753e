//! `flotilla validate SCENARIO`: check a file, print the resolved scenario.

use std::path::Path;

use crate::exit::{Failure, Outcome};
use crate::load;

/// Prints the resolved scenario (defaults filled in) to stdout.
pub fn run(path: &Path) -> Result<Outcome, Failure> {
    let scenario = load::scenario_to_run(path)?;
    crate::out::write(format_args!("{}", scenario.to_resolved_toml()))?;
    eprintln!(
        "{}: valid ({} agents)",
        path.display(),
        scenario.topology.agents()
    );
    Ok(Outcome::Done)
}
