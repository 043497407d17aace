//! What the metrics read at one point of a run: from its sample (`f64`), or from a batch's
//! point on the lanes (`super::lanes`).

use crate::control::TrackingErrors;
use crate::linearization::{ExtendedInput, LinearizedOutputs};
use crate::model::{PlantState, RotorInputs};
use crate::num::{norm_squared, Real, V3};
use crate::sim::closed_loop::THRUST;

/// Where φ, θ, ψ are in the closed-loop state.
const ATTITUDE: usize = PlantState::ATTITUDE;

/// What the metrics read at one point of a run (one per lane at `Lanes<N>`).
#[derive(Debug, Clone, Copy)]
pub struct MetricPoint<T: Real> {
    /// x2, m/s.
    pub x2_m_s: V3<T>,
    /// φ, θ (the plant's) and x5 = ψ − ψ_d, rad.
    pub attitude_rad: [T; 3],
    /// e1..e6 in the order of `TrackingErrors::to_array` (e1 in m first; their usage is
    /// measured against the bounds of the metrics, `Fold::usage`).
    pub errors: [T; 14],
    /// ‖d1 − d̂1‖², (m/s²)².
    pub force_error_sq: T,
    /// ‖d2 − d̂2‖², (N·m)².
    pub moment_error_sq: T,
    /// V of Eq. (37).
    pub lyapunov: T,
    /// T_M of the plant, N.
    pub main_thrust_n: T,
    /// T_T received, N.
    pub tail_thrust_n: T,
    /// a, b received, rad.
    pub flap_rad: [T; 2],
    /// T_M2 applied, N/s².
    pub thrust_accel_n_s2: T,
    /// τ applied, N·m.
    pub torque_n_m: V3<T>,
}

impl<T: Real> MetricPoint<T> {
    /// e1, m.
    #[inline(always)]
    pub fn e1(&self) -> V3<T> {
        V3::new(self.errors[0], self.errors[1], self.errors[2])
    }

    /// The point with lane `i` taken from `p` (its scalar path's).
    pub fn with_lane(&self, i: usize, p: &MetricPoint<f64>) -> Self {
        let put = |lanes: T, v: f64| put_lane(lanes, i, v);
        let put3 = |lanes: &V3<T>, v: &V3<f64>| V3::from_fn(|k, _| put(lanes[k], v[k]));
        Self {
            x2_m_s: put3(&self.x2_m_s, &p.x2_m_s),
            attitude_rad: put_lanes(&self.attitude_rad, i, &p.attitude_rad),
            errors: put_lanes(&self.errors, i, &p.errors),
            force_error_sq: put(self.force_error_sq, p.force_error_sq),
            moment_error_sq: put(self.moment_error_sq, p.moment_error_sq),
            lyapunov: put(self.lyapunov, p.lyapunov),
            main_thrust_n: put(self.main_thrust_n, p.main_thrust_n),
            tail_thrust_n: put(self.tail_thrust_n, p.tail_thrust_n),
            flap_rad: put_lanes(&self.flap_rad, i, &p.flap_rad),
            thrust_accel_n_s2: put(self.thrust_accel_n_s2, p.thrust_accel_n_s2),
            torque_n_m: put3(&self.torque_n_m, &p.torque_n_m),
        }
    }
}

/// `lanes` with lane `i` set to `v`.
fn put_lane<T: Real>(lanes: T, i: usize, v: f64) -> T {
    T::from_fn(|j| if j == i { v } else { lanes.lane(j) })
}

fn put_lanes<T: Real, const K: usize>(lanes: &[T; K], i: usize, v: &[f64; K]) -> [T; K] {
    core::array::from_fn(|k| put_lane(lanes[k], i, v[k]))
}

/// max(|v_x|, |v_y|, |v_z|) (`f64::max`: nalgebra's `amax` for finite values).
#[inline(always)]
pub fn amax3<T: Real>(v: &V3<T>) -> T {
    v[0].abs().max(v[1].abs()).max(v[2].abs())
}

/// Where a point's numbers come from: one evaluation of the closed loop and its state.
pub struct PointSource<'a, T: Real> {
    /// e1..e6.
    pub errors: &'a TrackingErrors<T>,
    /// x1..x6 of Eq. (5).
    pub outputs: &'a LinearizedOutputs<T>,
    /// The closed-loop state (the plant and T_M, T_M1 first).
    pub state: &'a [T],
    /// d1 − d̂1, m/s², and d2 − d̂2, N·m.
    pub observer_errors: (V3<T>, V3<T>),
    /// V of Eq. (37).
    pub lyapunov: T,
    /// [T_M, T_T, a, b] received.
    pub rotor: &'a RotorInputs<T>,
    /// The extended input applied.
    pub applied: &'a ExtendedInput<T>,
}

impl<T: Real> MetricPoint<T> {
    /// What the metrics read of `s`.
    #[inline]
    pub fn new(s: &PointSource<T>) -> Self {
        Self {
            x2_m_s: s.outputs.x2,
            attitude_rad: [s.state[ATTITUDE], s.state[ATTITUDE + 1], s.outputs.x5],
            errors: s.errors.to_array(),
            force_error_sq: norm_squared(&s.observer_errors.0),
            moment_error_sq: norm_squared(&s.observer_errors.1),
            lyapunov: s.lyapunov,
            main_thrust_n: s.state[THRUST],
            tail_thrust_n: s.rotor.tail_thrust_n,
            flap_rad: [s.rotor.flap_a_rad, s.rotor.flap_b_rad],
            thrust_accel_n_s2: s.applied.thrust_accel_n_s2,
            torque_n_m: s.applied.torque_n_m,
        }
    }
}

impl MetricPoint<f64> {
    /// The point of a run's sample: its telemetry, state and V.
    pub fn of(s: &crate::sim::LogSample) -> Self {
        let e = &s.evaluated;
        let tel = &e.evaluation.telemetry;
        Self::new(&PointSource {
            errors: &tel.errors,
            outputs: &tel.outputs,
            state: s.state.as_slice(),
            observer_errors: (
                e.d1_m_s2 - tel.force_estimate_m_s2,
                e.d2_n_m - tel.moment_estimate_n_m,
            ),
            lyapunov: s.lyapunov,
            rotor: &e.rotor,
            applied: &e.applied,
        })
    }
}
