//! Controllers: the [`Controller`] interface and the paper's backstepping family.
//!
//! * [`Backstepping`] with [`BarrierKind::Logarithmic`] is the paper's full-state-constrained
//!   BLF + dynamic-surface controller, Eq. (11)–(36), with the observers of Eq. (7), (9);
//! * the same law with [`BarrierKind::Quadratic`] is the comparison baseline, "NDO +
//!   backstepping without the state-constrained scheme" (C_j = I/kb_j², fixed);
//! * [`LinearFeedback`] is "NDO + feedback linearization": the same observers and
//!   linearization with linear feedback on each chain.
//!
//! A controller is a system with its own states (observers, filters, integrators): it reads
//! time, the measured plant state and the reference. A continuous-time one (the default)
//! returns the extended input `[T_M2; τ]` and the derivative of its states; a discrete-time
//! one ([`Timing::Discrete`], e.g. [`CascadePid`]) updates its states at each controller
//! sample and holds a [`Command`] until the next: `[T_M2; τ]`, or the actuators
//! `[T_M, T_T, a, b]` themselves. Nothing here allocates.

mod backstepping;
mod barrier;
mod cascade;
mod gains;
mod law;
pub mod layout;
mod linear;
mod observers;
mod real_law;

pub use backstepping::{lyapunov_of, Backstepping, Eq28Form};
pub use barrier::BarrierKind;
pub use cascade::{CascadeGains, CascadeLimits, CascadePid};
pub use gains::{BacksteppingGains, BarrierBounds};
pub use law::{BacksteppingLaw, Cascade, LawChecks, LawPoint};
pub use linear::{gains_of_poles, LinearFeedback, LinearLaw};
pub use real_law::{Law, LawConfiguration, RealLaw};

use crate::linearization::{ExtendedInput, LinearizedOutputs};
use crate::math::Short;
use crate::math::Vec3;
use crate::model::{Attitude, ModelError, PlantState, RotorInputs, ThrustState};
use crate::num::{Real, V3};
use crate::reference::ReferenceSample;

/// The states the built-in laws' layout holds (the backstepping family uses all of them):
/// the closed loop's fixed-size state has room for this many, and flies a controller that
/// declares more ([`Controller::states`]) on a state sized at run time.
pub const CONTROLLER_STATES: usize = 16;

/// The most states a controller may declare ([`Controller::states`]): a closed-loop state
/// of 14 + 65,536 values is 0.5 MiB, and Dop853 keeps 13 of them.
pub const MAX_STATES: usize = 1 << 16;

/// The internal states of a built-in law (observers, filters), in its fixed layout.
pub type ControllerState<T = f64> = nalgebra::SVector<T, CONTROLLER_STATES>;

/// The 3-vector at `i..i + 3` of a controller state.
#[inline(always)]
pub(crate) fn vec_at<T: Real>(s: &[T], i: usize) -> V3<T> {
    V3::new(s[i], s[i + 1], s[i + 2])
}

/// Writes `v` at `i..i + 3` of a controller state.
#[inline(always)]
pub(crate) fn set_vec<T: Real>(s: &mut [T], i: usize, v: &V3<T>) {
    s[i] = v[0];
    s[i + 1] = v[1];
    s[i + 2] = v[2];
}

/// What the controller measures: the plant and the thrust extension of Eq. (4).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement<T: Real = f64> {
    /// Rigid-body states.
    pub plant: PlantState<T>,
    /// T_M and T_M1.
    pub thrust: ThrustState<T>,
}

/// The tracking errors e1..e6 of Steps 1–6 (also used for barrier usage |e|/kb).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackingErrors<T: Real = f64> {
    /// e1 = x1, m.
    pub e1: V3<T>,
    /// e2 = x2 − x2c, m/s.
    pub e2: V3<T>,
    /// e3 = x3 − x3c, m/s².
    pub e3: V3<T>,
    /// e4 = x4 − x4c, m/s³.
    pub e4: V3<T>,
    /// e5 = x5, rad.
    pub e5: T,
    /// e6 = x6 − x6c, rad/s.
    pub e6: T,
}

impl<T: Real> TrackingErrors<T> {
    /// The 14 components in the order e1x, e1y, e1z, e2x, …, e4z, e5, e6.
    #[inline(always)]
    pub fn to_array(&self) -> [T; 14] {
        // Element by element: no temporary array (a `memcpy` call per use on the lanes).
        let [a, b, c, d] = [&self.e1, &self.e2, &self.e3, &self.e4];
        [
            a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2], d[0], d[1], d[2], self.e5,
            self.e6,
        ]
    }

    /// From the 14 components in the order of [`TrackingErrors::to_array`].
    pub fn from_array(a: &[T; 14]) -> Self {
        let v = |j: usize| V3::new(a[3 * j], a[3 * j + 1], a[3 * j + 2]);
        Self {
            e1: v(0),
            e2: v(1),
            e3: v(2),
            e4: v(3),
            e5: a[12],
            e6: a[13],
        }
    }

    /// The barrier usage |e_ji| / kb_ji of every component against `bounds` (in the order
    /// of [`TrackingErrors::to_array`]; 1.0 is the barrier).
    pub fn usage_of(&self, bounds: &[T; 14]) -> [T; 14] {
        let errors = self.to_array();
        core::array::from_fn(|i| errors[i].abs() / bounds[i])
    }
}

