//! What the law's methods are given: `step` and each entry of `heard` as small read-only
//! objects (`flotilla.Step`, `flotilla.Heard`), `params` as a dict.

use control::law::{Heard, Step};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// One update's step: `tick` (int), `time` (float, s), `h` (float, the agent's own step, s).
#[pyclass(frozen, name = "Step", module = "flotilla")]
pub struct PyStep {
    /// The tick of the update.
    #[pyo3(get)]
    tick: u64,
    /// Simulated time of the update, seconds.
    #[pyo3(get)]
    time: f64,
    /// The agent's step h, seconds.
    #[pyo3(get)]
    h: f64,
}

#[pymethods]
impl PyStep {
    fn __repr__(&self) -> String {
        format!(
            "Step(tick={}, time={}, h={})",
            self.tick,
            float_text(self.time),
            float_text(self.h)
        )
    }
}

/// One value heard: `sender` (int, 1-based), `weight` (float, aᵢⱼ), `value` (list of floats).
#[pyclass(frozen, name = "Heard", module = "flotilla")]
pub struct PyHeard {
    /// The sender, 1-based.
    #[pyo3(get)]
    sender: u32,
    /// The weight of the link from the sender.
    #[pyo3(get)]
    weight: f64,
    /// The sender's state as received.
    #[pyo3(get)]
    value: Py<PyList>,
}

#[pymethods]
impl PyHeard {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Heard(sender={}, weight={}, value={})",
            self.sender,
            float_text(self.weight),
            self.value.bind(py).repr()?
        ))
    }
}

/// As Python writes a float (`0.5`, `1.0`).
fn float_text(x: f64) -> String {
    if x.is_finite() && x.fract() == 0.0 && x.abs() < 1e16 {
        format!("{x:.1}")
    } else {
        format!("{x}")
    }
}

/// `step` as the law receives it.
pub fn step<'py>(py: Python<'py>, step: &Step) -> PyResult<Bound<'py, PyStep>> {
    Bound::new(
        py,
        PyStep {
            tick: step.tick,
            time: step.time,
            h: step.h,
        },
    )
}

/// `heard` as the law receives it, in sender order.
pub fn heard<'py>(py: Python<'py>, heard: &[Heard<'_>]) -> PyResult<Bound<'py, PyList>> {
    let entries = heard
        .iter()
        .map(|h| {
            Bound::new(
                py,
                PyHeard {
                    sender: h.sender.get(),
                    weight: h.weight,
                    value: PyList::new(py, h.value)?.unbind(),
                },
            )
        })
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, entries)
}

/// A TOML table as a dict: numbers, strings, booleans, arrays and tables as Python's, dates
/// and times as their TOML text.
pub fn params<'py>(py: Python<'py>, table: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (key, value) in table {
        dict.set_item(key, value_of(py, value)?)?;
    }
    Ok(dict)
}

fn value_of<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => x.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(items) => PyList::new(
            py,
            items
                .iter()
                .map(|v| value_of(py, v))
                .collect::<PyResult<Vec<_>>>()?,
        )?
        .into_any(),
        toml::Value::Table(t) => params(py, t)?.into_any(),
    })
}
