//! The closed-loop right-hand side of [`ClosedLoop::derivative`] for `N` runs at once,
//! for the configurations [`super::eligible`] admits: a [`Backstepping`] controller
//! (Eq. (28) corrected), ideal sensors and actuators, the simplified force model, no wind.
//!
//! It is a transcription of the scalar path — `Attitude`, `LinearizedOutputs`,
//! `Linearization`, `Backstepping::cascade`, the observers, `rotor_inputs_for_torque`,
//! `body_torque_n_m`, `rigid_body_derivative_with` — with the same operations in the same
//! order, so each lane is bit for bit the scalar run (`tests/lanes.rs` checks every logged
//! state, the stop and the evaluation count of each lane, failures included). A change to
//! those functions must be made here too; that test fails until it is. Every check of the
//! scalar path is a lane mask here: a flagged lane is redone by the scalar path, which says
//! why it stopped.
//!
//! [`ClosedLoop::derivative`]: crate::sim::ClosedLoop::derivative
//! [`Backstepping`]: crate::control::Backstepping

use super::lane::{
    add, any_not_finite, dot, flag, mat_t_vec, mat_vec, mul, neg, scale, sub, Lanes, Mask, M3, V3,
};
use crate::control::{Backstepping, BarrierKind};
use crate::linearization::MIN_THRUST_N;
use crate::model::{HelicopterParams, SINGULAR_COS};
use crate::sim::closed_loop::{CLOSED_LOOP_STATES, CONTROLLER};

/// A closed-loop state per lane.
pub type LaneState<const N: usize> = [Lanes<N>; CLOSED_LOOP_STATES];

/// The rotor terms of Eq. (3) for one set of parameters per lane.
#[derive(Clone, Copy)]
pub struct RotorLanes<const N: usize> {
    c_ma: Lanes<N>,
    c_mb: Lanes<N>,
    c_mq: Lanes<N>,
    d_mq: Lanes<N>,
    z_m: Lanes<N>,
    x_t: Lanes<N>,
    z_t: Lanes<N>,
}

/// Mass, inertia and gravity per lane.
#[derive(Clone, Copy)]
pub struct BodyLanes<const N: usize> {
    mass: Lanes<N>,
    /// 1 / mass, as the scalar code divides it.
    inv_mass: Lanes<N>,
    inertia: V3<N>,
    gravity: Lanes<N>,
}

fn gather<const N: usize>(
    p: &[&HelicopterParams; N],
    f: impl Fn(&HelicopterParams) -> f64,
) -> Lanes<N> {
    Lanes::from_fn(|i| f(p[i]))
}

impl<const N: usize> RotorLanes<N> {
    /// From one parameter set per lane.
    pub fn new(p: &[&HelicopterParams; N]) -> Self {
        Self {
            c_ma: gather(p, |q| q.c_ma_n_m_per_rad),
            c_mb: gather(p, |q| q.c_mb_n_m_per_rad),
            c_mq: gather(p, |q| q.c_mq_m_per_sqrt_n),
            d_mq: gather(p, |q| q.d_mq_n_m),
            z_m: gather(p, |q| q.z_m_m),
            x_t: gather(p, |q| q.x_t_m),
            z_t: gather(p, |q| q.z_t_m),
        }
    }
}

impl<const N: usize> BodyLanes<N> {
    /// From one parameter set per lane.
    pub fn new(p: &[&HelicopterParams; N]) -> Self {
        Self {
            mass: gather(p, |q| q.mass_kg),
            inv_mass: gather(p, |q| 1.0 / q.mass_kg),
            inertia: [0, 1, 2].map(|k| gather(p, |q| q.inertia_kg_m2[k])),
            gravity: gather(p, |q| q.gravity_m_s2),
        }
    }
}

