//! `flotilla`: the one binary. `main` only sets up logging and parses the command line; each
//! subcommand lives in `commands/` and returns an [`exit::Outcome`] or an [`exit::Failure`].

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

fn main() -> ExitCode {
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
