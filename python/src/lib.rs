//! The extension module `helictl._helictl`: the Rust engine under the Python package
//! (`python/helictl/__init__.py` is its public face; see `python/README.md`).
//!
//! Each function is a thin layer over the library: scenarios ([`scenario`]), runs and their
//! columns ([`run`], [`frames`]), controllers written in Python ([`controller`]), Monte Carlo
//! and merging ([`montecarlo`]), Eq. (5)–(6) at one state ([`linearize`]). Long work runs
//! with the interpreter released and stops on Ctrl-C ([`interrupt`]).

use pyo3::prelude::*;

mod controller;
mod errors;
mod frames;
mod interrupt;
mod linearize;
mod montecarlo;
mod run;
mod scenario;
mod signals;

#[pymodule]
fn _helictl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", helictl::output::provenance::VERSION)?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_function(wrap_pyfunction!(run::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(run::timeseries_columns, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo::montecarlo_study, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo::montecarlo_python, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo::merge, m)?)?;
    m.add_function(wrap_pyfunction!(linearize::linearize, m)?)?;
    m.add_function(wrap_pyfunction!(signals::measurement_names, m)?)?;
    m.add_function(wrap_pyfunction!(signals::reference_names, m)?)?;
    Ok(())
}
