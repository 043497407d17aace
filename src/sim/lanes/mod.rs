//! Several runs advanced together, one per SIMD lane: the same results as
//! [`simulate_with`](super::simulate_with), bit for bit, in less time per run.
//!
//! [`simulate_lanes`] integrates `LANES` closed loops in lockstep with sampled-data RK4 —
//! the one loop (`run::fly_grid`) with its zero-order hold — evaluating their right-hand sides
//! together in `kernel.rs` (the core's own functions at [`Lanes<N>`], with each run's wind,
//! sensors and actuator limits). The time-only signals are computed once per time for what the
//! lanes share (the reference, when they follow one; the sines and cosines of their
//! disturbance frequencies) and per lane for the rest (the disturbance sums). Every point's
//! sample is built per lane from the kernel's telemetry there (`evaluated_of_lane`, bit for
//! bit what `evaluate_with` gives, so the log and the metrics are the scalar ones), or the
//! point goes on the lanes to one [`LaneSink`] ([`simulate_lanes_into`]: a Monte Carlo
//! batch's metrics). Every step in which a lane fails one of the scalar path's checks stays
//! scalar (that lane's step is redone by the scalar code, which stops it with the scalar
//! cause and time, or carries it on). [`eligible`] says which runs it takes; Monte Carlo
//! uses it for those and the scalar loop for the rest.

mod batch;
mod class;
mod held;
mod kernel;
mod out;
mod signals;
mod sinusoids;
mod table;
mod telemetry;
mod wind;

pub use class::BatchClass;
pub use held::{held_batchable, simulate_held};
pub use kernel::LaneState;
pub use out::{LanePoint, LaneSink};
pub use signals::Shared;
pub use table::TimeTable;
pub use telemetry::LaneTelemetry;

use crate::num::{LaneCount, SupportedLaneCount};
use signals::{reference_of_lane, time_signals, TimeSources};

/// Runs per Monte Carlo batch.
pub const LANES: usize = 4;

use super::run::Points;
use super::{ClosedLoop, ClosedLoopState, RunResult};
use super::{SimulationSettings, Sink, StopCause};
use crate::control::{Measurement, RealLaw};
use crate::linearization::ExtendedInput;
use crate::num::{LaneFlags, Lanes, V3};
use kernel::{LaneModel, LaneTimeSignals};
use out::Out;
use telemetry::NoTelemetry;

/// One run of a batch: its closed loop (whose controller is `controller`) and initial state.
pub struct LaneRun<'a> {
    /// Plant, controller, reference and disturbances.
    pub closed_loop: &'a ClosedLoop<'a>,
    /// The law of `closed_loop`'s controller ([`crate::control::Controller::real_law`]).
    pub controller: RealLaw<'a>,
    /// The plant's initial state.
    pub initial: &'a Measurement,
}

/// Whether [`simulate_lanes`] takes `run` with `settings`: sampled-data RK4 (with or without
/// a computation delay). The kernel takes every closed loop of a controller whose law is
/// written over `Real` ([`RealLaw`]: the backstepping family and the linear baseline; either
/// force model, either form of Eq. (28), any wind, sensors and actuator limits).
pub fn eligible(run: &LaneRun, settings: &SimulationSettings) -> bool {
    let _ = run;
    settings.integrator.is_sampled()
}

/// Whether `runs` can fly as one batch on the lane kernel: all of one [`BatchClass`], a
/// [`BatchClass::Lanes`] (the configuration branches: the law, its barrier kind of Eq.
/// (11)–(36)'s weights and form of Eq. (28), the plant's force model, wind or none and its
/// shape, sensors or none, actuator limits or none).
pub fn batchable(runs: &[LaneRun], settings: &SimulationSettings) -> bool {
    let class = |r: &LaneRun| BatchClass::of(r.closed_loop, Some(r.controller), settings);
    runs.first().is_some_and(|first| {
        matches!(class(first), BatchClass::Lanes { .. })
            && runs.iter().all(|r| class(r) == class(first))
    })
}

