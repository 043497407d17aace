//! `N` runs in lockstep on the lanes: the parts of a grid point the one sampled-data loop
//! (`run::fly_grid`) calls, as the scalar run's (`run::rk4_loop`) for one, split by concern.
//!
//! * [`Fixed`]: what the runs hold over the whole flight (the kernel's data per lane, the
//!   time sources, wind and actuator limits, the step and the sample period).
//! * [`Flight`]: what changes (each lane's state, result and held command, the sensors'
//!   offsets, the computation delay's ring buffers and the slew's last inputs), with one
//!   file per part of a step: `sample.rs`, a controller sample (the sensors' draw, and the
//!   sample's own evaluation when a delay or a slew holds another command); `point.rs`, the
//!   point's evaluation and each lane's sample for its sink; `step.rs`, RK4's three held
//!   stages, the scalar redo of a flagged lane and the turbulence grid.
//!
//! [`fly`] flies them as a [`Lockstep`] (`Batch`) over the grid.

mod point;
mod sample;
mod step;

use super::kernel::{self, LaneModel, LaneState, LaneTimeSignals};
use super::out::Out;
use super::signals::{time_signals_into, zero_signals, Shared, TimeSources};
use super::telemetry::LaneTelemetry;
use super::wind;
use super::{lane_model, LaneRun};
use crate::disturbance::Segment;
use crate::linearization::ExtendedInput;
use crate::model::{PlantState, RotorInputs};
use crate::num::{LaneCount, SupportedLaneCount};
use crate::num::{Lanes, Real};
use crate::sim::digital::{LaneLimits, SensorNoise};
use crate::sim::run::{fly_grid, with_observer_terms, DelayLine, Grid, Lockstep};
use crate::sim::{
    ClosedLoop, ClosedLoopState, Integrator, LogSample, RunResult, RunStatus, SimulationSettings,
    StopCause, CLOSED_LOOP_STATES,
};
use sample::offset_lanes_of;

/// The loop's shape, from sampled-data RK4 settings: step, period in steps, delay in samples.
pub(super) fn sampled_rk4(settings: &SimulationSettings) -> Option<(f64, u32, u32)> {
    match settings.integrator {
        Integrator::Rk4 {
            step_s,
            controller_period_steps: Some(period),
            delay_samples,
        } => Some((step_s, period, delay_samples)),
        _ => None,
    }
}

/// What the runs hold over the whole flight.
pub(super) struct Fixed<'r, 'a, const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    runs: &'r [LaneRun<'a>; N],
    /// The runs' closed loops.
    loops: [&'a ClosedLoop<'a>; N],
    model: LaneModel<N>,
    sources: TimeSources<'r, N>,
    wind: wind::LaneWind<N>,
    limits: Option<LaneLimits<N>>,
    /// Any lane with per-sample rate limits on (T_T, a, b).
    rate_limited: bool,
    any_wind: bool,
    /// The steps, rows and samples.
    grid: Grid,
    /// Each lane's controller bounds, for the barrier usage and V of Eq. (37).
    bounds: [Lanes<N>; 14],
}

