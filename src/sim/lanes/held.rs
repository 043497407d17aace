//! Discrete-time controllers ([`Timing::Discrete`], e.g. the cascade PID) in a batch. Each
//! run is its own scalar run (`run::ScalarRun`: its controller's updates at the samples, its
//! points with their telemetry, the delay, the slew, the sensors); the three held stages of
//! every RK4 step — the plant flying the command its controller holds, the controller's
//! states constant — are computed on the lanes for all runs at once, bit for bit each run's
//! `ClosedLoop::derivative`. A step's lanes hold one kind of command (rotor inputs, or the
//! extended input [T_M2; τ]: that of the first run); a lane holding the other kind, or one a
//! check flags, takes its step on the scalar path, which names any cause.
//!
//! [`Timing::Discrete`]: crate::control::Timing::Discrete

use super::kernel::lane3;
use super::kernel::{self, LaneState, LaneTimeSignals};
use super::signals::{reference_of_lane, time_signals_into, zero_signals, Shared, TimeSources};
use super::wind::{self, LaneWind};
use super::{has_wind, lane_of, set_lane, BatchClass};
use crate::control::{Command, Measurement};
use crate::disturbance::Segment;
use crate::linearization::ExtendedInput;
use crate::model::dynamics::{plant, servo_thrust_accel, thrust_derivative};
use crate::model::rotor::inputs_for_torque;
use crate::model::{Attitude, Prepared, RotorInputs};
use crate::num::{LaneCount, SupportedLaneCount};
use crate::num::{LaneFlags, Lanes, Real};
use crate::sim::closed_loop::{CONTROLLER, THRUST};
use crate::sim::digital::LaneLimits;
use crate::sim::rk4::rk4_in_place;
use crate::sim::run::{fly_grid, Grid, Lockstep, Points, ScalarRun};
use crate::sim::{
    ClosedLoop, Integrator, RunResult, RunStatus, SimulationSettings, Sink, CLOSED_LOOP_STATES,
};
use nalgebra::Const;

/// Whether [`simulate_held`] takes these closed loops with `settings`: all of one
/// [`BatchClass::Held`] (sampled-data RK4, discrete-time controllers whose states fit the
/// fixed-size closed-loop state, and what the lanes hold once for all the same in every
/// run: the force model, the wind's shape, actuator limits or none).
pub fn held_batchable(loops: &[&ClosedLoop], settings: &SimulationSettings) -> bool {
    let class = |cl: &ClosedLoop| BatchClass::of(cl, None, settings);
    loops.first().is_some_and(|first| {
        matches!(class(first), BatchClass::Held { .. })
            && loops.iter().all(|cl| class(cl) == class(first))
    })
}

/// Flies the `N` closed loops from `initial` over `settings`, handing lane i's samples (the
/// `points` asked for) to `sinks[i]`, with their held steps on the lanes: each result
/// equals `simulate_with`'s for its run, bit for bit. `None` unless [`held_batchable`].
pub fn simulate_held<const N: usize>(
    loops: &[&ClosedLoop; N],
    initial: [&Measurement; N],
    settings: &SimulationSettings,
    shared: Shared,
    points: Points,
    sinks: &mut [&mut Sink; N],
) -> Option<[RunResult; N]>
where
    LaneCount<N>: SupportedLaneCount,
{
    let Integrator::Rk4 {
        step_s,
        controller_period_steps: Some(period),
        delay_samples,
    } = settings.integrator
    else {
        return None;
    };
    if !held_batchable(loops, settings) {
        return None;
    }
    if let Some(cause) = settings.refusal() {
        return Some(super::batch::refused(loops, cause));
    }
    let mut results = loops.map(RunResult::before_flight);
    let grid = Grid::new(settings, step_s, Some(period));
    let shared = Shared {
        table: shared.table.filter(|t| t.fits(settings)),
        ..shared
    };
    let model = HeldModel::new(*loops, shared);
    {
        let (mut sinks, mut results) = (sinks.iter_mut(), results.iter_mut());
        let runs: [_; N] = core::array::from_fn(|i| {
            let (sink, result) = (sinks.next()?, results.next()?);
            match loops[i].initial_state_in(Const::<CLOSED_LOOP_STATES>, 0.0, initial[i]) {
                Ok(y) => {
                    let out = (points, &mut **sink);
                    Some(ScalarRun::new(
                        loops[i],
                        y,
                        grid,
                        delay_samples,
                        out,
                        result,
                    ))
                }
                Err(cause) => {
                    result.status = RunStatus::Stopped { t_s: 0.0, cause };
                    None
                }
            }
        });
        let mut batch = Held {
            turbulence: wind::turbulence_lanes(loops),
            model: &model,
            grid,
            runs,
            mid: zero_signals(),
            end: zero_signals(),
            work: [[Lanes::splat(0.0); CLOSED_LOOP_STATES]; 4],
        };
        fly_grid(&grid, &mut batch);
        for run in batch.runs.into_iter().flatten() {
            run.finish();
        }
    }
    Some(results)
}

