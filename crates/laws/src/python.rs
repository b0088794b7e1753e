//! `[python]`: information-only agents whose law is a Python class, named by a scenario in
//! place of `[consensus]` (docs/EXTENDING.md, "A law in Python"):
//!
//! ```python
//! class Bounded:
//!     def __init__(self, agent, initial, params): ...  # agent 1-based, initial ξᵢ(0), params
//!     def state(self): ...                              # ξᵢ, what the neighbours receive
//!     def update(self, step, heard): ...                # one update (step.tick, .time, .h)
//!     def snapshot(self): ...                           # optional: named telemetry columns
//! ```
//!
//! This module is the law's pure part: its section, its checks, its columns, its report (the
//! consensus block of every information-only law) and what theory says of it (nothing: the
//! class is code Flotilla cannot see). What needs an interpreter — importing the module,
//! checking the class, one Python object per agent behind `control::law::Law` — is a
//! [`PythonHost`], which the executable that embeds Python installs once at start
//! ([`install_host`]); an executable without one names the law and runs nothing of it. The
//! reference, the agents and the launcher build the law through [`crate::build_law`] as every
//! other, so the same `heard` reaches `update` in `simulate` and in a stepped launch.

use std::path::Path;
use std::sync::OnceLock;

use control::law::Law;
use rules::{Resumed, Schedule};
use rundata::Sample;
use scenario::{At, Finite, Measures, OneOrList, ScenarioError, Source, check};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use crate::information::{self, Predictions};
use crate::{
    AnyLaw, Compared, LawError, LawReport, LawSpec, Processes, RunView, Scenario, Tables, Theory,
};

/// The tables of a scenario whose law is a Python class: `[python]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PythonLaw {
    /// Information-only agents whose law is a Python class: one instance per agent, with
    /// `state()` (ξᵢ, what the neighbours receive) and `update(step, heard)`.
    pub python: At<PythonClass>,
}

/// `[python]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PythonClass {
    /// The Python file that defines the class, e.g. "bounded.py": a path relative to the
    /// scenario file (the resolved scenario names it from the scenario's folder).
    pub module: At<String>,
    /// The name of the class in that file, e.g. "Bounded": built once per agent as
    /// Class(agent, initial, params).
    pub class: At<String>,
    /// ξ_i(0) for every agent: one row of components per agent, or one number each for
    /// scalar states; passed to the constructor as a list of floats.
    pub initial: At<Vec<At<OneOrList<Finite>>>>,
    /// The names of the telemetry columns the class's `snapshot()` adds, in its order: filled
    /// in from the class when the scenario is checked (`flotilla validate` prints them);
    /// given, they must be the keys `snapshot()` returns.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub columns: Vec<String>,
    /// Any table, passed to the constructor as a dict ({} if absent): numbers, strings,
    /// booleans, arrays and tables as Python's; dates and times as their TOML text.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    #[schemars(with = "serde_json::Map<String, serde_json::Value>")]
    pub params: toml::Table,
    #[serde(skip)]
    rows: Vec<Vec<f64>>,
}

impl PythonClass {
    /// The module's path: relative to the working folder, or absolute (the scenario's folder
    /// joined to the path the file gives).
    pub fn module_path(&self) -> &Path {
        Path::new(self.module.as_str())
    }

    /// The class's name.
    pub fn class_name(&self) -> &str {
        &self.class
    }

