//! Why a run stopped.

use crate::control::ControlError;
use crate::math::Short;
use crate::model::ModelError;
use std::fmt;

/// The cause of an early stop.
#[derive(Debug, Clone, PartialEq)]
pub enum StopCause {
    /// The controller could not act (barrier reached, singular map, …).
    Controller(ControlError),
    /// The plant state is outside the model's domain.
    Model(ModelError),
    /// Main-rotor thrust T_M ≤ 0.
    NonPositiveThrust {
        /// T_M, N.
        thrust_n: f64,
    },
    /// A state became NaN or infinite.
    NotFinite {
        /// Which part of the state.
        what: &'static str,
    },
    /// The adaptive integrator could not continue (step size underflow, too many steps).
    Integrator(String),
    /// The run's sink asked to stop (its output failed).
    Aborted,
}

impl fmt::Display for StopCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopCause::Controller(e) => write!(f, "{e}"),
            StopCause::Model(e) => write!(f, "{e}"),
            StopCause::NonPositiveThrust { thrust_n } => {
                write!(
                    f,
                    "main-rotor thrust T_M = {} N is not positive",
                    Short(*thrust_n)
                )
            }
            StopCause::NotFinite { what } => write!(f, "{what} became NaN or infinite"),
            StopCause::Integrator(msg) => write!(f, "integrator failure: {msg}"),
            StopCause::Aborted => write!(f, "aborted by its output"),
        }
    }
}

impl StopCause {
    /// A short machine-readable kind: `barrier`, `controller`, `singular_attitude`, `thrust`,
    /// `flapping`, `nan`, `integrator`, `aborted`.
    pub fn kind(&self) -> &'static str {
        match self {
            StopCause::Controller(ControlError::BarrierReached { .. }) => "barrier",
            StopCause::Controller(ControlError::External { .. }) => "controller",
            StopCause::Controller(ControlError::Model(m)) | StopCause::Model(m) => match m {
                ModelError::SingularPitch { .. } | ModelError::SingularRoll { .. } => {
                    "singular_attitude"
                }
                ModelError::NonPositiveThrust { .. } => "thrust",
                ModelError::FlappingDenominator { .. } => "flapping",
                ModelError::NotFinite { .. } => "nan",
            },
            StopCause::NonPositiveThrust { .. } => "thrust",
            StopCause::NotFinite { .. } => "nan",
            StopCause::Integrator(_) => "integrator",
            StopCause::Aborted => "aborted",
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// Reached the horizon.
    Completed,
    /// Stopped early at `t_s`.
    Stopped {
        /// Time of the stop, s.
        t_s: f64,
        /// Why.
        cause: StopCause,
    },
}

impl fmt::Display for RunStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunStatus::Completed => write!(f, "completed"),
            RunStatus::Stopped { t_s, cause } => {
                write!(f, "stopped at t = {:.4} s: {cause}", Short(*t_s))
            }
        }
    }
}
