//! Exit codes (README.md): 0 done and every `[expect]` held; 1 an expectation failed; 2 bad
//! usage or a bad scenario; 3 an unexpected runtime failure.

use std::process::ExitCode;

/// How a command ended, when it ran to its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Done, and every `[expect]` check held.
    Done,
    /// Done, but an `[expect]` check failed.
    ExpectFailed,
}

/// A command that could not run to its end, with the exit code it earns.
#[derive(Debug)]
pub enum Failure {
    /// Bad usage or a bad scenario file: exit 2.
    Usage(anyhow::Error),
    /// Something failed at run time: exit 3.
    Runtime(anyhow::Error),
    /// Standard output was closed by its reader (`… | head`): the command stops quietly,
    /// exit 0.
    Closed,
}

impl Failure {
    /// The process exit code.
    pub fn code(&self) -> ExitCode {
        match self {
            Failure::Usage(_) => ExitCode::from(2),
            Failure::Runtime(_) => ExitCode::from(3),
            Failure::Closed => ExitCode::SUCCESS,
        }
    }

    /// The error to print, if any: its cause chain, each cause once.
    pub fn message(&self) -> Option<String> {
        match self {
            Failure::Usage(e) | Failure::Runtime(e) => Some(format!("{e:#}")),
            Failure::Closed => None,
        }
    }
}

impl Outcome {
    /// The process exit code.
    pub fn code(self) -> ExitCode {
        match self {
            Outcome::Done => ExitCode::SUCCESS,
            Outcome::ExpectFailed => ExitCode::from(1),
        }
    }

    /// `Done` if `passed`, else `ExpectFailed`.
    pub fn from_checks(passed: bool) -> Self {
        if passed {
            Outcome::Done
        } else {
            Outcome::ExpectFailed
        }
    }
}

/// Marks an error as bad usage (exit 2).
pub trait UsageContext<T> {
    /// Converts the error into [`Failure::Usage`].
    fn or_usage(self) -> Result<T, Failure>;
}

/// Marks an error as a runtime failure (exit 3).
pub trait RuntimeContext<T> {
    /// Converts the error into [`Failure::Runtime`].
    fn or_runtime(self) -> Result<T, Failure>;
}

impl<T, E: Into<anyhow::Error>> UsageContext<T> for Result<T, E> {
    fn or_usage(self) -> Result<T, Failure> {
        self.map_err(|e| Failure::Usage(e.into()))
    }
}

impl<T, E: Into<anyhow::Error>> RuntimeContext<T> for Result<T, E> {
    fn or_runtime(self) -> Result<T, Failure> {
        self.map_err(|e| Failure::Runtime(e.into()))
    }
}
