//! Several runs advanced together, one per SIMD lane: the same results as
//! [`simulate_with`](super::simulate_with), bit for bit, in less time per run.
//!
//! [`simulate_lanes`] integrates `LANES` closed loops in lockstep with sampled-data RK4 —
//! the loop of `run::run_rk4` with its zero-order hold — evaluating their right-hand sides
//! together in `kernel.rs` (the core's own functions at [`Lanes<N>`], with each run's wind,
//! sensors and actuator limits). The time-only signals are computed once per time for what the
//! lanes share (the reference, when they follow one; the sines and cosines of their
//! disturbance frequencies) and per lane for the rest (the disturbance sums). Every point's
//! sample is built per lane from the kernel's telemetry there (`evaluated_of_lane`, bit for
//! bit what `evaluate_with` gives, so the log and the metrics are the scalar ones); every
//! step in which a lane fails one of the scalar path's checks stays scalar (that lane's step is redone by the scalar code, which stops it
//! with the scalar cause and time, or carries it on). [`eligible`] says which runs it takes;
//! Monte Carlo uses it for those and the scalar loop for the rest.

mod kernel;
mod signals;
mod sinusoids;
mod table;

pub use signals::Shared;
pub use table::TimeTable;

use signals::{reference_of_lane, time_signals, time_signals_into, zero_signals, TimeSources};

/// Runs per Monte Carlo batch.
pub const LANES: usize = 4;

use super::digital::{LaneLimits, SensorNoise};
use super::rk4::rk4_step_between;
use super::run::{logged as logged_sample, slew, MAX_DELAY_SAMPLES};
use super::{ClosedLoop, ClosedLoopState, Integrator, RunResult, RunStatus};
use super::{SimulationSettings, Sink, StopCause};
use crate::control::{Backstepping, Command, Measurement};
use crate::linearization::ExtendedInput;
use crate::model::PlantState;
use crate::num::{LaneFlags, Lanes, Real, V3};
use kernel::{LaneModel, LaneState, LaneTelemetry, LaneTimeSignals, NoTelemetry};

/// One run of a batch: its closed loop (whose controller is `controller`) and initial state.
pub struct LaneRun<'a> {
    /// Plant, controller, reference and disturbances.
    pub closed_loop: &'a ClosedLoop<'a>,
    /// The controller of `closed_loop`, by type.
    pub controller: &'a Backstepping,
    /// The plant's initial state.
    pub initial: &'a Measurement,
}

/// Whether [`simulate_lanes`] takes `run` with `settings`: sampled-data RK4 (with or without
/// a computation delay). The kernel takes every closed loop of a [`Backstepping`] controller
/// (either force model, either form of Eq. (28), any wind, sensors and actuator limits).
pub fn eligible(run: &LaneRun, settings: &SimulationSettings) -> bool {
    let _ = run;
    settings.integrator.is_sampled()
}

/// Commands waiting out a computation delay, lane by lane: `run_rk4`'s ring buffer on `N`
/// lanes (the command of sample k is applied from sample k + delay; until then the first).
struct Pending<const N: usize> {
    delay: usize,
    taken: usize,
    ring: [[ExtendedInput; MAX_DELAY_SAMPLES as usize + 1]; N],
}

impl<const N: usize> Pending<N> {
    fn new(delay_samples: u32) -> Self {
        Self {
            delay: delay_samples.min(MAX_DELAY_SAMPLES) as usize,
            taken: 0,
            ring: [[ExtendedInput::default(); MAX_DELAY_SAMPLES as usize + 1]; N],
        }
    }

    /// Lane `i`'s command of this sample in, the command due now out.
    fn put(&mut self, i: usize, command: ExtendedInput) -> ExtendedInput {
        let len = self.ring[i].len();
        self.ring[i][self.taken % len] = command;
        self.ring[i][self.taken.saturating_sub(self.delay) % len]
    }
}

/// Whether `runs` can fly as one batch: each [`eligible`], and what the core holds once
/// per batch the same for all (the configuration branches: the barrier kind of Eq. (11)–(36)'s
/// weights, the form of Eq. (28), the plant's force model, wind or none, sensors or none,
/// actuator limits or none). The one rule that splits a set of runs into batches.
pub fn batchable(runs: &[LaneRun], settings: &SimulationSettings) -> bool {
    let key = |r: &LaneRun| {
        (
            r.controller.barrier,
            r.controller.eq28,
            r.closed_loop.plant.force_model,
            r.closed_loop.disturbance().wind.is_some(),
            r.closed_loop.sensors.is_some(),
            r.closed_loop.actuators.is_some(),
        )
    };
    runs.iter().all(|r| eligible(r, settings)) && runs.iter().all(|r| key(r) == key(&runs[0]))
}

