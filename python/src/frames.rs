//! A run's log as columns: one numpy array per time-series column, built from a Rust
//! buffer the array then owns (no copy through Python objects).

use helictl::output::timeseries::{fill_row, header};
use helictl::sim::LogSample;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The log rows of `samples` as `{column: array}` in the order of the CSV's header.
pub fn columns<'py>(py: Python<'py>, samples: &[LogSample]) -> PyResult<Bound<'py, PyDict>> {
    let names = header();
    let mut cols: Vec<Vec<f64>> = names
        .iter()
        .map(|_| Vec::with_capacity(samples.len()))
        .collect();
    let mut row = Vec::with_capacity(names.len());
    for s in samples.iter().filter(|s| s.row) {
        fill_row(s, &mut row);
        for (c, v) in cols.iter_mut().zip(&row) {
            c.push(*v);
        }
    }
    let out = PyDict::new(py);
    for (name, col) in names.iter().zip(cols) {
        out.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(out)
}
