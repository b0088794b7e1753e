//! One agent's law as a Python object behind `control::law::Law`: `update(step, heard)` with
//! the values the reception rule delivered, then `state()` read back and checked (its length,
//! every number finite) and `snapshot()`'s values in the scenario's column order. A failure
//! stops the law: it is kept, with the agent, the tick, the file, the line and Python's
//! message, for the clock to stop the agent with (`Law::failure`), and its traceback logged.

use std::path::{Path, PathBuf};

use control::consensus::sync_error;
use control::law::{Heard, Law, Snapshot, Step, pairs};
use laws::python::PythonClass;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use wire::AgentId;

use crate::failure::Failure;
use crate::{interpreter, objects};

/// The law's class, imported and checked: what every agent of this process is built from.
pub struct Class<'py> {
    class: Bound<'py, PyAny>,
    file: PathBuf,
    /// Where `state` and `snapshot` are defined, for failures that raise nothing.
    state_line: Option<u32>,
    snapshot_line: Option<u32>,
    has_snapshot: bool,
}

impl<'py> Class<'py> {
    /// Imports the module (once per process) and finds the class with its methods.
    pub fn load(py: Python<'py>, law: &PythonClass) -> Result<Self, Failure> {
        let file = law.module_path().to_path_buf();
        let module = interpreter::module(py, &file)?;
        let helper = interpreter::helper(py).map_err(Failure::plain)?;
        let found = helper
            .call_method1("find_class", (&module, law.class_name()))
            .and_then(|f| f.extract::<(Bound<'py, PyAny>, Option<u32>, Option<String>)>())
            .map_err(|e| Failure::of(py, &e, &file))?;
        let (class, line, problem) = found;
        if let Some(problem) = problem {
            return Err(Failure::at(&file, line, problem));
        }
        let line_of = |method: &str| {
            class
                .getattr(method)
                .and_then(|m| helper.call_method1("line_of", (m,)))
                .and_then(|l| l.extract::<Option<u32>>())
                .ok()
                .flatten()
        };
        let has_snapshot = helper
            .call_method1("has_snapshot", (&class,))
            .and_then(|b| b.extract::<bool>())
            .map_err(|e| Failure::of(py, &e, &file))?;
        Ok(Self {
            state_line: line_of("state"),
            snapshot_line: line_of("snapshot"),
            has_snapshot,
            class,
            file,
        })
    }

    /// Whether the class has the optional `snapshot()`.
    pub fn has_snapshot(&self) -> bool {
        self.has_snapshot
    }
}

/// What went wrong in one of the law's calls, before it is said of an agent and a moment.
type Called<T> = Result<T, Failure>;

/// One agent's Python object and what Flotilla keeps of it.
pub struct PythonAgent {
    agent: AgentId,
    file: PathBuf,
    object: Py<PyAny>,
    update: Py<PyAny>,
    state: Py<PyAny>,
    /// `snapshot`, when the scenario has columns for it.
    snapshot: Option<Py<PyAny>>,
    state_line: Option<u32>,
    snapshot_line: Option<u32>,
    columns: Vec<String>,
    xi: Vec<f64>,
    extras: Vec<f64>,
    sync_error: f64,
    failure: Option<String>,
}

impl PythonAgent {
    /// Agent `agent`'s object, `Class(agent, xi, params)`, with its first state read and
    /// checked against the scenario's `p` components; the values of `snapshot()` are read for
    /// the scenario's columns.
    pub fn new(
        py: Python<'_>,
        class: &Class<'_>,
        law: &PythonClass,
        agent: AgentId,
        xi: &[f64],
    ) -> Result<Self, String> {
        let said = |when: &str, f: Failure| said(agent, when, &f);
        let params = objects::params(py, law.params()).map_err(|e| {
            said(
                "constructor",
                Failure::plain(format!("cannot pass [python.params]: {e}")),
            )
        })?;
        let object = class
            .class
            .call1((
                agent.get(),
                PyList::new(py, xi).map_err(|e| e.to_string())?,
                params,
            ))
            .map_err(|e| said("constructor", Failure::of(py, &e, &class.file)))?;
        let method = |name: &str| {
            object
                .getattr(name)
                .map(Bound::unbind)
                .map_err(|e| said("constructor", Failure::of(py, &e, &class.file)))
        };
        let columns = law.columns().to_vec();
        let mut made = Self {
            agent,
            file: class.file.clone(),
            update: method("update")?,
            state: method("state")?,
            snapshot: if columns.is_empty() {
                None
            } else {
                Some(method("snapshot")?)
            },
            state_line: class.state_line,
            snapshot_line: class.snapshot_line,
            columns,
            xi: Vec::new(),
            extras: Vec::new(),
            sync_error: 0.0,
            failure: None,
            object: object.unbind(),
        };
        made.xi = made
            .read_state(py, xi.len())
            .map_err(|f| said("state() after construction", f))?;
        made.extras = made
            .read_snapshot(py)
            .map_err(|f| said("snapshot() after construction", f))?;
        Ok(made)
    }

    /// `state()`, checked: a sequence of `p` finite numbers.
    fn read_state(&self, py: Python<'_>, p: usize) -> Called<Vec<f64>> {
        let returned = self
            .state
            .bind(py)
            .call0()
            .map_err(|e| Failure::of(py, &e, &self.file))?;
        let at = |message: String| Failure::at(&self.file, self.state_line, message);
        let values: Vec<f64> = returned.extract().map_err(|_| {
            at(format!(
                "state() returned {}: expected a list of {p} floats",
                type_name(&returned)
            ))
        })?;
        if values.len() != p {
            return Err(at(format!(
                "state() returned {} numbers; the state has {p} (the rows of [python] initial)",
                values.len()
            )));
        }
        if let Some((c, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(at(format!(
                "state() returned {x} as component {}: every number must be finite",
                c + 1
            )));
        }
        Ok(values)
    }

    /// `snapshot()`'s values in the scenario's column order (none without columns).
    fn read_snapshot(&self, py: Python<'_>) -> Called<Vec<f64>> {
        let Some(snapshot) = &self.snapshot else {
            return Ok(Vec::new());
        };
        let returned = snapshot
            .bind(py)
            .call0()
            .map_err(|e| Failure::of(py, &e, &self.file))?;
        let (keys, values) = snapshot_items(&returned, &self.file, self.snapshot_line)?;
        if keys != self.columns {
            return Err(Failure::at(
                &self.file,
                self.snapshot_line,
                format!(
                    "snapshot() returned the keys {keys:?}; the scenario's columns are {:?}",
                    self.columns
                ),
            ));
        }
        Ok(values)
    }

    /// The keys of `snapshot()` now, in its order, every value checked.
    pub fn snapshot_keys(&self, py: Python<'_>) -> Result<Vec<String>, String> {
        let got = self
            .object
            .bind(py)
            .call_method0("snapshot")
            .map_err(|e| Failure::of(py, &e, &self.file))
            .and_then(|r| snapshot_items(&r, &self.file, self.snapshot_line));
        got.map(|(keys, _)| keys)
            .map_err(|f| said(self.agent, "snapshot() after construction", &f))
    }

    fn step(&mut self, py: Python<'_>, step: &Step, heard: &[Heard<'_>]) -> Result<(), String> {
        let tick = step.tick;
        let call = objects::step(py, step)
            .and_then(|s| Ok((s, objects::heard(py, heard)?)))
            .and_then(|args| self.update.bind(py).call1(args));
        if let Err(e) = call {
            return Err(said(
                self.agent,
                &format!("update at tick {tick}"),
                &Failure::of(py, &e, &self.file),
            ));
        }
        self.xi = self.read_state(py, self.xi.len()).map_err(|f| {
            said(
                self.agent,
                &format!("state() after the update at tick {tick}"),
                &f,
            )
        })?;
        self.extras = self.read_snapshot(py).map_err(|f| {
            said(
                self.agent,
                &format!("snapshot() after the update at tick {tick}"),
                &f,
            )
        })?;
        Ok(())
    }
}

/// `failure` said of `agent` at `when`; its traceback, if any, logged.
fn said(agent: AgentId, when: &str, failure: &Failure) -> String {
    if let Some(traceback) = &failure.traceback {
        tracing::error!("agent {agent}, {when}:\n{traceback}");
    }
    let logged = if failure.traceback.is_some() {
        " (the traceback is in this process's log)"
    } else {
        ""
    };
    format!("agent {agent}, {when}: {failure}{logged}")
}

/// The keys and values of a `snapshot()` result: a dict of names to finite numbers.
fn snapshot_items(
    returned: &Bound<'_, PyAny>,
    file: &Path,
    line: Option<u32>,
) -> Called<(Vec<String>, Vec<f64>)> {
    let at = |message: String| Failure::at(file, line, message);
    let dict = returned.cast::<PyDict>().map_err(|_| {
        at(format!(
            "snapshot() returned {}: expected a dict of names to floats",
            type_name(returned)
        ))
    })?;
    let mut keys = Vec::with_capacity(dict.len());
    let mut values = Vec::with_capacity(dict.len());
    for (key, value) in dict.iter() {
        let key: String = key.extract().map_err(|_| {
            at(format!(
                "snapshot() has the key {}: its keys must be str",
                key.repr().map_or_else(|_| "?".into(), |r| r.to_string())
            ))
        })?;
        let value: f64 = value.extract().map_err(|_| {
            at(format!(
                "snapshot()[{key:?}] is {}: expected a float",
                type_name(&value)
            ))
        })?;
        if !value.is_finite() {
            return Err(at(format!(
                "snapshot()[{key:?}] is {value}: every number must be finite"
            )));
        }
        keys.push(key);
        values.push(value);
    }
    Ok((keys, values))
}

/// "a str", "a NoneType" …: what a method returned, for its message.
fn type_name(value: &Bound<'_, PyAny>) -> String {
    let name = value
        .get_type()
        .name()
        .map_or_else(|_| "?".to_owned(), |n| n.to_string());
    format!("a {name}")
}

impl Law for PythonAgent {
    fn state(&self) -> &[f64] {
        &self.xi
    }

    /// Once the law has failed it is not called again; the clock stops the agent.
    fn update(&mut self, step: &Step, heard: &[Heard<'_>]) {
        if self.failure.is_some() {
            return;
        }
        self.sync_error = sync_error(&self.xi, &pairs(heard));
        let stepped = Python::attach(|py| self.step(py, step, heard));
        if let Err(failure) = stepped {
            self.failure = Some(failure);
        }
    }

    fn snapshot(&self, _pattern: usize) -> Snapshot {
        let mut xi = self.xi.clone();
        xi.extend_from_slice(&self.extras);
        Snapshot {
            xi,
            vehicle: None,
            measures: wire::Measures {
                sync_error: self.sync_error,
                ..wire::Measures::default()
            },
        }
    }

    fn failure(&self) -> Option<String> {
        self.failure
            .as_ref()
            .map(|f| format!("the law in Python failed: {f}"))
    }
}
