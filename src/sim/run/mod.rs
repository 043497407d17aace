//! The simulation loop: integrate the closed loop, check the stop conditions, keep the log.
//!
//! Two integrators:
//!
//! * [`Integrator::Dop853`] — continuous-time control (the controller is evaluated at every
//!   stage) with the adaptive Dormand–Prince 8(5,3) method ([`super::dop853`]): the accuracy
//!   reference. Its steps land exactly on every log time.
//! * [`Integrator::Rk4`] — fixed-step RK4. With `controller_period_steps = Some(n)` it is
//!   sampled-data control: every n steps the controller is evaluated on the current state
//!   and its extended input [T_M2; τ] is held (zero-order hold) until the next sample, while
//!   the controller's own states (observers, filters) keep integrating with the plant using
//!   that held input. With `None` the controller is evaluated at every RK4 stage.
//!
//! A failure of the right-hand side (barrier reached, singular attitude, T_M ≤ 0, NaN)
//! stops the run: the log keeps everything up to the last good point and the
//! [`RunStatus`] says when and why.

mod dop853_loop;
mod grid;
mod rk4_loop;

use super::closed_loop::Evaluated;
use super::closed_loop::{fixed_part, LoopState};
use super::{ClosedLoop, ClosedLoopState, RunStatus, StopCause, CLOSED_LOOP_STATES};
use crate::control::{Command, Measurement};
use crate::math::Short;
use crate::num::{norm_squared, Real, V3};
use dop853_loop::run_dop853;
pub use grid::MAX_DELAY_SAMPLES;
pub(crate) use grid::{fly_grid, DelayLine, Grid, Lockstep};
use nalgebra::{allocator::Allocator, Const, DefaultAllocator, Dim, Dyn};
use rk4_loop::run_rk4;
pub(crate) use rk4_loop::{slew, ScalarRun};

/// Why a computation delay cannot fly without controller samples (RK4 at every stage, or
/// Dop853).
pub const DELAY_NEEDS_SAMPLES: &str = "a computation delay needs sampled-data control: RK4 \
    with a controller period (a scenario's controller_rate_hz)";

/// Which integrator and, for RK4, which control timing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Fixed-step RK4.
    Rk4 {
        /// Step, s.
        step_s: f64,
        /// Controller period in steps (sampled-data, zero-order hold), or `None` for
        /// continuous-time control evaluated at every stage.
        controller_period_steps: Option<u32>,
        /// Computation delay in whole samples: the command computed at sample k is applied
        /// from sample k + delay (sampled-data only; before that the first command is held).
        delay_samples: u32,
    },
    /// Adaptive Dop853, continuous-time control.
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest number of steps before giving up.
        max_steps: u32,
    },
}

impl Integrator {
    /// True for sampled-data control: RK4 with a controller period of at least one step (the
    /// controller samples a discrete-time controller needs, where sensor noise is drawn).
    pub fn is_sampled(&self) -> bool {
        matches!(
            self,
            Integrator::Rk4 {
                controller_period_steps: Some(p),
                ..
            } if *p > 0
        )
    }

    /// Why this integrator cannot fly, if it cannot, and the field that says so: a step
    /// that is not a positive finite time, a controller period of zero steps, a computation
    /// delay longer than [`MAX_DELAY_SAMPLES`] or without controller samples, tolerances
    /// that are not positive and finite. The one home of these rules: a scenario's
    /// validation asks it too (`simulation.<field>`).
    pub fn refusal(&self) -> Option<(&'static str, String)> {
        match *self {
            Integrator::Rk4 { step_s, .. } if !(step_s.is_finite() && step_s > 0.0) => Some((
                "step_s",
                format!("step_s = {}: an RK4 step is a positive, finite time", Short(step_s)),
            )),
            Integrator::Rk4 {
                controller_period_steps: Some(0),
                ..
            } => Some((
                "controller_period_steps",
                "controller_period_steps = 0: a controller period is at least one RK4 step".into(),
            )),
            Integrator::Rk4 { delay_samples, .. } if delay_samples > MAX_DELAY_SAMPLES => Some((
                "delay_samples",
                format!("delay_samples = {delay_samples} exceeds the longest delay, {MAX_DELAY_SAMPLES} samples"),
            )),
            Integrator::Rk4 {
                controller_period_steps: None,
                delay_samples: 1..,
                ..
            } => Some((
                "delay_samples",
                DELAY_NEEDS_SAMPLES.into(),
            )),
            Integrator::Dop853 { rtol, atol, .. }
                if !(rtol.is_finite() && rtol > 0.0 && atol.is_finite() && atol > 0.0) =>
            {
                Some((
                    "rtol",
                    format!("rtol = {}, atol = {}: Dop853's tolerances are positive and finite", Short(rtol), Short(atol)),
                ))
            }
            _ => None,
        }
    }
}

