//! Metrics of one run and the verdicts on the paper's claims.

use crate::control::{BacksteppingGains, BarrierBounds, BarrierKind, ControlError};
use crate::math::Vec3;
use crate::scenario::MetricsSettings;
use crate::sim::{LogSample, RunResult, RunStatus, StopCause};
use serde::Serialize;

/// One constrained error component's barrier record.
#[derive(Debug, Clone, Serialize)]
pub struct BarrierRecord {
    /// e.g. `e2[x]`.
    pub error: String,
    /// kb.
    pub bound: f64,
    /// max |e|/kb over the run.
    pub max_usage: f64,
    /// min (kb − |e|) over the run (negative: crossed).
    pub min_margin: f64,
    /// First time |e| ≥ kb, s.
    pub first_crossing_s: Option<f64>,
}

/// Theorem 1's conditions along the run.
#[derive(Debug, Clone, Serialize)]
pub struct TheoremConditions {
    /// sup over the free ε8..ε13 of k̄7..k̄12: 2/λ1 − 1/ε1, 2/λ2 − 1/ε2, 2/λ3 − 1/ε4,
    /// 2/λ4 − 2/ε6, 2 l1 − 1/ε3, 2 l2 − 1/ε5 − 1/ε7 (each must be > 0).
    pub kbar_7_to_12_sup: [f64; 6],
    /// All six > 0.
    pub constant_conditions_hold: bool,
    /// Per step j = 1..6: min over the run of k_j − max_i 1/(kb_ji² − e_ji²) (≥ 0 holds).
    pub state_condition_min_margin: [f64; 6],
    /// Per step: fraction of samples where k_j ≥ 1/(kb_ji² − e_ji²) for every i.
    pub state_condition_fraction: [f64; 6],
}

/// Everything measured on one run.
#[derive(Debug, Clone, Serialize)]
pub struct RunMetrics {
    /// Controller name.
    pub controller: String,
    /// `completed` or `stopped`.
    pub status: String,
    /// Stop time, s.
    pub stop_time_s: Option<f64>,
    /// Stop cause kind (`barrier`, `singular_attitude`, …).
    pub stop_kind: Option<String>,
    /// Stop cause, in words.
    pub stop_reason: Option<String>,
    /// Last logged time, s.
    pub simulated_until_s: f64,
    /// Earliest time after which ‖e1‖∞ < tolerance for the rest of the run, s.
    pub time_to_tolerance_s: Option<f64>,
    /// max |e1| per axis over the run, m.
    pub max_abs_e1_m: [f64; 3],
    /// max |e1| per axis after the settling time, m.
    pub max_abs_e1_after_settling_m: [f64; 3],
    /// RMS of e1 per axis over the run, m.
    pub rmse_e1_m: [f64; 3],
    /// RMS of e1 per axis after the settling time, m.
    pub rmse_e1_after_settling_m: [f64; 3],
    /// Transient position overshoot per axis, as the paper's Fig. 8 reads it: the largest
    /// excursion past the reference opposite to the initial error, max of −sign(e1(0))·e1(t)
    /// over t ≤ the settling time, m.
    pub overshoot_m: [f64; 3],
    /// The same after the settling time (the ripple about the reference), m.
    pub overshoot_after_settling_m: [f64; 3],
    /// Velocity overshoot per axis: max of −sign(x2(0))·x2(t) beyond zero, m/s.
    pub velocity_overshoot_m_s: [f64; 3],
    /// max |x2| per axis, m/s.
    pub peak_velocity_error_m_s: [f64; 3],
    /// max |φ|, |θ|, and max |ψ − ψ_d|, rad.
    pub peak_attitude_rad: [f64; 3],
    /// Barrier record of every constrained error (e1x … e4z, e5, e6).
    pub barriers: Vec<BarrierRecord>,
    /// Largest |e|/kb of all.
    pub max_usage: f64,
    /// min and max T_M, N.
    pub thrust_range_n: [f64; 2],
    /// max |T_T|, N.
    pub peak_tail_thrust_n: f64,
    /// max |a|, |b|, rad.
    pub peak_flapping_rad: [f64; 2],
    /// max |T_M2|, N/s².
    pub peak_thrust_accel_n_s2: f64,
    /// max ‖τ‖∞, N·m.
    pub peak_torque_n_m: f64,
    /// RMS of ‖d1 − d̂1‖ after the settling time, m/s².
    pub force_observer_rms_error_m_s2: f64,
    /// RMS of ‖d2 − d̂2‖ after the settling time, N·m.
    pub moment_observer_rms_error_n_m: f64,
    /// V(0) and max V of Eq. (37).
    pub lyapunov_initial_and_max: [f64; 2],
    /// Theorem 1 (BLF runs only).
    pub theorem1: Option<TheoremConditions>,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
}

