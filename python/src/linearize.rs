//! `helictl.linearize`: Eq. (5)–(6) at one measurement and reference, for feedback-
//! linearizing laws written in Python.

use crate::signals::{measurement_of, reference_of};
use helictl::linearization::Linearization;
use helictl::model::HelicopterParams;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// x1..x6 of Eq. (5) and F, G of Eq. (6) ([u1; u2] = F + G [T_M2; τ]) at `measurement` and
/// `reference` (dicts keyed as `measurement_names()` and `reference_names()`), with the
/// controllers' model of `params` (a `Scenario`; `None`: Table 1). x1..x4 are arrays of 3,
/// x5 and x6 floats, F an array of 4, G a 4×4 array.
#[pyfunction]
#[pyo3(signature = (measurement, reference, params = None))]
pub fn linearize<'py>(
    py: Python<'py>,
    measurement: &Bound<'py, PyDict>,
    reference: &Bound<'py, PyDict>,
    params: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = match params {
        None => HelicopterParams::default(),
        Some(p) => {
            crate::scenario::scenario_of(py, p)?
                .scenario
                .controller
                .model
        }
    };
    let m = measurement_of(measurement)?;
    let r = reference_of(reference)?;
    let lin = Linearization::new(&model, &m.plant, &m.thrust, &r)
        .map_err(|e| PyValueError::new_err(format!("Eq. (5) is singular here: {e}")))?;
    let x = &lin.outputs;
    let out = PyDict::new(py);
    for (name, v) in [("x1", x.x1), ("x2", x.x2), ("x3", x.x3), ("x4", x.x4)] {
        out.set_item(name, PyArray1::from_slice(py, v.as_slice()))?;
    }
    out.set_item("x5", x.x5)?;
    out.set_item("x6", x.x6)?;
    out.set_item("F", PyArray1::from_slice(py, lin.drift().as_slice()))?;
    let g = lin.gain();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|i| (0..4).map(|k| g[(i, k)]).collect())
        .collect();
    out.set_item("G", PyArray2::from_vec2(py, &rows)?)?;
    Ok(out)
}