impl TrackingErrors {
    /// The barrier usage |e_ji| / kb_ji of every component (1.0 is the barrier).
    pub fn usage(&self, bounds: &BarrierBounds) -> Self {
        Self::from_array(&self.usage_of(&bounds.to_array()))
    }
}

/// Internal signals of one evaluation, for logging and analysis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Telemetry {
    /// x1..x6 of Eq. (5).
    pub outputs: LinearizedOutputs,
    /// e1..e6.
    pub errors: TrackingErrors,
    /// |e_ji| / kb_ji for every constrained error (1.0 is the barrier).
    pub usage: TrackingErrors,
    /// Filter errors γ2, γ3, γ4 (m/s, m/s², m/s³) of Eq. (15), (20), (25).
    pub filter_errors: [Vec3; 3],
    /// Filter error γ6 of Eq. (33), rad/s.
    pub filter_error_yaw: f64,
    /// d̂1, m/s².
    pub force_estimate_m_s2: Vec3,
    /// d̂2, N·m.
    pub moment_estimate_n_m: Vec3,
}

impl Telemetry {
    /// The telemetry of a controller without virtual controls, filters or observers (a
    /// controller of your own, say): its constrained errors are the outputs x1..x6
    /// themselves (e1 = x1 … e6 = x6), their usage is measured against `bounds`, and the
    /// filter errors and disturbance estimates are zero. With it, such a controller gets
    /// every metric of `helictl run` (see `experiment::run_metrics_of`).
    pub fn of_outputs(outputs: LinearizedOutputs, bounds: &BarrierBounds) -> Self {
        let errors = TrackingErrors {
            e1: outputs.x1,
            e2: outputs.x2,
            e3: outputs.x3,
            e4: outputs.x4,
            e5: outputs.x5,
            e6: outputs.x6,
        };
        Self {
            outputs,
            errors,
            usage: errors.usage(bounds),
            filter_errors: [Vec3::zeros(); 3],
            filter_error_yaw: 0.0,
            force_estimate_m_s2: Vec3::zeros(),
            moment_estimate_n_m: Vec3::zeros(),
        }
    }
}

/// Why a controller could not produce an output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlError {
    /// The model maps are singular at this state.
    Model(ModelError),
    /// A constrained error reached its barrier |e_ji| ≥ kb_ji (the BLF law is undefined).
    BarrierReached {
        /// Which error: "e1" … "e6".
        error: &'static str,
        /// Axis 0, 1, 2 (x, y, z) for vectors, 0 for e5, e6.
        axis: usize,
        /// The value of e_ji.
        value: f64,
        /// The bound kb_ji.
        bound: f64,
    },
    /// A controller defined outside this crate failed; `what` says how (a Python controller
    /// that raised, say: the Python package reports the exception itself beside the stop).
    External {
        /// What failed, in words.
        what: &'static str,
    },
}

impl From<ModelError> for ControlError {
    fn from(e: ModelError) -> Self {
        ControlError::Model(e)
    }
}

impl core::fmt::Display for ControlError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ControlError::Model(e) => e.fmt(f),
            ControlError::BarrierReached {
                error,
                axis,
                value,
                bound,
            } => {
                let axis_name = if error == &"e5" || error == &"e6" {
                    ""
                } else {
                    ["[x]", "[y]", "[z]"][(*axis).min(2)]
                };
                write!(
                    f,
                    "barrier reached: |{error}{axis_name}| = {:.6} ≥ kb = {} (the BLF law is undefined there)",
                    Short(value.abs()),
                    Short(*bound)
                )
            }
            ControlError::External { what } => write!(f, "the controller failed: {what}"),
        }
    }
}

/// One evaluation of a controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// The extended input [T_M2; τ] the controller asks for now. A held evaluation
    /// (`applied` given) may skip the law and return the applied input, as the paper's
    /// controllers do: between samples a sampled-data controller computes nothing new.
    pub command: ExtendedInput,
    /// Internal signals.
    pub telemetry: Telemetry,
}

/// What one integrator stage needs from a controller: no telemetry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage {
    /// The command computed now, or a copy of the `applied` input when one was given (a
    /// held stage of a sampled-data controller computes no new command).
    pub command: ExtendedInput,
    /// The trigonometry of the measured attitude, if the controller computed it: a
    /// simulation whose sensors are ideal reuses it for the plant (same bits, three
    /// `sin_cos` fewer per stage). `None` is always correct.
    pub attitude: Option<Attitude>,
}