fn max_into(acc: &mut [f64], values: impl IntoIterator<Item = f64>) {
    for (a, v) in acc.iter_mut().zip(values) {
        *a = a.max(v);
    }
}

/// Theorem 1's state-dependent conditions: the smallest k_j with k_j ≥ 1/(kb_ji² − e_ji²)
/// for every component i of step j, given the 14 `bounds` and `errors` (infinite at or
/// beyond a barrier).
pub fn theorem1_need(bounds: &[f64; 14], errors: &[f64; 14]) -> [f64; 6] {
    core::array::from_fn(|j| {
        let idx: &[usize] = match j {
            0..=3 => &[3 * j, 3 * j + 1, 3 * j + 2][..],
            4 => &[12][..],
            _ => &[13][..],
        };
        idx.iter()
            .map(|&i| {
                let gap = bounds[i] * bounds[i] - errors[i] * errors[i];
                if gap > 0.0 {
                    1.0 / gap
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0, f64::max)
    })
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Theorem 1's constant conditions as functions of the gains alone.
pub fn theorem_constants(g: &BacksteppingGains) -> [f64; 6] {
    let (l, e) = (&g.lambda_s, &g.epsilon);
    [
        2.0 / l[0] - 1.0 / e[0],
        2.0 / l[1] - 1.0 / e[1],
        2.0 / l[2] - 1.0 / e[3],
        2.0 / l[3] - 2.0 / e[5],
        2.0 * g.l1_per_s - 1.0 / e[2],
        2.0 * g.l2_per_s - 1.0 / e[4] - 1.0 / e[6],
    ]
}

/// Computes the metrics of `run`.
pub fn compute(
    run: &RunResult,
    gains: &BacksteppingGains,
    barrier: BarrierKind,
    settings: &MetricsSettings,
) -> RunMetrics {
    let mut acc = MetricsAccumulator::new(gains, barrier, settings);
    for s in &run.samples {
        acc.push(s);
    }
    acc.finish(&run.controller, &run.status, run.rhs_evaluations)
}

/// The metrics of a run, one sample at a time: a run need not keep its history.
pub struct MetricsAccumulator {
    /// The gains whose Theorem 1 conditions are checked (the BLF controller's), if any.
    theorem1: Option<BacksteppingGains>,
    settings: MetricsSettings,
    bounds: [f64; 14],
    m: RunMetrics,
    n: usize,
    first_t: Option<f64>,
    e1_sign0: Vec3,
    x2_sign0: Vec3,
    max_usage: [f64; 14],
    min_margin: [f64; 14],
    first_crossing: [Option<f64>; 14],
    sum_sq: [f64; 3],
    sum_sq_after: [f64; 3],
    n_after: usize,
    d1_sq: f64,
    d2_sq: f64,
    last_outside: Option<f64>,
    inside_since: Option<f64>,
    theorem_margin: [f64; 6],
    theorem_count: [usize; 6],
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
                status: String::new(),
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
            n: 0,
            first_t: None,
            e1_sign0: Vec3::zeros(),
            x2_sign0: Vec3::zeros(),
            max_usage: [0.0; 14],
            min_margin: [f64::INFINITY; 14],
            first_crossing: [None; 14],
            sum_sq: [0.0; 3],
            sum_sq_after: [0.0; 3],
            n_after: 0,
            d1_sq: 0.0,
            d2_sq: 0.0,
            last_outside: None,
            inside_since: None,
            theorem_margin: [f64::INFINITY; 6],
            theorem_count: [0; 6],
        }
    }

    /// Adds one logged sample (in time order).
    pub fn push(&mut self, s: &LogSample) {
        let (m, bounds, settings) = (&mut self.m, &self.bounds, &self.settings);
        let e = &s.evaluated;
        let tel = &e.evaluation.telemetry;
        let e1 = tel.errors.e1;
        if self.first_t.is_none() {
            self.first_t = Some(s.t_s);
            self.e1_sign0 = e1.map(sign);
            self.x2_sign0 = tel.outputs.x2.map(sign);
            m.lyapunov_initial_and_max[0] = s.lyapunov;
        }
        self.n += 1;
        m.simulated_until_s = s.t_s;
        max_into(&mut m.max_abs_e1_m, e1.iter().map(|v| v.abs()));
        if e1.amax() >= settings.tolerance_m {
            self.last_outside = Some(s.t_s);
            self.inside_since = None;
        } else if self.inside_since.is_none() {
            self.inside_since = Some(s.t_s);
        }
        let overshoot = if s.t_s <= settings.settling_time_s {
            &mut m.overshoot_m
        } else {
            &mut m.overshoot_after_settling_m
        };
        for i in 0..3 {
            self.sum_sq[i] += e1[i] * e1[i];
            overshoot[i] = overshoot[i].max(-self.e1_sign0[i] * e1[i]);
            m.velocity_overshoot_m_s[i] =
                m.velocity_overshoot_m_s[i].max(-self.x2_sign0[i] * tel.outputs.x2[i]);
        }
        if s.t_s >= settings.settling_time_s {
            self.n_after += 1;
            max_into(
                &mut m.max_abs_e1_after_settling_m,
                e1.iter().map(|v| v.abs()),
            );
            for i in 0..3 {
                self.sum_sq_after[i] += e1[i] * e1[i];
            }
            self.d1_sq += (e.d1_m_s2 - tel.force_estimate_m_s2).norm_squared();
            self.d2_sq += (e.d2_n_m - tel.moment_estimate_n_m).norm_squared();
        }
        max_into(
            &mut m.peak_velocity_error_m_s,
            tel.outputs.x2.iter().map(|v| v.abs()),
        );
        max_into(
            &mut m.peak_attitude_rad,
            [s.state[6].abs(), s.state[7].abs(), tel.outputs.x5.abs()],
        );
        let errors = tel.errors.to_array();
        let usage = tel.usage.to_array();
        for i in 0..14 {
            self.max_usage[i] = self.max_usage[i].max(usage[i]);
            self.min_margin[i] = self.min_margin[i].min(bounds[i] - errors[i].abs());
            if usage[i] >= 1.0 && self.first_crossing[i].is_none() {
                self.first_crossing[i] = Some(s.t_s);
            }
        }
        // Theorem 1: k_j ≥ 1/(kb_ji² − e_ji²) for every i of step j.
        if let Some(gains) = &self.theorem1 {
            let need = theorem1_need(bounds, &errors);
            for (j, need) in need.iter().enumerate() {
                let margin = gains.k[j] - need;
                self.theorem_margin[j] = self.theorem_margin[j].min(margin);
                if margin >= 0.0 {
                    self.theorem_count[j] += 1;
                }
            }
        }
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
        m.lyapunov_initial_and_max[1] = m.lyapunov_initial_and_max[1].max(s.lyapunov);
    }

    /// The metrics of the samples pushed, for a run that ended with `status`.
    pub fn finish(
        mut self,
        controller: &str,
        status: &RunStatus,
        rhs_evaluations: u64,
    ) -> RunMetrics {
        let mut m = self.m;
        m.controller = controller.to_string();
        m.rhs_evaluations = rhs_evaluations;
        m.status = match status {
            RunStatus::Completed => "completed".into(),
            RunStatus::Stopped { .. } => "stopped".into(),
        };
        if let RunStatus::Stopped { t_s, cause } = status {
            m.stop_time_s = Some(*t_s);
            m.stop_kind = Some(cause.kind().to_string());
            m.stop_reason = Some(cause.to_string());
            // A run stopped at a barrier reports the error it stopped at (usage ≥ 1).
            if let StopCause::Controller(ControlError::BarrierReached {
                error,
                axis,
                value,
                bound,
            }) = cause
            {
                if let Some(i) = crate::scenario::barrier_index(error, *axis) {
                    self.max_usage[i] = self.max_usage[i].max(value.abs() / bound);
                    self.min_margin[i] = self.min_margin[i].min(bound - value.abs());
                    self.first_crossing[i].get_or_insert(*t_s);
                }
            }
        }
        m.barriers = (0..14)
            .map(|i| BarrierRecord {
                error: crate::scenario::error_label(i).0,
                bound: self.bounds[i],
                max_usage: self.max_usage[i],
                min_margin: self.min_margin[i],
                first_crossing_s: self.first_crossing[i],
            })
            .collect();
        m.max_usage = self.max_usage.iter().copied().fold(0.0, f64::max);
        let Some(first_t) = self.first_t else {
            return m;
        };
        let n = self.n as f64;
        let n_after = self.n_after;
        for i in 0..3 {
            m.rmse_e1_m[i] = (self.sum_sq[i] / n).sqrt();
            if n_after > 0 {
                m.rmse_e1_after_settling_m[i] = (self.sum_sq_after[i] / n_after as f64).sqrt();
            }
        }
        if n_after == 0 {
            // No sample after the settling time: "after settling" metrics are undefined.
            m.max_abs_e1_after_settling_m = [f64::NAN; 3];
            m.rmse_e1_after_settling_m = [f64::NAN; 3];
            m.force_observer_rms_error_m_s2 = f64::NAN;
            m.moment_observer_rms_error_n_m = f64::NAN;
        } else {
            m.force_observer_rms_error_m_s2 = (self.d1_sq / n_after as f64).sqrt();
            m.moment_observer_rms_error_n_m = (self.d2_sq / n_after as f64).sqrt();
        }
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
                state_condition_fraction: self.theorem_count.map(|c| c as f64 / n),
            });
        }
        m
    }
}

pub use super::verdicts::{verdicts, Judgement, Verdict};
