//! The metrics of a run, point by point: at every point the integrator accepts (each RK4
//! step and controller sample, each accepted Dop853 step) and the stop, not at the rows of
//! the log, so that the log rate changes no metric. Means are time means (trapezoidal), and
//! crossing times are interpolated between the points either side.

use super::{
    theorem1_need, theorem_constants, BarrierRecord, RunMetrics, Status, TheoremConditions,
};
use crate::control::{BacksteppingGains, BarrierBounds, BarrierKind, ControlError};
use crate::math::Vec3;
use crate::output::metrics::MetricsSettings;
use crate::sim::{LogSample, RunStatus, StopCause};

/// The time mean of `K` signals over the points pushed: the trapezoidal integral over the
/// span, or the single value when the span is empty.
#[derive(Debug, Clone, Copy)]
struct TimeMean<const K: usize> {
    start_s: Option<f64>,
    last_s: f64,
    last: [f64; K],
    integral: [f64; K],
}

impl<const K: usize> TimeMean<K> {
    fn new() -> Self {
        Self {
            start_s: None,
            last_s: 0.0,
            last: [0.0; K],
            integral: [0.0; K],
        }
    }

    fn push(&mut self, t_s: f64, values: [f64; K]) {
        if self.start_s.is_some() {
            let half_dt = 0.5 * (t_s - self.last_s);
            for (i, v) in values.iter().enumerate() {
                self.integral[i] += half_dt * (self.last[i] + v);
            }
        } else {
            self.start_s = Some(t_s);
        }
        self.last_s = t_s;
        self.last = values;
    }

    /// `None` when nothing was pushed.
    fn mean(&self) -> Option<[f64; K]> {
        let span = self.last_s - self.start_s?;
        Some(if span > 0.0 {
            self.integral.map(|v| v / span)
        } else {
            self.last
        })
    }
}

/// When a signal going from `v0` at `t0` to `v1` at `t1` passes `level` (linear
/// interpolation, within [t0, t1]).
fn crossing_time(t0: f64, v0: f64, t1: f64, v1: f64, level: f64) -> f64 {
    let fraction = (v0 - level) / (v0 - v1);
    if fraction.is_finite() {
        t0 + fraction.clamp(0.0, 1.0) * (t1 - t0)
    } else {
        t1
    }
}

fn max_into(acc: &mut [f64], values: impl IntoIterator<Item = f64>) {
    for (a, v) in acc.iter_mut().zip(values) {
        *a = a.max(v);
    }
}

/// Below this |e1(0)| (m) or |x2(0)| (m/s) an initial error has no side to overshoot from
/// (rounding of a reference that starts on the state gives 1e-14).
const NO_SIDE: f64 = 1e-9;

/// The side of an initial error: ±1, or 0 within [`NO_SIDE`] of zero.
fn side(v: f64) -> f64 {
    if v > NO_SIDE {
        1.0
    } else if v < -NO_SIDE {
        -1.0
    } else {
        0.0
    }
}

/// How far `v` is past zero on the side opposite to `side` (any side when `side` is 0).
fn past(side: f64, v: f64) -> f64 {
    if side == 0.0 {
        v.abs()
    } else {
        -side * v
    }
}

/// The last point pushed: what interpolated crossings need.
#[derive(Debug, Clone, Copy)]
struct Previous {
    t_s: f64,
    e1_inf_m: f64,
    usage: [f64; 14],
}

/// The metrics of a run, one point at a time: a run need not keep its history.
pub struct MetricsAccumulator {
    /// The gains whose Theorem 1 conditions are checked (the BLF controller's), if any.
    theorem1: Option<BacksteppingGains>,
    settings: MetricsSettings,
    bounds: [f64; 14],
    m: RunMetrics,
    previous: Option<Previous>,
    e1_sign0: Vec3,
    x2_sign0: Vec3,
    max_usage: [f64; 14],
    min_margin: [f64; 14],
    first_crossing: [Option<f64>; 14],
    /// e1² per axis.
    e1_sq: TimeMean<3>,
    /// After the settling time: e1² per axis, ‖d1 − d̂1‖², ‖d2 − d̂2‖².
    after: TimeMean<5>,
    last_outside: Option<f64>,
    inside_since: Option<f64>,
    theorem_margin: [f64; 6],
    /// Per step of Theorem 1: 1 where its state condition holds, else 0.
    theorem_holds: TimeMean<6>,
}

