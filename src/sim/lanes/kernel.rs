//! The closed-loop right-hand side of [`ClosedLoop::derivative`] for `N` runs at once:
//! the core's own functions (the controller's `control::Law`, `Linearization`, the observers,
//! `rotor::inputs_for_torque`, `dynamics::plant`) at [`Lanes<N>`], wired as the scalar
//! closed loop wires them, with the sensors, actuator limits and wind of the runs.
//! Nothing of the equations is written here: each lane computes the bits its run computes
//! alone (`tests/lanes.rs` checks every logged state, the stop and the evaluation count of
//! each lane, failures included). Every check of the core is a lane flag here: a flagged
//! lane is redone by the scalar path, which says why it stopped.
//!
//! [`ClosedLoop::derivative`]: crate::sim::ClosedLoop::derivative

use crate::control::CONTROLLER_STATES;
use crate::control::{Law, Measurement, RealLaw};
use crate::disturbance::Segment;
use crate::linearization::ExtendedInput;
use crate::math::Vec3;
use crate::model::dynamics::{plant, thrust_derivative};
use crate::model::rotor::{inputs_for_torque, torque};
use crate::model::{Attitude, HelicopterParams, PlantState, Prepared, RotorInputs, ThrustState};
use crate::num::{Checks, LaneFlags, LaneMask, Lanes, Mask, Real, M3, V3};
use crate::num::{LaneCount, SupportedLaneCount};
use crate::reference::ReferenceSample;
use crate::sim::closed_loop::{CLOSED_LOOP_STATES, CONTROLLER, THRUST};
use crate::sim::digital::LaneLimits;
use crate::sim::lanes::telemetry::{LaneTelemetry, TelemetryOut};
use crate::sim::lanes::wind::LaneWind;
use crate::sim::ClosedLoop;

/// A closed-loop state per lane.
pub type LaneState<const N: usize> = [Lanes<N>; CLOSED_LOOP_STATES];

/// Everything of one run that is fixed over the run, per lane.
#[derive(Clone, Copy)]
pub struct LaneModel<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The true helicopter.
    pub plant: Prepared<Lanes<N>>,
    /// The rotor model the controller inverts (`ClosedLoop::actuator_model`).
    pub actuator: Prepared<Lanes<N>>,
    /// The controller's law.
    pub controller: Law<Lanes<N>>,
}

impl<const N: usize> LaneModel<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Lane i from `plant(i)`, `actuator(i)` and `controller(i)`.
    pub fn gather<'a>(
        plant: impl Fn(usize) -> &'a HelicopterParams,
        actuator: impl Fn(usize) -> &'a HelicopterParams,
        controller: impl Fn(usize) -> RealLaw<'a>,
    ) -> Self {
        let force_model = plant(0).force_model;
        debug_assert!((0..N).all(|i| plant(i).force_model == force_model));
        Self {
            plant: Prepared::gather(plant),
            actuator: Prepared::gather(actuator),
            controller: Law::gather(controller),
        }
    }
}

/// The reference sample and the time-dependent (d1, d2) at one time, per lane.
#[derive(Clone, Copy, Default)]
pub struct LaneTimeSignals<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The time, s.
    pub t_s: f64,
    /// P_d, ψ_d and their derivatives.
    pub reference: ReferenceSample<Lanes<N>>,
    /// d1, m/s².
    pub d1_m_s2: V3<Lanes<N>>,
    /// d2, N·m.
    pub d2_n_m: V3<Lanes<N>>,
}

/// What departs from the ideal loop, per lane ([`Imperfect::new`]).
#[derive(Clone, Copy)]
pub struct Imperfect<'a, const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The runs and their winds, when they fly through wind (its drag depends on each
    /// lane's state: `Environment::add_state_dependent` of each run).
    wind: Option<(&'a [&'a ClosedLoop<'a>; N], &'a LaneWind<N>)>,
    /// Every lane's in-loop turbulence interval, when each run has one (else each lane's
    /// turbulence is read from its run).
    turbulence: Option<&'a Segment<Lanes<N>>>,
    /// What the sensors add to the true state (bias, and noise drawn at the last sample).
    sensor_offset: Option<&'a PlantState<Lanes<N>>>,
    /// Each run's limits on what the plant receives (magnitudes and the T_M rate; a batch
    /// has them in every lane or in none).
    actuators: Option<&'a LaneLimits<N>>,
    /// None of the above: decided once here, not at each of a step's kernel calls (there
    /// the four tests, vectorized over a copy of this struct, stalled on its stores: 5 % of
    /// a single run).
    ideal: bool,
}