/// The controller's gains, bounds and model per lane.
#[derive(Clone, Copy)]
pub struct ControllerLanes<const N: usize> {
    barrier: BarrierKind,
    model: BodyLanes<N>,
    k: [Lanes<N>; 6],
    epsilon: [Lanes<N>; 7],
    lambda: [Lanes<N>; 4],
    l1: Lanes<N>,
    l2: Lanes<N>,
    /// kb1²..kb4² per axis, kb5², kb6²: the barriers enter only squared.
    kb_sq: [V3<N>; 4],
    kb5_sq: Lanes<N>,
    kb6_sq: Lanes<N>,
    /// ε1/2, (ε2 + ε3)/2, ε4/2, ε5/2, ε7/2: the factors of Eq. (13)–(36) as the scalar code
    /// computes them on every call (the same division, done once).
    half_epsilon: [Lanes<N>; 5],
    /// 1/J of the controller's model, as `Linearization` divides it.
    inv_inertia: V3<N>,
}

impl<const N: usize> ControllerLanes<N> {
    /// From one controller per lane (all with the same barrier kind: [`super::batchable`]).
    pub fn new(c: &[&Backstepping; N]) -> Self {
        debug_assert!(
            c.iter().all(|x| x.barrier == c[0].barrier),
            "a batch of mixed barrier kinds"
        );
        let g = |f: &dyn Fn(&Backstepping) -> f64| Lanes::from_fn(|i| f(c[i]));
        let v = |f: &dyn Fn(&Backstepping) -> [f64; 3]| -> V3<N> {
            [0, 1, 2].map(|k| Lanes::from_fn(|i| f(c[i])[k]))
        };
        let sq = |v: V3<N>| v.map(|k| k * k);
        Self {
            barrier: c[0].barrier,
            model: BodyLanes::new(&c.map(|x| &x.params)),
            k: core::array::from_fn(|j| g(&|x| x.gains.k[j])),
            epsilon: core::array::from_fn(|j| g(&|x| x.gains.epsilon[j])),
            lambda: core::array::from_fn(|j| g(&|x| x.gains.lambda_s[j])),
            l1: g(&|x| x.gains.l1_per_s),
            l2: g(&|x| x.gains.l2_per_s),
            kb_sq: [
                sq(v(&|x| x.gains.bounds.kb1_m)),
                sq(v(&|x| x.gains.bounds.kb2_m_s)),
                sq(v(&|x| x.gains.bounds.kb3_m_s2)),
                sq(v(&|x| x.gains.bounds.kb4_m_s3)),
            ],
            kb5_sq: g(&|x| x.gains.bounds.kb5_rad * x.gains.bounds.kb5_rad),
            kb6_sq: g(&|x| x.gains.bounds.kb6_rad_s * x.gains.bounds.kb6_rad_s),
            half_epsilon: [
                g(&|x| x.gains.epsilon[0] / 2.0),
                g(&|x| (x.gains.epsilon[1] + x.gains.epsilon[2]) / 2.0),
                g(&|x| x.gains.epsilon[3] / 2.0),
                g(&|x| x.gains.epsilon[4] / 2.0),
                g(&|x| x.gains.epsilon[6] / 2.0),
            ],
            inv_inertia: v(&|x| x.params.inertia_kg_m2).map(|j| Lanes::splat(1.0) / j),
        }
    }

    /// `BarrierKind::weight_and_inverse`, flagging lanes at or beyond the barrier.
    #[inline(always)]
    fn weight(&self, e: Lanes<N>, kb_sq: Lanes<N>, failed: &mut Mask<N>) -> (Lanes<N>, Lanes<N>) {
        match self.barrier {
            BarrierKind::Logarithmic => {
                let gap = flagged_gap(e, kb_sq, failed);
                (Lanes::splat(1.0) / gap, gap)
            }
            BarrierKind::Quadratic => (Lanes::splat(1.0) / kb_sq, kb_sq),
            BarrierKind::Unit => (Lanes::splat(1.0), Lanes::splat(1.0)),
        }
    }

    /// The check of [`Self::weight`] alone: flags lanes at or beyond the barrier.
    #[inline(always)]
    fn check(&self, e: Lanes<N>, kb_sq: Lanes<N>, failed: &mut Mask<N>) {
        if self.barrier == BarrierKind::Logarithmic {
            flagged_gap(e, kb_sq, failed);
        }
    }