/// What the plants of a batch hold over the flight, per lane.
struct HeldModel<'r, 'a, const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    loops: [&'a ClosedLoop<'a>; N],
    plant: Prepared<Lanes<N>>,
    /// The rotor model an extended input is turned into rotor inputs through.
    actuator: Prepared<Lanes<N>>,
    /// ω (rad/s) and ζ of each run's thrust servo.
    servo: (Lanes<N>, Lanes<N>),
    limits: Option<LaneLimits<N>>,
    wind: LaneWind<N>,
    any_wind: bool,
    sources: TimeSources<'r, N>,
}

impl<'r, 'a, const N: usize> HeldModel<'r, 'a, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn new(loops: [&'a ClosedLoop<'a>; N], shared: Shared<'r>) -> Self {
        Self {
            plant: Prepared::gather(|i| &loops[i].plant),
            actuator: Prepared::gather(|i| &loops[i].actuator_model),
            servo: (
                Lanes::from_fn(|i| loops[i].thrust_servo.natural_rad_s),
                Lanes::from_fn(|i| loops[i].thrust_servo.damping),
            ),
            limits: loops[0].actuators.map(|_| {
                LaneLimits::new(core::array::from_fn(|i| {
                    loops[i].actuators.unwrap_or_default()
                }))
            }),
            wind: wind::wind_lanes(&loops),
            any_wind: has_wind(&loops),
            sources: TimeSources::new(&loops, shared),
            loops,
        }
    }
}

/// The commands a step's lanes hold: one kind for all.
#[derive(Clone, Copy)]
enum HeldLanes<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// [T_M, T_T, a, b].
    Rotor(RotorInputs<Lanes<N>>),
    /// [T_M2; τ].
    Extended(ExtendedInput<Lanes<N>>),
}

