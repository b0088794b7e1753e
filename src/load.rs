//! Reading scenario files (the pure `scenario` crate never opens files).

use std::path::{Path, PathBuf};

use anyhow::Context;
use laws::Scenario;

use crate::exit::{Failure, UsageContext};

/// Reads and validates a scenario file; every failure is a usage error (exit 2) that names
/// the file, and for content errors the line and column.
pub fn scenario_file(path: &Path) -> Result<Scenario, Failure> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read scenario file {}", path.display()))
        .or_usage()?;
    Scenario::from_toml_str(&text, &path.display().to_string()).or_usage()
}

/// The default run folder: `runs/<name>-<local timestamp>`.
pub fn default_run_folder(scenario: &Scenario) -> PathBuf {
    let now = jiff::ZonedDateTime::now();
    PathBuf::from("runs").join(format!(
        "{}-{}",
        scenario.name,
        now.strftime("%Y%m%dT%H%M%S")
    ))
}