    #[inline(always)]
    fn check_all(&self, e: &V3<N>, kb_sq: &V3<N>, failed: &mut Mask<N>) {
        for k in 0..3 {
            self.check(e[k], kb_sq[k], failed);
        }
    }

    #[inline(always)]
    fn weights(&self, e: &V3<N>, kb_sq: &V3<N>, failed: &mut Mask<N>) -> (V3<N>, V3<N>) {
        let (c0, a0) = self.weight(e[0], kb_sq[0], failed);
        let (c1, a1) = self.weight(e[1], kb_sq[1], failed);
        let (c2, a2) = self.weight(e[2], kb_sq[2], failed);
        ([c0, c1, c2], [a0, a1, a2])
    }
}

/// kb² − e², flagging the lanes where it is not > 0 (NaN included): at or beyond the barrier.
#[inline(always)]
fn flagged_gap<const N: usize>(e: Lanes<N>, kb_sq: Lanes<N>, failed: &mut Mask<N>) -> Lanes<N> {
    let gap = kb_sq - e * e;
    flag(failed, gap.mask(|g| g <= 0.0 || g.is_nan()));
    gap
}

/// Everything of one run that is fixed over the run, per lane.
#[derive(Clone, Copy)]
pub struct LaneModel<const N: usize> {
    /// The true helicopter.
    pub plant: BodyLanes<N>,
    /// Its rotor.
    pub plant_rotor: RotorLanes<N>,
    /// The rotor model the controller inverts.
    pub actuator_rotor: RotorLanes<N>,
    /// The controller.
    pub controller: ControllerLanes<N>,
}

/// The reference sample and the time-dependent (d1, d2) at one time, per lane.
#[derive(Clone, Copy)]
pub struct LaneTimeSignals<const N: usize> {
    /// P_d and its four derivatives.
    pub position: [V3<N>; 5],
    /// ψ_d, ψ̇_d, ψ̈_d.
    pub yaw: [Lanes<N>; 3],
    /// d1, m/s².
    pub d1_m_s2: V3<N>,
    /// d2, N·m.
    pub d2_n_m: V3<N>,
}

/// The extended input [T_M2; τ] per lane.
#[derive(Clone, Copy)]
pub struct LaneInput<const N: usize> {
    /// T_M2, N/s².
    pub thrust_accel_n_s2: Lanes<N>,
    /// τ, N·m.
    pub torque_n_m: V3<N>,
}

/// What a logged sample reads of an evaluation that computed the law, per lane: the
/// telemetry of `Backstepping::evaluate` (usage aside) and the rotor inputs of
/// `ClosedLoop::actuate`, computed by the scalar path's operations.
#[derive(Clone, Copy)]
pub struct LaneTelemetry<const N: usize> {
    /// x1..x4 of Eq. (5).
    pub outputs: [V3<N>; 4],
    /// x5, x6.
    pub yaw_outputs: [Lanes<N>; 2],
    /// e1..e4.
    pub errors: [V3<N>; 4],
    /// e5, e6.
    pub yaw_errors: [Lanes<N>; 2],
    /// γ2, γ3, γ4.
    pub filter_errors: [V3<N>; 3],
    /// γ6.
    pub filter_error_yaw: Lanes<N>,
    /// d̂1, m/s².
    pub force_estimate_m_s2: V3<N>,
    /// d̂2, N·m.
    pub moment_estimate_n_m: V3<N>,
    /// T_T, N.
    pub tail_thrust_n: Lanes<N>,
    /// a, rad.
    pub flap_a_rad: Lanes<N>,
    /// b, rad.
    pub flap_b_rad: Lanes<N>,
}

