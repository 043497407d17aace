//! The closed loop as one state: plant (12), thrust extension (2), controller (16).
//!
//! Layout of [`ClosedLoopState`]: `[x, y, z, vx, vy, vz, φ, θ, ψ, p, q, r, T_M, T_M1,
//! controller states…]`. Inputs: none (the reference and disturbances are functions of
//! time). Outputs: the [`Evaluation`] of the controller and the applied rotor inputs.

use super::digital::{offset_state, ActuatorLimits, SensorModel};
use super::StopCause;
use crate::control::{Controller, ControllerState, Evaluation, Measurement, CONTROLLER_STATES};
use crate::disturbance::Environment;
use crate::linearization::ExtendedInput;
use crate::math::Vec3;
use crate::model::dynamics::{plant_derivative, thrust_derivative};
use crate::model::rotor::{body_torque_n_m, rotor_inputs_for_torque};
use crate::model::{HelicopterParams, PlantState, RotorInputs, ThrustState};
use crate::reference::{Reference, ReferenceSample};
use std::cell::Cell;

/// Number of closed-loop states.
pub const CLOSED_LOOP_STATES: usize = PlantState::DIM + 2 + CONTROLLER_STATES;
/// The closed-loop state vector.
pub type ClosedLoopState = nalgebra::SVector<f64, CLOSED_LOOP_STATES>;

const THRUST: usize = PlantState::DIM;
const CONTROLLER: usize = PlantState::DIM + 2;

/// Everything the right-hand side computes at one point.
#[derive(Debug, Clone, Copy)]
pub struct Evaluated {
    /// d(state)/dt.
    pub derivative: ClosedLoopState,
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
    /// The disturbances.
    pub disturbance: &'a Environment,
    /// Parameters the controller uses to turn τ into (T_T, a, b).
    pub actuator_model: HelicopterParams,
    /// Limits on what the plant receives.
    pub actuators: Option<ActuatorLimits>,
    /// Bias and noise of what the controller reads (noise only under sampled data).
    pub sensors: Option<SensorModel>,
    /// The functions of time alone at the last time asked for (RK4 asks each time twice).
    time_cache: Cell<Option<TimeSample>>,
}

/// The reference and the time-dependent disturbances at one time.
#[derive(Debug, Clone, Copy)]
pub struct TimeSample {
    t_s: f64,
    reference: ReferenceSample,
    disturbance: (Vec3, Vec3),
}

/// Splits a closed-loop state.
pub fn unpack(y: &ClosedLoopState) -> (Measurement, ControllerState) {
    let plant = PlantState::from_slice(&y.as_slice()[..PlantState::DIM]);
    let thrust = ThrustState {
        thrust_n: y[THRUST],
        thrust_rate_n_s: y[THRUST + 1],
    };
    let controller = ControllerState::from_fn(|i, _| y[CONTROLLER + i]);
    (Measurement { plant, thrust }, controller)
}