impl<'r, 'a, const N: usize> Fixed<'r, 'a, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    pub(super) fn new(
        runs: &'r [LaneRun<'a>; N],
        settings: &SimulationSettings,
        shared: Shared<'r>,
        (step_s, period): (f64, u32),
    ) -> Self {
        let shared = Shared {
            table: shared.table.filter(|t| t.fits(settings)),
            ..shared
        };
        let limits = runs[0].closed_loop.actuators.map(|_| {
            LaneLimits::new(core::array::from_fn(|i| {
                runs[i].closed_loop.actuators.unwrap_or_default()
            }))
        });
        let loops = runs.each_ref().map(|r| r.closed_loop);
        Self {
            runs,
            model: lane_model(runs),
            sources: TimeSources::new(&loops, shared),
            wind: wind::wind_lanes(&loops),
            loops,
            limits,
            rate_limited: runs.iter().any(|r| {
                r.closed_loop
                    .actuators
                    .is_some_and(|a| a.has_rotor_rate_limits())
            }),
            any_wind: super::has_wind(&loops),
            grid: Grid::new(settings, step_s, Some(period)),
            bounds: {
                let b = runs.each_ref().map(|r| r.controller.bounds().to_array());
                core::array::from_fn(|k| Lanes::from_fn(|i| b[i][k]))
            },
        }
    }

    /// V of Eq. (37) of each lane at the point whose telemetry is `tel` (the sample's
    /// `lyapunov`, on the lanes).
    fn lyapunov(&self, tel: &LaneTelemetry<N>) -> Lanes<N> {
        let law = &self.model.controller;
        let (truth, estimate) = (&tel.disturbance, &tel.estimates);
        with_observer_terms(
            law.lyapunov(&tel.errors, &self.bounds, &tel.gamma),
            &(truth.0 - estimate.0),
            &(truth.1 - estimate.1),
        )
    }

    /// The time signals at `t_s` (grid row `row`) into `out`.
    #[inline(always)]
    fn signals(&self, t_s: f64, row: usize, out: &mut LaneTimeSignals<N>) {
        time_signals_into(&self.loops, &self.sources, t_s, Some(row), out)
    }

    /// What departs from the ideal loop, with the sensors' offsets and the turbulence's
    /// intervals now.
    #[inline(always)]
    fn imperfect<'s>(
        &'s self,
        sensor_offset: Option<&'s PlantState<Lanes<N>>>,
        turbulence: Option<&'s Segment<Lanes<N>>>,
    ) -> kernel::Imperfect<'s, N> {
        let wind = self.any_wind.then_some((&self.loops, &self.wind));
        kernel::Imperfect::new(wind, turbulence, sensor_offset, self.limits.as_ref())
    }
}

/// What changes over the flight.
pub(super) struct Flight<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    results: [RunResult; N],
    /// Steps the scalar path redid per lane.
    redone: [u64; N],
    alive: [bool; N],
    y: LaneState<N>,
    /// The command each lane holds (from step 0 on, a sample's).
    hold: [ExtendedInput; N],
    /// Each lane's commands waiting out the computation delay.
    pending: [DelayLine<ExtendedInput>; N],
    /// Each lane's rotor inputs at the last sample (per-sample rate limits).
    previous_rotor: [Option<RotorInputs>; N],
    /// What each run's sensors add (the bias, plus noise drawn at each sample).
    noise: [Option<SensorNoise>; N],
    /// Each lane's offset at this sample, and the same on the lanes.
    offsets: [Option<PlantState>; N],
    offset_lanes: Option<PlantState<Lanes<N>>>,
    /// Every run's in-loop turbulence interval on the lanes (`wind::turbulence_lanes`),
    /// read again after each step whose end reached a grid point.
    turbulence: Option<Segment<Lanes<N>>>,
    /// RK4's first stage k1 at a grid point, and a sample's own derivative when its command
    /// does not fly at once (a delayed or slewed sample's).
    k: [LaneState<N>; 2],
    /// RK4's stage state and k2..k4 ([`crate::sim::rk4::rk4_in_place`]).
    work: [LaneState<N>; 4],
    telemetry: LaneTelemetry<N>,
    /// The telemetry of a sample's own evaluation ([`Flight::sample_commands`]).
    telemetry_first: LaneTelemetry<N>,
    /// Each lane's sample at the point, where one is built.
    samples: [Option<LogSample>; N],
}