impl MetricsAccumulator {
    /// An empty accumulator for the backstepping controller with `gains` and `barrier`
    /// terms (Theorem 1's conditions are checked for the BLF, [`BarrierKind::Logarithmic`]).
    pub fn new(
        gains: &BacksteppingGains,
        barrier: BarrierKind,
        settings: &MetricsSettings,
    ) -> Self {
        let mut acc = Self::for_any_controller(&gains.bounds, settings);
        if barrier == BarrierKind::Logarithmic {
            acc.theorem1 = Some(*gains);
        }
        acc
    }

    /// An empty accumulator for any controller: usage against `bounds`, no Theorem 1.
    pub fn for_any_controller(bounds: &BarrierBounds, settings: &MetricsSettings) -> Self {
        Self {
            theorem1: None,
            settings: *settings,
            bounds: bounds.to_array(),
            m: RunMetrics {
                controller: String::new(),
                status: Status::Completed, // set by finish
                stop_time_s: None,
                stop_kind: None,
                stop_reason: None,
                simulated_until_s: 0.0,
                time_to_tolerance_s: None,
                max_abs_e1_m: [0.0; 3],
                max_abs_e1_after_settling_m: [0.0; 3],
                rmse_e1_m: [0.0; 3],
                rmse_e1_after_settling_m: [0.0; 3],
                overshoot_m: [0.0; 3],
                overshoot_after_settling_m: [0.0; 3],
                velocity_overshoot_m_s: [0.0; 3],
                peak_velocity_error_m_s: [0.0; 3],
                peak_attitude_rad: [0.0; 3],
                barriers: Vec::new(),
                max_usage: 0.0,
                thrust_range_n: [f64::INFINITY, f64::NEG_INFINITY],
                peak_tail_thrust_n: 0.0,
                peak_flapping_rad: [0.0; 2],
                peak_thrust_accel_n_s2: 0.0,
                peak_torque_n_m: 0.0,
                force_observer_rms_error_m_s2: 0.0,
                moment_observer_rms_error_n_m: 0.0,
                lyapunov_initial_and_max: [0.0, 0.0],
                theorem1: None,
                rhs_evaluations: 0,
            },
            previous: None,
            e1_sign0: Vec3::zeros(),
            x2_sign0: Vec3::zeros(),
            max_usage: [0.0; 14],
            min_margin: [f64::INFINITY; 14],
            first_crossing: [None; 14],
            e1_sq: TimeMean::new(),
            after: TimeMean::new(),
            last_outside: None,
            inside_since: None,
            theorem_margin: [f64::INFINITY; 6],
            theorem_holds: TimeMean::new(),
        }
    }

    /// Adds one point of the run (in time order): every sample a simulation hands its sink,
    /// rows of the log or not.
    pub fn push(&mut self, s: &LogSample) {
        let e = &s.evaluated;
        let tel = &e.evaluation.telemetry;
        let e1 = tel.errors.e1;
        if self.previous.is_none() {
            self.e1_sign0 = e1.map(side);
            self.x2_sign0 = tel.outputs.x2.map(side);
            self.m.lyapunov_initial_and_max[0] = s.lyapunov;
        }
        self.m.simulated_until_s = s.t_s;
        self.tolerance(s.t_s, e1.amax());
        self.position(s, &e1);
        let errors = tel.errors.to_array();
        let usage = tel.usage.to_array();
        self.barriers(s.t_s, &errors, &usage);
        self.theorem1(s.t_s, &errors);
        self.actuation(s);
        self.previous = Some(Previous {
            t_s: s.t_s,
            e1_inf_m: e1.amax(),
            usage,
        });
    }

    /// Time to tolerance: the last crossing into ‖e1‖∞ < tolerance.
    fn tolerance(&mut self, t_s: f64, e1_inf_m: f64) {
        let tolerance = self.settings.tolerance_m;
        if e1_inf_m >= tolerance {
            self.last_outside = Some(t_s);
            self.inside_since = None;
        } else if self.inside_since.is_none() {
            self.inside_since = Some(match self.previous {
                Some(p) if p.e1_inf_m >= tolerance => {
                    crossing_time(p.t_s, p.e1_inf_m, t_s, e1_inf_m, tolerance)
                }
                _ => t_s,
            });
        }
    }