/// One closed loop's right-hand side on one lane of the kernel, for an integrator of its own
/// (Dop853, continuous-time control): bit for bit [`ClosedLoop::derivative`] with no hold.
pub struct OneLane<'a> {
    run: LaneRun<'a>,
    model: LaneModel<1>,
    sources: TimeSources<'a, 1>,
    drag: kernel::DragOf1,
}

impl<'a> OneLane<'a> {
    /// `run` on one lane, if it has ideal sensors and
    /// actuators.
    pub fn new(run: LaneRun<'a>) -> Option<Self> {
        let cl = run.closed_loop;
        let ideal = cl.sensors.is_none() && cl.actuators.is_none();
        ideal.then(|| Self {
            model: lane_model(core::array::from_ref(&run)),
            sources: TimeSources::new(core::array::from_ref(&run), Shared::default()),
            drag: kernel::drag_lanes(core::array::from_ref(&run)),
            run,
        })
    }

    /// d(state)/dt at (`t_s`, `y`); a failed check goes to the scalar path, which gives the
    /// error (or the value).
    pub fn derivative(&self, t_s: f64, y: &ClosedLoopState) -> Result<ClosedLoopState, StopCause> {
        let signals = time_signals(core::array::from_ref(&self.run), &self.sources, t_s, None);
        let lane_y: LaneState<1> = core::array::from_fn(|j| Lanes([y[j]]));
        let mut dy: LaneState<1> = [Lanes([0.0]); super::CLOSED_LOOP_STATES];
        let mut failed = LaneFlags::default();
        let runs = core::array::from_ref(&self.run);
        let imperfect = kernel::Imperfect {
            wind: has_wind(runs).then_some((runs, &self.drag)),
            ..Default::default()
        };
        kernel::derivative(
            &self.model,
            &signals,
            &lane_y,
            None,
            &mut failed,
            &mut dy,
            &mut NoTelemetry,
            imperfect,
        );
        if failed.failed(0) {
            return self.scalar(t_s, y);
        }
        Ok(lane_of(&dy, 0))
    }

    fn scalar(&self, t_s: f64, y: &ClosedLoopState) -> Result<ClosedLoopState, StopCause> {
        self.run
            .closed_loop
            .derivative(t_s, y, None, None)
            .map(|(d, _)| d)
    }
}

/// One kernel evaluation, with `telemetry` when given. One lane uses a kernel compiled
/// without telemetry when none is wanted (nothing kept alive for it: single runs are about
/// 4 % faster); more lanes use one kernel for both (two copies of the wider kernel cost more
/// than they save: a Monte Carlo batch is about 10 % slower with them). Measured with
/// `examples/profile_run`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn evaluate<const N: usize>(
    model: &LaneModel<N>,
    time: &LaneTimeSignals<N>,
    y: &LaneState<N>,
    hold: Option<&ExtendedInput<Lanes<N>>>,
    failed: &mut LaneFlags<N>,
    dy: &mut LaneState<N>,
    telemetry: Option<&mut LaneTelemetry<N>>,
    imperfect: kernel::Imperfect<N>,
) -> ExtendedInput<Lanes<N>> {
    let i = imperfect;
    if N == 1 {
        match telemetry {
            Some(out) => kernel::derivative(model, time, y, hold, failed, dy, out, i),
            None => kernel::derivative(model, time, y, hold, failed, dy, &mut NoTelemetry, i),
        }
    } else {
        let mut out = telemetry;
        kernel::derivative(model, time, y, hold, failed, dy, &mut out, i)
    }
}

/// Whether the runs fly through wind (then every lane's drag is its own, at its state).
fn has_wind(runs: &[LaneRun]) -> bool {
    runs.iter()
        .any(|r| r.closed_loop.disturbance().wind.is_some())
}

/// The fixed data of the runs, per lane.
fn lane_model<const N: usize>(runs: &[LaneRun; N]) -> LaneModel<N> {
    LaneModel::gather(
        |i| &runs[i].closed_loop.plant,
        |i| &runs[i].closed_loop.actuator_model,
        |i| runs[i].controller,
    )
}

