//! A controller written in Python, flown by the Rust closed loop.
//!
//! A continuous-time object has `initial_state() -> list[float]` (any number of states) and
//! `evaluate(t, measurement, reference, state) -> (command, state_derivative)`, where
//! `command` is the extended input `[T_M2, tau_x, tau_y, tau_z]` (N/s², N·m) and the dicts
//! are keyed as in [`crate::signals`]. A discrete-time one (it has `update`) has
//! `initial_state()` (any number: the command it holds takes four more) and
//! `update(t, measurement, reference, state, period_s) -> (state, command)`, called at each
//! controller sample; `command` is `[T_M2, tau_x, tau_y, tau_z]`, or the actuators
//! `[T_M, T_T, a, b]` (N, N, rad, rad) when the object's `commands` is `"rotor"`. Its
//! barrier usage is measured on x1..x6 against the scenario's bounds
//! (`Telemetry::of_outputs`), so it gets every metric of `helictl run`. An exception (or a
//! malformed return) stops the run; the first is kept for the caller.

use crate::signals::Names;
use helictl::control::{
    BarrierBounds, Command, ControlError, Controller, Evaluation, Measurement, Telemetry, Timing,
    MAX_STATES,
};
use helictl::linearization::{ExtendedInput, Linearization};
use helictl::math::Vec3;
use helictl::model::{HelicopterParams, RotorInputs};
use helictl::reference::ReferenceSample;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// What a discrete-time Python controller commands.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Commands {
    /// `[T_M2, tau_x, tau_y, tau_z]`.
    Extended,
    /// `[T_M, T_T, a, b]`.
    Rotor,
}

/// Slots of the controller state a discrete-time controller's held command takes (after its
/// own states).
const HELD_SLOTS: usize = 4;

/// What a failed evaluation tells the closed loop; the exception itself is kept.
const RAISED: ControlError = ControlError::External {
    what: "the Python controller raised an exception (see the run's stop)",
};

/// A Python object flown as a [`Controller`].
pub struct PyController {
    name: String,
    object: Py<PyAny>,
    states: usize,
    initial: Vec<f64>,
    /// A discrete-time controller's commands (it has `update`); `None`: continuous-time.
    discrete: Option<Commands>,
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
        let discrete = if object.hasattr("update")? {
            Some(commands_of(name, object)?)
        } else {
            None
        };
        let methods: &[&str] = match discrete {
            Some(_) => &["initial_state", "update"],
            None => &["initial_state", "evaluate"],
        };
        for method in methods {
            if !object.hasattr(*method)? {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "controller `{name}` has no method `{method}`"
                )));
            }
        }
        let initial: Vec<f64> = object.call_method0("initial_state")?.extract()?;
        let room = MAX_STATES - if discrete.is_some() { HELD_SLOTS } else { 0 };
        if initial.len() > room {
            return Err(PyValueError::new_err(format!(
                "controller `{name}`: initial_state() gives {} states, at most {room}",
                initial.len()
            )));
        }
        if let Some(i) = initial.iter().position(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "controller `{name}`: initial_state()[{i}] = {} is not finite",
                initial[i]
            )));
        }
        Ok(Self {
            name: name.to_string(),
            object: object.clone().unbind(),
            states: initial.len(),
            initial,
            discrete,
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
                        initial: Vec::new(),
                        discrete: None,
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

    /// `method(t, measurement, reference, state[, period_s])` of the object: the two
    /// sequences of floats it returns (`shape` names them for the error).
    #[allow(clippy::too_many_arguments)]
    fn call_two(
        &self,
        py: Python<'_>,
        method: &str,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        period_s: Option<f64>,
        shape: &str,
    ) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let m = self.names.measurement(py, measurement)?;
        let r = self.names.reference(py, reference)?;
        let x = PyList::new(py, &state[..self.states])?;
        let object = self.object.bind(py);
        let out = match period_s {
            Some(p) => object.call_method1(method, (t_s, m, r, x, p))?,
            None => object.call_method1(method, (t_s, m, r, x))?,
        };
        out.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "controller `{}`: {method}() must return {shape}, two sequences of floats",
                self.name
            ))
        })
    }

    /// One call of `evaluate`: the command; the state derivative into `derivative`.
    fn call(
        &self,
        py: Python<'_>,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        derivative: &mut [f64],
    ) -> PyResult<ExtendedInput> {
        let shape = "(command, state_derivative)";
        let (command, returned) = self.call_two(
            py,
            "evaluate",
            t_s,
            measurement,
            reference,
            state,
            None,
            shape,
        )?;
        if command.len() != 4 || returned.len() != self.states {
            return Err(PyValueError::new_err(format!(
                "controller `{}` at t = {t_s} s: evaluate() returned {} command values (4: T_M2, tau_x, tau_y, tau_z) and {} state derivatives ({} states)",
                self.name,
                command.len(),
                returned.len(),
                self.states
            )));
        }
        derivative[..self.states].copy_from_slice(&returned);
        Ok(extended(&command))
    }
}