/// Horizon, log interval and integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationSettings {
    /// Final time, s.
    pub horizon_s: f64,
    /// Interval between logged samples, s.
    pub output_interval_s: f64,
    /// Integrator.
    pub integrator: Integrator,
}

impl SimulationSettings {
    /// Why these settings cannot fly, if they cannot (every run stops at t = 0 with it): a
    /// horizon that is not a finite time ≥ 0, a log interval that is not a positive finite
    /// time, or [`Integrator::refusal`]'s reasons. Each would make the loop's step count
    /// infinite or meaningless.
    pub fn refusal(&self) -> Option<StopCause> {
        let (horizon, interval) = (self.horizon_s, self.output_interval_s);
        if !(horizon.is_finite() && horizon >= 0.0) {
            let why = format!(
                "horizon_s = {}: a horizon is a finite time ≥ 0 s",
                Short(horizon)
            );
            return Some(StopCause::Integrator(why));
        }
        if !(interval.is_finite() && interval > 0.0) {
            let why = format!(
                "output_interval_s = {}: a log interval is a positive, finite time",
                Short(interval)
            );
            return Some(StopCause::Integrator(why));
        }
        let (_, why) = self.integrator.refusal()?;
        Some(StopCause::Integrator(why))
    }
}

/// What a sink answers after each sample: go on, or stop the run there (its output
/// failed, say); a run stopped so ends with [`StopCause::Aborted`].
pub type Flow = core::ops::ControlFlow<()>;

/// Where a run hands its samples: every point the integrator accepts (each RK4 step, each
/// controller sample, each accepted Dop853 step), in time order. Those with
/// [`LogSample::row`] are the log (the time series at the output rate); metrics read all.
pub type Sink<'a> = dyn FnMut(&LogSample) -> Flow + 'a;

/// Which points a run hands its sink.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Points {
    /// Every point the integrator accepts, rows marked (what metrics read).
    #[default]
    Every,
    /// The log's rows alone ([`LogSample::row`]): between them the loops build no sample
    /// (no telemetry, no V of Eq. (37)); the rows and the run are the same bits.
    Rows,
}

impl Points {
    /// Whether the sink takes a point that is a row of the log (`row`) or not.
    pub fn wants(self, row: bool) -> bool {
        row || self == Points::Every
    }
}

/// One instant of a run.
#[derive(Debug, Clone, Copy)]
pub struct LogSample {
    /// Time, s.
    pub t_s: f64,
    /// A row of the log (a point of the output grid); `false` at the integrator's other
    /// points, which metrics read and the time series leaves out.
    pub row: bool,
    /// The closed-loop state: the plant, the thrust extension and the controller's states
    /// (the first [`crate::control::CONTROLLER_STATES`] of a controller that declares more).
    pub state: ClosedLoopState,
    /// Everything the right-hand side computed there.
    pub evaluated: Evaluated,
    /// V(t) of Eq. (37), with the observer terms from the true disturbances.
    pub lyapunov: f64,
    /// The air around the plant: wind, turbulence, airspeed, altitude.
    pub air: crate::disturbance::AirSample,
}

/// The outcome of one run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The controller's name.
    pub controller: String,
    /// The log, up to the end or the stop.
    pub samples: Vec<LogSample>,
    /// Completed or stopped.
    pub status: RunStatus,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Integrator steps taken (accepted).
    pub steps: u64,
}

impl RunResult {
    /// `cl`'s result before it flies: completed, nothing logged or counted.
    pub fn before_flight(cl: &ClosedLoop) -> Self {
        Self {
            controller: cl.controller.name().to_string(),
            samples: Vec::new(),
            status: RunStatus::Completed,
            rhs_evaluations: 0,
            steps: 0,
        }
    }
}

pub(super) fn log_sample<D: Dim>(
    cl: &ClosedLoop,
    t_s: f64,
    y: &LoopState<D>,
    hold: Option<&Command>,
    sensor_offset: Option<&crate::model::PlantState>,
    row: bool,
) -> Result<LogSample, StopCause>
where
    DefaultAllocator: Allocator<D>,
{
    let (_, evaluated) = cl.evaluate_with(t_s, y, hold, sensor_offset)?;
    Ok(logged(cl, t_s, y, evaluated, row))
}

