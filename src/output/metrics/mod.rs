//! Metrics of one run and the verdicts on the paper's claims.

use crate::control::{BacksteppingGains, BarrierKind};
use crate::sim::RunResult;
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
    /// First time |e| ≥ kb, s (interpolated between the points either side; a run stopped
    /// at this barrier without a point beyond it: the stop time).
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
    /// Per step: fraction of the run's time where k_j ≥ 1/(kb_ji² − e_ji²) for every i
    /// (trapezoidal over every point).
    pub state_condition_fraction: [f64; 6],
}

/// Everything measured on one run.
#[derive(Debug, Clone, Serialize)]
pub struct RunMetrics {
    /// Controller name.
    pub controller: String,
    /// `completed` or `stopped`.
    pub status: Status,
    /// Stop time, s.
    pub stop_time_s: Option<f64>,
    /// Stop cause kind (`barrier`, `singular_attitude`, …).
    pub stop_kind: Option<String>,
    /// Stop cause, in words.
    pub stop_reason: Option<String>,
    /// Last logged time, s.
    pub simulated_until_s: f64,
    /// Earliest time after which ‖e1‖∞ < tolerance for the rest of the run, s (the last
    /// crossing into the tolerance, interpolated between the points either side).
    pub time_to_tolerance_s: Option<f64>,
    /// max |e1| per axis over the run, m.
    pub max_abs_e1_m: [f64; 3],
    /// max |e1| per axis after the settling time, m.
    pub max_abs_e1_after_settling_m: [f64; 3],
    /// RMS of e1 per axis over the run (time mean, trapezoidal), m.
    pub rmse_e1_m: [f64; 3],
    /// RMS of e1 per axis after the settling time, m.
    pub rmse_e1_after_settling_m: [f64; 3],
    /// Transient position overshoot per axis, as the paper's Fig. 8 reads it: the largest
    /// excursion past the reference opposite to the initial error, max of −sign(e1(0))·e1(t)
    /// over t ≤ the settling time (with |e1(0)| ≤ 1e-9 m there is no side: max |e1(t)|), m.
    pub overshoot_m: [f64; 3],
    /// The same after the settling time (the ripple about the reference), m.
    pub overshoot_after_settling_m: [f64; 3],
    /// Velocity overshoot per axis: max of −sign(x2(0))·x2(t) beyond zero (with
    /// |x2(0)| ≤ 1e-9 m/s, max |x2(t)|), m/s.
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

/// Computes the metrics of `run` from the rows it kept (the log grid): a run streamed
/// through a [`MetricsAccumulator`] is measured at every point the integrator accepted.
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

pub use super::verdicts::{verdicts, Judgement, Verdict};

/// How a run of one controller ended, as metrics.json and runs.csv write it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Reached the horizon.
    #[default]
    Completed,
    /// Stopped early (the stop's time, kind and reason say why).
    Stopped,
    /// Never started: its draw or its barriers at t = 0 were refused (Monte Carlo).
    Infeasible,
}

impl Status {
    /// The word files hold: `completed`, `stopped`, `infeasible`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Stopped => "stopped",
            Status::Infeasible => "infeasible",
        }
    }

    /// From [`Self::as_str`]'s word.
    pub fn parse(word: &str) -> Option<Self> {
        [Status::Completed, Status::Stopped, Status::Infeasible]
            .into_iter()
            .find(|s| s.as_str() == word)
    }
}

impl core::fmt::Display for Status {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<&str> for Status {
    fn eq(&self, word: &&str) -> bool {
        self.as_str() == *word
    }
}
pub use accumulator::MetricsAccumulator;
pub use fold::{theorem1_need, Fold};
pub use lanes::LaneAccumulator;
pub use point::MetricPoint;

/// A length in m as centimetres for a message: rounded to 12 significant digits, so a
/// tolerance of 0.003 m is quoted as 0.3 cm, not the product's 0.30000000000000004.
pub fn quoted_cm(length_m: f64) -> f64 {
    let cm = length_m * 100.0;
    format!("{cm:.11e}").parse().unwrap_or(cm)
}

/// Settings of the run metrics.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MetricsSettings {
    /// Time after which the run is "after the transient", s.
    pub settling_time_s: f64,
    /// Position tolerance of the accuracy claim, m.
    pub tolerance_m: f64,
}

pub use descriptors::{distribution, Distribution, DISTRIBUTIONS};

mod accumulator;
pub mod descriptors;
mod fold;
mod lanes;
mod point;