impl<const N: usize> Flight<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Every lane at t = 0 (a run whose initial state fails stops there).
    pub(super) fn start(runs: &[LaneRun; N], delay_samples: u32) -> Self {
        let mut results = runs
            .each_ref()
            .map(|r| RunResult::before_flight(r.closed_loop));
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
        let offsets = core::array::from_fn(|i| runs[i].closed_loop.sensors.map(|s| s.bias));
        let zero: LaneState<N> = [Lanes::splat(0.0); CLOSED_LOOP_STATES];
        Self {
            results,
            redone: [0; N],
            alive,
            y: core::array::from_fn(|j| Lanes::from_fn(|i| start[i][j])),
            hold: [ExtendedInput::default(); N],
            pending: [DelayLine::new(delay_samples, ExtendedInput::default()); N],
            previous_rotor: [None; N],
            noise: core::array::from_fn(|i| {
                runs[i].closed_loop.sensors.as_ref().map(SensorNoise::new)
            }),
            offset_lanes: offset_lanes_of(&offsets),
            offsets,
            turbulence: wind::turbulence_lanes(&runs.each_ref().map(|r| r.closed_loop)),
            k: [zero; 2],
            work: [zero; 4],
            telemetry: LaneTelemetry::default(),
            telemetry_first: LaneTelemetry::default(),
            samples: [const { None }; N],
        }
    }

    pub(super) fn any_alive(&self) -> bool {
        self.alive.iter().any(|a| *a)
    }

    pub(super) fn finish(self) -> ([RunResult; N], [u64; N]) {
        (self.results, self.redone)
    }

    fn stop(&mut self, i: usize, t_s: f64, cause: StopCause) {
        self.results[i].status = RunStatus::Stopped { t_s, cause };
        self.alive[i] = false;
    }
}

/// Every run stopped at t = 0 with `cause` (settings that cannot fly, `SimulationSettings::refusal`).
pub(in crate::sim::lanes) fn refused<const N: usize>(
    loops: &[&ClosedLoop; N],
    cause: StopCause,
) -> [RunResult; N] {
    loops.map(|cl| RunResult {
        status: RunStatus::Stopped {
            t_s: 0.0,
            cause: cause.clone(),
        },
        ..RunResult::before_flight(cl)
    })
}

/// The loop: [`fly_grid`] over the batch.
pub(super) fn fly<const N: usize>(fixed: &Fixed<N>, flight: &mut Flight<N>, out: &mut Out<N>)
where
    LaneCount<N>: SupportedLaneCount,
{
    let mut batch = Batch {
        fixed,
        flight,
        out,
        ends: [zero_signals(), zero_signals()],
        now: 0,
        mid: zero_signals(),
    };
    fixed.signals(0.0, 0, &mut batch.ends[0]);
    fly_grid(&fixed.grid, &mut batch);
}

/// A batch flying the grid: the runs, their flight and sinks, and the time signals at the
/// point (`ends[now]`), at the step's middle and at its end (filled in place, the two ends
/// taking turns).
struct Batch<'b, 'r, 'a, 's, 'o, 'k, const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    fixed: &'b Fixed<'r, 'a, N>,
    flight: &'b mut Flight<N>,
    out: &'b mut Out<'s, 'o, 'k, N>,
    ends: [LaneTimeSignals<N>; 2],
    now: usize,
    mid: LaneTimeSignals<N>,
}

impl<const N: usize> Lockstep for Batch<'_, '_, '_, '_, '_, '_, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn flying(&self) -> bool {
        self.flight.any_alive()
    }

    fn sample(&mut self, _k: u64) {
        self.flight.draw_offsets();
    }

    fn point(&mut self, k: u64, sampled: bool, row: bool) {
        let (fixed, t) = (self.fixed, self.fixed.grid.t_s(k));
        let signals = &self.ends[self.now];
        self.flight
            .log_point(fixed, t, sampled, row, signals, self.out);
    }

    fn step(&mut self, k: u64) {
        let fixed = self.fixed;
        let [first, second] = &mut self.ends;
        let next = if self.now == 0 { second } else { first };
        self.flight.step(fixed, k, &mut self.mid, next);
        self.flight.advance_turbulence(fixed, fixed.grid.t_s(k + 1));
        self.now = 1 - self.now;
    }
}
