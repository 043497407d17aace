//! Rust errors as Python exceptions: a scenario's as `helictl.ScenarioError` (key, line,
//! rule), an interrupt as `KeyboardInterrupt`, anything else as `RuntimeError` with the
//! whole chain of causes; each message through `math::Brief` (a huge key or cell cut).

use helictl::experiment::Interrupted;
use helictl::math::Brief;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;

pyo3::create_exception!(
    helictl,
    ScenarioError,
    pyo3::exceptions::PyValueError,
    "A scenario that cannot be used. `key` is the dotted key (or None), `line` the 1-based line in the TOML text (or None), `rule` what is wrong."
);

/// `e` as a `helictl.ScenarioError` with its key, line and rule as attributes.
pub fn scenario_error(py: Python<'_>, e: &helictl::scenario::ScenarioError) -> PyErr {
    let err = ScenarioError::new_err(Brief(&e.to_string()).to_string());
    let value = err.value(py);
    let key = (!e.path.is_empty()).then_some(e.path.as_str());
    // Setting attributes on a fresh exception instance cannot fail.
    let _ = value.setattr("key", key);
    let _ = value.setattr("line", e.line);
    let _ = value.setattr("rule", Brief(&e.message).to_string());
    err
}

/// An error of the library as the Python exception that says it best.
pub fn to_py(py: Python<'_>, e: anyhow::Error) -> PyErr {
    if let Some(s) = e
        .chain()
        .find_map(|c| c.downcast_ref::<helictl::scenario::ScenarioError>())
    {
        return scenario_error(py, s);
    }
    if e.chain().any(|c| c.is::<Interrupted>()) {
        return PyKeyboardInterrupt::new_err(Brief(&format!("{e:#}")).to_string());
    }
    PyRuntimeError::new_err(Brief(&format!("{e:#}")).to_string())
}