/// `[T_M2, tau_x, tau_y, tau_z]` as the extended input.
fn extended(v: &[f64]) -> ExtendedInput {
    ExtendedInput {
        thrust_accel_n_s2: v[0],
        torque_n_m: Vec3::new(v[1], v[2], v[3]),
    }
}

impl PyController {
    /// One call of `update`: the next states and the command, into `next`.
    #[allow(clippy::too_many_arguments)]
    fn call_update(
        &self,
        py: Python<'_>,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        period_s: f64,
        out: &mut [f64],
    ) -> PyResult<()> {
        let shape = "(state, command)";
        let (next, command) = self.call_two(
            py,
            "update",
            t_s,
            measurement,
            reference,
            state,
            Some(period_s),
            shape,
        )?;
        if next.len() != self.states || command.len() != HELD_SLOTS {
            return Err(PyValueError::new_err(format!(
                "controller `{}` at t = {t_s} s: update() returned {} states ({} states) and {} command values (4: {})",
                self.name,
                next.len(),
                self.states,
                command.len(),
                match self.discrete {
                    Some(Commands::Rotor) => "T_M, T_T, a, b",
                    _ => "T_M2, tau_x, tau_y, tau_z",
                }
            )));
        }
        out[..self.states].copy_from_slice(&next);
        out[self.states..self.states + HELD_SLOTS].copy_from_slice(&command);
        Ok(())
    }

    /// Whether the run must stop before calling Python: an earlier exception, or Ctrl-C.
    fn refused(&self) -> Result<(), ControlError> {
        if self.error.borrow().is_some() {
            return Err(RAISED);
        }
        match &self.study {
            Some(study) if study.stop.load(Ordering::Relaxed) => Err(INTERRUPTED),
            _ => Ok(()),
        }
    }
}

/// `"extended"` (the default) or `"rotor"`, from the object's `commands`.
fn commands_of(name: &str, object: &Bound<'_, PyAny>) -> PyResult<Commands> {
    if !object.hasattr("commands")? {
        return Ok(Commands::Extended);
    }
    let commands: String = object.getattr("commands")?.extract()?;
    match commands.as_str() {
        "extended" => Ok(Commands::Extended),
        "rotor" => Ok(Commands::Rotor),
        other => Err(PyValueError::new_err(format!(
            "controller `{name}`: commands = {other:?}; it is \"extended\" ([T_M2, tau_x, tau_y, tau_z]) or \"rotor\" ([T_M, T_T, a, b])"
        ))),
    }
}

impl Controller for PyController {
    fn name(&self) -> &str {
        &self.name
    }

    /// Its own states, and after them the command a discrete-time one holds.
    fn states(&self) -> usize {
        self.states
            + if self.discrete.is_some() {
                HELD_SLOTS
            } else {
                0
            }
    }

    fn initial_state(
        &self,
        _t_s: f64,
        _measurement: &Measurement,
        _reference: &ReferenceSample,
        state: &mut [f64],
    ) -> Result<(), ControlError> {
        state[..self.initial.len()].copy_from_slice(&self.initial);
        Ok(())
    }

    fn evaluate(
        &self,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        applied: Option<&ExtendedInput>,
        derivative: &mut [f64],
    ) -> Result<Evaluation, ControlError> {
        self.refused()?;
        // x1..x6 of Eq. (5) for the barrier usage, with the controllers' model.
        let lin = Linearization::new(
            &self.model,
            &measurement.plant,
            &measurement.thrust,
            reference,
        )?;
        if self.discrete.is_some() {
            // Telemetry alone: its states move at its samples only.
            return Ok(Evaluation {
                command: applied.copied().unwrap_or_default(),
                telemetry: Telemetry::of_outputs(lin.outputs, &self.bounds),
            });
        }
        let command =
            Python::attach(|py| self.call(py, t_s, measurement, reference, state, derivative))
                .map_err(|e| self.fail(e))?;
        Ok(Evaluation {
            // A held evaluation (sampled data, between samples) applies the held input.
            command: applied.copied().unwrap_or(command),
            telemetry: Telemetry::of_outputs(lin.outputs, &self.bounds),
        })
    }

    fn timing(&self) -> Timing {
        match self.discrete {
            Some(_) => Timing::Discrete,
            None => Timing::Continuous,
        }
    }

    fn update(
        &self,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        period_s: f64,
        next: &mut [f64],
    ) -> Result<(), ControlError> {
        self.refused()?;
        Python::attach(|py| {
            self.call_update(py, t_s, measurement, reference, state, period_s, next)
        })
        .map_err(|e| self.fail(e))
    }

    fn held_command(&self, state: &[f64]) -> Option<Command> {
        let h = state.get(self.states..self.states + HELD_SLOTS)?;
        Some(match self.discrete? {
            Commands::Extended => Command::Extended(extended(h)),
            Commands::Rotor => Command::Rotor(RotorInputs {
                main_thrust_n: h[0],
                tail_thrust_n: h[1],
                flap_a_rad: h[2],
                flap_b_rad: h[3],
            }),
        })
    }
}