    /// Position and velocity errors, overshoot, attitude, observer errors.
    fn position(&mut self, s: &LogSample, e1: &Vec3) {
        let (m, settling_s) = (&mut self.m, self.settings.settling_time_s);
        let e = &s.evaluated;
        let tel = &e.evaluation.telemetry;
        max_into(&mut m.max_abs_e1_m, e1.iter().map(|v| v.abs()));
        let overshoot = if s.t_s <= settling_s {
            &mut m.overshoot_m
        } else {
            &mut m.overshoot_after_settling_m
        };
        for i in 0..3 {
            overshoot[i] = overshoot[i].max(past(self.e1_sign0[i], e1[i]));
            m.velocity_overshoot_m_s[i] =
                m.velocity_overshoot_m_s[i].max(past(self.x2_sign0[i], tel.outputs.x2[i]));
        }
        let e1_sq = [e1[0] * e1[0], e1[1] * e1[1], e1[2] * e1[2]];
        self.e1_sq.push(s.t_s, e1_sq);
        if s.t_s >= settling_s {
            max_into(
                &mut m.max_abs_e1_after_settling_m,
                e1.iter().map(|v| v.abs()),
            );
            let d1 = (e.d1_m_s2 - tel.force_estimate_m_s2).norm_squared();
            let d2 = (e.d2_n_m - tel.moment_estimate_n_m).norm_squared();
            self.after
                .push(s.t_s, [e1_sq[0], e1_sq[1], e1_sq[2], d1, d2]);
        }
        max_into(
            &mut m.peak_velocity_error_m_s,
            tel.outputs.x2.iter().map(|v| v.abs()),
        );
        max_into(
            &mut m.peak_attitude_rad,
            [s.state[6].abs(), s.state[7].abs(), tel.outputs.x5.abs()],
        );
        m.lyapunov_initial_and_max[1] = m.lyapunov_initial_and_max[1].max(s.lyapunov);
    }

    /// Usage, margin and the first (interpolated) crossing of every barrier.
    fn barriers(&mut self, t_s: f64, errors: &[f64; 14], usage: &[f64; 14]) {
        for i in 0..14 {
            self.max_usage[i] = self.max_usage[i].max(usage[i]);
            self.min_margin[i] = self.min_margin[i].min(self.bounds[i] - errors[i].abs());
            if usage[i] >= 1.0 && self.first_crossing[i].is_none() {
                self.first_crossing[i] = Some(match self.previous {
                    Some(p) if p.usage[i] < 1.0 => {
                        crossing_time(p.t_s, p.usage[i], t_s, usage[i], 1.0)
                    }
                    _ => t_s,
                });
            }
        }
    }

    /// Theorem 1: k_j ≥ 1/(kb_ji² − e_ji²) for every i of step j.
    fn theorem1(&mut self, t_s: f64, errors: &[f64; 14]) {
        let Some(gains) = &self.theorem1 else {
            return;
        };
        let need = theorem1_need(&self.bounds, errors);
        let mut holds = [0.0; 6];
        for (j, need) in need.iter().enumerate() {
            let margin = gains.k[j] - need;
            self.theorem_margin[j] = self.theorem_margin[j].min(margin);
            holds[j] = if margin >= 0.0 { 1.0 } else { 0.0 };
        }
        self.theorem_holds.push(t_s, holds);
    }

    /// Thrust, tail thrust, flapping, T_M2 and torque peaks.
    fn actuation(&mut self, s: &LogSample) {
        let (m, e) = (&mut self.m, &s.evaluated);
        let tm = s.state[12];
        m.thrust_range_n = [m.thrust_range_n[0].min(tm), m.thrust_range_n[1].max(tm)];
        m.peak_tail_thrust_n = m.peak_tail_thrust_n.max(e.rotor.tail_thrust_n.abs());
        m.peak_flapping_rad = [
            m.peak_flapping_rad[0].max(e.rotor.flap_a_rad.abs()),
            m.peak_flapping_rad[1].max(e.rotor.flap_b_rad.abs()),
        ];
        m.peak_thrust_accel_n_s2 = m
            .peak_thrust_accel_n_s2
            .max(e.applied.thrust_accel_n_s2.abs());
        m.peak_torque_n_m = m.peak_torque_n_m.max(e.applied.torque_n_m.amax());
    }

    /// A run stopped at a barrier reports the error it stopped at (usage ≥ 1).
    fn stopped_at(&mut self, t_s: f64, cause: &StopCause) {
        if let StopCause::Controller(ControlError::BarrierReached {
            error,
            axis,
            value,
            bound,
        }) = cause
        {
            if let Some(i) = crate::control::layout::barrier_index(error, *axis) {
                self.max_usage[i] = self.max_usage[i].max(value.abs() / bound);
                self.min_margin[i] = self.min_margin[i].min(bound - value.abs());
                self.first_crossing[i].get_or_insert(t_s);
            }
        }
    }

