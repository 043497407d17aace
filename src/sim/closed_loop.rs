//! The closed loop as one state: plant (12), thrust extension (2), the controller's states.
//!
//! Layout of [`ClosedLoopState`]: `[x, y, z, vx, vy, vz, φ, θ, ψ, p, q, r, T_M, T_M1,
//! controller states…]`. Its dimension `D` is [`CLOSED_LOOP_STATES`] (fixed-size, room for
//! [`CONTROLLER_STATES`] controller states, the unused ones zero) or, for a controller that
//! declares more ([`Controller::states`]), `Dyn` of 14 + its count: the same right-hand side,
//! generic over `D`. Inputs: none (the reference and disturbances are functions of time).
//! Outputs: the [`Evaluation`] of the controller and the applied rotor inputs.

use super::digital::{offset_state, ActuatorLimits, SensorModel};
use super::StopCause;
use crate::control::{
    Command, Controller, Evaluation, Measurement, Timing, CONTROLLER_STATES, MAX_STATES,
};
use crate::disturbance::{DrydenField, Environment, TimeDisturbance};
use crate::linearization::ExtendedInput;
use crate::math::Vec3;
use crate::model::dynamics::{plant_derivative, plant_derivative_with, thrust_derivative};
use crate::model::{Attitude, HelicopterParams, PlantState, RotorInputs, ThrustServo, ThrustState};
use crate::reference::{Reference, ReferenceSample};
use nalgebra::{allocator::Allocator, Const, DefaultAllocator, Dim, OVector};
use std::cell::{Ref, RefCell};

mod actuation;
mod turbulence;

use actuation::Actuation;

/// Number of states of the fixed-size closed-loop state.
pub const CLOSED_LOOP_STATES: usize = PlantState::DIM + 2 + CONTROLLER_STATES;
/// The fixed-size closed-loop state's dimension.
pub type Fixed = Const<CLOSED_LOOP_STATES>;
/// The fixed-size closed-loop state vector.
pub type ClosedLoopState = OVector<f64, Fixed>;
/// A closed-loop state vector of dimension `D`: [`Fixed`], or `Dyn` for a controller of more
/// than [`CONTROLLER_STATES`] states.
pub type LoopState<D> = OVector<f64, D>;

/// Where T_M is in a closed-loop state (T_M1 follows).
pub(crate) const THRUST: usize = PlantState::DIM;
/// Where the controller states start in a closed-loop state.
pub(crate) const CONTROLLER: usize = PlantState::DIM + 2;

/// Everything the right-hand side computes at one point besides d(state)/dt.
#[derive(Debug, Clone, Copy)]
pub struct Evaluated {
    /// The controller's evaluation.
    pub evaluation: Evaluation,
    /// The extended input the plant receives.
    pub applied: ExtendedInput,
    /// The rotor inputs [T_M, T_T, a, b] the plant receives.
    pub rotor: RotorInputs,
    /// The reference at this time.
    pub reference: ReferenceSample,
    /// True d1, m/s².
    pub d1_m_s2: Vec3,
    /// True d2, N·m.
    pub d2_n_m: Vec3,
}

/// Plant, controller, reference and disturbances wired together.
pub struct ClosedLoop<'a> {
    /// The plant's parameters (the controller has its own model).
    pub plant: HelicopterParams,
    /// The controller.
    pub controller: &'a dyn Controller,
    /// The reference trajectory.
    pub reference: &'a dyn Reference,
    /// The disturbances (read through [`ClosedLoop::disturbance`]).
    disturbance: &'a Environment,
    /// Its time-dependent part, laid out for evaluation at many times.
    time_disturbance: TimeDisturbance,
    /// Parameters the controller uses to turn τ into (T_T, a, b).
    pub actuator_model: HelicopterParams,
    /// Limits on what the plant receives.
    pub actuators: Option<ActuatorLimits>,
    /// Bias and noise of what the controller reads (noise only under sampled data).
    pub sensors: Option<SensorModel>,
    /// How the rotor's thrust follows an actuator-level controller's thrust command.
    pub thrust_servo: ThrustServo,
    /// The functions of time alone at the last time asked for (RK4 asks each time twice).
    /// Borrowed only by a [`Point`], which lives within one right-hand-side call: the
    /// `borrow_mut` in `at_time` never meets a live borrow.
    time_cache: RefCell<TimeSample>,
    /// The in-loop turbulence of this run (started by [`ClosedLoop::initial_state`],
    /// advanced by [`ClosedLoop::reached`]); `None` unless the wind has one.
    turbulence: RefCell<Option<DrydenField>>,
}

