//! A controller written in Python, flown by the Rust closed loop.
//!
//! The object has `initial_state() -> list[float]` (at most 16 states) and
//! `evaluate(t, measurement, reference, state) -> (command, state_derivative)`, where
//! `command` is the extended input `[T_M2, tau_x, tau_y, tau_z]` (N/s², N·m) and the dicts
//! are keyed as in [`crate::signals`]. Its barrier usage is measured on x1..x6 against the
//! scenario's bounds (`Telemetry::of_outputs`), so it gets every metric of `helictl run`.
//! An exception (or a malformed return) stops the run; the first is kept for the caller.

use crate::signals::Names;
use helictl::control::{
    BarrierBounds, ControlError, Controller, ControllerState, Evaluation, Measurement, Telemetry,
    CONTROLLER_STATES,
};
use helictl::linearization::{ExtendedInput, Linearization};
use helictl::math::Vec3;
use helictl::model::HelicopterParams;
use helictl::reference::ReferenceSample;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// What a failed evaluation tells the closed loop; the exception itself is kept.
const RAISED: ControlError = ControlError::External {
    what: "the Python controller raised an exception (see the run's stop)",
};

/// A Python object flown as a [`Controller`].
pub struct PyController {
    name: String,
    object: Py<PyAny>,
    states: usize,
    initial: ControllerState,
    model: HelicopterParams,
    bounds: BarrierBounds,
    names: Names,
    /// The first exception, for the run's stop.
    error: RefCell<Option<PyErr>>,
    /// A Monte Carlo's stop request and its first exception, shared by its runs.
    study: Option<Study>,
}

/// What the runs of one Monte Carlo study share: Ctrl-C (their evaluations run on worker
/// threads, where Python raises no KeyboardInterrupt) and the first exception any raised.
#[derive(Clone, Default)]
pub struct Study {
    pub stop: Arc<AtomicBool>,
    pub first_error: Arc<Mutex<Option<PyErr>>>,
}

/// Ends a study's run when its stop request came.
const INTERRUPTED: ControlError = ControlError::External {
    what: "interrupted (Ctrl-C)",
};