    /// The metrics of the points pushed, for a run that ended with `status`.
    pub fn finish(
        mut self,
        controller: &str,
        status: &RunStatus,
        rhs_evaluations: u64,
    ) -> RunMetrics {
        self.m.controller = controller.to_string();
        self.m.rhs_evaluations = rhs_evaluations;
        self.m.status = match status {
            RunStatus::Completed => Status::Completed,
            RunStatus::Stopped { .. } => Status::Stopped,
        };
        if let RunStatus::Stopped { t_s, cause } = status {
            self.m.stop_time_s = Some(*t_s);
            self.m.stop_kind = Some(cause.kind().to_string());
            self.m.stop_reason = Some(cause.to_string());
            self.stopped_at(*t_s, cause);
        }
        let mut m = self.m;
        m.barriers = (0..14)
            .map(|i| BarrierRecord {
                error: crate::control::layout::error_label(i).0,
                bound: self.bounds[i],
                max_usage: self.max_usage[i],
                min_margin: self.min_margin[i],
                first_crossing_s: self.first_crossing[i],
            })
            .collect();
        m.max_usage = self.max_usage.iter().copied().fold(0.0, f64::max);
        let Some(e1_sq) = self.e1_sq.mean() else {
            return m;
        };
        m.rmse_e1_m = e1_sq.map(f64::sqrt);
        match self.after.mean() {
            Some(after) => {
                m.rmse_e1_after_settling_m = [after[0], after[1], after[2]].map(f64::sqrt);
                m.force_observer_rms_error_m_s2 = after[3].sqrt();
                m.moment_observer_rms_error_n_m = after[4].sqrt();
            }
            None => {
                // No point after the settling time: "after settling" metrics are undefined.
                m.max_abs_e1_after_settling_m = [f64::NAN; 3];
                m.rmse_e1_after_settling_m = [f64::NAN; 3];
                m.force_observer_rms_error_m_s2 = f64::NAN;
                m.moment_observer_rms_error_n_m = f64::NAN;
            }
        }
        let first_t = self.e1_sq.start_s.unwrap_or(0.0);
        m.time_to_tolerance_s = match self.last_outside {
            None => Some(first_t),
            Some(_) => self.inside_since,
        };
        if let Some(gains) = &self.theorem1 {
            let kbar = theorem_constants(gains);
            m.theorem1 = Some(TheoremConditions {
                kbar_7_to_12_sup: kbar,
                constant_conditions_hold: kbar.iter().all(|v| *v > 0.0),
                state_condition_min_margin: self.theorem_margin,
                state_condition_fraction: self.theorem_holds.mean().unwrap_or([0.0; 6]),
            });
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An overshoot is past zero opposite to the initial error; an initial error of rounding
    /// size (or zero) has no side, and every excursion counts.
    #[test]
    fn overshoot_has_a_side_only_for_a_real_initial_error() {
        assert_eq!(
            (side(-8.0), side(2e-9), side(1e-14), side(-0.0)),
            (-1.0, 1.0, 0.0, 0.0)
        );
        assert_eq!((past(-1.0, 0.5), past(-1.0, -0.5)), (0.5, -0.5));
        assert_eq!((past(0.0, 0.5), past(0.0, -2.0)), (0.5, 2.0));
    }

    #[test]
    fn the_time_mean_is_trapezoidal_over_uneven_points() {
        // v = t on [0, 1] at uneven points: mean 1/2 exactly; v = t²: trapezoid error known.
        let mut m = TimeMean::<2>::new();
        for t in [0.0, 0.1, 0.5, 0.55, 1.0] {
            m.push(t, [t, t * t]);
        }
        let [linear, square] = m.mean().unwrap();
        assert!((linear - 0.5).abs() < 1e-15);
        let trapezoid: f64 = [(0.0, 0.1), (0.1, 0.5), (0.5, 0.55), (0.55, 1.0)]
            .iter()
            .map(|(a, b): &(f64, f64)| 0.5 * (b - a) * (a * a + b * b))
            .sum();
        assert!((square - trapezoid).abs() < 1e-15);
        let mut one = TimeMean::<1>::new();
        assert!(one.mean().is_none());
        one.push(3.0, [7.0]);
        assert_eq!(one.mean(), Some([7.0]));
    }

    #[test]
    fn crossings_are_interpolated_within_their_interval() {
        assert_eq!(crossing_time(1.0, 2.0, 2.0, 0.0, 1.0), 1.5);
        assert_eq!(crossing_time(0.0, 0.0, 1.0, 4.0, 1.0), 0.25);
        // A flat or non-finite interval gives its end.
        assert_eq!(crossing_time(0.0, 1.0, 1.0, 1.0, 1.0), 1.0);
        assert_eq!(crossing_time(0.0, f64::NAN, 1.0, 2.0, 1.0), 1.0);
    }
}