/// Where [`derivative`] puts its telemetry: a [`LaneTelemetry`], nowhere ([`NoTelemetry`]:
/// that kernel is compiled apart and keeps nothing alive for it), or one chosen at run time
/// (`Option`: one kernel for both).
pub trait TelemetryOut<const N: usize> {
    /// Stores the telemetry `make` gives (or drops it unevaluated).
    fn put(&mut self, make: impl FnOnce() -> LaneTelemetry<N>);
}

/// No telemetry wanted.
pub struct NoTelemetry;

impl<const N: usize> TelemetryOut<N> for NoTelemetry {
    #[inline(always)]
    fn put(&mut self, _: impl FnOnce() -> LaneTelemetry<N>) {}
}

impl<const N: usize> TelemetryOut<N> for LaneTelemetry<N> {
    #[inline(always)]
    fn put(&mut self, make: impl FnOnce() -> LaneTelemetry<N>) {
        *self = make();
    }
}

impl<const N: usize> TelemetryOut<N> for Option<&mut LaneTelemetry<N>> {
    #[inline(always)]
    fn put(&mut self, make: impl FnOnce() -> LaneTelemetry<N>) {
        if let Some(out) = self {
            **out = make();
        }
    }
}

impl<const N: usize> Default for LaneTelemetry<N> {
    fn default() -> Self {
        let zero = Lanes::splat(0.0);
        Self {
            outputs: [[zero; 3]; 4],
            yaw_outputs: [zero; 2],
            errors: [[zero; 3]; 4],
            yaw_errors: [zero; 2],
            filter_errors: [[zero; 3]; 3],
            filter_error_yaw: zero,
            force_estimate_m_s2: [zero; 3],
            moment_estimate_n_m: [zero; 3],
            tail_thrust_n: zero,
            flap_a_rad: zero,
            flap_b_rad: zero,
        }
    }
}

#[inline(always)]
fn at<const N: usize>(y: &LaneState<N>, i: usize) -> V3<N> {
    [y[i], y[i + 1], y[i + 2]]
}

#[inline(always)]
fn put<const N: usize>(y: &mut LaneState<N>, i: usize, v: &V3<N>) {
    y[i] = v[0];
    y[i + 1] = v[1];
    y[i + 2] = v[2];
}

/// Q_m = c_mq T_M^1.5 + d_mq, `main_rotor_torque_n_m`.
#[inline(always)]
fn main_rotor_torque<const N: usize>(r: &RotorLanes<N>, thrust: Lanes<N>) -> Lanes<N> {
    let t = thrust.map(|v| v.max(0.0));
    r.c_mq * t * t.map(crate::math::sqrt) + r.d_mq
}