impl<'a, const N: usize> Imperfect<'a, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The departures from the ideal loop: the wind (the runs and their winds), the
    /// turbulence intervals on the lanes, the sensors' offsets and the actuator limits.
    pub fn new(
        wind: Option<(&'a [&'a ClosedLoop<'a>; N], &'a LaneWind<N>)>,
        turbulence: Option<&'a Segment<Lanes<N>>>,
        sensor_offset: Option<&'a PlantState<Lanes<N>>>,
        actuators: Option<&'a LaneLimits<N>>,
    ) -> Self {
        let ideal = wind.is_none()
            && turbulence.is_none()
            && sensor_offset.is_none()
            && actuators.is_none();
        Self {
            wind,
            turbulence,
            sensor_offset,
            actuators,
            ideal,
        }
    }

    /// Nothing departs from the ideal loop.
    #[inline(always)]
    pub fn is_ideal(&self) -> bool {
        self.ideal
    }
}

impl<const N: usize> Default for Imperfect<'_, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The ideal loop.
    fn default() -> Self {
        Self::new(None, None, None, None)
    }
}

/// A kernel: [`derivative`] with its arguments.
pub(super) type Kernel<const N: usize, O> = fn(
    &LaneModel<N>,
    &LaneTimeSignals<N>,
    &LaneState<N>,
    Option<&ExtendedInput<Lanes<N>>>,
    &mut LaneFlags<N>,
    &mut LaneState<N>,
    &mut O,
    Imperfect<N>,
) -> ExtendedInput<Lanes<N>>;

/// The ideal loop's kernel ([`derivative`] where nothing departs from the ideal loop).
pub(super) fn ideal<const N: usize, O: TelemetryOut<N>>() -> Kernel<N, O>
where
    LaneCount<N>: SupportedLaneCount,
{
    derivative::<N, true, O>
}

/// The kernel of any loop.
pub(super) fn general<const N: usize, O: TelemetryOut<N>>() -> Kernel<N, O>
where
    LaneCount<N>: SupportedLaneCount,
{
    derivative::<N, false, O>
}