impl PyController {
    /// `object` as the controller `name`, with the controllers' model and bounds of the
    /// scenario; asks it for its initial state now (errors raise here, before any run).
    pub fn new(
        py: Python<'_>,
        name: &str,
        object: &Bound<'_, PyAny>,
        scenario: &helictl::scenario::Scenario,
    ) -> PyResult<Self> {
        for method in ["initial_state", "evaluate"] {
            if !object.hasattr(method)? {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "controller `{name}` has no method `{method}`"
                )));
            }
        }
        let initial: Vec<f64> = object.call_method0("initial_state")?.extract()?;
        if initial.len() > CONTROLLER_STATES {
            return Err(PyValueError::new_err(format!(
                "controller `{name}`: initial_state() gives {} states, at most {CONTROLLER_STATES} fit",
                initial.len()
            )));
        }
        if let Some(i) = initial.iter().position(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "controller `{name}`: initial_state()[{i}] = {} is not finite",
                initial[i]
            )));
        }
        let mut state = ControllerState::zeros();
        state.as_mut_slice()[..initial.len()].copy_from_slice(&initial);
        Ok(Self {
            name: name.to_string(),
            object: object.clone().unbind(),
            states: initial.len(),
            initial: state,
            model: scenario.controller.model,
            bounds: scenario.controller.gains.bounds,
            names: Names::new(py),
            error: RefCell::new(None),
            study: None,
        })
    }

    /// One run of a Monte Carlo `study`: [`Self::new`] on the run's sampled scenario, with
    /// the interpreter taken on this (worker) thread; if that fails, a controller that
    /// stops at its first evaluation with the error.
    pub fn for_study(
        name: &str,
        object: &Py<PyAny>,
        scenario: &helictl::scenario::Scenario,
        study: &Study,
    ) -> Self {
        Python::attach(|py| {
            let mut c = match Self::new(py, name, object.bind(py), scenario) {
                Ok(c) => c,
                Err(e) => {
                    let copy = e.clone_ref(py);
                    let mut first = study.first_error.lock().unwrap_or_else(|p| p.into_inner());
                    first.get_or_insert(copy);
                    drop(first);
                    Self {
                        name: name.to_string(),
                        object: object.clone_ref(py),
                        states: 0,
                        initial: ControllerState::zeros(),
                        model: scenario.controller.model,
                        bounds: scenario.controller.gains.bounds,
                        names: Names::new(py),
                        error: RefCell::new(Some(e)),
                        study: None,
                    }
                }
            };
            c.study = Some(study.clone());
            c
        })
    }

    /// The first exception the object raised (or the malformed value it returned), if any.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.borrow_mut().take()
    }

    fn fail(&self, e: PyErr) -> ControlError {
        if let Some(study) = &self.study {
            // The copy is made before the lock: a thread holding the lock never waits for
            // the interpreter (another may hold the interpreter and wait for the lock).
            let copy = Python::attach(|py| e.clone_ref(py));
            let mut first = study.first_error.lock().unwrap_or_else(|p| p.into_inner());
            first.get_or_insert(copy);
        }
        self.error.borrow_mut().get_or_insert(e);
        RAISED
    }

    /// One call of `evaluate`: the command and the state derivative.
    fn call(
        &self,
        py: Python<'_>,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &ControllerState,
    ) -> PyResult<(ExtendedInput, ControllerState)> {
        let m = self.names.measurement(py, measurement)?;
        let r = self.names.reference(py, reference)?;
        let x = PyList::new(py, &state.as_slice()[..self.states])?;
        let out = self
            .object
            .bind(py)
            .call_method1("evaluate", (t_s, m, r, x))?;
        let (command, derivative): (Vec<f64>, Vec<f64>) = out.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "controller `{}`: evaluate() must return (command, state_derivative), two sequences of floats",
                self.name
            ))
        })?;
        if command.len() != 4 || derivative.len() != self.states {
            return Err(PyValueError::new_err(format!(
                "controller `{}` at t = {t_s} s: evaluate() returned {} command values (4: T_M2, tau_x, tau_y, tau_z) and {} state derivatives ({} states)",
                self.name,
                command.len(),
                derivative.len(),
                self.states
            )));
        }
        let mut dx = ControllerState::zeros();
        dx.as_mut_slice()[..self.states].copy_from_slice(&derivative);
        let command = ExtendedInput {
            thrust_accel_n_s2: command[0],
            torque_n_m: Vec3::new(command[1], command[2], command[3]),
        };
        Ok((command, dx))
    }
}

impl Controller for PyController {
    fn name(&self) -> &str {
        &self.name
    }

    fn initial_state(
        &self,
        _t_s: f64,
        _measurement: &Measurement,
        _reference: &ReferenceSample,
    ) -> Result<ControllerState, ControlError> {
        Ok(self.initial)
    }

    fn evaluate(
        &self,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &ControllerState,
        applied: Option<&ExtendedInput>,
    ) -> Result<Evaluation, ControlError> {
        if self.error.borrow().is_some() {
            return Err(RAISED);
        }
        if let Some(study) = &self.study {
            if study.stop.load(Ordering::Relaxed) {
                return Err(INTERRUPTED);
            }
        }
        // x1..x6 of Eq. (5) for the barrier usage, with the controllers' model.
        let lin = Linearization::new(
            &self.model,
            &measurement.plant,
            &measurement.thrust,
            reference,
        )?;
        let (command, state_derivative) =
            Python::attach(|py| self.call(py, t_s, measurement, reference, state))
                .map_err(|e| self.fail(e))?;
        Ok(Evaluation {
            // A held evaluation (sampled data, between samples) applies the held input.
            command: applied.copied().unwrap_or(command),
            state_derivative,
            telemetry: Telemetry::of_outputs(lin.outputs, &self.bounds),
        })
    }
}