/// The scalar state of lane `i`.
fn lane_of<const N: usize>(y: &LaneState<N>, i: usize) -> ClosedLoopState {
    ClosedLoopState::from_fn(|j, _| y[j].0[i])
}

/// Lane `i`'s [`Evaluated`](super::closed_loop::Evaluated) at a controller sample, from the
/// kernel's evaluation there (`k1`, `telemetry`, the `command` in force, the time
/// `signals`): bit for bit what `ClosedLoop::evaluate_with` computes (`tests/lanes.rs`
/// compares whole samples).
fn evaluated_of_lane<const N: usize>(
    run: &LaneRun,
    telemetry: &LaneTelemetry<N>,
    k1: &LaneState<N>,
    command: &ExtendedInput,
    signals: &LaneTimeSignals<N>,
    i: usize,
) -> super::closed_loop::Evaluated {
    use crate::control::{Evaluation, Telemetry, TrackingErrors};
    use crate::linearization::LinearizedOutputs;
    let v = |x: &V3<Lanes<N>>| kernel::lane3(x, i);
    let x = &telemetry.outputs;
    let outputs = LinearizedOutputs {
        x1: v(&x.x1),
        x2: v(&x.x2),
        x3: v(&x.x3),
        x4: v(&x.x4),
        x5: x.x5.0[i],
        x6: x.x6.0[i],
    };
    let e = &telemetry.errors;
    let errors = TrackingErrors {
        e1: v(&e.e1),
        e2: v(&e.e2),
        e3: v(&e.e3),
        e4: v(&e.e4),
        e5: e.e5.0[i],
        e6: e.e6.0[i],
    };
    let derivative = lane_of(k1, i);
    let reference = reference_of_lane(signals, i);
    let (d1_m_s2, d2_n_m) = (v(&telemetry.disturbance.0), v(&telemetry.disturbance.1));
    super::closed_loop::Evaluated {
        derivative,
        evaluation: Evaluation {
            command: *command,
            state_derivative: crate::control::ControllerState::from_fn(|j, _| {
                derivative[super::closed_loop::CONTROLLER + j]
            }),
            telemetry: Telemetry {
                outputs,
                errors,
                usage: errors.usage(&run.controller.gains.bounds),
                filter_errors: telemetry.gamma.0.each_ref().map(v),
                filter_error_yaw: telemetry.gamma.1 .0[i],
                force_estimate_m_s2: v(&telemetry.estimates.0),
                moment_estimate_n_m: v(&telemetry.estimates.1),
            },
        },
        applied: command_of(&telemetry.applied, i),
        rotor: crate::model::RotorInputs {
            main_thrust_n: telemetry.rotor.main_thrust_n.0[i],
            tail_thrust_n: telemetry.rotor.tail_thrust_n.0[i],
            flap_a_rad: telemetry.rotor.flap_a_rad.0[i],
            flap_b_rad: telemetry.rotor.flap_b_rad.0[i],
        },
        reference,
        d1_m_s2,
        d2_n_m,
    }
}

fn command_of<const N: usize>(input: &ExtendedInput<Lanes<N>>, i: usize) -> ExtendedInput {
    ExtendedInput {
        thrust_accel_n_s2: input.thrust_accel_n_s2.0[i],
        torque_n_m: kernel::lane3(&input.torque_n_m, i),
    }
}

/// `out = y + k · c` lane by lane.
fn axpy<const N: usize>(out: &mut LaneState<N>, y: &LaneState<N>, k: &LaneState<N>, c: Lanes<N>) {
    for j in 0..out.len() {
        out[j] = y[j] + k[j] * c;
    }
}

/// Simulates the `LANES` runs over `settings` (every run [`eligible`]; `settings` shared),
/// handing lane i's samples (every point, rows marked) to `sinks[i]`. The results equal `simulate_with`'s for
/// each run, bit for bit, whatever `shared` offers.
pub fn simulate_lanes<const N: usize>(
    runs: &[LaneRun; N],
    settings: &SimulationSettings,
    shared: Shared,
    sinks: &mut [&mut Sink; N],
) -> [RunResult; N] {
    simulate_lanes_counted(runs, settings, shared, sinks).0
}