    /// ξᵢ(0) per agent; every row has the same length p ≥ 1.
    pub fn initial(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Dimension p of each state.
    pub fn components(&self) -> usize {
        self.rows.first().map_or(0, Vec::len)
    }

    /// The constructor's `params`.
    pub fn params(&self) -> &toml::Table {
        &self.params
    }

    /// The names of the values `snapshot()` adds to each telemetry row, in order.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Why `names` cannot be the columns `snapshot()` adds, if so: each must be a name of its
    /// own, not one of the row's other columns.
    pub fn refuse_columns(&self, names: &[String]) -> Option<String> {
        let state: Vec<String> = xi_columns(self.components());
        for (i, name) in names.iter().enumerate() {
            let plain = !name.is_empty()
                && name
                    .chars()
                    .all(|c| !c.is_control() && c != ',' && c != '"');
            if !plain {
                return Some(format!(
                    "snapshot() key {name:?} cannot name a telemetry column: use a non-empty name without commas, quotes or control characters"
                ));
            }
            if ["time", "tick", "agent"].contains(&name.as_str()) || state.contains(name) {
                return Some(format!(
                    "snapshot() key {name:?} is already a telemetry column (time, tick, agent and xi_1 … xi_p are): rename it"
                ));
            }
            if names[..i].contains(name) {
                return Some(format!("snapshot() key {name:?} is given twice"));
            }
        }
        None
    }
}

/// `xi_1` … `xi_p`.
fn xi_columns(p: usize) -> Vec<String> {
    (1..=p).map(|c| format!("xi_{c}")).collect()
}

/// Whether `name` is a Python identifier (the class's name).
fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c == '_' || c.is_alphabetic())
        && chars.all(|c| c == '_' || c.is_alphanumeric())
}

impl Tables for PythonLaw {
    const TABLES: &'static [&'static str] = &["python"];

    /// One row per agent, a `.py` module (joined to the scenario's folder), a class name that
    /// Python could define, and columns of their own.
    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError> {
        let py = &self.python;
        let mut out = (**py).clone();
        out.rows = check::rows(&py.initial, scenario.topology.agents(), "initial", src)?;
        if !py.module.ends_with(".py") {
            return Err(src.error(
                py.module.span(),
                format!(
                    "module = {:?} is not a Python file: name the .py file that defines the class, relative to the scenario file",
                    py.module.as_str()
                ),
            ));
        }
        if !is_identifier(&py.class) {
            return Err(src.error(
                py.class.span(),
                format!(
                    "class = {:?} is not a Python class name: give the name the class is defined with, e.g. \"Bounded\"",
                    py.class.as_str()
                ),
            ));
        }
        out.module = At::new(
            py.module.span(),
            src.path(&py.module).to_string_lossy().into_owned(),
        );
        if let Some(why) = out.refuse_columns(&py.columns) {
            return Err(src.error(py.span(), format!("columns: {why}")));
        }
        Ok(Self {
            python: At::new(py.span(), out),
        })
    }
}

impl LawSpec for PythonLaw {
    fn name(&self) -> &'static str {
        "law in Python"
    }

    fn agents_hint(&self) -> Option<usize> {
        Some(self.python.initial.len())
    }

    fn measures(&self) -> Measures {
        Measures::Information
    }

    fn processes(&self) -> Processes {
        Processes::Agents {
            state_len: self.python.components(),
        }
    }

    /// The host's object for `agent`, constructed with its initial state, or — restarted —
    /// with the state its last telemetry recorded (the values `snapshot()` added are not
    /// part of it).
    fn build(
        &self,
        _: &Scenario,
        _: &Schedule,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
    ) -> Result<Box<dyn Law>, LawError> {
        let py = &self.python;
        let p = py.components();
        let xi = match resumed {
            Some(r) if r.xi.len() != p + py.columns.len() => {
                return Err(LawError::Resume(format!(
                    "the row has {} values, the scenario's state {p} and snapshot() {}",
                    r.xi.len(),
                    py.columns.len()
                )));
            }
            Some(r) => &r.xi[..p],
            None => &py.rows[agent.index()],
        };
        host()?.build(py, agent, xi)
    }

    fn columns(&self, _: &Scenario) -> Vec<String> {
        let mut columns = xi_columns(self.python.components());
        columns.extend(self.python.columns.iter().cloned());
        columns
    }

    fn compared(&self) -> Compared {
        Compared::Xi
    }

    /// The consensus block of information-only agents, on the published states (the values
    /// `snapshot()` adds are left out), without a prediction.
    fn report(&self, run: &RunView<'_>) -> LawReport {
        let mut report = LawReport::default();
        let p = self.python.components();
        if self.python.columns.is_empty() {
            information::report(run, &Predictions::default(), &mut report);
            return report;
        }
        let states: Vec<Sample> = run
            .samples
            .iter()
            .map(|s| Sample {
                xi: s.xi[..p.min(s.xi.len())].to_vec(),
                ..s.clone()
            })
            .collect();
        let view = RunView {
            samples: &states,
            ..*run
        };
        information::report(&view, &Predictions::default(), &mut report);
        report
    }

    fn theory<'a>(&'a self, _: &'a Scenario) -> Theory<'a> {
        Theory::None(format!(
            "the law is Python code ({}, class {}) that Flotilla cannot see: chapter 3's ν, equilibrium and rates hold for the linear law (3.3), and nothing says the class computes it; run `flotilla simulate` to see what it does",
            self.python.module.as_str(),
            self.python.class.as_str()
        ))
    }
}