/// Joins plant, thrust and controller states.
pub fn pack(m: &Measurement, c: &ControllerState) -> ClosedLoopState {
    let mut y = ClosedLoopState::zeros();
    m.plant.write_to(&mut y.as_mut_slice()[..PlantState::DIM]);
    y[THRUST] = m.thrust.thrust_n;
    y[THRUST + 1] = m.thrust.thrust_rate_n_s;
    for i in 0..CONTROLLER_STATES {
        y[CONTROLLER + i] = c[i];
    }
    y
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
            actuator_model: plant,
            actuators: None,
            sensors: None,
            time_cache: Cell::new(None),
        }
    }

    /// Reference and time-dependent disturbances at `t_s`, from the cache when the time is
    /// the last one asked for (bit-for-bit the same value either way).
    fn at_time(&self, t_s: f64) -> TimeSample {
        if let Some(c) = self.time_cache.get() {
            if c.t_s.to_bits() == t_s.to_bits() {
                return c;
            }
        }
        let c = TimeSample {
            t_s,
            reference: self.reference.sample(t_s),
            disturbance: self.disturbance.time_dependent(t_s),
        };
        self.time_cache.set(Some(c));
        c
    }

    /// The closed-loop state at `t_s` from the plant's initial state (controller initialised).
    pub fn initial_state(
        &self,
        t_s: f64,
        measurement: &Measurement,
    ) -> Result<ClosedLoopState, StopCause> {
        let reference = self.reference.sample(t_s);
        let c = self
            .controller
            .initial_state(t_s, measurement, &reference)
            .map_err(StopCause::Controller)?;
        Ok(pack(measurement, &c))
    }

    /// The right-hand side at (`t_s`, `y`). `hold` is the command held by a sampled-data
    /// controller; `None` applies the command computed now (continuous-time control). The
    /// controller reads the state plus the sensors' constant bias.
    pub fn evaluate(
        &self,
        t_s: f64,
        y: &ClosedLoopState,
        hold: Option<&ExtendedInput>,
    ) -> Result<Evaluated, StopCause> {
        let bias = self.sensors.map(|s| s.bias);
        self.evaluate_with(t_s, y, hold, bias.as_ref())
    }

    /// [`ClosedLoop::evaluate`] with the controller reading the state plus `sensor_offset`.
    pub fn evaluate_with(
        &self,
        t_s: f64,
        y: &ClosedLoopState,
        hold: Option<&ExtendedInput>,
        sensor_offset: Option<&PlantState>,
    ) -> Result<Evaluated, StopCause> {
        if !y.iter().all(|v| v.is_finite()) {
            return Err(StopCause::NotFinite {
                what: "closed-loop state",
            });
        }
        let (m, c) = unpack(y);
        if m.thrust.thrust_n <= 0.0 {
            return Err(StopCause::NonPositiveThrust {
                thrust_n: m.thrust.thrust_n,
            });
        }
        let time = self.at_time(t_s);
        let reference = time.reference;
        let measured = Measurement {
            plant: match sensor_offset {
                Some(o) => offset_state(&m.plant, o),
                None => m.plant,
            },
            thrust: m.thrust,
        };
        let mut evaluation = self
            .controller
            .evaluate(t_s, &measured, &reference, &c, hold)
            .map_err(StopCause::Controller)?;
        let commanded = *hold.unwrap_or(&evaluation.command);
        let rotor_cmd = rotor_inputs_for_torque(
            &self.actuator_model,
            m.thrust.thrust_n,
            &commanded.torque_n_m,
        )
        .map_err(StopCause::Model)?;
        let (rotor, applied) = match &self.actuators {
            None => (rotor_cmd, commanded),
            Some(limits) => {
                let rotor = limits.limit_rotor(&rotor_cmd);
                let applied = ExtendedInput {
                    thrust_accel_n_s2: limits
                        .limit_thrust_accel(m.thrust.thrust_rate_n_s, commanded.thrust_accel_n_s2),
                    torque_n_m: body_torque_n_m(&self.actuator_model, &rotor),
                };
                if limits.told && applied != commanded {
                    // The observers integrate with the input the plant really receives.
                    evaluation.state_derivative = self
                        .controller
                        .evaluate(t_s, &measured, &reference, &c, Some(&applied))
                        .map_err(StopCause::Controller)?
                        .state_derivative;
                }
                (rotor, applied)
            }
        };
        let (d1, d2) = self
            .disturbance
            .add_state_dependent(t_s, &m.plant, time.disturbance);
        let dp = plant_derivative(&self.plant, &m.plant, &rotor, &d1, &d2);
        let dt = thrust_derivative(&m.thrust, applied.thrust_accel_n_s2);
        let derivative = pack(
            &Measurement {
                plant: dp,
                thrust: dt,
            },
            &evaluation.state_derivative,
        );
        Ok(Evaluated {
            derivative,
            evaluation,
            applied,
            rotor,
            reference,
            d1_m_s2: d1,
            d2_n_m: d2,
        })
    }
}