/// The reference and the time-dependent disturbances at one time.
#[derive(Debug, Clone, Copy)]
pub struct TimeSample {
    t_s: f64,
    reference: ReferenceSample,
    disturbance: (Vec3, Vec3),
}

/// Splits a fixed-size closed-loop state (a log sample's): the measurement and the
/// [`CONTROLLER_STATES`] controller states it has room for.
pub fn unpack(y: &ClosedLoopState) -> (Measurement, &[f64]) {
    let y = y.as_slice();
    (measurement_of(y), &y[CONTROLLER..])
}

/// The plant and thrust states at the start of a closed-loop state.
fn measurement_of(y: &[f64]) -> Measurement {
    Measurement {
        plant: PlantState::from_slice(&y[..PlantState::DIM]),
        thrust: ThrustState {
            thrust_n: y[THRUST],
            thrust_rate_n_s: y[THRUST + 1],
        },
    }
}

/// Writes `m` at the start of a closed-loop state (or its derivative).
fn write_measurement(m: &Measurement, y: &mut [f64]) {
    m.plant.write_to(&mut y[..PlantState::DIM]);
    y[THRUST] = m.thrust.thrust_n;
    y[THRUST + 1] = m.thrust.thrust_rate_n_s;
}

/// A zero vector of `y`'s dimension.
#[inline(always)]
fn zeros_like<D: Dim>(y: &LoopState<D>) -> LoopState<D>
where
    DefaultAllocator: Allocator<D>,
{
    LoopState::zeros_generic(y.shape_generic().0, Const::<1>)
}

/// The first [`CLOSED_LOOP_STATES`] values of `y` (zero beyond its end): what a log sample
/// keeps of a closed-loop state of any dimension.
pub fn fixed_part<D: Dim>(y: &LoopState<D>) -> ClosedLoopState
where
    DefaultAllocator: Allocator<D>,
{
    let mut fixed = ClosedLoopState::from([0.0; CLOSED_LOOP_STATES]);
    let n = y.len().min(CLOSED_LOOP_STATES);
    fixed.as_mut_slice()[..n].copy_from_slice(&y.as_slice()[..n]);
    fixed
}

impl<'a> ClosedLoop<'a> {
    /// `controller` on `plant` (ideal actuators and sensors; the controller's actuator
    /// model is the plant), following `reference` through `disturbance`.
    pub fn new(
        plant: HelicopterParams,
        controller: &'a dyn Controller,
        reference: &'a dyn Reference,
        disturbance: &'a Environment,
    ) -> Self {
        Self {
            plant,
            controller,
            reference,
            disturbance,
            time_disturbance: TimeDisturbance::new(disturbance),
            actuator_model: plant,
            actuators: None,
            sensors: None,
            thrust_servo: ThrustServo::default(),
            time_cache: RefCell::new(TimeSample {
                t_s: f64::NAN,
                reference: ReferenceSample::default(),
                disturbance: (Vec3::zeros(), Vec3::zeros()),
            }),
            turbulence: RefCell::new(None),
        }
    }