/// V of Eq. (37) from the controller's terms (NaN for a controller without them) and the
/// observers' ½(|d1 − d̂1|² + |d2 − d̂2|²), the true disturbances' errors.
#[inline(always)]
pub(crate) fn with_observer_terms<T: Real>(
    controller: Option<T>,
    d1_error: &V3<T>,
    d2_error: &V3<T>,
) -> T {
    controller.unwrap_or(T::splat(f64::NAN))
        + T::splat(0.5) * (norm_squared(d1_error) + norm_squared(d2_error))
}

/// The sample of `evaluated` (what `ClosedLoop::evaluate_with` gives at (`t_s`, `y`)):
/// with V of Eq. (37).
pub(super) fn logged<D: Dim>(
    cl: &ClosedLoop,
    t_s: f64,
    y: &LoopState<D>,
    evaluated: Evaluated,
    row: bool,
) -> LogSample
where
    DefaultAllocator: Allocator<D>,
{
    let tel = &evaluated.evaluation.telemetry;
    let lyapunov = with_observer_terms(
        cl.controller.lyapunov(tel),
        &(evaluated.d1_m_s2 - tel.force_estimate_m_s2),
        &(evaluated.d2_n_m - tel.moment_estimate_n_m),
    );
    let plant =
        crate::model::PlantState::from_slice(&y.as_slice()[..crate::model::PlantState::DIM]);
    LogSample {
        t_s,
        row,
        air: cl
            .disturbance()
            .air_at(t_s, &plant, &cl.turbulence_uvw(t_s)),
        state: fixed_part(y),
        evaluated,
        lyapunov,
    }
}

/// Simulates the closed loop from `initial` over the settings' horizon, keeping the log.
pub fn simulate(
    cl: &ClosedLoop,
    initial: &Measurement,
    settings: &SimulationSettings,
) -> RunResult {
    keeping_the_log(settings, |sink| {
        simulate_points(cl, initial, settings, Points::Rows, sink)
    })
}

/// [`simulate`] always on the scalar reference path ([`simulate_reference_with`]).
pub fn simulate_reference(
    cl: &ClosedLoop,
    initial: &Measurement,
    settings: &SimulationSettings,
) -> RunResult {
    keeping_the_log(settings, |sink| {
        simulate_on(cl, initial, settings, Points::Rows, sink, false)
    })
}

/// Runs `run`, keeping the rows of its log in `RunResult::samples`; room for the rows
/// `settings` asks for is taken once, up front (up to a million; a longer log grows as it
/// goes).
fn keeping_the_log(
    settings: &SimulationSettings,
    run: impl FnOnce(&mut Sink) -> RunResult,
) -> RunResult {
    let expected = settings.horizon_s / settings.output_interval_s.max(f64::MIN_POSITIVE) + 2.0;
    let capacity = if expected.is_finite() {
        expected.clamp(0.0, 1e6) as usize
    } else {
        0
    };
    let mut samples = Vec::with_capacity(capacity);
    let mut result = run(&mut |s| {
        if s.row {
            samples.push(*s);
        }
        Flow::Continue(())
    });
    result.samples = samples;
    result
}

/// Simulates the closed loop, handing every accepted point to `sink` instead of keeping it
/// (`RunResult::samples` stays empty): memory does not grow with the horizon.
///
/// A run of the paper's controllers that the lane kernel takes ([`super::lanes`]) evaluates
/// its right-hand side there, on one lane: sampled-data RK4 through
/// [`super::lanes::simulate_lanes`], Dop853 through [`super::lanes::OneLane`]. Every other
/// run, and [`simulate_reference_with`] always, use the scalar path. Both give the same bits
/// (`tests/lanes.rs`).
pub fn simulate_with(
    cl: &ClosedLoop,
    initial: &Measurement,
    settings: &SimulationSettings,
    sink: &mut Sink,
) -> RunResult {
    simulate_points(cl, initial, settings, Points::Every, sink)
}

/// [`simulate_with`] handing `sink` the `points` asked for.
pub fn simulate_points(
    cl: &ClosedLoop,
    initial: &Measurement,
    settings: &SimulationSettings,
    points: Points,
    sink: &mut Sink,
) -> RunResult {
    if let Some(controller) = cl.controller.real_law() {
        let run = super::lanes::LaneRun {
            closed_loop: cl,
            controller,
            initial,
        };
        if super::lanes::eligible(&run, settings) {
            let ([result], _) = super::lanes::simulate_lanes_counted(
                &[run],
                settings,
                super::lanes::Shared::default(),
                points,
                &mut [sink],
            );
            return result;
        }
    }
    if cl.is_discrete() {
        let held = super::lanes::simulate_held(
            &[cl],
            [initial],
            settings,
            super::lanes::Shared::default(),
            points,
            &mut [sink],
        );
        if let Some([result]) = held {
            return result;
        }
    }
    simulate_on(cl, initial, settings, points, sink, true)
}