/// d(state)/dt of every lane whose plant flies the command `held`, its controller's states
/// constant: `ClosedLoop::derivative` with a discrete-time controller's held command
/// (`point`; `actuate_rotor` — T_T, a and b at once, T_M through the thrust servo — or
/// `actuate_extended`; `plant_side`). Lanes flagged in `failed` failed a check of the scalar
/// path.
#[inline(never)]
fn held_derivative<const N: usize>(
    model: &HeldModel<N>,
    time: &LaneTimeSignals<N>,
    turbulence: Option<&Segment<Lanes<N>>>,
    y: &LaneState<N>,
    held: &HeldLanes<N>,
    failed: &mut LaneFlags<N>,
    dy: &mut LaneState<N>,
) where
    LaneCount<N>: SupportedLaneCount,
{
    let (truth, thrust) = kernel::checked_state(y, failed);
    let (rotor, accel) = match held {
        HeldLanes::Rotor(held) => {
            // T_M is the state, T_T, a, b the held ones.
            let demanded = RotorInputs {
                main_thrust_n: thrust.thrust_n,
                ..*held
            };
            let (w, damping) = model.servo;
            let accel = servo_thrust_accel(w, damping, held.main_thrust_n, &thrust);
            (demanded, accel)
        }
        HeldLanes::Extended(e) => {
            let torque = &e.torque_n_m;
            let rotor = inputs_for_torque(&model.actuator, thrust.thrust_n, torque, failed);
            (rotor, e.thrust_accel_n_s2)
        }
    };
    let (rotor, accel) = match &model.limits {
        None => (rotor, accel),
        Some(l) => (
            l.limit_rotor(&rotor),
            l.limit_thrust_accel(thrust.thrust_rate_n_s, accel),
        ),
    };
    // ClosedLoop::plant_side.
    let attitude = Attitude::new(&truth.attitude_rad);
    let (d1, d2) = if model.any_wind {
        let rotation = attitude.rotation();
        let wind = &model.wind;
        kernel::with_wind(&model.loops, wind, turbulence, time, &truth, &rotation)
    } else {
        (time.d1_m_s2, time.d2_n_m)
    };
    let plant_rate = plant(&model.plant, &truth, &attitude, &rotor, &d1, &d2);
    let thrust_rate = thrust_derivative(&thrust, accel);
    plant_rate.write_to(&mut dy[..THRUST]);
    dy[THRUST] = thrust_rate.thrust_n;
    dy[THRUST + 1] = thrust_rate.thrust_rate_n_s;
    for v in &mut dy[CONTROLLER..] {
        *v = Lanes::splat(0.0);
    }
}

/// The runs of a batch flying the grid: each its own [`ScalarRun`] (`None`: stopped before
/// its first point), their held stages on the lanes.
struct Held<'m, 'r, 'a, 's, 'k, const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    model: &'m HeldModel<'r, 'a, N>,
    grid: Grid,
    runs: [Option<Run<'a, 's, 'k>>; N],
    /// Every run's in-loop turbulence interval on the lanes, when each has one.
    turbulence: Option<Segment<Lanes<N>>>,
    /// The time signals at the step's middle and end.
    mid: LaneTimeSignals<N>,
    end: LaneTimeSignals<N>,
    /// RK4's stage state and k2..k4.
    work: [LaneState<N>; 4],
}

/// Lane `i` of `lanes` set to `r`.
fn put_rotor<const N: usize>(lanes: &mut RotorInputs<Lanes<N>>, i: usize, r: &RotorInputs)
where
    LaneCount<N>: SupportedLaneCount,
{
    lanes.main_thrust_n.0[i] = r.main_thrust_n;
    lanes.tail_thrust_n.0[i] = r.tail_thrust_n;
    lanes.flap_a_rad.0[i] = r.flap_a_rad;
    lanes.flap_b_rad.0[i] = r.flap_b_rad;
}

/// A run of a batch on the scalar path.
type Run<'a, 's, 'k> = ScalarRun<'a, 's, 'k, Const<CLOSED_LOOP_STATES>>;

/// The runs of `runs` still flying, with their lanes.
fn flying<'r, 'a: 'r, 's: 'r, 'k: 'r, const N: usize>(
    runs: &'r mut [Option<Run<'a, 's, 'k>>; N],
) -> impl Iterator<Item = (usize, &'r mut Run<'a, 's, 'k>)> {
    let runs = runs.iter_mut().enumerate();
    runs.filter_map(|(i, r)| r.as_mut().filter(|r| r.flying()).map(|r| (i, r)))
}