    /// Reference and time-dependent disturbances at `t_s`, from the cache when the time is
    /// the last one asked for (bit-for-bit the same value either way).
    #[inline(always)]
    fn at_time(&self, t_s: f64) -> Ref<'_, TimeSample> {
        // The empty cache holds t = NaN, which no time matches.
        let fresh = !t_s.is_nan() && self.time_cache.borrow().t_s.to_bits() == t_s.to_bits();
        if !fresh {
            *self.time_cache.borrow_mut() = TimeSample {
                t_s,
                reference: self.reference.sample(t_s),
                disturbance: self.time_disturbance.evaluate(t_s),
            };
        }
        self.time_cache.borrow()
    }

    /// Keeps the reference and the time-dependent (d1, d2) at `t_s` computed elsewhere (a
    /// batch's lanes, `sim::lanes::held`, bit for bit what `at_time` computes) for the next
    /// right-hand side at `t_s`. Between right-hand sides, where no [`Point`] borrows it.
    pub(crate) fn remember_time(
        &self,
        t_s: f64,
        reference: ReferenceSample,
        disturbance: (Vec3, Vec3),
    ) {
        if let Ok(mut cache) = self.time_cache.try_borrow_mut() {
            *cache = TimeSample {
                t_s,
                reference,
                disturbance,
            };
        }
    }

    /// The disturbances it flies through.
    pub fn disturbance(&self) -> &'a Environment {
        self.disturbance
    }

    /// The time-dependent part of the disturbances, prepared for evaluation at many times
    /// ([`Environment::time_dependent`] bit for bit).
    pub fn time_disturbance(&self) -> &TimeDisturbance {
        &self.time_disturbance
    }

    /// The closed-loop state at `t_s` from the plant's initial state (controller
    /// initialised), fixed-size: for a controller of at most [`CONTROLLER_STATES`] states.
    pub fn initial_state(
        &self,
        t_s: f64,
        measurement: &Measurement,
    ) -> Result<ClosedLoopState, StopCause> {
        self.initial_state_in(Const::<CLOSED_LOOP_STATES>, t_s, measurement)
    }

    /// The dimension of the closed-loop state this controller flies on: 14 plus its states
    /// (a controller of more than [`MAX_STATES`] is refused).
    pub fn dimension(&self) -> Result<usize, StopCause> {
        self.room(usize::MAX).map(|n| CONTROLLER + n)
    }

    /// [`ClosedLoop::initial_state`] of dimension `dim` (at least [`ClosedLoop::dimension`]'s).
    pub fn initial_state_in<D: Dim>(
        &self,
        dim: D,
        t_s: f64,
        measurement: &Measurement,
    ) -> Result<LoopState<D>, StopCause>
    where
        DefaultAllocator: Allocator<D>,
    {
        let mut y = LoopState::zeros_generic(dim, Const::<1>);
        let n = self.room(y.len())?;
        let reference = self.reference.sample(t_s);
        let state = &mut y.as_mut_slice()[CONTROLLER..CONTROLLER + n];
        self.controller
            .initial_state(t_s, measurement, &reference, state)
            .map_err(StopCause::Controller)?;
        if let Some((wind, spec)) = self.in_loop_turbulence() {
            // The filters start from their stationary distribution; the airspeed in their
            // time constants is taken against the wind without turbulence.
            let p = &measurement.plant;
            let still = Vec3::new(0.0, 0.0, 0.0);
            let air = wind.air_at(t_s, &p.position_m, &p.velocity_m_s, &still);
            *self.turbulence.borrow_mut() =
                Some(DrydenField::start(spec, air.altitude_m, air.airspeed_m_s));
        }
        write_measurement(measurement, y.as_mut_slice());
        Ok(y)
    }

    /// The controller's number of states, if a closed-loop state of `len` values holds them.
    #[inline(always)]
    fn room(&self, len: usize) -> Result<usize, StopCause> {
        let n = self.controller.states();
        if n > MAX_STATES {
            return Err(StopCause::Integrator(format!(
                "{} declares {n} states; a controller has at most {MAX_STATES}",
                self.controller.name()
            )));
        }
        if CONTROLLER + n > len {
            return Err(StopCause::Integrator(format!(
                "{} declares {n} states; this closed-loop state holds {}",
                self.controller.name(),
                len.saturating_sub(CONTROLLER)
            )));
        }
        Ok(n)
    }

    /// The right-hand side at (`t_s`, `y`): d(state)/dt and what was computed on the way.
    /// `hold` is the command held by a sampled-data controller; `None` applies the command
    /// computed now (continuous-time control) or, for a discrete-time controller, the one
    /// it holds in its state. The controller reads the state plus the sensors' constant bias.
    pub fn evaluate<D: Dim>(
        &self,
        t_s: f64,
        y: &LoopState<D>,
        hold: Option<&Command>,
    ) -> Result<(LoopState<D>, Evaluated), StopCause>
    where
        DefaultAllocator: Allocator<D>,
    {
        let bias = self.sensors.map(|s| s.bias);
        self.evaluate_with(t_s, y, hold, bias.as_ref())
    }

    /// [`ClosedLoop::evaluate`] with the controller reading the state plus `sensor_offset`.
    pub fn evaluate_with<D: Dim>(
        &self,
        t_s: f64,
        y: &LoopState<D>,
        hold: Option<&Command>,
        sensor_offset: Option<&PlantState>,
    ) -> Result<(LoopState<D>, Evaluated), StopCause>
    where
        DefaultAllocator: Allocator<D>,
    {
        let point = self.point(t_s, y, sensor_offset)?;
        let mut dy = zeros_like(y);
        let ds = &mut dy.as_mut_slice()[CONTROLLER..CONTROLLER + point.controller.len()];
        let evaluate = |applied: Option<&ExtendedInput>, ds: &mut [f64]| {
            self.controller
                .evaluate(
                    t_s,
                    &point.measured,
                    &point.time.reference,
                    point.controller,
                    applied,
                    ds,
                )
                .map_err(StopCause::Controller)
        };
        let (evaluation, commanded, actuation) = match self.held(&point, hold)? {
            Some(Command::Extended(e)) => {
                let evaluation = evaluate(Some(&e), ds)?;
                (evaluation, e, self.actuate_extended(&point, &e)?)
            }
            Some(Command::Rotor(r)) => {
                let actuation = self.actuate_rotor(&point, &r);
                let mut evaluation = evaluate(Some(&actuation.applied), ds)?;
                evaluation.command = actuation.applied;
                (evaluation, actuation.applied, actuation)
            }
            None => {
                let evaluation = evaluate(None, ds)?;
                let actuation = self.actuate_extended(&point, &evaluation.command)?;
                (evaluation, evaluation.command, actuation)
            }
        };
        if self.is_discrete() {
            ds.fill(0.0);
        } else {
            self.observer_correction(&point, &commanded, &actuation, ds)?;
        }
        let (d1_m_s2, d2_n_m) = self.plant_side(&point, &actuation, None, dy.as_mut_slice());
        let evaluated = Evaluated {
            evaluation,
            applied: actuation.applied,
            rotor: actuation.rotor,
            reference: point.time.reference,
            d1_m_s2,
            d2_n_m,
        };
        Ok((dy, evaluated))
    }

    /// d(state)/dt and the command in force (`hold` when given), equal bit for bit to
    /// [`ClosedLoop::evaluate_with`]'s: the integrators' hot path (no telemetry; a held
    /// stage computes no control law, a discrete-time controller's none at all).
    pub fn derivative<D: Dim>(
        &self,
        t_s: f64,
        y: &LoopState<D>,
        hold: Option<&Command>,
        sensor_offset: Option<&PlantState>,
    ) -> Result<(LoopState<D>, Command), StopCause>
    where
        DefaultAllocator: Allocator<D>,
    {
        let point = self.point(t_s, y, sensor_offset)?;
        let mut dy = zeros_like(y);
        if self.is_discrete() {
            // Its states are constant between samples; the plant flies the held command.
            let command = self.held(&point, hold)?.ok_or_else(no_held_command)?;
            let actuation = match &command {
                Command::Extended(e) => self.actuate_extended(&point, e)?,
                Command::Rotor(r) => self.actuate_rotor(&point, r),
            };
            self.plant_side(&point, &actuation, None, dy.as_mut_slice());
            return Ok((dy, command));
        }
        let extended = match hold {
            Some(Command::Extended(e)) => Some(e),
            Some(Command::Rotor(_)) => return Err(rotor_hold_of_continuous()),
            None => None,
        };
        let ds = &mut dy.as_mut_slice()[CONTROLLER..CONTROLLER + point.controller.len()];
        let stage = self
            .controller
            .stage(
                t_s,
                &point.measured,
                &point.time.reference,
                point.controller,
                extended,
                ds,
            )
            .map_err(StopCause::Controller)?;
        let actuation = self.actuate_extended(&point, &stage.command)?;
        self.observer_correction(&point, &stage.command, &actuation, ds)?;
        // With ideal sensors the controller read the true attitude: reuse its trigonometry.
        let attitude = if sensor_offset.is_none() {
            stage.attitude
        } else {
            None
        };
        self.plant_side(&point, &actuation, attitude.as_ref(), dy.as_mut_slice());
        Ok((dy, Command::Extended(stage.command)))
    }

    /// True for a discrete-time controller ([`Timing::Discrete`]).
    pub fn is_discrete(&self) -> bool {
        self.controller.timing() == Timing::Discrete
    }

    /// A discrete-time controller's update at the controller sample (`t_s`, `y`): its new
    /// states written into `y`, and the command it holds from now (the controller reads
    /// the state plus `sensor_offset`).
    pub fn sample_discrete<D: Dim>(
        &self,
        t_s: f64,
        y: &mut LoopState<D>,
        sensor_offset: Option<&PlantState>,
        period_s: f64,
    ) -> Result<Command, StopCause>
    where
        DefaultAllocator: Allocator<D>,
    {
        let mut next = zeros_like(y);
        let n = {
            let point = self.point(t_s, y, sensor_offset)?;
            let n = point.controller.len();
            self.controller
                .update(
                    t_s,
                    &point.measured,
                    &point.time.reference,
                    point.controller,
                    period_s,
                    &mut next.as_mut_slice()[..n],
                )
                .map_err(StopCause::Controller)?;
            n
        };
        let next = &next.as_slice()[..n];
        if !next.iter().all(|v| v.is_finite()) {
            return Err(StopCause::NotFinite {
                what: "controller state after its update",
            });
        }
        y.as_mut_slice()[CONTROLLER..CONTROLLER + n].copy_from_slice(next);
        self.controller
            .held_command(next)
            .ok_or_else(no_held_command)
    }

    /// The command in force at `point`: `hold`, or a discrete-time controller's own.
    fn held(&self, point: &Point, hold: Option<&Command>) -> Result<Option<Command>, StopCause> {
        if let Some(h) = hold {
            return Ok(Some(*h));
        }
        if !self.is_discrete() {
            return Ok(None);
        }
        self.controller
            .held_command(point.controller)
            .map(Some)
            .ok_or_else(no_held_command)
    }

    /// Checks and splits `y`, and gathers what the controller reads at `t_s`.
    #[inline(always)]
    fn point<'y, D: Dim>(
        &self,
        t_s: f64,
        y: &'y LoopState<D>,
        sensor_offset: Option<&PlantState>,
    ) -> Result<Point<'_, 'y>, StopCause>
    where
        DefaultAllocator: Allocator<D>,
    {
        let y = y.as_slice();
        if !y.iter().all(|v| v.is_finite()) {
            return Err(StopCause::NotFinite {
                what: "closed-loop state",
            });
        }
        let n = self.room(y.len())?;
        let m = measurement_of(y);
        if m.thrust.thrust_n <= 0.0 {
            return Err(StopCause::NonPositiveThrust {
                thrust_n: m.thrust.thrust_n,
            });
        }
        let time = self.at_time(t_s);
        let measured = Measurement {
            plant: match sensor_offset {
                Some(o) => offset_state(&m.plant, o),
                None => m.plant,
            },
            thrust: m.thrust,
        };
        Ok(Point {
            t_s,
            truth: m,
            measured,
            controller: &y[CONTROLLER..CONTROLLER + n],
            time,
        })
    }

    /// The plant's and the thrust's derivatives into the start of `dy`; the true (d1, d2).
    #[inline(always)]
    fn plant_side(
        &self,
        point: &Point,
        actuation: &Actuation,
        attitude: Option<&Attitude>,
        dy: &mut [f64],
    ) -> (Vec3, Vec3) {
        let m = &point.truth;
        let uvw = self.turbulence_uvw(point.t_s);
        let (d1, d2) =
            self.disturbance
                .add_state_dependent(point.t_s, &m.plant, point.time.disturbance, &uvw);
        let dp = match attitude {
            Some(att) => {
                plant_derivative_with(&self.plant, &m.plant, att, &actuation.rotor, &d1, &d2)
            }
            None => plant_derivative(&self.plant, &m.plant, &actuation.rotor, &d1, &d2),
        };
        let dt = thrust_derivative(&m.thrust, actuation.applied.thrust_accel_n_s2);
        write_measurement(
            &Measurement {
                plant: dp,
                thrust: dt,
            },
            dy,
        );
        (d1, d2)
    }
}

fn no_held_command() -> StopCause {
    StopCause::Controller(crate::control::ControlError::External {
        what: "a discrete-time controller holds no command",
    })
}

fn rotor_hold_of_continuous() -> StopCause {
    StopCause::Controller(crate::control::ControlError::External {
        what: "a continuous-time controller was held on actuator commands",
    })
}

/// One point of the right-hand side: the true and measured states, the controller's
/// states and the time signals.
struct Point<'a, 'y> {
    t_s: f64,
    truth: Measurement,
    measured: Measurement,
    controller: &'y [f64],
    time: Ref<'a, TimeSample>,
}