/// One closed loop's right-hand side on one lane of the kernel, for an integrator of its own
/// (Dop853, continuous-time control): bit for bit [`ClosedLoop::derivative`] with no hold.
pub struct OneLane<'a> {
    run: LaneRun<'a>,
    model: LaneModel<1>,
    sources: TimeSources<'a, 1>,
    wind: wind::LaneWind<1>,
    /// The time signals last computed: Dop853 evaluates its last two stages at one time.
    last: core::cell::Cell<Option<LaneTimeSignals<1>>>,
}

impl<'a> OneLane<'a> {
    /// `run` on one lane, if it has ideal sensors and
    /// actuators.
    pub fn new(run: LaneRun<'a>) -> Option<Self> {
        let cl = run.closed_loop;
        let ideal = cl.sensors.is_none() && cl.actuators.is_none();
        ideal.then(|| Self {
            model: lane_model(core::array::from_ref(&run)),
            sources: TimeSources::new(&[cl], Shared::default()),
            wind: wind::wind_lanes(&[cl]),
            last: core::cell::Cell::new(None),
            run,
        })
    }

    /// The time signals at `t_s` (those of the last call again when its time was `t_s`).
    fn signals(&self, t_s: f64) -> LaneTimeSignals<1> {
        match self.last.get() {
            Some(last) if last.t_s.to_bits() == t_s.to_bits() => last,
            _ => {
                let signals = time_signals(&[self.run.closed_loop], &self.sources, t_s, None);
                self.last.set(Some(signals));
                signals
            }
        }
    }

