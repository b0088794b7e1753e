//! Laws in Python (`[python]`, docs/EXTENDING.md): the host that `flotilla-python` installs
//! ([`install`]), which imports the law's module into an interpreter embedded with PyO3 and
//! gives every agent of the process its own object of the class behind `control::law::Law`.
//!
//! - `interpreter`: started once per process on first use, as the installation PyO3 was built
//!   against (the build's rpath loads that library), with an active virtual environment's
//!   packages; the law's module imported once;
//! - `agent`: one object per agent, each call's result checked;
//! - `objects`: the `step` and `heard` the law is given;
//! - `failure`: an exception said as file, line and message, its traceback for the log.
//!
//! The pure side — the section, its columns, its report — is `laws::python`.

mod agent;
mod failure;
mod interpreter;
mod objects;

use control::law::Law;
use laws::LawError;
use laws::python::{PythonClass, PythonHost};
use pyo3::Python;
use wire::AgentId;

pub use agent::PythonAgent;
pub use failure::Failure;
pub use interpreter::BUILT_WITH;

/// The Python host (module doc).
#[derive(Debug, Clone, Copy, Default)]
pub struct Host;

/// Installs [`Host`] as this process's Python host; `false` if one was installed already.
pub fn install() -> bool {
    static HOST: Host = Host;
    laws::python::install_host(&HOST)
}

/// `f` with the interpreter attached, started first if need be.
fn attached<T>(f: impl for<'py> FnOnce(Python<'py>) -> Result<T, String>) -> Result<T, LawError> {
    interpreter::start().map_err(LawError::Python)?;
    Python::attach(f).map_err(LawError::Python)
}

/// What failed while loading the class, said of the scenario's section.
fn not_loaded(law: &PythonClass, failure: &Failure) -> String {
    if let Some(traceback) = &failure.traceback {
        tracing::error!("loading {}:\n{traceback}", law.module_path().display());
    }
    format!(
        "[python] class {} of {} cannot be loaded: {failure}",
        law.class_name(),
        law.module_path().display()
    )
}

impl PythonHost for Host {
    fn check(&self, law: &PythonClass, agents: usize) -> Result<Vec<String>, LawError> {
        attached(|py| {
            let class = agent::Class::load(py, law).map_err(|f| not_loaded(law, &f))?;
            let mut columns: Option<Vec<String>> = None;
            for (agent, xi) in AgentId::all(agents).zip(law.initial()) {
                let made = PythonAgent::new(py, &class, law, agent, xi)?;
                if !class.has_snapshot() {
                    continue;
                }
                let keys = made.snapshot_keys(py)?;
                match &columns {
                    None => columns = Some(keys),
                    Some(first) if *first != keys => {
                        return Err(format!(
                            "agent {agent}'s snapshot() returned the keys {keys:?}, agent 1's {first:?}: every agent must give the same keys, in the same order"
                        ));
                    }
                    Some(_) => {}
                }
            }
            Ok(columns.unwrap_or_default())
        })
    }

    fn build(
        &self,
        law: &PythonClass,
        agent: AgentId,
        xi: &[f64],
    ) -> Result<Box<dyn Law>, LawError> {
        attached(|py| {
            let class = agent::Class::load(py, law).map_err(|f| not_loaded(law, &f))?;
            let made = PythonAgent::new(py, &class, law, agent, xi)?;
            Ok(Box::new(made) as Box<dyn Law>)
        })
    }
}