/// When a controller computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Timing {
    /// A continuous-time system: evaluated at every integrator stage (or held by a
    /// sampled-data loop), its states integrated with the plant.
    #[default]
    Continuous,
    /// A discrete-time system: [`Controller::update`] at each controller sample (the
    /// scenario's controller rate; sampled-data RK4 only), its states constant between
    /// samples and its [`Controller::held_command`] held until the next.
    Discrete,
}

/// What a controller commands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// The extended input `[T_M2; τ]` of Eq. (4).
    Extended(ExtendedInput),
    /// The actuators `[T_M, T_T, a, b]`: `main_thrust_n` is the main rotor's thrust command,
    /// which the rotor's thrust follows through [`crate::model::ThrustServo`]; T_T, a, b act
    /// at once (`docs/derivation.md` §11).
    Rotor(RotorInputs),
}

impl From<ExtendedInput> for Command {
    fn from(input: ExtendedInput) -> Self {
        Command::Extended(input)
    }
}

/// A feedback controller for the extended plant of Eq. (4).
///
/// Implement it to compare your own controller with the paper's on the same plant,
/// scenario and metrics. A controller declares how many states it has
/// ([`Controller::states`], any number); every method reads them as a slice of that length
/// and writes its results into one (zeroed before the call: write each entry you use). A
/// continuous-time controller implements `initial_state` and `evaluate`; a discrete-time one
/// also `timing`, `update` and `held_command` (its `evaluate` then gives the telemetry at a
/// point; its state derivative is not used).
pub trait Controller {
    /// Short name used in file names and tables (e.g. `"blf"`).
    fn name(&self) -> &str;

    /// How many states the controller has (observers, filters, integrators, a discrete
    /// controller's memory): the length of every `state` slice it is handed. Up to
    /// [`CONTROLLER_STATES`] fly on the closed loop's fixed-size state; more, up to
    /// [`MAX_STATES`], on one sized at run time (the same equations, a few allocations per
    /// step); a run of a controller that declares more stops at t = 0 and says so.
    fn states(&self) -> usize;

    /// Writes the controller states at the start of a run into `state`.
    fn initial_state(
        &self,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &mut [f64],
    ) -> Result<(), ControlError>;

    /// Evaluates the control law, and writes the time derivative of the controller's states
    /// into `derivative`.
    ///
    /// `applied` is the input the plant actually receives when it differs from the one
    /// computed now (sampled-data control holds the last sample's command); observers
    /// integrate with it. `None` means the command computed now is applied.
    fn evaluate(
        &self,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        applied: Option<&ExtendedInput>,
        derivative: &mut [f64],
    ) -> Result<Evaluation, ControlError>;

    /// The part of [`Controller::evaluate`] an integrator stage needs: the command (only when
    /// `applied` is `None`) and the state derivative, which must equal `evaluate`'s bit for
    /// bit. The default calls `evaluate`; override it to skip the telemetry (and the control
    /// law when `applied` is given) on the hot path.
    fn stage(
        &self,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        applied: Option<&ExtendedInput>,
        derivative: &mut [f64],
    ) -> Result<Stage, ControlError> {
        let e = self.evaluate(t_s, measurement, reference, state, applied, derivative)?;
        Ok(Stage {
            command: applied.copied().unwrap_or(e.command),
            attitude: None,
        })
    }

    /// Continuous-time (the default) or discrete-time.
    fn timing(&self) -> Timing {
        Timing::Continuous
    }

    /// A discrete-time controller's update at a controller sample: writes into `next` its
    /// next state from the state at the previous sample (`period_s` ago, or the initial
    /// state at the first). The command it holds until the next sample is
    /// [`Controller::held_command`] of it.
    fn update(
        &self,
        t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        period_s: f64,
        next: &mut [f64],
    ) -> Result<(), ControlError> {
        let _ = (t_s, measurement, reference, state, period_s, next);
        Err(ControlError::External {
            what: "a continuous-time controller has no discrete update",
        })
    }

    /// The command a discrete-time controller holds in `state` (what its last update
    /// computed). A continuous-time controller's is its [`Evaluation::command`]: `None`.
    fn held_command(&self, state: &[f64]) -> Option<Command> {
        let _ = state;
        None
    }

    /// This controller's law written over [`Real`], if it is one of those ([`RealLaw`]: the
    /// backstepping family, the linear baseline): a simulation may then compute it on SIMD
    /// lanes (`sim::lanes`, the same bits).
    fn real_law(&self) -> Option<RealLaw<'_>> {
        None
    }

    /// The controller's part of a Lyapunov function for `telemetry` (for Eq. (37): the
    /// barrier and filter terms; the observer terms need the true disturbances and are added
    /// by the simulation). Computed only when logging. `None` if it has none.
    fn lyapunov(&self, telemetry: &Telemetry) -> Option<f64> {
        let _ = telemetry;
        None
    }
}

impl dyn Controller + '_ {
    /// This controller as the paper's [`Backstepping`], if it is one ([`Controller::real_law`]).
    pub fn as_backstepping(&self) -> Option<&Backstepping> {
        self.real_law()?.backstepping()
    }
}