/// [`simulate_with`] always on the scalar path written as the equations read (the reference
/// the lane kernel is tested against).
pub fn simulate_reference_with(
    cl: &ClosedLoop,
    initial: &Measurement,
    settings: &SimulationSettings,
    sink: &mut Sink,
) -> RunResult {
    simulate_on(cl, initial, settings, Points::Every, sink, false)
}

/// The loops of `run_rk4` and `run_dop853`; with `lane_kernel`, Dop853 evaluates the paper's
/// controllers on one lane of the kernel when it takes them (the same bits).
fn simulate_on(
    cl: &ClosedLoop,
    initial: &Measurement,
    settings: &SimulationSettings,
    points: Points,
    sink: &mut Sink,
    lane_kernel: bool,
) -> RunResult {
    let mut result = RunResult::before_flight(cl);
    if let Some(cause) = settings.refusal() {
        result.status = RunStatus::Stopped { t_s: 0.0, cause };
        return result;
    }
    if cl.is_discrete() && !settings.integrator.is_sampled() {
        let cause = StopCause::Integrator(format!(
            "{} is a discrete-time controller: it needs controller samples (RK4 with a controller period)",
            cl.controller.name()
        ));
        result.status = RunStatus::Stopped { t_s: 0.0, cause };
        return result;
    }
    let dimension = match cl.dimension() {
        Ok(d) => d,
        Err(cause) => {
            result.status = RunStatus::Stopped { t_s: 0.0, cause };
            return result;
        }
    };
    if dimension <= CLOSED_LOOP_STATES {
        let fixed = Const::<CLOSED_LOOP_STATES>;
        let dop853 = matches!(settings.integrator, Integrator::Dop853 { .. });
        let one_lane = (lane_kernel && dop853)
            .then(|| cl.controller.real_law())
            .flatten()
            .and_then(|controller| {
                super::lanes::OneLane::new(super::lanes::LaneRun {
                    closed_loop: cl,
                    controller,
                    initial,
                })
            });
        let lane = one_lane
            .as_ref()
            .map(|lane| move |t: f64, y: &ClosedLoopState| lane.derivative(t, y));
        let lane = lane
            .as_ref()
            .map(|f| f as &Rhs<'_, Const<CLOSED_LOOP_STATES>>);
        fly(
            cl,
            fixed,
            initial,
            settings,
            (points, sink),
            lane,
            &mut result,
        );
    } else {
        let sized = Dyn(dimension);
        fly(
            cl,
            sized,
            initial,
            settings,
            (points, sink),
            None,
            &mut result,
        );
    }
    result
}

/// A right-hand side in place of [`ClosedLoop::derivative`] (the lane kernel's, on one lane).
type Rhs<'a, D> = dyn Fn(f64, &LoopState<D>) -> Result<LoopState<D>, StopCause> + 'a;

/// The run on a closed-loop state of dimension `dim`, by the settings' integrator (Dop853's
/// right-hand side `lane` when given).
fn fly<D: Dim>(
    cl: &ClosedLoop,
    dim: D,
    initial: &Measurement,
    settings: &SimulationSettings,
    (points, sink): (Points, &mut Sink),
    lane: Option<&Rhs<'_, D>>,
    result: &mut RunResult,
) where
    DefaultAllocator: Allocator<D>,
{
    let y0 = match cl.initial_state_in(dim, 0.0, initial) {
        Ok(y) => y,
        Err(cause) => {
            result.status = RunStatus::Stopped { t_s: 0.0, cause };
            return;
        }
    };
    match settings.integrator {
        Integrator::Rk4 {
            step_s,
            controller_period_steps,
            delay_samples,
        } => run_rk4(
            cl,
            y0,
            settings,
            (step_s, controller_period_steps, delay_samples),
            points,
            result,
            sink,
        ),
        Integrator::Dop853 {
            rtol,
            atol,
            max_steps,
        } => run_dop853(
            cl,
            y0,
            settings,
            (rtol, atol, max_steps),
            lane,
            points,
            result,
            sink,
        ),
    }
}