/// What an executable that embeds Python does for this law: the part that needs an
/// interpreter. Implemented by the `python` crate.
pub trait PythonHost: Send + Sync {
    /// Imports the module, checks the class and its methods, constructs every agent (agent
    /// ids 1…`agents`) and checks its first `state()`, before any process starts; returns the
    /// keys of `snapshot()`, in order (none without one). An error names the Python file, the
    /// line and Python's message.
    fn check(&self, class: &PythonClass, agents: usize) -> Result<Vec<String>, LawError>;

    /// The law of `agent`, an object of the class constructed with state `xi`; the module is
    /// imported once per process.
    fn build(
        &self,
        class: &PythonClass,
        agent: AgentId,
        xi: &[f64],
    ) -> Result<Box<dyn Law>, LawError>;
}

static HOST: OnceLock<&'static dyn PythonHost> = OnceLock::new();

/// Installs this process's Python host, once, before any scenario is run; `false` if one was
/// installed already (the first stays).
pub fn install_host(host: &'static dyn PythonHost) -> bool {
    HOST.set(host).is_ok()
}

/// Whether this process has a Python host.
pub fn has_host() -> bool {
    HOST.get().is_some()
}

fn host() -> Result<&'static dyn PythonHost, LawError> {
    HOST.get().copied().ok_or_else(|| {
        LawError::Python(
            "this executable runs no Python: a law in Python runs in flotilla-python, which `cargo build` builds beside flotilla".into(),
        )
    })
}

/// Whether `scenario`'s law is a Python class, which only a process with a [`PythonHost`]
/// can run.
pub fn needs_host(scenario: &Scenario) -> bool {
    matches!(scenario.law, AnyLaw::Python(_))
}

