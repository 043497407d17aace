//! Right-hand side of the plant, Eq. (1), and of its dynamic extension, Eq. (4).

use super::rotor::{body_force_n, body_torque_n_m};
use super::{Attitude, HelicopterParams, PlantState, RotorInputs, ThrustState};
use crate::math::{skew, Vec3};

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
    let r = att.rotation();
    let w = state.body_rate_rad_s;
    let j = Vec3::from(params.inertia_kg_m2);
    let jw = j.component_mul(&w);
    let gravity = Vec3::new(0.0, 0.0, params.gravity_m_s2);
    let moment = -skew(&w) * jw + torque_n_m + d2_n_m;
    PlantState {
        position_m: state.velocity_m_s,
        velocity_m_s: gravity + r * force_n / params.mass_kg + d1_m_s2,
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
    let force = body_force_n(params.force_model, input);
    let torque = body_torque_n_m(params, input);
    rigid_body_derivative_with(params, state, att, &force, &torque, d1_m_s2, d2_n_m)
}

/// Eq. (4): Ṫ_M = T_M1, Ṫ_M1 = T_M2.
pub fn thrust_derivative(thrust: &ThrustState, thrust_accel_n_s2: f64) -> ThrustState {
    ThrustState {
        thrust_n: thrust.thrust_rate_n_s,
        thrust_rate_n_s: thrust_accel_n_s2,
    }
}
