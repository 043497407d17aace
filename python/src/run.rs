//! `helictl.run`: the scenario's runs (the paper pair, and its sampled-data run when the
//! scenario asks for one) or the controllers the caller names, each with its log as columns
//! and its metrics as metrics.json gives them.

use crate::controller::PyController;
use crate::errors::to_py;
use crate::frames::columns;
use crate::interrupt::detached;
use crate::scenario::PyScenario;
use helictl::control::Controller;
use helictl::experiment::{
    baseline_controller, proposed_controller, run_comparison_until, run_kept, run_warnings,
    sampled_directory, ControllerRun,
};
use helictl::scenario::check_feasibility;
use helictl::scenario::limits;
use helictl::scenario::BuiltController;
use helictl::sim::RunStatus;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

/// One run as the Python layer takes it: name, columns, metrics (JSON), status and stop.
fn run_dict<'py>(
    py: Python<'py>,
    name: &str,
    run: &ControllerRun,
    exception: Option<PyErr>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", name)?;
    d.set_item("columns", columns(py, &run.result.samples)?)?;
    let mut metrics = run.metrics.clone();
    metrics.controller = name.to_string();
    d.set_item(
        "metrics",
        serde_json::to_string(&metrics).map_err(|e| PyValueError::new_err(e.to_string()))?,
    )?;
    match &run.result.status {
        RunStatus::Completed => {
            d.set_item("status", "completed")?;
            d.set_item("stop", py.None())?;
        }
        RunStatus::Stopped { t_s, cause } => {
            d.set_item("status", "stopped")?;
            let stop = PyDict::new(py);
            stop.set_item("time_s", *t_s)?;
            stop.set_item("kind", cause.kind())?;
            stop.set_item("reason", cause.to_string())?;
            stop.set_item("exception", exception.map(|e| e.into_value(py)))?;
            d.set_item("stop", stop)?;
        }
    }
    Ok(d)
}

fn json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// A controller of the scenario by name, else a built-in kind.
fn builtin(scenario: &helictl::scenario::Scenario, kind: &str) -> PyResult<BuiltController> {
    if let Some(entry) = scenario.controller_named(kind) {
        return entry
            .build(scenario)
            .map_err(|e| PyValueError::new_err(format!("controller `{kind}`: {e}")));
    }
    match kind {
        "blf" => Ok(BuiltController::Backstepping(proposed_controller(scenario))),
        "backstepping" => Ok(BuiltController::Backstepping(baseline_controller(scenario))),
        other => Err(PyValueError::new_err(format!(
            "`{other}` is neither one of the scenario's [[controllers]] ({}) nor a built-in controller (\"blf\", \"backstepping\"), nor a Python object with initial_state() and evaluate()",
            scenario.controllers.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
        ))),
    }
}

/// The runs of `scenario`. `controllers`: `None` for the scenario's own (then also its
/// verdicts, warnings and position differences), else `{name: "blf" | "backstepping" | a
/// name of the scenario's [[controllers]] | object}`. Returns `{"runs": [...], "verdicts":
/// JSON or None, "warnings": [...], "position_differences": JSON or None}`.
#[pyfunction]
#[pyo3(signature = (scenario, controllers = None, allow_large = false))]
pub fn run_scenario<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    controllers: Option<&Bound<'py, PyDict>>,
    allow_large: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario: PyScenario = crate::scenario::scenario_of(py, scenario)?;
    let s = &scenario.scenario;
    let out = PyDict::new(py);
    let runs = PyList::empty(py);
    let Some(controllers) = controllers else {
        limits::check_run(s, s.run_count(), allow_large).map_err(|e| to_py(py, e))?;
        let c = detached(py, |stop| run_comparison_until(s, stop))?.map_err(|e| to_py(py, e))?;
        for run in &c.runs {
            runs.append(run_dict(py, &run.metrics.controller, run, None)?)?;
        }
        if let Some(sampled) = &c.sampled {
            let name = sampled_directory(&sampled.run.metrics.controller);
            runs.append(run_dict(py, &name, &sampled.run, None)?)?;
        }
        out.set_item("runs", runs)?;
        out.set_item("verdicts", json(&c.verdicts)?)?;
        out.set_item("warnings", c.warnings.clone())?;
        out.set_item("position_differences", json(&c.position_differences)?)?;
        return Ok(out);
    };
    limits::check_run(s, controllers.len(), allow_large).map_err(|e| to_py(py, e))?;
    let mut builtins: Vec<(String, BuiltController)> = Vec::new();
    let mut objects: Vec<(String, PyController)> = Vec::new();
    for (name, c) in controllers.iter() {
        let name: String = name
            .extract()
            .map_err(|_| PyValueError::new_err("controller names are strings"))?;
        if name.is_empty() || name.contains(['/', '\\']) {
            return Err(PyValueError::new_err(format!(
                "`{name}` cannot name a controller: a name is a non-empty string without / or \\"
            )));
        }
        match c.cast::<PyString>() {
            Ok(kind) => builtins.push((name, builtin(s, &kind.extract::<String>()?)?)),
            Err(_) => objects.push((name.clone(), PyController::new(py, &name, &c, s)?)),
        }
    }
    if !builtins.is_empty() {
        check_feasibility(s).map_err(|e| crate::errors::scenario_error(py, &e))?;
    }
    let flown: Vec<anyhow::Result<ControllerRun>> = detached(py, |stop| {
        std::thread::scope(|scope| {
            let handles: Vec<_> = builtins
                .iter()
                .map(|(_, c)| scope.spawn(move || run_kept(s, c.controller(), stop)))
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(anyhow::anyhow!("a simulation thread panicked")))
                })
                .collect()
        })
    })?;
    let mut by_name: Vec<(String, Bound<'py, PyDict>)> = Vec::new();
    let mut warnings = s.notes.clone();
    // Each run's warnings under the caller's name for it.
    let mut said = |name: &str, run: &ControllerRun| warnings.extend(run_warnings(name, run));
    for ((name, _), run) in builtins.iter().zip(flown) {
        let run = run.map_err(|e| to_py(py, e))?;
        said(name, &run);
        by_name.push((name.clone(), run_dict(py, name, &run, None)?));
    }
    for (name, c) in &objects {
        // Flown attached: every evaluation calls Python. Ctrl-C surfaces as a
        // KeyboardInterrupt raised inside evaluate(), which stops the run and is re-raised.
        let never = std::sync::atomic::AtomicBool::new(false);
        let run = run_kept(s, c as &dyn Controller, &never).map_err(|e| to_py(py, e))?;
        match c.take_error() {
            Some(e) if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => {
                return Err(e)
            }
            error => {
                said(name, &run);
                by_name.push((name.clone(), run_dict(py, name, &run, error)?))
            }
        }
    }
    // In the caller's order.
    for (name, _) in controllers.iter() {
        let name: String = name.extract()?;
        if let Some((_, d)) = by_name.iter().find(|(n, _)| *n == name) {
            runs.append(d)?;
        }
    }
    out.set_item("runs", runs)?;
    out.set_item("verdicts", py.None())?;
    out.set_item("warnings", warnings)?;
    out.set_item("position_differences", py.None())?;
    Ok(out)
}

/// The time series' column names, in order (the CSV's header).
#[pyfunction]
pub fn timeseries_columns() -> Vec<String> {
    helictl::output::timeseries::header()
}
