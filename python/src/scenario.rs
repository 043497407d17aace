//! `helictl.Scenario`: a validated scenario, the TOML text it came from and the `--set`
//! overrides applied to it, in order.

use crate::errors::scenario_error;
use helictl::files::{read_bounded, MAX_SCENARIO_BYTES};
use helictl::math::Brief;
use helictl::scenario::{check_feasibility, inline_csv, Override, Scenario, PAPER_SCENARIO_TOML};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;

/// A scenario: plant, reference, disturbances, controllers, simulation and metric settings.
#[pyclass(name = "Scenario", module = "helictl")]
#[derive(Clone)]
pub struct PyScenario {
    /// The text as given (before the overrides).
    text: String,
    /// `.set` calls so far, in order.
    overrides: Vec<Override>,
    /// The validated result of both.
    pub scenario: Scenario,
}

impl PyScenario {
    fn new(py: Python<'_>, text: String, overrides: Vec<Override>) -> PyResult<Self> {
        let scenario =
            Scenario::from_toml_with(&text, &overrides).map_err(|e| scenario_error(py, &e))?;
        Ok(Self {
            text,
            overrides,
            scenario,
        })
    }
}

/// A Python value as a TOML value: bool, int, float, str, and lists and dicts of them.
fn toml_value(value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(value.extract()?));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value.try_iter()?.collect::<PyResult<_>>()?;
        return items
            .iter()
            .map(toml_value)
            .collect::<PyResult<_>>()
            .map(toml::Value::Array);
    }
    if let Ok(d) = value.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            t.insert(k.extract::<String>()?, toml_value(&v)?);
        }
        return Ok(toml::Value::Table(t));
    }
    // numpy scalars and other number types: anything that converts to float.
    if let Ok(v) = value.extract::<f64>() {
        return Ok(toml::Value::Float(v));
    }
    Err(PyTypeError::new_err(format!(
        "a scenario value is a bool, int, float, str, list or dict, not {}",
        value.get_type().name()?
    )))
}

#[pymethods]
impl PyScenario {
    /// The paper's Section 5 scenario (`scenarios/paper.toml`).
    #[staticmethod]
    fn paper(py: Python<'_>) -> PyResult<Self> {
        Self::new(py, PAPER_SCENARIO_TOML.to_string(), Vec::new())
    }

    /// The scenario in the TOML file at `path` (at most 4 MiB, a regular file); a CSV
    /// reference it names (relative to its directory) is read in as a table.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let text = read_bounded(&path, MAX_SCENARIO_BYTES).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(Brief(&format!("{e:#}")).to_string())
        })?;
        let dir = path.parent().unwrap_or_else(|| std::path::Path::new("."));
        let text = inline_csv(&text, dir).map_err(|e| {
            let message = format!("invalid scenario {}: {e:#}", path.display());
            PyValueError::new_err(Brief(&message).to_string())
        })?;
        Self::new(py, text, Vec::new())
    }

    /// The scenario in TOML `text`.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: String) -> PyResult<Self> {
        Self::new(py, text, Vec::new())
    }

    /// Sets the dotted `key` (as `helictl run --set KEY=VALUE`) to `value`, validates the
    /// result and returns this scenario. An error (`ScenarioError`) leaves it unchanged.
    fn set<'py>(
        mut slf: PyRefMut<'py, Self>,
        key: &str,
        value: &Bound<'py, PyAny>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let py = slf.py();
        // The key's syntax is checked as --set checks it.
        let mut o = Override::parse(&format!("{key}=0")).map_err(|e| scenario_error(py, &e))?;
        o.value = toml_value(value)?;
        let mut overrides = slf.overrides.clone();
        overrides.push(o);
        *slf = Self::new(py, slf.text.clone(), overrides)?;
        Ok(slf)
    }

    /// The scenario as TOML: the text with the overrides applied, or with `resolved=True`
    /// every key written out (the defaults filled in).
    #[pyo3(signature = (resolved = false))]
    fn to_toml(&self, py: Python<'_>, resolved: bool) -> PyResult<String> {
        if resolved {
            self.scenario
                .resolved_toml()
                .map_err(|e| scenario_error(py, &e))
        } else {
            Ok(self.scenario.source.clone())
        }
    }

    /// The barriers at t = 0, as `helictl check` prints them: for each constrained error
    /// (`"e1[x]"` … `"e6"`) its value, bound, usage |e|/kb and the key of its bound. A
    /// scenario whose errors start at or beyond their barriers, or whose `[montecarlo]`
    /// table is invalid, raises `ScenarioError`; one `run` would refuse as too large
    /// (steps, rows, output size) raises `RuntimeError` as `run` does, unless
    /// `allow_large`.
    #[pyo3(signature = (allow_large = false))]
    fn check<'py>(&self, py: Python<'py>, allow_large: bool) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.scenario;
        helictl::scenario::limits::check_run(s, s.run_count(), allow_large)
            .map_err(|e| crate::errors::to_py(py, e))?;
        let feasibility = check_feasibility(s).map_err(|e| scenario_error(py, &e))?;
        helictl::montecarlo::MonteCarloSpec::from_toml(&s.source)
            .and_then(|spec| spec.check(s, &s.source))
            .map_err(|e| scenario_error(py, &e))?;
        let out = PyDict::new(py);
        for e in &feasibility.entries {
            let row = PyDict::new(py);
            row.set_item("value", e.value)?;
            row.set_item("bound", e.bound)?;
            row.set_item("usage", e.usage())?;
            row.set_item("key", &e.bound_path)?;
            out.set_item(&e.name, row)?;
        }
        Ok(out)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.scenario.name.clone()
    }

    /// The controllers a run flies (`[[controllers]]`, else the paper pair), in order:
    /// `{"name", "kind"}` each.
    #[getter]
    fn controllers(&self) -> Vec<std::collections::BTreeMap<&'static str, String>> {
        self.scenario
            .controllers
            .iter()
            .map(|c| {
                std::collections::BTreeMap::from([
                    ("name", c.name.clone()),
                    ("kind", c.kind.label().to_string()),
                ])
            })
            .collect()
    }

    /// What is valid but questionable in the scenario, in words (printed as warnings by
    /// the command line).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.scenario.notes.clone()
    }

    /// The overrides applied so far, as `(key, TOML value)` pairs.
    #[getter]
    fn overrides(&self) -> Vec<(String, String)> {
        self.overrides
            .iter()
            .map(|o| (o.key.clone(), o.value.to_string()))
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, {} override(s))",
            self.scenario.name,
            self.overrides.len()
        )
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    /// A copy to change without changing this one.
    fn copy(&self) -> Self {
        self.clone()
    }
}

/// `scenario` (a `Scenario`, a path, or TOML text) as a `Scenario`.
pub fn scenario_of(py: Python<'_>, scenario: &Bound<'_, PyAny>) -> PyResult<PyScenario> {
    if let Ok(s) = scenario.cast::<PyScenario>() {
        return Ok(s.borrow().clone());
    }
    if let Ok(path) = scenario.extract::<PathBuf>() {
        return PyScenario::load(py, path);
    }
    Err(PyValueError::new_err(
        "a scenario is a helictl.Scenario or the path of a scenario file",
    ))
}
