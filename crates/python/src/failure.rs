//! What went wrong in the law's Python code, said as a researcher can act on it: the file and
//! line (a syntax error's own place, else the innermost frame of the traceback in the law's
//! file) and Python's message; the whole traceback apart, for the log.

use std::fmt;
use std::path::Path;

use pyo3::prelude::*;

use crate::interpreter;

/// A failure of the law's Python code, or of loading it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    /// The Python file it points at, if any.
    pub file: Option<String>,
    /// The line in that file, if known.
    pub line: Option<u32>,
    /// Python's message (`ZeroDivisionError: division by zero`), or ours.
    pub message: String,
    /// The traceback as Python prints it, for the log.
    pub traceback: Option<String>,
}

impl Failure {
    /// A failure with no Python exception behind it.
    pub fn plain(message: impl Into<String>) -> Self {
        Self {
            file: None,
            line: None,
            message: message.into(),
            traceback: None,
        }
    }

    /// `message` about the law's file at `line`.
    pub fn at(file: &Path, line: Option<u32>, message: impl Into<String>) -> Self {
        Self {
            file: Some(file.display().to_string()),
            line,
            message: message.into(),
            traceback: None,
        }
    }

    /// The exception `error`, located in the law's file `law_file` where its traceback passes
    /// through it.
    pub fn of(py: Python<'_>, error: &PyErr, law_file: &Path) -> Self {
        let located = interpreter::helper(py).and_then(|helper| {
            // The exception with its traceback attached (a fetched error keeps it apart).
            let exc = &error.clone_ref(py).into_value(py).into_bound(py);
            let (file, line, message) = helper
                .call_method1("where", (exc, law_file))
                .and_then(|w| w.extract::<(String, Option<u32>, String)>())
                .map_err(|e| e.to_string())?;
            let traceback = helper
                .call_method1("format_traceback", (exc,))
                .and_then(|t| t.extract::<String>())
                .ok();
            Ok(Self {
                file: Some(file),
                line,
                message,
                traceback,
            })
        });
        // Without the helper, Python's own text of the exception.
        located.unwrap_or_else(|_: String| Self::at(law_file, None, error.to_string()))
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, "{file}:{line}: {}", self.message),
            (Some(file), None) => write!(f, "{file}: {}", self.message),
            (None, _) => write!(f, "{}", self.message),
        }
    }
}
