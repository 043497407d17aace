//! Rotor forces and moments: Eq. (2), Eq. (3) and the inverse of Eq. (3).
//!
//! Each map is written once over [`Real`] on [`Prepared`] parameters (`force`, `torque`,
//! `inputs_for_torque`); the functions on [`HelicopterParams`] are their `f64` forms.

use super::{ForceModel, HelicopterParams, ModelError, Prepared, RotorInputs};
use crate::math::Vec3;
use crate::num::{Checks, FirstCause, Real, V3};

/// Main-rotor reaction torque Q_m = c_mq T_M^1.5 + d_mq, N·m (Section 2, after Eq. (3)).
///
/// T_M^1.5 is taken as `T_M·sqrt(T_M)` for T_M ≥ 0 and as 0 below (no real value exists).
pub fn main_rotor_torque_n_m(params: &HelicopterParams, thrust_n: f64) -> f64 {
    main_rotor_torque(&Prepared::of(params), thrust_n)
}

/// Q_m = c_mq T_M^1.5 + d_mq (after Eq. (3)) over any [`Real`] ([`main_rotor_torque_n_m`]).
#[inline(always)]
pub fn main_rotor_torque<T: Real>(p: &Prepared<T>, thrust_n: T) -> T {
    let t = thrust_n.max(T::zero());
    p.c_mq * t * t.sqrt() + p.d_mq
}

/// Body-frame force f, Eq. (2), or its simplification `[0, 0, -T_M]`, N.
pub fn body_force_n(model: ForceModel, input: &RotorInputs) -> Vec3 {
    force(model, input)
}

/// Eq. (2), or its simplification, over any [`Real`] ([`body_force_n`]).
#[inline(always)]
pub fn force<T: Real>(model: ForceModel, input: &RotorInputs<T>) -> V3<T> {
    let tm = input.main_thrust_n;
    match model {
        ForceModel::Simplified => V3::new(T::zero(), T::zero(), -tm),
        ForceModel::Flapping => {
            let (sa, ca) = input.flap_a_rad.sin_cos();
            let (sb, cb) = input.flap_b_rad.sin_cos();
            V3::new(
                -sa * cb * tm,
                ca * sb * tm - input.tail_thrust_n,
                -ca * cb * tm,
            )
        }
    }
}

/// Body-frame moment τ, Eq. (3), N·m.
pub fn body_torque_n_m(params: &HelicopterParams, input: &RotorInputs) -> Vec3 {
    torque(&Prepared::of(params), input)
}

/// Eq. (3) over any [`Real`] ([`body_torque_n_m`]).
#[inline(always)]
pub fn torque<T: Real>(p: &Prepared<T>, input: &RotorInputs<T>) -> V3<T> {
    let (tm, tt, a, b) = (
        input.main_thrust_n,
        input.tail_thrust_n,
        input.flap_a_rad,
        input.flap_b_rad,
    );
    V3::new(
        p.z_m * b * tm - p.z_t * tt + p.c_mb * b,
        p.z_m * a * tm + p.c_ma * a,
        p.x_t * tt - main_rotor_torque(p, tm),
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
    let mut checks = FirstCause::new();
    let inputs = inputs_for_torque(&Prepared::of(params), thrust_n, torque_n_m, &mut checks);
    checks.result(inputs)
}

/// The inverse of Eq. (3) over any [`Real`] ([`rotor_inputs_for_torque`]): a vanishing
/// denominator is flagged.
#[inline(always)]
pub fn inputs_for_torque<T: Real>(
    p: &Prepared<T>,
    thrust_n: T,
    torque_n_m: &V3<T>,
    checks: &mut impl Checks<T, ModelError>,
) -> RotorInputs<T> {
    let tiny = T::splat(1e-12);
    let den_a = p.z_m * thrust_n + p.c_ma;
    let den_b = p.z_m * thrust_n + p.c_mb;
    for (term, value) in [
        ("x_t", p.x_t),
        ("z_m T_M + c_ma", den_a),
        ("z_m T_M + c_mb", den_b),
    ] {
        checks.flag(value.abs().lt(tiny), || ModelError::FlappingDenominator {
            term,
            value: value.lane(0),
        });
    }
    let tail = (torque_n_m[2] + main_rotor_torque(p, thrust_n)) / p.x_t;
    RotorInputs {
        main_thrust_n: thrust_n,
        tail_thrust_n: tail,
        flap_a_rad: torque_n_m[1] / den_a,
        flap_b_rad: (torque_n_m[0] + p.z_t * tail) / den_b,
    }
}

/// Hover trim of the simplified model: T_M = m g and the (T_T, a, b) giving τ = 0.
pub fn hover_trim(params: &HelicopterParams) -> Result<RotorInputs, ModelError> {
    rotor_inputs_for_torque(params, params.hover_thrust_n(), &Vec3::zeros())
}
