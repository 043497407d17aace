//! The signals a Python controller reads, as dicts keyed by SI-suffixed names: the
//! measurement by the time series' own column names (`x_m` … `r_rad_s`, `T_M_N`,
//! `T_M1_N_per_s`), the reference by the columns `xd_m` … `psid_rad` and, for the
//! derivatives the linearization needs, the same names with `_dot`, `_ddot`, `_d3`, `_d4`
//! and the derivative's unit (`xd_dot_m_s`, `zd_d4_m_s4`, `psid_ddot_rad_s2`).

use helictl::control::Measurement;
use helictl::model::{PlantState, ThrustState};
use helictl::output::timeseries;
use helictl::reference::ReferenceSample;
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// Where the measurement's 14 columns start in the time series (after `t_s`).
const MEASUREMENT_AT: usize = 1;
/// How many: the 12 plant states, T_M and T_M1.
const MEASUREMENT_LEN: usize = 14;
/// The derivatives' name parts and units, order 1 to 4 (position) and 1 to 2 (yaw).
const ORDERS: [(&str, &str); 4] = [("dot", "_s"), ("ddot", "_s2"), ("d3", "_s3"), ("d4", "_s4")];

/// The measurement's names, in the order of `[x, y, z, vx, …, r, T_M, T_M1]` (made once).
pub fn measurement_keys() -> &'static [String] {
    static KEYS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    KEYS.get_or_init(|| {
        timeseries::header()[MEASUREMENT_AT..MEASUREMENT_AT + MEASUREMENT_LEN].to_vec()
    })
}

/// The reference's names: P_d, Ṗ_d … P_d⁽⁴⁾ (x, y, z each), then ψ_d, ψ̇_d, ψ̈_d (made once).
pub fn reference_keys() -> &'static [String] {
    static KEYS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    KEYS.get_or_init(reference_keys_of_header)
}

fn reference_keys_of_header() -> Vec<String> {
    let h = timeseries::header();
    let at = |name: &str| h.iter().position(|c| c == name);
    // The time series' reference columns: xd_m, yd_m, zd_m, psid_rad.
    let start = at("xd_m").unwrap_or(0);
    let base: Vec<&String> = h[start..start + 4].iter().collect();
    let derivative = |name: &str, order: usize| {
        let (stem, unit) = name.split_once('_').unwrap_or((name, ""));
        let (part, per) = ORDERS[order - 1];
        format!("{stem}_{part}_{unit}{per}")
    };
    let mut keys: Vec<String> = base[..3].iter().map(|s| s.to_string()).collect();
    for order in 1..=4 {
        keys.extend(base[..3].iter().map(|n| derivative(n, order)));
    }
    keys.push(base[3].to_string());
    keys.extend((1..=2).map(|order| derivative(base[3], order)));
    keys
}

/// The measurement's names (`helictl.measurement_names()`).
#[pyfunction]
pub fn measurement_names() -> Vec<String> {
    measurement_keys().to_vec()
}

/// The reference's names (`helictl.reference_names()`).
#[pyfunction]
pub fn reference_names() -> Vec<String> {
    reference_keys().to_vec()
}

/// The measurement's values in the order of [`measurement_keys`].
pub fn measurement_values(m: &Measurement) -> [f64; MEASUREMENT_LEN] {
    let mut v = [0.0; MEASUREMENT_LEN];
    m.plant.write_to(&mut v[..12]);
    v[12] = m.thrust.thrust_n;
    v[13] = m.thrust.thrust_rate_n_s;
    v
}

/// The reference's values in the order of [`reference_keys`].
pub fn reference_values(r: &ReferenceSample) -> [f64; 18] {
    let mut v = [0.0; 18];
    for (k, p) in r.position.iter().enumerate() {
        v[3 * k..3 * k + 3].copy_from_slice(p.as_slice());
    }
    v[15..].copy_from_slice(&r.yaw);
    v
}

/// Interned names, made once per controller: a dict per evaluation then costs no new strings.
pub struct Names {
    measurement: Vec<Py<PyString>>,
    reference: Vec<Py<PyString>>,
}

impl Names {
    pub fn new(py: Python<'_>) -> Self {
        let intern = |keys: &[String]| {
            keys.iter()
                .map(|k| PyString::intern(py, k).unbind())
                .collect()
        };
        Self {
            measurement: intern(measurement_keys()),
            reference: intern(reference_keys()),
        }
    }

    /// `values` under `names` as a new dict.
    fn dict<'py>(
        py: Python<'py>,
        names: &[Py<PyString>],
        values: &[f64],
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in names.iter().zip(values) {
            d.set_item(k.bind(py), *v)?;
        }
        Ok(d)
    }

    pub fn measurement<'py>(
        &self,
        py: Python<'py>,
        m: &Measurement,
    ) -> PyResult<Bound<'py, PyDict>> {
        Self::dict(py, &self.measurement, &measurement_values(m))
    }

    pub fn reference<'py>(
        &self,
        py: Python<'py>,
        r: &ReferenceSample,
    ) -> PyResult<Bound<'py, PyDict>> {
        Self::dict(py, &self.reference, &reference_values(r))
    }
}

/// The values of `keys` in `d`, each a finite float; a missing key is a `KeyError` naming
/// every missing one.
fn read(d: &Bound<'_, PyDict>, keys: &[String], what: &str) -> PyResult<Vec<f64>> {
    let missing: Vec<&str> = keys
        .iter()
        .filter(|k| !matches!(d.contains(k.as_str()), Ok(true)))
        .map(String::as_str)
        .collect();
    if !missing.is_empty() {
        return Err(PyKeyError::new_err(format!(
            "the {what} lacks {}",
            missing.join(", ")
        )));
    }
    keys.iter()
        .map(|k| {
            let v: f64 = d
                .get_item(k.as_str())?
                .ok_or_else(|| PyKeyError::new_err(k.clone()))?
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{what} `{k}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(PyValueError::new_err(format!(
                    "{what} `{k}` = {v} is not finite"
                )))
            }
        })
        .collect()
}

/// A measurement from a dict of [`measurement_keys`].
pub fn measurement_of(d: &Bound<'_, PyDict>) -> PyResult<Measurement> {
    let v = read(d, measurement_keys(), "measurement")?;
    Ok(Measurement {
        plant: PlantState::from_slice(&v[..12]),
        thrust: ThrustState {
            thrust_n: v[12],
            thrust_rate_n_s: v[13],
        },
    })
}

/// A reference sample from a dict of [`reference_keys`].
pub fn reference_of(d: &Bound<'_, PyDict>) -> PyResult<ReferenceSample> {
    let v = read(d, reference_keys(), "reference")?;
    let mut r = ReferenceSample::default();
    for (k, p) in r.position.iter_mut().enumerate() {
        *p = helictl::math::Vec3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    }
    r.yaw.copy_from_slice(&v[15..]);
    Ok(r)
}
