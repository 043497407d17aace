//! The metrics of a run, point by point: at every point the integrator accepts (each RK4
//! step and controller sample, each accepted Dop853 step) and the stop, not at the rows of
//! the log, so that the log rate changes no metric. Means are time means (trapezoidal), and
//! crossing times are interpolated between the points either side (`fold.rs`).

use super::fold::Fold;
use super::point::MetricPoint;
use super::{theorem_constants, BarrierRecord, RunMetrics, Status, TheoremConditions};
use crate::control::{BacksteppingGains, BarrierBounds, BarrierKind, ControlError};
use crate::output::metrics::MetricsSettings;
use crate::sim::{LogSample, RunStatus, StopCause};

/// The metrics of a run, one point at a time: a run need not keep its history.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    /// The gains whose Theorem 1 conditions are checked (the BLF controller's), if any.
    theorem1: Option<BacksteppingGains>,
    fold: Fold<f64>,
}

impl MetricsAccumulator {
    /// An empty accumulator for the backstepping controller with `gains` and `barrier`
    /// terms (Theorem 1's conditions are checked for the BLF, [`BarrierKind::Logarithmic`]).
    pub fn new(
        gains: &BacksteppingGains,
        barrier: BarrierKind,
        settings: &MetricsSettings,
    ) -> Self {
        let theorem1 = (barrier == BarrierKind::Logarithmic).then_some(*gains);
        Self {
            theorem1,
            fold: Fold::new(gains.bounds.to_array(), theorem1.map(|g| g.k), settings),
        }
    }

    /// An empty accumulator for any controller: usage against `bounds`, no Theorem 1.
    pub fn for_any_controller(bounds: &BarrierBounds, settings: &MetricsSettings) -> Self {
        Self {
            theorem1: None,
            fold: Fold::new(bounds.to_array(), None, settings),
        }
    }

    /// The accumulator of a run whose points `fold` holds.
    pub(super) fn with_fold(&self, fold: Fold<f64>) -> Self {
        Self {
            theorem1: self.theorem1,
            fold,
        }
    }

    /// Its fold: the bounds, the gains of Theorem 1 and what the points gave.
    pub(super) fn fold(&self) -> &Fold<f64> {
        &self.fold
    }

    /// Adds one point of the run (in time order): every sample a simulation hands its sink,
    /// rows of the log or not.
    pub fn push(&mut self, s: &LogSample) {
        self.fold.push(s.t_s, &MetricPoint::of(s));
    }

    /// Every barrier's record over the points, and for a run stopped at a barrier the
    /// error it stopped at (usage ≥ 1).
    fn barriers(&self, status: &RunStatus) -> Vec<BarrierRecord> {
        let f = &self.fold;
        let stop = match status {
            RunStatus::Stopped {
                t_s,
                cause:
                    StopCause::Controller(ControlError::BarrierReached {
                        error,
                        axis,
                        value,
                        bound,
                    }),
            } => crate::control::layout::barrier_index(error, *axis)
                .map(|i| (i, *t_s, value.abs(), *bound)),
            _ => None,
        };
        (0..14)
            .map(|i| {
                let mut record = BarrierRecord {
                    error: crate::control::layout::error_label(i).0,
                    bound: f.bounds[i],
                    max_usage: f.usage(i),
                    min_margin: f.margin(i),
                    first_crossing_s: crossed(f.first_crossing_s[i]),
                };
                if let Some((_, t_s, abs, bound)) = stop.filter(|s| s.0 == i) {
                    record.max_usage = record.max_usage.max(abs / bound);
                    record.min_margin = record.min_margin.min(bound - abs);
                    record.first_crossing_s.get_or_insert(t_s);
                }
                record
            })
            .collect()
    }

    /// The metrics of the points pushed, for a run that ended with `status`.
    pub fn finish(self, controller: &str, status: &RunStatus, rhs_evaluations: u64) -> RunMetrics {
        let f = &self.fold;
        let barriers = self.barriers(status);
        let (stop_time_s, stop_kind, stop_reason) = match status {
            RunStatus::Completed => (None, None, None),
            RunStatus::Stopped { t_s, cause } => (
                Some(*t_s),
                Some(cause.kind().to_string()),
                Some(cause.to_string()),
            ),
        };
        let mut m = RunMetrics {
            controller: controller.to_string(),
            status: match status {
                RunStatus::Completed => Status::Completed,
                RunStatus::Stopped { .. } => Status::Stopped,
            },
            stop_time_s,
            stop_kind,
            stop_reason,
            simulated_until_s: f.simulated_until_s,
            time_to_tolerance_s: None,
            max_abs_e1_m: core::array::from_fn(|i| f64::max(0.0, f.max_abs_error[i])),
            max_abs_e1_after_settling_m: f.max_abs_e1_after_settling_m,
            rmse_e1_m: [0.0; 3],
            rmse_e1_after_settling_m: [0.0; 3],
            overshoot_m: f.overshoot_m,
            overshoot_after_settling_m: f.overshoot_after_settling_m,
            velocity_overshoot_m_s: f.velocity_overshoot_m_s,
            peak_velocity_error_m_s: f.peak_velocity_error_m_s,
            peak_attitude_rad: f.peak_attitude_rad,
            max_usage: barriers.iter().map(|b| b.max_usage).fold(0.0, f64::max),
            barriers,
            thrust_range_n: f.thrust_range_n,
            peak_tail_thrust_n: f.peak_tail_thrust_n,
            peak_flapping_rad: f.peak_flapping_rad,
            peak_thrust_accel_n_s2: f.peak_thrust_accel_n_s2,
            peak_torque_n_m: f.peak_torque_n_m,
            force_observer_rms_error_m_s2: 0.0,
            moment_observer_rms_error_n_m: 0.0,
            lyapunov_initial_and_max: f.lyapunov_initial_and_max,
            theorem1: None,
            rhs_evaluations,
        };
        let Some(e1_sq) = f.e1_sq.mean() else {
            return m;
        };
        m.rmse_e1_m = e1_sq.map(f64::sqrt);
        match f.after.mean() {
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
        let first_t = f.e1_sq.start_s.unwrap_or(0.0);
        m.time_to_tolerance_s = if f.ever_outside {
            crossed(f.inside_since_s)
        } else {
            Some(first_t)
        };
        if let Some(gains) = &self.theorem1 {
            let kbar = theorem_constants(gains);
            m.theorem1 = Some(TheoremConditions {
                kbar_7_to_12_sup: kbar,
                constant_conditions_hold: kbar.iter().all(|v| *v > 0.0),
                state_condition_min_margin: f.theorem_margin,
                state_condition_fraction: f.theorem_holds.mean().unwrap_or([0.0; 6]),
            });
        }
        m
    }
}

/// A time the fold keeps as NaN until it happens: `None` until then.
fn crossed(t_s: f64) -> Option<f64> {
    (!t_s.is_nan()).then_some(t_s)
}