/// d(state)/dt of every lane into `dy`, and the command (`hold`, or computed now when
/// `None`): `ClosedLoop::derivative` with the departures from the ideal loop in `imperfect`.
/// Lanes flagged in `failed` failed a check of the scalar path (their values are
/// meaningless). Also what a sample of the run reads into `telemetry` (held or not).
/// `IDEAL` (`imperfect` must then be ideal: no sensors, limits or wind) compiles the ideal
/// loop's kernel: without the branches for what departs from it, it spills less ([`ideal`],
/// [`general`]; `lanes::evaluate` says which exist).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn derivative<const N: usize, const IDEAL: bool, O: TelemetryOut<N>>(
    model: &LaneModel<N>,
    time: &LaneTimeSignals<N>,
    y: &LaneState<N>,
    hold: Option<&ExtendedInput<Lanes<N>>>,
    failed: &mut LaneFlags<N>,
    dy: &mut LaneState<N>,
    telemetry: &mut O,
    imperfect: Imperfect<N>,
) -> ExtendedInput<Lanes<N>>
where
    LaneCount<N>: SupportedLaneCount,
{
    debug_assert!(!IDEAL || imperfect.is_ideal());
    let imperfect = if IDEAL {
        Imperfect::default()
    } else {
        imperfect
    };
    let (plant_state, thrust) = checked_state(y, failed);
    // With ideal sensors the measurement is the true state itself (no copy of it).
    let (measurement, offset_truth) = match imperfect.sensor_offset {
        Some(offset) => {
            let plant = plant_state.offset_by(offset);
            (Measurement { plant, thrust }, Some(plant_state))
        }
        None => (
            Measurement {
                plant: plant_state,
                thrust,
            },
            None,
        ),
    };
    let truth = offset_truth.as_ref().unwrap_or(&measurement.plant);
    let state = &y[CONTROLLER..CONTROLLER + CONTROLLER_STATES];

    // The controller's stage, then ClosedLoop::actuate and the plant, Eq. (1)–(4).
    let law = &model.controller;
    let point = law.at(&measurement, &time.reference, state, hold, failed);
    let command = point.command;
    let rotor_command = inputs_for_torque(
        &model.actuator,
        thrust.thrust_n,
        &command.torque_n_m,
        failed,
    );
    // ClosedLoop::actuate and its observer correction: with limits, the plant receives the
    // limited inputs, and observers that are told integrate with them. Borrowed, not
    // copied (a copy of each cost a single run 7 % of its time): a batch without limits
    // flies the command itself.
    let limited_inputs;
    let (rotor, applied, observed) = match imperfect.actuators {
        None => (&rotor_command, &command, &command),
        Some(limits) => {
            limited_inputs = limited(limits, &model.actuator, &thrust, &command, &rotor_command);
            (&limited_inputs.0, &limited_inputs.1, &limited_inputs.2)
        }
    };
    // The true attitude's trigonometry: the measured one's with ideal sensors.
    let true_attitude = match imperfect.sensor_offset {
        Some(_) => Attitude::new(&truth.attitude_rad),
        None => point.attitude,
    };
    let with_drag;
    let (d1, d2) = match imperfect.wind {
        None => (&time.d1_m_s2, &time.d2_n_m),
        Some((loops, wind)) => {
            let rotation = true_attitude.rotation();
            let turbulence = imperfect.turbulence;
            with_drag = with_wind(loops, wind, turbulence, time, truth, &rotation);
            (&with_drag.0, &with_drag.1)
        }
    };
    let plant_rate = plant(&model.plant, truth, &true_attitude, rotor, d1, d2);
    let thrust_rate = thrust_derivative(&thrust, applied.thrust_accel_n_s2);
    plant_rate.write_to(&mut dy[..THRUST]);
    dy[THRUST] = thrust_rate.thrust_n;
    dy[THRUST + 1] = thrust_rate.thrust_rate_n_s;
    law.state_derivative_into(
        &point,
        &measurement,
        observed,
        &mut dy[CONTROLLER..CONTROLLER + CONTROLLER_STATES],
    );
    let cascade = &point.cascade;
    telemetry.put(|| LaneTelemetry {
        outputs: point.outputs,
        errors: cascade.errors,
        gamma: (cascade.gamma, cascade.gamma6),
        estimates: (cascade.d1_hat, cascade.d2_hat),
        rotor: *rotor,
        applied: *applied,
        disturbance: (*d1, *d2),
    });
    command
}

/// `ClosedLoop::point`'s checks of every lane (a finite state, T_M > 0, flagged in `failed`),
/// and the plant's and the thrust's states.
#[inline(always)]
pub(super) fn checked_state<const N: usize>(
    y: &LaneState<N>,
    failed: &mut LaneFlags<N>,
) -> (PlantState<Lanes<N>>, ThrustState<Lanes<N>>)
where
    LaneCount<N>: SupportedLaneCount,
{
    Checks::<_, ()>::flag(failed, Lanes::any_not_finite(y), || ());
    let thrust = ThrustState {
        thrust_n: y[THRUST],
        thrust_rate_n_s: y[THRUST + 1],
    };
    Checks::<_, ()>::flag(failed, thrust.thrust_n.le(Lanes::splat(0.0)), || ());
    (PlantState::from_slice(&y[..THRUST]), thrust)
}