/// `scenario` with its Python class checked by this process's host before anything runs
/// ([`PythonHost::check`]) and the columns of its `snapshot()` filled in; any other scenario
/// as it is.
pub fn checked(mut scenario: Scenario) -> Result<Scenario, LawError> {
    let agents = scenario.topology.agents();
    let AnyLaw::Python(law) = &mut scenario.law else {
        return Ok(scenario);
    };
    let py = &mut *law.python;
    let found = host()?.check(py, agents)?;
    if let Some(why) = py.refuse_columns(&found) {
        return Err(LawError::Python(format!(
            "{} class {}: {why}",
            py.module.as_str(),
            py.class.as_str()
        )));
    }
    if !py.columns.is_empty() && py.columns != found {
        return Err(LawError::Python(format!(
            "[python] columns = {:?}, but class {}'s snapshot() returns the keys {found:?}: give its keys in its order, or leave columns out",
            py.columns,
            py.class.as_str()
        )));
    }
    py.columns = found;
    Ok(scenario)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"
name = "py"
[run]
duration = 1.0
[topology]
adjacency = [[0.0, 1.0], [1.0, 0.0]]
[python]
module = "laws/bounded.py"
class = "Bounded"
initial = [[0.0, 1.0], [2.0, 3.0]]
[python.params]
bound = 0.5
names = ["a", "b"]
"#;

    fn python(s: &Scenario) -> &PythonClass {
        match &s.law {
            AnyLaw::Python(law) => &law.python,
            other => panic!("not a Python law: {other:?}"),
        }
    }

    #[test]
    fn the_module_is_read_from_the_scenario_s_folder_and_stays_there() {
        let s = Scenario::from_toml_str_in(TEXT, "py.toml", Path::new("/home/r/study")).unwrap();
        let py = python(&s);
        assert_eq!(py.module_path(), Path::new("/home/r/study/laws/bounded.py"));
        assert_eq!(py.initial(), [vec![0.0, 1.0], vec![2.0, 3.0]]);
        assert_eq!(py.params()["bound"].as_float(), Some(0.5));
        // The resolved scenario names the same file wherever it is read from.
        let again =
            Scenario::from_toml_str(&s.to_resolved_toml(), "/tmp/run/scenario.toml").unwrap();
        assert_eq!(again, s);
    }

    #[test]
    fn the_telemetry_has_the_state_then_the_snapshot_columns() {
        let mut s = Scenario::from_toml_str(TEXT, "py.toml").unwrap();
        let spec = s.law.spec();
        assert_eq!(spec.processes(), Processes::Agents { state_len: 2 });
        assert_eq!(spec.columns(&s), ["xi_1", "xi_2"]);
        if let AnyLaw::Python(law) = &mut s.law {
            law.python.columns = vec!["energy".into()];
        }
        assert_eq!(s.law.spec().columns(&s), ["xi_1", "xi_2", "energy"]);
    }

    #[test]
    fn columns_that_clash_with_the_row_are_refused() {
        let s = Scenario::from_toml_str(TEXT, "py.toml").unwrap();
        let py = python(&s);
        assert_eq!(py.refuse_columns(&["energy".into(), "gap".into()]), None);
        for bad in [vec!["xi_2".to_string()], vec!["tick".into()], vec!["a,b".into()]] {
            let why = py.refuse_columns(&bad).expect("refused");
            assert!(why.contains(&format!("{:?}", bad[0])), "{why}");
        }
        let twice = py.refuse_columns(&["e".into(), "e".into()]).unwrap();
        assert!(twice.contains("twice"), "{twice}");
    }

    #[test]
    fn a_module_that_is_no_python_file_or_a_class_no_name_is_refused_where_written() {
        let no_py = TEXT.replace("laws/bounded.py", "laws/bounded");
        let e = Scenario::from_toml_str(&no_py, "py.toml").unwrap_err();
        assert_eq!((e.line, e.column), (8, 10), "{e}");
        assert!(e.message.contains("is not a Python file"), "{e}");
        let bad_class = TEXT.replace("\"Bounded\"", "\"2Bounded\"");
        let e = Scenario::from_toml_str(&bad_class, "py.toml").unwrap_err();
        assert_eq!((e.line, e.column), (9, 9), "{e}");
        assert!(e.message.contains("is not a Python class name"), "{e}");
    }

    #[test]
    fn without_a_host_the_law_says_where_it_runs() {
        let s = Scenario::from_toml_str(TEXT, "py.toml").unwrap();
        assert!(needs_host(&s));
        let e = crate::build_law(&s, AgentId::from_index(0), None).err().unwrap();
        assert!(e.to_string().contains("flotilla-python"), "{e}");
        let e = checked(s).unwrap_err();
        assert!(e.to_string().contains("flotilla-python"), "{e}");
    }

    #[test]
    fn theory_says_it_cannot_see_the_class() {
        let s = Scenario::from_toml_str(TEXT, "py.toml").unwrap();
        let Theory::None(why) = s.law.spec().theory(&s) else {
            panic!("a Python law has no prediction");
        };
        assert!(why.contains("cannot see") && why.contains("Bounded"), "{why}");
    }
}
