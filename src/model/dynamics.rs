//! Right-hand side of the plant, Eq. (1), and of its dynamic extension, Eq. (4).
//!
//! Written once over [`Real`] on [`Prepared`] parameters (`rigid_body`, `plant`); the
//! functions on [`HelicopterParams`] are their `f64` forms.

use super::rotor::{force, torque};
use super::{Attitude, HelicopterParams, PlantState, Prepared, RotorInputs, ThrustState};
use crate::math::{skew, Vec3};
use crate::num::{Real, V3};

/// Time derivative of the rigid-body state under body force `force_n` and moment `torque_n_m`
/// (both body frame) and the disturbances d1 (m/s², earth frame) and d2 (N·m, body frame).
///
/// Eq. (1): Ṗ = V; V̇ = g e3 + R f/m + d1; Ω̇ = H ω; J ω̇ = −ω×Jω + τ + d2.
/// Needs cos θ ≠ 0 (see [`Attitude::checked`]).
pub fn rigid_body_derivative(
    params: &HelicopterParams,
    state: &PlantState,
    force_n: &Vec3,
    torque_n_m: &Vec3,
    d1_m_s2: &Vec3,
    d2_n_m: &Vec3,
) -> PlantState {
    let att = Attitude::new(&state.attitude_rad);
    rigid_body_derivative_with(params, state, &att, force_n, torque_n_m, d1_m_s2, d2_n_m)
}

/// [`rigid_body_derivative`] with the trigonometry of `state.attitude_rad` already computed.
#[inline]
pub fn rigid_body_derivative_with(
    params: &HelicopterParams,
    state: &PlantState,
    att: &Attitude,
    force_n: &Vec3,
    torque_n_m: &Vec3,
    d1_m_s2: &Vec3,
    d2_n_m: &Vec3,
) -> PlantState {
    let p = Prepared::of(params);
    rigid_body(&p, state, att, force_n, torque_n_m, d1_m_s2, d2_n_m)
}

/// Eq. (1) over any [`Real`] ([`rigid_body_derivative_with`]).
#[inline(always)]
pub fn rigid_body<T: Real>(
    p: &Prepared<T>,
    state: &PlantState<T>,
    att: &Attitude<T>,
    force_n: &V3<T>,
    torque_n_m: &V3<T>,
    d1_m_s2: &V3<T>,
    d2_n_m: &V3<T>,
) -> PlantState<T> {
    let r = att.rotation();
    let w = state.body_rate_rad_s;
    let j = p.inertia_kg_m2;
    let jw = j.component_mul(&w);
    let gravity = V3::new(T::zero(), T::zero(), p.gravity_m_s2);
    let moment = -skew(&w) * jw + torque_n_m + d2_n_m;
    PlantState {
        position_m: state.velocity_m_s,
        velocity_m_s: gravity + r * force_n / p.mass_kg + d1_m_s2,
        attitude_rad: att.attitude_matrix() * w,
        body_rate_rad_s: moment.component_div(&j),
    }
}

/// Eq. (1) with the rotor inputs [T_M, T_T, a, b] through Eq. (2)/(3) (force model from
/// `params.force_model`).
pub fn plant_derivative(
    params: &HelicopterParams,
    state: &PlantState,
    input: &RotorInputs,
    d1_m_s2: &Vec3,
    d2_n_m: &Vec3,
) -> PlantState {
    let att = Attitude::new(&state.attitude_rad);
    plant_derivative_with(params, state, &att, input, d1_m_s2, d2_n_m)
}

/// [`plant_derivative`] with the trigonometry of `state.attitude_rad` already computed.
#[inline]
pub fn plant_derivative_with(
    params: &HelicopterParams,
    state: &PlantState,
    att: &Attitude,
    input: &RotorInputs,
    d1_m_s2: &Vec3,
    d2_n_m: &Vec3,
) -> PlantState {
    plant(&Prepared::of(params), state, att, input, d1_m_s2, d2_n_m)
}

/// Eq. (1) with Eq. (2)/(3) over any [`Real`] ([`plant_derivative_with`]).
#[inline(always)]
pub fn plant<T: Real>(
    p: &Prepared<T>,
    state: &PlantState<T>,
    att: &Attitude<T>,
    input: &RotorInputs<T>,
    d1_m_s2: &V3<T>,
    d2_n_m: &V3<T>,
) -> PlantState<T> {
    let f = force(p.force_model, input);
    let tau = torque(p, input);
    rigid_body(p, state, att, &f, &tau, d1_m_s2, d2_n_m)
}

/// Eq. (4): Ṫ_M = T_M1, Ṫ_M1 = T_M2.
#[inline(always)]
pub fn thrust_derivative<T: Real>(thrust: &ThrustState<T>, thrust_accel_n_s2: T) -> ThrustState<T> {
    ThrustState {
        thrust_n: thrust.thrust_rate_n_s,
        thrust_rate_n_s: thrust_accel_n_s2,
    }
}

/// How the main rotor's thrust follows a thrust command `T_c` from an actuator-level
/// controller: the second-order lag T̈_M = ω² (T_c − T_M) − 2ζω Ṫ_M, driving Eq. (4)'s
/// T_M2 (`docs/derivation.md` §11): the collective servo and the rotor's inflow together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustServo {
    /// Natural frequency ω, rad/s.
    pub natural_rad_s: f64,
    /// Damping ratio ζ.
    pub damping: f64,
}

impl Default for ThrustServo {
    /// ω = 20 rad/s, ζ = 0.7: a 10–90 % rise in about 0.1 s, the order of a small
    /// helicopter's collective servo and rotor inflow.
    fn default() -> Self {
        Self {
            natural_rad_s: 20.0,
            damping: 0.7,
        }
    }
}

impl ThrustServo {
    /// T_M2 = ω² (T_c − T_M) − 2ζω T_M1 (§11), N/s².
    #[inline]
    pub fn thrust_accel_n_s2(&self, command_n: f64, thrust: &ThrustState) -> f64 {
        servo_thrust_accel(self.natural_rad_s, self.damping, command_n, thrust)
    }
}

/// [`ThrustServo::thrust_accel_n_s2`] over any [`Real`]: ω (rad/s) and ζ given, one per lane.
#[inline(always)]
pub fn servo_thrust_accel<T: Real>(w: T, damping: T, command_n: T, thrust: &ThrustState<T>) -> T {
    w * w * (command_n - thrust.thrust_n) - T::splat(2.0) * damping * w * thrust.thrust_rate_n_s
}