/// [`simulate_lanes`], and per lane how many steps (controller samples and RK4 steps) the
/// scalar path redid because the lane failed a check there: a run that flies through has
/// none, a run that stops has the one it stops in.
pub fn simulate_lanes_counted<const N: usize>(
    runs: &[LaneRun; N],
    settings: &SimulationSettings,
    shared: Shared,
    sinks: &mut [&mut Sink; N],
) -> ([RunResult; N], [u64; N]) {
    let mut redone = [0u64; N];
    let mut results: [RunResult; N] = core::array::from_fn(|i| RunResult {
        controller: runs[i].closed_loop.controller.name().to_string(),
        samples: Vec::new(),
        status: RunStatus::Completed,
        rhs_evaluations: 0,
        steps: 0,
    });
    let Integrator::Rk4 {
        step_s: h,
        controller_period_steps: Some(period),
        delay_samples,
    } = settings.integrator
    else {
        return (results, redone);
    };
    if period == 0 {
        // No controller samples (`eligible` refuses such settings): nothing flies.
        for r in &mut results {
            r.status = RunStatus::Stopped {
                t_s: 0.0,
                cause: StopCause::Integrator("controller_period_steps = 0".into()),
            };
        }
        return (results, redone);
    }
    let mut pending = Pending::<N>::new(delay_samples);
    // Per-sample rate limits on (T_T, a, b), and each lane's inputs at the last sample.
    let rate_limited = runs.iter().any(|r| {
        r.closed_loop
            .actuators
            .is_some_and(|a| a.has_rotor_rate_limits())
    });
    let mut previous_rotor: [Option<crate::model::RotorInputs>; N] = [None; N];
    let mut telemetry_first = LaneTelemetry::default();
    let mut alive = [true; N];
    let mut start = [ClosedLoopState::zeros(); N];
    for i in 0..N {
        match runs[i].closed_loop.initial_state(0.0, runs[i].initial) {
            Ok(y) => start[i] = y,
            Err(cause) => {
                results[i].status = RunStatus::Stopped { t_s: 0.0, cause };
                alive[i] = false;
            }
        }
    }
    let model = lane_model(runs);
    let mut y: LaneState<N> = core::array::from_fn(|j| Lanes::from_fn(|i| start[i][j]));
    let n_steps = (settings.horizon_s / h).round() as u64;
    let log_every = ((settings.output_interval_s / h).round() as u64).max(1);
    let mut hold: [ExtendedInput; N] = [ExtendedInput::default(); N];
    let stop = |results: &mut [RunResult; N],
                alive: &mut [bool; N],
                i: usize,
                t_s: f64,
                cause: super::StopCause| {
        results[i].status = RunStatus::Stopped { t_s, cause };
        alive[i] = false;
    };
    let shared = Shared {
        table: shared.table.filter(|t| t.fits(settings)),
        ..shared
    };
    let sources = TimeSources::new(runs, shared);
    let drag = kernel::drag_lanes(runs);
    let wind = has_wind(runs).then_some((runs, &drag));
    // What each run's sensors add (the bias, plus noise drawn at each sample).
    let mut noise: [Option<SensorNoise>; N] =
        core::array::from_fn(|i| runs[i].closed_loop.sensors.as_ref().map(SensorNoise::new));
    let mut offsets: [Option<PlantState>; N] =
        core::array::from_fn(|i| runs[i].closed_loop.sensors.map(|s| s.bias));
    let mut offset_lanes = offset_lanes_of(&offsets);
    let limits: Option<LaneLimits<N>> = runs[0].closed_loop.actuators.map(|_| {
        LaneLimits::new(core::array::from_fn(|i| {
            runs[i].closed_loop.actuators.unwrap_or_default()
        }))
    });
    let signals = |t_s: f64, row: usize, out: &mut LaneTimeSignals<N>| {
        time_signals_into(runs, &sources, t_s, Some(row), out)
    };
    // The signals at t and at t + h alternate between two buffers (filled in place).
    let (mut buffer_t, mut buffer_next, mut signals_mid) =
        (zero_signals(), zero_signals(), zero_signals());
    let (mut signals_t, mut signals_next) = (&mut buffer_t, &mut buffer_next);
    signals(0.0, 0, signals_t);
    let zero_state: LaneState<N> = [Lanes::splat(0.0); super::CLOSED_LOOP_STATES];
    let (mut k1, mut k2, mut k3, mut k4, mut stage) =
        (zero_state, zero_state, zero_state, zero_state, zero_state);
    let mut telemetry = LaneTelemetry::default();
    for k in 0..=n_steps {
        if !alive.iter().any(|a| *a) {
            break;
        }
        let t = k as f64 * h;
        let sampled = k % u64::from(period) == 0;
        let row = k % log_every == 0;
        // The closed loop at (t, y) as the plant flies it: the command at a sample, each
        // lane's sample for its sink, and the first RK4 stage of the step from here.
        if sampled && noise.iter().any(Option::is_some) {
            for (offset, n) in offsets.iter_mut().zip(&mut noise) {
                if let Some(n) = n {
                    *offset = Some(n.next_offset());
                }
            }
            offset_lanes = offset_lanes_of(&offsets);
        }
        let imperfect = kernel::Imperfect {
            wind,
            sensor_offset: offset_lanes.as_ref(),
            actuators: limits.as_ref(),
        };
        // With a computation delay or per-sample rate limits, the sample's own command is not
        // what the plant flies at once (`run_rk4`): the sample's evaluation gives it, the
        // delay and the slew make the command held, and a lane whose held command differs
        // from it (delayed, or slewed) evaluates the point again with the held one.
        let second = sampled && (pending.delay > 0 || rate_limited);
        let mut first_look = [false; N];
        let mut scalar_first: [Option<super::closed_loop::Evaluated>; N] = [None; N];
        let mut computed = ExtendedInput::<Lanes<N>>::default();
        if second {
            let mut failed_now = LaneFlags::<N>::default();
            computed = evaluate(
                &model,
                signals_t,
                &y,
                None,
                &mut failed_now,
                &mut k2,
                Some(&mut telemetry_first),
                imperfect,
            );
            for i in 0..N {
                if !alive[i] {
                    continue;
                }
                results[i].rhs_evaluations += 1;
                let command = if failed_now.failed(i) {
                    redone[i] += 1;
                    let cl = runs[i].closed_loop;
                    match cl.evaluate_with(t, &lane_of(&y, i), None, offsets[i].as_ref()) {
                        Ok(e) => {
                            scalar_first[i] = Some(e);
                            e.evaluation.command
                        }
                        Err(cause) => {
                            stop(&mut results, &mut alive, i, t, cause);
                            continue;
                        }
                    }
                } else {
                    command_of(&computed, i)
                };
                let due = pending.put(i, command);
                let period_s = h * f64::from(period);
                let (next, slewed) = slew(
                    runs[i].closed_loop,
                    &lane_of(&y, i),
                    &mut previous_rotor[i],
                    Command::Extended(due),
                    period_s,
                );
                if let Command::Extended(e) = next {
                    hold[i] = e;
                }
                first_look[i] = pending.delay == 0 && !slewed;
            }
            pending.taken += 1;
        }
        let mut failed = LaneFlags::<N>::default();
        let held_lanes = (!sampled || second).then(|| kernel::input_of(&hold));
        let command = evaluate(
            &model,
            signals_t,
            &y,
            held_lanes.as_ref(),
            &mut failed,
            &mut k1,
            Some(&mut telemetry),
            imperfect,
        );
        // Sinks that ask to stop, handled after the loop (a stop inside it slows the whole
        // loop's code by several per cent).
        let mut broke = [false; N];
        for i in 0..N {
            if !alive[i] {
                continue;
            }
            let cl = runs[i].closed_loop;
            let y_i = lane_of(&y, i);
            let evaluated = if first_look[i] {
                // The sample's own evaluation is the point's (its command flies at once).
                match scalar_first[i] {
                    Some(evaluated) => {
                        set_lane(&mut k1, i, &evaluated.derivative);
                        evaluated
                    }
                    None => {
                        set_lane(&mut k1, i, &lane_of(&k2, i));
                        let own = command_of(&computed, i);
                        evaluated_of_lane(&runs[i], &telemetry_first, &k1, &own, signals_t, i)
                    }
                }
            } else if failed.failed(i) {
                results[i].rhs_evaluations += 1;
                // The scalar path names the cause (or finds none).
                redone[i] += 1;
                let hold_i = (!sampled || second).then_some(Command::Extended(hold[i]));
                match cl.evaluate_with(t, &y_i, hold_i.as_ref(), offsets[i].as_ref()) {
                    Ok(evaluated) => {
                        set_lane(&mut k1, i, &evaluated.derivative);
                        evaluated
                    }
                    Err(cause) => {
                        stop(&mut results, &mut alive, i, t, cause);
                        continue;
                    }
                }
            } else {
                results[i].rhs_evaluations += 1;
                let commanded = if sampled && !second {
                    command_of(&command, i)
                } else {
                    hold[i]
                };
                evaluated_of_lane(&runs[i], &telemetry, &k1, &commanded, signals_t, i)
            };
            if sampled && !second {
                hold[i] = evaluated.evaluation.command;
            }
            broke[i] = sinks[i](&logged_sample(cl, t, &y_i, evaluated, row)).is_break();
        }
        for (i, _) in broke.iter().enumerate().filter(|(_, b)| **b) {
            stop(&mut results, &mut alive, i, t, StopCause::Aborted);
        }
        if k == n_steps || !alive.iter().any(|a| *a) {
            break;
        }
        // rk4_step_between, lane by lane.
        let t_next = (k + 1) as f64 * h;
        let hh = t_next - t;
        let mid = t + 0.5 * hh;
        // Step 0 is a sample: from here on every lane holds a command.
        let hold_lanes = kernel::input_of(&hold);
        let hold_arg = Some(&hold_lanes);
        let mut failed = LaneFlags::<N>::default();
        // The three held stages of RK4.
        let held_stage = |signals: &LaneTimeSignals<N>,
                          at: &LaneState<N>,
                          failed: &mut LaneFlags<N>,
                          out: &mut LaneState<N>| {
            evaluate(&model, signals, at, hold_arg, failed, out, None, imperfect);
        };
        signals(mid, 2 * k as usize + 1, &mut signals_mid);
        axpy(&mut stage, &y, &k1, Lanes::splat(0.5 * hh));
        held_stage(&signals_mid, &stage, &mut failed, &mut k2);
        axpy(&mut stage, &y, &k2, Lanes::splat(0.5 * hh));
        held_stage(&signals_mid, &stage, &mut failed, &mut k3);
        signals(t_next, 2 * k as usize + 2, signals_next);
        axpy(&mut stage, &y, &k3, Lanes::splat(hh));
        held_stage(signals_next, &stage, &mut failed, &mut k4);
        let two = Lanes::splat(2.0);
        let sixth = Lanes::splat(hh / 6.0);
        // `stage` keeps the state at the start of the step.
        stage = y;
        for j in 0..y.len() {
            y[j] += (k1[j] + (k2[j] + k3[j]) * two + k4[j]) * sixth;
        }
        for i in 0..N {
            if !alive[i] {
                set_lane(&mut y, i, &lane_of(&stage, i));
                continue;
            }
            if !failed.failed(i) {
                results[i].rhs_evaluations += 3;
                results[i].steps += 1;
                continue;
            }
            // The scalar step, with the scalar counts.
            redone[i] += 1;
            let cl = runs[i].closed_loop;
            let y_i = lane_of(&stage, i);
            let k1_i = Some(lane_of(&k1, i));
            let hold_i = Some(Command::Extended(hold[i]));
            let offset_i = offsets[i];
            let mut evaluations = 0u64;
            let step = rk4_step_between(t, t_next, &y_i, k1_i.as_ref(), |t, y| {
                evaluations += 1;
                cl.derivative(t, y, hold_i.as_ref(), offset_i.as_ref())
                    .map(|(d, _)| d)
            });
            results[i].rhs_evaluations += evaluations;
            match step {
                Ok(next) => {
                    set_lane(&mut y, i, &next);
                    results[i].steps += 1;
                }
                Err(cause) => {
                    set_lane(&mut y, i, &y_i);
                    stop(&mut results, &mut alive, i, t, cause);
                }
            }
        }
        if wind.is_some() {
            // The in-loop turbulence of each run draws the grid points the step passed.
            for i in (0..N).filter(|i| alive[*i]) {
                runs[i].closed_loop.reached(t_next, &lane_of(&y, i));
            }
        }
        core::mem::swap(&mut signals_t, &mut signals_next);
    }
    (results, redone)
}

/// The sensors' offsets on the lanes (`None` for ideal sensors: a batch has sensors in
/// every lane or in none).
fn offset_lanes_of<const N: usize>(
    offsets: &[Option<PlantState>; N],
) -> Option<PlantState<Lanes<N>>> {
    offsets[0]?;
    let mut values = [[0.0; 12]; N];
    for (v, o) in values.iter_mut().zip(offsets) {
        o.unwrap_or_default().write_to(v);
    }
    let lanes: [Lanes<N>; 12] = core::array::from_fn(|j| Lanes::from_fn(|i| values[i][j]));
    Some(PlantState::from_slice(&lanes))
}

fn set_lane<const N: usize>(y: &mut LaneState<N>, i: usize, v: &ClosedLoopState) {
    for j in 0..y.len() {
        y[j].0[i] = v[j];
    }
}