impl<'a, 's, 'k, const N: usize> Held<'_, '_, 'a, 's, 'k, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The runs still flying, with their lanes.
    fn flying_runs(&mut self) -> impl Iterator<Item = (usize, &mut Run<'a, 's, 'k>)> {
        flying(&mut self.runs)
    }

    /// What the step's held stages start from on the lanes: the state, the first stage and
    /// the commands held (of the first flying run's kind: `None` when no run flies), and
    /// the lanes whose runs take them.
    #[allow(clippy::type_complexity)]
    fn gather(&mut self) -> (LaneState<N>, LaneState<N>, Option<HeldLanes<N>>, [bool; N]) {
        let zero = [Lanes::splat(0.0); CLOSED_LOOP_STATES];
        let (mut y, mut k1) = (zero, zero);
        let mut held = None;
        let mut on_lanes = [false; N];
        for (i, run) in self.flying_runs() {
            let Some((y_i, k1_i, command)) = run.held() else {
                continue;
            };
            let lanes = held.get_or_insert(match command {
                Command::Rotor(_) => HeldLanes::Rotor(RotorInputs::default()),
                Command::Extended(_) => HeldLanes::Extended(ExtendedInput::default()),
            });
            on_lanes[i] = match (lanes, command) {
                (HeldLanes::Rotor(lanes), Command::Rotor(r)) => {
                    put_rotor(lanes, i, r);
                    true
                }
                (HeldLanes::Extended(lanes), Command::Extended(e)) => {
                    lanes.thrust_accel_n_s2.0[i] = e.thrust_accel_n_s2;
                    (0..3).for_each(|k| lanes.torque_n_m[k].0[i] = e.torque_n_m[k]);
                    true
                }
                _ => false,
            };
            if on_lanes[i] {
                set_lane(&mut y, i, y_i);
                set_lane(&mut k1, i, k1_i);
            }
        }
        (y, k1, held, on_lanes)
    }
}

impl<const N: usize> Lockstep for Held<'_, '_, '_, '_, '_, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn flying(&self) -> bool {
        self.runs.iter().flatten().any(|r| r.flying())
    }

    fn sample(&mut self, k: u64) {
        self.flying_runs().for_each(|(_, r)| r.sample(k));
    }

    fn point(&mut self, k: u64, sampled: bool, row: bool) {
        self.flying_runs()
            .for_each(|(_, r)| r.point(k, sampled, row));
    }

    fn step(&mut self, k: u64) {
        let (t, t_next) = (self.grid.t_s(k), self.grid.t_s(k + 1));
        let (mut y, k1, held, on_lanes) = self.gather();
        let mut failed = LaneFlags::<N>::default();
        if let Some(held) = held {
            let (model, turbulence) = (self.model, self.turbulence.as_ref());
            let (mid, end) = (&mut self.mid, &mut self.end);
            let row = 2 * k as usize;
            let mut stages = 0;
            let stage = |t_s: f64, at: &LaneState<N>, out: &mut LaneState<N>| {
                // k2 and k3 at the step's middle, k4 at its end: each time's signals once.
                match stages {
                    0 => time_signals_into(&model.loops, &model.sources, t_s, Some(row + 1), mid),
                    2 => time_signals_into(&model.loops, &model.sources, t_s, Some(row + 2), end),
                    _ => {}
                }
                let signals = if stages < 2 { &*mid } else { &*end };
                stages += 1;
                held_derivative(model, signals, turbulence, at, &held, &mut failed, out);
                Ok::<_, core::convert::Infallible>(())
            };
            let Ok(()) = rk4_in_place(t, t_next, &mut y, &k1, &mut self.work, stage);
        }
        let mut drew = false;
        let (loops, end) = (&self.model.loops, &self.end);
        for (i, run) in flying(&mut self.runs) {
            if on_lanes[i] && !failed.failed(i) {
                // The next point's time signals are the last stage's.
                let disturbance = (lane3(&end.d1_m_s2, i), lane3(&end.d2_n_m, i));
                loops[i].remember_time(t_next, reference_of_lane(end, i), disturbance);
                drew |= run.stepped(lane_of(&y, i), t_next);
            } else {
                run.step(k);
                drew = true;
            }
        }
        if drew && self.turbulence.is_some() {
            self.turbulence = wind::turbulence_lanes(&self.model.loops);
        }
    }
}
