//! The `flotilla` command line, shared by its two executables: `flotilla` (src/main.rs) and
//! `flotilla-python` (src/bin/flotilla-python.rs), the same commands with the Python host
//! installed, which `flotilla` re-executes itself as when a scenario's law is a Python class
//! (so a process running a Rust law never maps libpython). [`main`] only sets up logging and
//! parses the command line; each subcommand lives in `commands/` and returns an
//! [`exit::Outcome`] or an [`exit::Failure`].

mod args;
mod commands;
mod connect;
mod exit;
mod load;
mod maths;
mod out;

use std::io::IsTerminal;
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
        .with_ansi(colour_logs(
            std::io::stderr().is_terminal(),
            std::env::var_os("NO_COLOR"),
        ))
        .init();
    let cli = commands::Cli::parse();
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

/// Whether log lines carry ANSI colour codes: only on a terminal, where someone reads them as
/// colours; never into a pipe or a file (a child's log, `| grep`), and never when `NO_COLOR`
/// is set to anything but the empty string (no-color.org).
fn colour_logs(stderr_is_a_terminal: bool, no_color: Option<std::ffi::OsString>) -> bool {
    stderr_is_a_terminal && no_color.is_none_or(|value| value.is_empty())
}

#[cfg(test)]
mod tests {
    use super::colour_logs;

    #[test]
    fn logs_are_coloured_only_on_a_terminal_without_no_color() {
        assert!(colour_logs(true, None));
        assert!(colour_logs(true, Some("".into())));
        assert!(!colour_logs(true, Some("1".into())));
        assert!(!colour_logs(false, None));
        assert!(!colour_logs(false, Some("".into())));
    }
}