/// d(state)/dt of every lane into `dy`, and the command (`hold`, or computed now when `None`); lanes
/// flagged in `failed` failed a check of the scalar path (their values are meaningless).
/// Also what a sample of the run reads into `telemetry` (held or not).
#[inline(never)]
pub fn derivative<const N: usize>(
    model: &LaneModel<N>,
    time: &LaneTimeSignals<N>,
    y: &LaneState<N>,
    hold: Option<&LaneInput<N>>,
    failed: &mut Mask<N>,
    dy: &mut LaneState<N>,
    telemetry: &mut impl TelemetryOut<N>,
) -> LaneInput<N> {
    let c = &model.controller;
    let one = Lanes::splat(1.0);
    let zero = Lanes::splat(0.0);
    // ClosedLoop::point: a finite state and T_M > 0.
    flag(failed, any_not_finite(y));
    let (pos, vel, w) = (at(y, 0), at(y, 3), at(y, 9));
    let (tm, tm1) = (y[12], y[13]);
    flag(failed, tm.mask(|t| t <= 0.0));

    // Attitude::checked and rotation().
    let (sf, cf) = y[6].sin_cos();
    let (st, ct) = y[7].sin_cos();
    let (sp, cp) = y[8].sin_cos();
    flag(failed, ct.mask(|v| v.abs() < SINGULAR_COS));
    flag(
        failed,
        y[7].mask(|v| v.abs() >= core::f64::consts::FRAC_PI_2),
    );
    let r: M3<N> = [
        ct * cp,
        st * sf * cp - cf * sp,
        cf * st * cp + sf * sp,
        ct * sp,
        sf * st * sp + cf * cp,
        cf * st * sp - sf * cp,
        -st,
        sf * ct,
        cf * ct,
    ];
    let (r0, r1, r_e3) = ([r[0], r[3], r[6]], [r[1], r[4], r[7]], [r[2], r[5], r[8]]);

    // LinearizedOutputs::from_rotation, Eq. (5).
    let m = &c.model;
    let inv_m = m.inv_mass;
    let sec_theta = one / ct;
    let yaw_row = [zero, sf * sec_theta, cf * sec_theta];
    let scale_tm = tm * inv_m;
    let r_wx_e3 = sub(&scale(&r0, w[1]), &scale(&r1, w[0]));
    let p = &time.position;
    let x1 = sub(&pos, &p[0]);
    let x2 = sub(&vel, &p[1]);
    let x3 = sub(
        &sub(&[zero, zero, m.gravity], &scale(&r_e3, scale_tm)),
        &p[2],
    );
    let x4 = sub(
        &sub(&scale(&neg(&r_e3), tm1 * inv_m), &scale(&r_wx_e3, scale_tm)),
        &p[3],
    );
    let x5 = y[8] - time.yaw[0];
    let x6 = dot(&yaw_row, &w) - time.yaw[1];

    // Backstepping::cascade, Steps 1–6 (Eq. (13), (18), (23), (31)) and the observers.
    let s = CONTROLLER;
    let d1_hat = add(&at(y, s), &scale(&x2, c.l1));
    let d2_hat = add(&at(y, s + 3), &scale(&mul(&m.inertia, &w), c.l2));
    let (k, eps, lam) = (&c.k, &c.epsilon, &c.lambda);
    let e1 = x1;
    let (c1, a1) = c.weights(&e1, &c.kb_sq[0], failed);
    let alpha1 = sub(
        &scale(&neg(&mul(&a1, &e1)), k[0]),
        &scale(&mul(&c1, &e1), c.half_epsilon[0]),
    );
    let x2c = at(y, s + 6);
    let gamma2 = sub(&x2c, &alpha1);
    let x2c_rate = neg(&gamma2).map(|v| v / lam[0]);
    let e2 = sub(&x2, &x2c);
    let (c2, a2) = c.weights(&e2, &c.kb_sq[1], failed);
    let alpha2 = add(
        &sub(
            &sub(
                &sub(
                    &scale(&neg(&mul(&a2, &e2)), k[1]),
                    &mul(&a2, &mul(&c1, &e1)),
                ),
                &scale(&mul(&c2, &e2), c.half_epsilon[1]),
            ),
            &d1_hat,
        ),
        &x2c_rate,
    );
    let x3c = at(y, s + 9);
    let gamma3 = sub(&x3c, &alpha2);
    let x3c_rate = neg(&gamma3).map(|v| v / lam[1]);
    let e3 = sub(&x3, &x3c);
    let (c3, a3) = c.weights(&e3, &c.kb_sq[2], failed);
    let alpha3 = add(
        &sub(
            &sub(
                &scale(&neg(&mul(&a3, &e3)), k[2]),
                &mul(&a3, &mul(&c2, &e2)),
            ),
            &scale(&mul(&c3, &e3), c.half_epsilon[2]),
        ),
        &x3c_rate,
    );
    let x4c = at(y, s + 12);
    let gamma4 = sub(&x4c, &alpha3);
    let x4c_rate = neg(&gamma4).map(|v| v / lam[2]);
    let e4 = sub(&x4, &x4c);
    c.check_all(&e4, &c.kb_sq[3], failed);
    let e5 = x5;
    let (c5, a5) = c.weight(e5, c.kb5_sq, failed);
    let alpha5 = -k[4] * e5 * a5 - eps[5] * c5 * e5;
    let x6c = y[s + 15];
    let gamma6 = x6c - alpha5;
    let x6c_rate = -gamma6 / lam[3];
    let e6 = x6 - x6c;
    c.check(e6, c.kb6_sq, failed);

    let command = match hold {
        Some(h) => *h,
        None => {
            // Linearization::with_attitude, Eq. (6), then Eq. (28) (corrected), Eq. (36) and
            // Linearization::inverse. The last two barrier weights only feed the law (a held
            // stage only checks them, above).
            let (c4, a4) = c.weights(&e4, &c.kb_sq[3], failed);
            let (c6, a6) = c.weight(e6, c.kb6_sq, failed);
            let j = m.inertia;
            let inv_j = c.inv_inertia;
            let tan_theta = st * sec_theta;
            let r_wx_wx_e3 = mat_vec(
                &r,
                &[w[0] * w[2], w[1] * w[2], -(w[0] * w[0] + w[1] * w[1])],
            );
            let jw = mul(&j, &w);
            let cross = [
                w[1] * jw[2] - w[2] * jw[1],
                w[2] * jw[0] - w[0] * jw[2],
                w[0] * jw[1] - w[1] * jw[0],
            ];
            let gyro = mul(&cross, &inv_j);
            let col0 = scale(&r1, -scale_tm * inv_j[0]);
            let col1 = scale(&r0, scale_tm * inv_j[1]);
            let g: M3<N> = [
                col0[0], col1[0], zero, col0[1], col1[1], zero, col0[2], col1[2], zero,
            ];
            let drift_u1 = sub(
                &sub(
                    &sub(
                        &scale(&sub(&scale(&r0, gyro[1]), &scale(&r1, gyro[0])), scale_tm),
                        &scale(&r_wx_e3, Lanes::splat(2.0) * tm1 * inv_m),
                    ),
                    &scale(&r_wx_wx_e3, scale_tm),
                ),
                &p[4],
            );
            let phi_dot = w[0] + (sf * w[1] + cf * w[2]) * tan_theta;
            let theta_dot = cf * w[1] - sf * w[2];
            let dh_q = cf * sec_theta * phi_dot + sf * tan_theta * sec_theta * theta_dot;
            let dh_r = -sf * sec_theta * phi_dot + cf * tan_theta * sec_theta * theta_dot;
            let n = mul(&yaw_row, &inv_j);
            let drift_u2 = -dot(&yaw_row, &gyro) + dh_q * w[1] + dh_r * w[2] - time.yaw[2];
            let c4e4 = mul(&c4, &e4);
            let u1 = add(
                &add(
                    &sub(
                        &sub(
                            &scale(&neg(&mul(&a4, &e4)), k[3]),
                            &mul(&a4, &mul(&c3, &e3)),
                        ),
                        &scale(&mat_vec(&g, &mat_t_vec(&g, &c4e4)), c.half_epsilon[3]),
                    ),
                    &mat_vec(&g, &d2_hat),
                ),
                &x4c_rate,
            );
            let u2 = -k[5] * e6 * a6
                - c5 * a6 * e5
                - c.half_epsilon[4] * c6 * dot(&n, &n) * e6
                - dot(&n, &d2_hat)
                + x6c_rate;
            flag(failed, tm.mask(|t| t.is_nan() || t <= MIN_THRUST_N));
            flag(failed, cf.mask(|v| v.abs() < SINGULAR_COS));
            let v = scale(&mat_t_vec(&r, &sub(&u1, &drift_u1)), m.mass);
            let wx = v[1] / tm;
            let wy = -v[0] / tm;
            let wz = (ct * (u2 - drift_u2) - sf * wy) / cf;
            let torque = mul(&[wx, wy, wz], &j);
            for t in [v[2], torque[0], torque[1], torque[2]] {
                flag(failed, t.mask(|x| !x.is_finite()));
            }
            LaneInput {
                thrust_accel_n_s2: -v[2],
                torque_n_m: torque,
            }
        }
    };

    // Backstepping::state_derivative: observers Eq. (7), (9) with the applied input, filters.
    put(dy, s, &scale(&neg(&add(&x3, &d1_hat)), c.l1));
    let jw_model = mul(&m.inertia, &w);
    let tau = &command.torque_n_m;
    put(
        dy,
        s + 3,
        &scale(
            &neg(&add(&add(&neg_skew_times(&w, &jw_model), tau), &d2_hat)),
            c.l2,
        ),
    );
    put(dy, s + 6, &x2c_rate);
    put(dy, s + 9, &x3c_rate);
    put(dy, s + 12, &x4c_rate);
    dy[s + 15] = x6c_rate;

    // ClosedLoop::actuate (rotor_inputs_for_torque with the controller's rotor model), then
    // the plant, Eq. (1)–(4), with its own parameters.
    let ar = &model.actuator_rotor;
    let tiny = 1e-12;
    let den_a = ar.z_m * tm + ar.c_ma;
    let den_b = ar.z_m * tm + ar.c_mb;
    for d in [ar.x_t, den_a, den_b] {
        flag(failed, d.mask(|x| x.abs() < tiny));
    }
    let tail = (tau[2] + main_rotor_torque(ar, tm)) / ar.x_t;
    let flap_a = tau[1] / den_a;
    let flap_b = (tau[0] + ar.z_t * tail) / den_b;
    let pr = &model.plant_rotor;
    let torque = [
        pr.z_m * flap_b * tm - pr.z_t * tail + pr.c_mb * flap_b,
        pr.z_m * flap_a * tm + pr.c_ma * flap_a,
        pr.x_t * tail - main_rotor_torque(pr, tm),
    ];
    let body = &model.plant;
    let force = [zero, zero, -tm];
    let jw = mul(&body.inertia, &w);
    let moment = add(&add(&neg_skew_times(&w, &jw), &torque), &time.d2_n_m);
    let accel = add(
        &add(
            &[zero, zero, body.gravity],
            &mat_vec(&r, &force).map(|v| v / body.mass),
        ),
        &time.d1_m_s2,
    );
    let t = st / ct;
    let sec = one / ct;
    let h: M3<N> = [one, sf * t, cf * t, zero, cf, -sf, zero, sf * sec, cf * sec];
    put(dy, 0, &vel);
    put(dy, 3, &accel);
    put(dy, 6, &mat_vec(&h, &w));
    put(
        dy,
        9,
        &[
            moment[0] / body.inertia[0],
            moment[1] / body.inertia[1],
            moment[2] / body.inertia[2],
        ],
    );
    dy[12] = tm1;
    dy[13] = command.thrust_accel_n_s2;
    {
        telemetry.put(|| LaneTelemetry {
            outputs: [x1, x2, x3, x4],
            yaw_outputs: [x5, x6],
            errors: [e1, e2, e3, e4],
            yaw_errors: [e5, e6],
            filter_errors: [gamma2, gamma3, gamma4],
            filter_error_yaw: gamma6,
            force_estimate_m_s2: d1_hat,
            moment_estimate_n_m: d2_hat,
            tail_thrust_n: tail,
            flap_a_rad: flap_a,
            flap_b_rad: flap_b,
        });
    }
    command
}

/// (−w×) v with −w× as the matrix `-skew(w)` of the scalar code (its zero terms included).
#[inline(always)]
fn neg_skew_times<const N: usize>(w: &V3<N>, v: &V3<N>) -> V3<N> {
    let zero = Lanes::splat(0.0);
    let m: M3<N> = [-zero, w[2], -w[1], -w[2], -zero, w[0], w[1], -w[0], -zero];
    mat_vec(&m, v)
}

/// Each lane's `[T_M2; τ]`, for building a hold.
pub fn input_of<const N: usize>(inputs: &[crate::linearization::ExtendedInput; N]) -> LaneInput<N> {
    LaneInput {
        thrust_accel_n_s2: Lanes::from_fn(|i| inputs[i].thrust_accel_n_s2),
        torque_n_m: [0, 1, 2].map(|k| Lanes::from_fn(|i| inputs[i].torque_n_m[k])),
    }
}
