//! Rotor forces and moments: Eq. (2), Eq. (3) and the inverse of Eq. (3).

use super::{ForceModel, HelicopterParams, ModelError, RotorInputs};
use crate::math::{sin_cos, Vec3};

/// Main-rotor reaction torque Q_m = c_mq T_M^1.5 + d_mq, N·m (Section 2, after Eq. (3)).
///
/// T_M^1.5 is taken as `T_M·sqrt(T_M)` for T_M ≥ 0 and as 0 below (no real value exists).
pub fn main_rotor_torque_n_m(params: &HelicopterParams, thrust_n: f64) -> f64 {
    let t = thrust_n.max(0.0);
    params.c_mq_m_per_sqrt_n * t * crate::math::sqrt(t) + params.d_mq_n_m
}

/// Body-frame force f, Eq. (2), or its simplification `[0, 0, -T_M]`, N.
pub fn body_force_n(model: ForceModel, input: &RotorInputs) -> Vec3 {
    let tm = input.main_thrust_n;
    match model {
        ForceModel::Simplified => Vec3::new(0.0, 0.0, -tm),
        ForceModel::Flapping => {
            let (sa, ca) = sin_cos(input.flap_a_rad);
            let (sb, cb) = sin_cos(input.flap_b_rad);
            Vec3::new(
                -sa * cb * tm,
                ca * sb * tm - input.tail_thrust_n,
                -ca * cb * tm,
            )
        }
    }
}

/// Body-frame moment τ, Eq. (3), N·m.
pub fn body_torque_n_m(params: &HelicopterParams, input: &RotorInputs) -> Vec3 {
    let (tm, tt, a, b) = (
        input.main_thrust_n,
        input.tail_thrust_n,
        input.flap_a_rad,
        input.flap_b_rad,
    );
    Vec3::new(
        params.z_m_m * b * tm - params.z_t_m * tt + params.c_mb_n_m_per_rad * b,
        params.z_m_m * a * tm + params.c_ma_n_m_per_rad * a,
        params.x_t_m * tt - main_rotor_torque_n_m(params, tm),
    )
}

/// Inverse of Eq. (3): the (T_T, a, b) that produce moment `torque_n_m` at thrust `thrust_n`.
///
/// Eq. (3) is linear in (T_T, a, b) for fixed T_M:
/// `T_T = (τ_z + Q_m)/x_t`, `a = τ_y/(z_m T_M + c_ma)`, `b = (τ_x + z_t T_T)/(z_m T_M + c_mb)`.
pub fn rotor_inputs_for_torque(
    params: &HelicopterParams,
    thrust_n: f64,
    torque_n_m: &Vec3,
) -> Result<RotorInputs, ModelError> {
    let tiny = 1e-12;
    if params.x_t_m.abs() < tiny {
        return Err(ModelError::FlappingDenominator {
            term: "x_t",
            value: params.x_t_m,
        });
    }
    let den_a = params.z_m_m * thrust_n + params.c_ma_n_m_per_rad;
    if den_a.abs() < tiny {
        return Err(ModelError::FlappingDenominator {
            term: "z_m T_M + c_ma",
            value: den_a,
        });
    }
    let den_b = params.z_m_m * thrust_n + params.c_mb_n_m_per_rad;
    if den_b.abs() < tiny {
        return Err(ModelError::FlappingDenominator {
            term: "z_m T_M + c_mb",
            value: den_b,
        });
    }
    let tail = (torque_n_m[2] + main_rotor_torque_n_m(params, thrust_n)) / params.x_t_m;
    Ok(RotorInputs {
        main_thrust_n: thrust_n,
        tail_thrust_n: tail,
        flap_a_rad: torque_n_m[1] / den_a,
        flap_b_rad: (torque_n_m[0] + params.z_t_m * tail) / den_b,
    })
}

/// Hover trim of the simplified model: T_M = m g and the (T_T, a, b) giving τ = 0.
pub fn hover_trim(params: &HelicopterParams) -> Result<RotorInputs, ModelError> {
    rotor_inputs_for_torque(params, params.hover_thrust_n(), &Vec3::zeros())
}