    /// d(state)/dt at (`t_s`, `y`); a failed check goes to the scalar path, which gives the
    /// error (or the value).
    pub fn derivative(&self, t_s: f64, y: &ClosedLoopState) -> Result<ClosedLoopState, StopCause> {
        let signals = self.signals(t_s);
        let lane_y: LaneState<1> = core::array::from_fn(|j| Lanes::new([y[j]]));
        let mut dy: LaneState<1> = [Lanes::new([0.0]); super::CLOSED_LOOP_STATES];
        let mut failed = LaneFlags::default();
        let loops = [self.run.closed_loop];
        let wind = has_wind(&loops).then_some((&loops, &self.wind));
        let imperfect = kernel::Imperfect::new(wind, None, None, None);
        let model = &self.model;
        evaluate(
            model,
            &signals,
            &lane_y,
            None,
            &mut failed,
            &mut dy,
            None,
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

/// One kernel evaluation, with `telemetry` when given. Two kernels per lane count (four in
/// all, each a few seconds of a cold build): for one lane, the ideal loop's without telemetry
/// (the held stages of a paper run, nothing kept alive for telemetry: single runs about 4 %
/// faster) and the general one with telemetry chosen at run time; for more lanes, the ideal
/// loop's and the general one, each with telemetry chosen at run time (two copies of the
/// wider kernel by telemetry cost more than they save: a Monte Carlo batch about 10 %
/// slower with them). Measured with `examples/profile_run`.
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
) -> ExtendedInput<Lanes<N>>
where
    LaneCount<N>: SupportedLaneCount,
{
    let i = imperfect;
    // `const` blocks: the lane count's branch is chosen when the lane count is, so the
    // other's kernel is not compiled at all.
    if const { N == 1 } && telemetry.is_none() && i.is_ideal() {
        return kernel::ideal()(model, time, y, hold, failed, dy, &mut NoTelemetry, i);
    }
    // One call site for either (two made the callers' loops too large to inline).
    let kernel = if const { N > 1 } && i.is_ideal() {
        kernel::ideal()
    } else {
        kernel::general()
    };
    kernel(model, time, y, hold, failed, dy, &mut { telemetry }, i)
}

/// Whether the runs fly through wind (then every lane's drag is its own, at its state).
fn has_wind(loops: &[&ClosedLoop]) -> bool {
    loops.iter().any(|cl| cl.disturbance().wind.is_some())
}

/// The fixed data of the runs, per lane.
fn lane_model<const N: usize>(runs: &[LaneRun; N]) -> LaneModel<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    LaneModel::gather(
        |i| &runs[i].closed_loop.plant,
        |i| &runs[i].closed_loop.actuator_model,
        |i| runs[i].controller,
    )
}

/// The scalar state of lane `i`.
fn lane_of<const N: usize>(y: &LaneState<N>, i: usize) -> ClosedLoopState
where
    LaneCount<N>: SupportedLaneCount,
{
    ClosedLoopState::from_fn(|j, _| y[j].0[i])
}

/// Lane `i`'s [`Evaluated`](super::closed_loop::Evaluated) at a controller sample, from the
/// kernel's evaluation there (`telemetry`, the `command` in force, the time `signals`): bit
/// for bit what `ClosedLoop::evaluate_with` computes (`tests/lanes.rs` compares whole
/// samples).
fn evaluated_of_lane<const N: usize>(
    run: &LaneRun,
    telemetry: &LaneTelemetry<N>,
    command: &ExtendedInput,
    signals: &LaneTimeSignals<N>,
    i: usize,
) -> super::closed_loop::Evaluated
where
    LaneCount<N>: SupportedLaneCount,
{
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
    let reference = reference_of_lane(signals, i);
    let (d1_m_s2, d2_n_m) = (v(&telemetry.disturbance.0), v(&telemetry.disturbance.1));
    super::closed_loop::Evaluated {
        evaluation: Evaluation {
            command: *command,
            telemetry: Telemetry {
                outputs,
                errors,
                usage: errors.usage(run.controller.bounds()),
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

fn command_of<const N: usize>(input: &ExtendedInput<Lanes<N>>, i: usize) -> ExtendedInput
where
    LaneCount<N>: SupportedLaneCount,
{
    ExtendedInput {
        thrust_accel_n_s2: input.thrust_accel_n_s2.0[i],
        torque_n_m: kernel::lane3(&input.torque_n_m, i),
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
) -> [RunResult; N]
where
    LaneCount<N>: SupportedLaneCount,
{
    simulate_lanes_counted(runs, settings, shared, Points::Every, sinks).0
}

/// [`simulate_lanes`] handing the sinks the `points` asked for, and per lane how many steps
/// (controller samples and RK4 steps) the scalar path redid because the lane failed a check
/// there: a run that flies through has none, a run that stops has the one it stops in.
pub fn simulate_lanes_counted<const N: usize>(
    runs: &[LaneRun; N],
    settings: &SimulationSettings,
    shared: Shared,
    points: Points,
    sinks: &mut [&mut Sink; N],
) -> ([RunResult; N], [u64; N])
where
    LaneCount<N>: SupportedLaneCount,
{
    fly_batch(runs, settings, shared, &mut Out::Sinks(sinks, points))
}

/// [`simulate_lanes`] handing every point to one `sink` on the lanes (each lane's values
/// those of its run's samples) instead of a sample per lane: what it computes of the points
/// is computed on the lanes too.
pub fn simulate_lanes_into<const N: usize>(
    runs: &[LaneRun; N],
    settings: &SimulationSettings,
    shared: Shared,
    sink: &mut dyn LaneSink<N>,
) -> [RunResult; N]
where
    LaneCount<N>: SupportedLaneCount,
{
    fly_batch(runs, settings, shared, &mut Out::Lanes(sink)).0
}

fn fly_batch<const N: usize>(
    runs: &[LaneRun; N],
    settings: &SimulationSettings,
    shared: Shared,
    out: &mut Out<N>,
) -> ([RunResult; N], [u64; N])
where
    LaneCount<N>: SupportedLaneCount,
{
    if let Some(cause) = settings.refusal() {
        let loops = runs.each_ref().map(|r| r.closed_loop);
        return (batch::refused(&loops, cause), [0; N]);
    }
    let Some((step_s, period, delay_samples)) = batch::sampled_rk4(settings) else {
        let idle = runs
            .each_ref()
            .map(|r| RunResult::before_flight(r.closed_loop));
        return (idle, [0; N]);
    };
    let fixed = batch::Fixed::new(runs, settings, shared, (step_s, period));
    let mut flight = batch::Flight::start(runs, delay_samples);
    batch::fly(&fixed, &mut flight, out);
    flight.finish()
}

fn set_lane<const N: usize>(y: &mut LaneState<N>, i: usize, v: &ClosedLoopState)
where
    LaneCount<N>: SupportedLaneCount,
{
    for j in 0..y.len() {
        y[j].0[i] = v[j];
    }
}
