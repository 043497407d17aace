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

use super::closed_loop::Evaluated;
use super::closed_loop::{fixed_part, LoopState};
use super::digital::SensorNoise;
use super::dop853::{Dop853, Dop853Error, Dop853Settings};
use super::rk4::rk4_step_between;
use super::{ClosedLoop, ClosedLoopState, RunStatus, StopCause, CLOSED_LOOP_STATES};
use crate::control::{Command, Measurement};
use crate::linearization::ExtendedInput;
use crate::model::rotor::{body_torque_n_m, rotor_inputs_for_torque};
use nalgebra::{allocator::Allocator, Const, DefaultAllocator, Dim, Dyn};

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

    /// Why these settings cannot fly, if they cannot: a controller period of zero steps
    /// (a scenario's is validated; one built in Rust may not be).
    pub(crate) fn refusal(&self) -> Option<StopCause> {
        matches!(
            self,
            Integrator::Rk4 {
                controller_period_steps: Some(0),
                ..
            }
        )
        .then(|| {
            StopCause::Integrator(
                "controller_period_steps = 0: a controller period is at least one RK4 step".into(),
            )
        })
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
    let d1_err = evaluated.d1_m_s2 - tel.force_estimate_m_s2;
    let d2_err = evaluated.d2_n_m - tel.moment_estimate_n_m;
    let lyapunov = cl.controller.lyapunov(tel).unwrap_or(f64::NAN)
        + 0.5 * (d1_err.norm_squared() + d2_err.norm_squared());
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

/// The constrained error nearest its barrier at (`t_s`, `y`), as "e4[z] at 99.97 % of kb":
/// a barrier approached so closely that the weights C = 1/(kb² − e²) make the right-hand
/// side too stiff to integrate explains a step-size underflow.
fn closest_barrier<D: Dim>(cl: &ClosedLoop, t_s: f64, y: &LoopState<D>) -> Option<String>
where
    DefaultAllocator: Allocator<D>,
{
    let (_, e) = cl.evaluate(t_s, y, None).ok()?;
    let usage = e.evaluation.telemetry.usage.to_array();
    let (i, u) = usage.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    let (name, _) = crate::control::layout::error_label(i);
    Some(format!("{name} at {:.4} % of kb", u * 100.0))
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
    let mut result = RunResult {
        controller: cl.controller.name().to_string(),
        samples: Vec::new(),
        status: RunStatus::Completed,
        rhs_evaluations: 0,
        steps: 0,
    };
    if let Some(cause) = settings.integrator.refusal() {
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
    if cl.dimension() <= CLOSED_LOOP_STATES {
        let fixed = Const::<CLOSED_LOOP_STATES>;
        let one_lane = matches!(settings.integrator, Integrator::Dop853 { .. })
            .then_some(())
            .filter(|()| lane_kernel)
            .and_then(|()| cl.controller.real_law())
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
        let sized = Dyn(cl.dimension());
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

/// The command computed at a controller sample and, for a continuous-time controller, the
/// evaluation that computed it (the point's own when that command is applied at once). A
/// discrete-time controller's update changes its states in `y`.
#[allow(clippy::type_complexity)]
fn sample_command<D: Dim>(
    cl: &ClosedLoop,
    t_s: f64,
    y: &mut LoopState<D>,
    offset: Option<&crate::model::PlantState>,
    period_s: f64,
) -> Result<(Command, Option<(LoopState<D>, Evaluated)>), StopCause>
where
    DefaultAllocator: Allocator<D>,
{
    if cl.is_discrete() {
        return Ok((cl.sample_discrete(t_s, y, offset, period_s)?, None));
    }
    let evaluated = cl.evaluate_with(t_s, y, None, offset)?;
    Ok((
        Command::Extended(evaluated.1.evaluation.command),
        Some(evaluated),
    ))
}

/// `next` after the rate limits on (T_T, a, b), per sample: each moves from the previous
/// sample's by at most rate × period. An extended input's moment is turned into (T_T, a, b)
/// at this sample's T_M and back. Also whether the limits changed it.
pub(super) fn slew(
    cl: &ClosedLoop,
    y: &[f64],
    previous_rotor: &mut Option<crate::model::RotorInputs>,
    next: Command,
    period_s: f64,
) -> (Command, bool) {
    let Some(limits) = cl.actuators.filter(|a| a.has_rotor_rate_limits()) else {
        return (next, false);
    };
    match next {
        Command::Rotor(cmd) => {
            let moved = limits.slew(&previous_rotor.unwrap_or(cmd), &cmd, period_s);
            *previous_rotor = Some(moved);
            (Command::Rotor(moved), moved != cmd)
        }
        Command::Extended(mut input) => {
            let thrust = y[crate::model::PlantState::DIM];
            let Ok(cmd) = rotor_inputs_for_torque(&cl.actuator_model, thrust, &input.torque_n_m)
            else {
                return (next, false);
            };
            let moved = limits.slew(&previous_rotor.unwrap_or(cmd), &cmd, period_s);
            *previous_rotor = Some(moved);
            input.torque_n_m = body_torque_n_m(&cl.actuator_model, &moved);
            (Command::Extended(input), moved != cmd)
        }
    }
}

/// Longest computation delay, in samples.
pub const MAX_DELAY_SAMPLES: u32 = 16;

/// Sampled-data (or plain) RK4 with step `h`, a controller `period` in steps and a `delay`
/// in samples.
fn run_rk4<D: Dim>(
    cl: &ClosedLoop,
    mut y: LoopState<D>,
    settings: &SimulationSettings,
    (h, period, delay): (f64, Option<u32>, u32),
    points: Points,
    result: &mut RunResult,
    sink: &mut Sink,
) where
    DefaultAllocator: Allocator<D>,
{
    let n_steps = (settings.horizon_s / h).round() as u64;
    let log_every = ((settings.output_interval_s / h).round() as u64).max(1);
    let mut hold: Option<Command> = None;
    // Commands waiting out the computation delay (ring buffer, no allocation).
    let delay = delay.min(MAX_DELAY_SAMPLES) as usize;
    let mut pending = [Command::Extended(ExtendedInput::default()); MAX_DELAY_SAMPLES as usize + 1];
    let mut samples_taken = 0usize;
    let mut noise = cl.sensors.as_ref().map(SensorNoise::new);
    let mut previous_rotor: Option<crate::model::RotorInputs> = None;
    let mut offset = cl.sensors.map(|s| s.bias);
    let mut evaluations = 0u64;
    for k in 0..=n_steps {
        let t = k as f64 * h;
        // The closed loop at (t, y) as the plant flies it: the sample for the sink and the
        // first RK4 stage of the step from here.
        let mut here: Option<(LoopState<D>, Evaluated)> = None;
        if let Some(p) = period.filter(|p| k % u64::from(*p) == 0) {
            if let Some(n) = noise.as_mut() {
                offset = Some(n.next_offset());
            }
            evaluations += 1;
            let period_s = h * f64::from(p);
            match sample_command(cl, t, &mut y, offset.as_ref(), period_s) {
                Ok((command, evaluated)) => {
                    let slot = samples_taken % pending.len();
                    pending[slot] = command;
                    let due = samples_taken.saturating_sub(delay) % pending.len();
                    let (next, slewed) = slew(
                        cl,
                        y.as_slice(),
                        &mut previous_rotor,
                        pending[due],
                        period_s,
                    );
                    hold = Some(next);
                    samples_taken += 1;
                    if delay == 0 && !slewed {
                        here = evaluated;
                    }
                }
                Err(cause) => {
                    result.status = RunStatus::Stopped { t_s: t, cause };
                    break;
                }
            }
        }
        let row = k % log_every == 0;
        let wanted = points.wants(row);
        // The first stage of the step from here, and the sample when the sink wants it.
        let first = match here {
            Some((derivative, evaluated)) => Ok((derivative, Some(evaluated))),
            None if wanted => {
                evaluations += 1;
                cl.evaluate_with(t, &y, hold.as_ref(), offset.as_ref())
                    .map(|(derivative, e)| (derivative, Some(e)))
            }
            None => {
                evaluations += 1;
                cl.derivative(t, &y, hold.as_ref(), offset.as_ref())
                    .map(|(derivative, _)| (derivative, None))
            }
        };
        let (k1, here) = match first {
            Ok(first) => first,
            Err(cause) => {
                result.status = RunStatus::Stopped { t_s: t, cause };
                break;
            }
        };
        let handed = here.filter(|_| wanted);
        if handed.is_some_and(|e| sink(&logged(cl, t, &y, e, row)).is_break()) {
            result.status = RunStatus::Stopped {
                t_s: t,
                cause: StopCause::Aborted,
            };
            break;
        }
        if k == n_steps {
            break;
        }
        let t_next = (k + 1) as f64 * h;
        let step = rk4_step_between(t, t_next, &y, Some(&k1), |t, y| {
            evaluations += 1;
            cl.derivative(t, y, hold.as_ref(), offset.as_ref())
                .map(|(derivative, _)| derivative)
        });
        match step {
            Ok(next) => {
                y = next;
                cl.reached(t_next, &y);
            }
            Err(cause) => {
                result.status = RunStatus::Stopped { t_s: t, cause };
                break;
            }
        }
        result.steps += 1;
    }
    result.rhs_evaluations = evaluations;
}

/// Dop853 with tolerances `rtol`, `atol` and at most `max_steps` steps, landing on every
/// output time (and every grid point of in-loop turbulence).
#[allow(clippy::too_many_arguments)]
fn run_dop853<D: Dim>(
    cl: &ClosedLoop,
    y0: LoopState<D>,
    settings: &SimulationSettings,
    (rtol, atol, max_steps): (f64, f64, u32),
    lane: Option<&Rhs<'_, D>>,
    points: Points,
    result: &mut RunResult,
    sink: &mut Sink,
) where
    DefaultAllocator: Allocator<D>,
{
    // One integration over the horizon that lands exactly on every output time (no dense
    // output, no restarts: the last derivative and the step size carry over).
    let bias = cl.sensors.map(|s| s.bias);
    let dt = settings.output_interval_s;
    let n_out = (settings.horizon_s / dt).round().max(1.0) as u64;
    let mut solver = Dop853::new(
        0.0,
        y0,
        Dop853Settings {
            rtol,
            atol,
            max_steps: u64::from(max_steps),
        },
        0.0,
    );
    for k in 0..=n_out {
        let t = (k as f64 * dt).min(settings.horizon_s);
        if k > 0 {
            // To `target`; at a grid point (not a row) the landing point is a metrics point.
            let mut leg = |target: f64, grid: bool| -> Result<(), (f64, StopCause)> {
                advance_dop853(
                    cl,
                    &mut solver,
                    target,
                    lane,
                    &bias,
                    (points, &mut *sink),
                    result,
                )?;
                let y = solver.state();
                if grid && points.wants(false) {
                    let sample = log_sample(cl, target, y, None, bias.as_ref(), false)
                        .map_err(|cause| (target, cause))?;
                    if sink(&sample).is_break() {
                        return Err((target, StopCause::Aborted));
                    }
                }
                cl.reached(target, y);
                Ok(())
            };
            // In-loop turbulence: land on every grid point of its noise before `t` (the
            // metrics read each; one within a billionth of the log interval is `t` itself).
            let mut flown = Ok(());
            while let Some(grid) = cl.next_turbulence_grid_s().filter(|g| *g < t - 1e-9 * dt) {
                flown = leg(grid, true);
                if flown.is_err() {
                    break;
                }
            }
            if let Err((t_s, cause)) = flown.and_then(|()| leg(t, false)) {
                result.status = RunStatus::Stopped { t_s, cause };
                return;
            }
        }
        match log_sample(cl, t, solver.state(), None, bias.as_ref(), true) {
            Ok(s) if sink(&s).is_break() => {
                result.status = RunStatus::Stopped {
                    t_s: t,
                    cause: StopCause::Aborted,
                };
                return;
            }
            Ok(_) => {}
            Err(cause) => {
                result.status = RunStatus::Stopped { t_s: t, cause };
                return;
            }
        }
    }
}

/// Advances `solver` to `target`, handing every accepted point before it to `sink` (not
/// rows); the failure, with its time.
#[allow(clippy::too_many_arguments)]
fn advance_dop853<D: Dim>(
    cl: &ClosedLoop,
    solver: &mut Dop853<D>,
    target: f64,
    lane: Option<&Rhs<'_, D>>,
    bias: &Option<crate::model::PlantState>,
    (points, sink): (Points, &mut Sink),
    result: &mut RunResult,
) -> Result<(), (f64, StopCause)>
where
    DefaultAllocator: Allocator<D>,
{
    let mut point = |t: f64, y: &LoopState<D>| -> Result<(), StopCause> {
        if !points.wants(false) {
            return Ok(());
        }
        let sample = log_sample(cl, t, y, None, bias.as_ref(), false)?;
        match sink(&sample) {
            Flow::Continue(()) => Ok(()),
            Flow::Break(()) => Err(StopCause::Aborted),
        }
    };
    let advanced = solver.advance_observing(
        target,
        |t, y| match lane {
            Some(lane) => lane(t, y),
            None => cl.derivative(t, y, None, bias.as_ref()).map(|(d, _)| d),
        },
        // Every accepted step before the target, for the metrics.
        &mut point,
    );
    let stats = solver.stats();
    result.rhs_evaluations = stats.evaluations;
    result.steps = stats.accepted_steps;
    match advanced {
        Ok(()) => Ok(()),
        Err(Dop853Error::Rhs { t_s, error }) => Err((t_s, error)),
        Err(Dop853Error::StepSizeUnderflow { t_s }) => Err((
            t_s,
            StopCause::Integrator(format!(
                "step size underflow at t = {t_s} s (a singularity or extreme stiffness ahead{})",
                closest_barrier(cl, t_s, solver.state())
                    .map(|b| format!("; closest barrier: {b}"))
                    .unwrap_or_default()
            )),
        )),
        Err(Dop853Error::MaxSteps { t_s, max_steps }) => Err((
            t_s,
            StopCause::Integrator(format!(
                "Stopped at t = {t_s}. Need more than {max_steps} steps (simulation.max_steps)."
            )),
        )),
    }
}
