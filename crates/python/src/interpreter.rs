//! The embedded interpreter: started once per process, on first use (a process that runs a
//! Rust law never starts it), as the installation it was built against; an active virtual
//! environment's packages on its path; the law's module imported once.

use std::collections::HashMap;
use std::ffi::CString;
use std::mem::MaybeUninit;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::types::PyModule;

use crate::failure::Failure;

/// The interpreter PyO3 built against (`PYO3_PYTHON`, else `python3` on the build's PATH):
/// its `sys.executable`, as the build script found it.
pub const BUILT_WITH: &str = env!("FLOTILLA_PYTHON_EXECUTABLE");

/// The helper module's text (`host.py`) and the name its frames carry.
const HOST_CODE: &str = include_str!("host.py");
const HOST_FILE: &std::ffi::CStr = c"<flotilla host.py>";

static STARTED: OnceLock<Result<Py<PyModule>, String>> = OnceLock::new();
static MODULES: Mutex<Option<HashMap<PathBuf, Py<PyModule>>>> = Mutex::new(None);

/// The helper module (`host.py`), the interpreter started first if it is not yet.
pub fn helper(py: Python<'_>) -> Result<Bound<'_, PyModule>, String> {
    match STARTED.get() {
        Some(started) => started
            .as_ref()
            .map(|m| m.bind(py).clone())
            .map_err(Clone::clone),
        None => Err("the Python interpreter has not been started".into()),
    }
}

/// Starts the interpreter, once per process: the installation PyO3 built against (its
/// standard library and packages, whatever `python3` the PATH finds now), unbuffered output
/// (a law's prints reach the terminal or the agent's log as they happen), no signal handlers
/// of its own (Ctrl-C stays the launcher's), and the packages of the virtual environment
/// `VIRTUAL_ENV` names, if any.
pub fn start() -> Result<(), String> {
    STARTED
        .get_or_init(|| {
            initialize()?;
            Python::attach(|py| {
                let helper =
                    PyModule::from_code(py, &cstring(HOST_CODE)?, HOST_FILE, c"flotilla_host")
                        .map_err(|e| format!("cannot load Flotilla's Python helper: {e}"))?;
                if let Some(venv) = std::env::var_os("VIRTUAL_ENV").filter(|v| !v.is_empty()) {
                    let warning = helper
                        .call_method1("activate", (PathBuf::from(venv),))
                        .and_then(|w| w.extract::<Option<String>>())
                        .map_err(|e| format!("cannot use the virtual environment: {e}"))?;
                    if let Some(warning) = warning {
                        tracing::warn!("{warning}");
                    }
                }
                Ok(helper.unbind())
            })
        })
        .as_ref()
        .map(|_| ())
        .map_err(Clone::clone)
}

fn cstring(text: &str) -> Result<CString, String> {
    CString::new(text).map_err(|_| format!("{text:?} holds a NUL character"))
}

/// `Py_InitializeFromConfig` with the settings of [`start`]; the GIL released afterwards, as
/// PyO3's own start does.
fn initialize() -> Result<(), String> {
    // SAFETY: the configuration is initialised by `PyConfig_InitPythonConfig` before any field
    // is read or written, every string is set through the API, and it is cleared after use;
    // nothing else in the process starts an interpreter (this runs once, under `STARTED`).
    unsafe {
        if ffi::Py_IsInitialized() != 0 {
            return Ok(());
        }
        let mut uninit = MaybeUninit::<ffi::PyConfig>::uninit();
        let config = uninit.as_mut_ptr();
        ffi::PyConfig_InitPythonConfig(config);
        (*config).install_signal_handlers = 0;
        (*config).buffered_stdio = 0;
        let program = cstring(BUILT_WITH)?;
        let status = if Path::new(BUILT_WITH).is_file() {
            ffi::PyConfig_SetBytesString(config, &raw mut (*config).program_name, program.as_ptr())
        } else {
            // Moved or removed since the build: the library finds its own installation.
            ffi::PyStatus_Ok()
        };
        let status = if ffi::PyStatus_Exception(status) == 0 {
            ffi::Py_InitializeFromConfig(config)
        } else {
            status
        };
        ffi::PyConfig_Clear(config);
        if ffi::PyStatus_Exception(status) != 0 {
            let why = if status.err_msg.is_null() {
                "no reason given".to_owned()
            } else {
                std::ffi::CStr::from_ptr(status.err_msg)
                    .to_string_lossy()
                    .into_owned()
            };
            return Err(format!("cannot start the Python interpreter: {why}"));
        }
        ffi::PyEval_SaveThread();
    }
    Ok(())
}

/// The law's module at `path`, imported on first use and kept: the module is imported once
/// per process, however many agents it builds.
pub fn module<'py>(py: Python<'py>, path: &Path) -> Result<Bound<'py, PyModule>, Failure> {
    start().map_err(Failure::plain)?;
    if let Some(m) = lock().as_ref().and_then(|m| m.get(path)) {
        return Ok(m.bind(py).clone());
    }
    if !path.is_file() {
        return Err(Failure::plain(format!(
            "{} is not a file ([python] module names the .py file relative to the scenario file)",
            path.display()
        )));
    }
    let helper = helper(py).map_err(Failure::plain)?;
    let imported = helper
        .call_method1("import_law", (path,))
        .and_then(|m| Ok(m.cast_into::<PyModule>()?))
        .map_err(|e| Failure::of(py, &e, path))?;
    lock()
        .get_or_insert_with(HashMap::new)
        .insert(path.to_path_buf(), imported.clone().unbind());
    Ok(imported)
}

/// The module cache, never left poisoned (it holds no invariant a panic could break).
fn lock() -> std::sync::MutexGuard<'static, Option<HashMap<PathBuf, Py<PyModule>>>> {
    MODULES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}