/// Each lane's `ClosedLoop::actuate` with its limits (`LaneLimits`: the scalar rules on the
/// lanes): the rotor inputs the plant receives, the extended input they amount to, and the
/// input the observers integrate with (the applied one where the run's observers are told
/// of the limits and it differs from the command, the command elsewhere).
#[inline(never)]
fn limited<const N: usize>(
    limits: &LaneLimits<N>,
    actuator: &Prepared<Lanes<N>>,
    thrust: &ThrustState<Lanes<N>>,
    command: &ExtendedInput<Lanes<N>>,
    rotor_command: &RotorInputs<Lanes<N>>,
) -> (
    RotorInputs<Lanes<N>>,
    ExtendedInput<Lanes<N>>,
    ExtendedInput<Lanes<N>>,
)
where
    LaneCount<N>: SupportedLaneCount,
{
    let rotor = limits.limit_rotor(rotor_command);
    let applied = ExtendedInput {
        thrust_accel_n_s2: limits
            .limit_thrust_accel(thrust.thrust_rate_n_s, command.thrust_accel_n_s2),
        torque_n_m: torque(actuator, &rotor),
    };
    // Each lane's `applied != command` of ExtendedInput: any component differs.
    let ne = |a: Lanes<N>, b: Lanes<N>| LaneMask::from_fn(|i| a.0[i] != b.0[i]);
    let differs = (0..3).fold(
        ne(applied.thrust_accel_n_s2, command.thrust_accel_n_s2),
        |m, k| m.or(ne(applied.torque_n_m[k], command.torque_n_m[k])),
    );
    let take = limits.told.and(differs);
    let pick = |a: Lanes<N>, c: Lanes<N>| Lanes::select(take, a, c);
    let observed = ExtendedInput {
        thrust_accel_n_s2: pick(applied.thrust_accel_n_s2, command.thrust_accel_n_s2),
        torque_n_m: V3::from_fn(|k, _| pick(applied.torque_n_m[k], command.torque_n_m[k])),
    };
    (rotor, applied, observed)
}

/// Each lane's (d1, d2) with its wind's drag at its state (`Environment::add_state_dependent`
/// of each run): the air's velocity on the lanes ([`WindOf`], with each run's turbulence —
/// its in-loop interval on the lanes, `turbulence`, or read lane by lane — and gust, read
/// lane by lane), the drag on the lanes ([`DragOf`]); the scalar path's arithmetic. A batch
/// with wind has it in every lane, of one shape (`batchable`).
///
/// [`WindOf`]: crate::disturbance::WindOf
/// [`DragOf`]: crate::disturbance::DragOf
#[inline(never)]
pub(super) fn with_wind<const N: usize>(
    loops: &[&ClosedLoop; N],
    wind: &LaneWind<N>,
    turbulence: Option<&Segment<Lanes<N>>>,
    time: &LaneTimeSignals<N>,
    plant: &PlantState<Lanes<N>>,
    rotation: &M3<Lanes<N>>,
) -> (V3<Lanes<N>>, V3<Lanes<N>>)
where
    LaneCount<N>: SupportedLaneCount,
{
    let lanes = |v: &[Vec3; N]| V3::from_fn(|k, _| Lanes::from_fn(|i| v[i][k]));
    let uvw = match turbulence {
        Some(segment) => segment.at(Lanes::splat(time.t_s)),
        None => lanes(&loops.map(|cl| cl.turbulence_uvw(time.t_s))),
    };
    let gust = wind.gust.then(|| {
        lanes(&loops.map(|cl| {
            let wind = cl.disturbance().wind.as_ref();
            wind.and_then(|w| w.gust.as_ref())
                .map_or(Vec3::zeros(), |g| g.velocity_m_s(time.t_s))
        }))
    });
    let air = wind
        .mean
        .velocity_m_s(&plant.position_m, gust.as_ref(), &uvw);
    let (f, m) = wind
        .drag
        .force_and_moment(&(plant.velocity_m_s - air), rotation);
    (time.d1_m_s2 + f, time.d2_n_m + m)
}

/// Lane `i` of a vector of lanes.
#[inline(always)]
pub fn lane3<const N: usize>(v: &V3<Lanes<N>>, i: usize) -> crate::math::Vec3
where
    LaneCount<N>: SupportedLaneCount,
{
    crate::math::Vec3::new(v[0].0[i], v[1].0[i], v[2].0[i])
}

/// Each lane's `[T_M2; τ]`, for building a hold.
pub fn input_of<const N: usize>(inputs: &[ExtendedInput; N]) -> ExtendedInput<Lanes<N>>
where
    LaneCount<N>: SupportedLaneCount,
{
    ExtendedInput {
        thrust_accel_n_s2: Lanes::from_fn(|i| inputs[i].thrust_accel_n_s2),
        torque_n_m: V3::from_fn(|k, _| Lanes::from_fn(|i| inputs[i].torque_n_m[k])),
    }
}
