//! The `flotilla` command line, shared by its two executables: `flotilla` (src/main.rs) and
//! `flotilla-python` (src/bin/flotilla-python.rs), the same commands with the Python host
//! installed, which `flotilla` re-executes itself as when a scenario's law is a Python class
//! (so a process running a Rust law never maps libpython). [`main`] only sets up logging and
//! parses the command line; each subcommand lives in `commands/` and returns an
//! [`exit::Outcome`] or an [`exit::Failure`].

mod cli;
mod commands;
mod connect;
mod exit;
mod load;
mod maths;
mod out;

use std::process::ExitCode;

use clap::Parser;
use tracing_subscriber::EnvFilter;

/// Warnings and errors, unless `FLOTILLA_LOG` says otherwise. Zenoh 1.10.2's Unix-socket link
/// warns at every connection of a client (its socket has no path, which is how client sockets
/// are), so that link logs only errors; a connection that fails is reported by the session
/// that could not open.
const DEFAULT_LOG_FILTER: &str = "warn,zenoh_link_unixsock_stream=error";

/// The command line of either executable: logging set up, the subcommand run, its exit code.
pub fn main() -> ExitCode {
    let filter = EnvFilter::try_from_env("FLOTILLA_LOG")
        .unwrap_or_else(|_| EnvFilter::new(DEFAULT_LOG_FILTER));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .init();
    let cli = cli::Cli::parse();
    match commands::run(cli.command) {
        Ok(outcome) => outcome.code(),
        Err(failure) => {
            if let Some(message) = failure.message() {
                eprintln!("error: {message}");
            }
            failure.code()
        }
    }
}
