//! The per-run values a Monte Carlo summarises (`summary.json`) and draws: metrics of
//! [`METRICS`], or one value of one.

use super::{Metric, AXES, METRICS};

/// The metric whose key is `key` (a compile-time error when there is none).
const fn metric(key: &str) -> Metric {
    let mut i = 0;
    while i < METRICS.len() {
        if same(METRICS[i].key.as_bytes(), key.as_bytes()) {
            return METRICS[i];
        }
        i += 1;
    }
    panic!("no metric of that key in METRICS")
}

const fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Which value of a metric a [`Distribution`] takes from each run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Of {
    /// The metric's one value.
    Whole,
    /// One component (its `runs.csv` column `<key>_<i>`).
    Component(usize),
    /// The largest of a per-axis metric's three.
    WorstAxis,
}

/// A per-run value whose distribution over a Monte Carlo's runs `summary.json` gives and
/// the study's figures draw: a metric of [`METRICS`], or one value of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distribution {
    /// The metric.
    pub metric: Metric,
    /// Which of its values.
    pub of: Of,
}

impl Distribution {
    /// Its key in `summary.json`: the metric's, a component's `runs.csv` column, or for the
    /// worst axis the metric's key with `_worst_axis` before its unit
    /// (`max_abs_e1_after_settling_worst_axis_m`).
    pub fn key(&self) -> String {
        let key = self.metric.key;
        match self.of {
            Of::Whole => key.to_string(),
            Of::Component(i) => format!("{key}_{i}"),
            Of::WorstAxis => {
                let unit = self.metric.unit;
                let stem = key.strip_suffix(&format!("_{unit}")).unwrap_or(key);
                format!("{stem}_worst_axis_{unit}")
            }
        }
    }

    /// The axis heading: the metric's heading of this value.
    pub fn heading(&self) -> String {
        match self.of {
            Of::Whole => self.metric.heading(None),
            Of::Component(i) => self
                .metric
                .heading(self.metric.components().get(i).copied()),
            Of::WorstAxis => self.metric.heading(Some("(worst axis)")),
        }
    }

    /// Its value in a run whose `runs.csv` columns `column` reads (NaN where absent).
    pub fn value(&self, column: impl Fn(&str) -> f64) -> f64 {
        match self.of {
            Of::Whole => column(self.metric.key),
            Of::Component(i) => column(&format!("{}_{i}", self.metric.key)),
            Of::WorstAxis => (0..AXES.len())
                .map(|i| column(&format!("{}_{i}", self.metric.key)))
                .fold(f64::NAN, f64::max),
        }
    }
}

const fn d(key: &str, of: Of) -> Distribution {
    Distribution {
        metric: metric(key),
        of,
    }
}

/// The values whose distributions a Monte Carlo summarises and draws ([`distribution`]
/// names the indices).
pub const DISTRIBUTIONS: [Distribution; 7] = [
    d("max_abs_e1_after_settling_m", Of::WorstAxis),
    d("max_usage", Of::Whole),
    d("peak_thrust_accel_n_s2", Of::Whole),
    d("peak_tail_thrust_n", Of::Whole),
    d("peak_flapping_rad", Of::Component(0)),
    d("peak_flapping_rad", Of::Component(1)),
    d("peak_torque_n_m", Of::Whole),
];

/// Indices into [`DISTRIBUTIONS`].
pub mod distribution {
    /// Worst axis of max |e1| after the settling time, m.
    pub const WORST_ERROR_AFTER_SETTLING: usize = 0;
    /// Largest barrier usage |e|/kb.
    pub const MAX_USAGE: usize = 1;
    /// Peak |T_M2|, N/s².
    pub const PEAK_THRUST_ACCEL: usize = 2;
    /// Peak |T_T|, N.
    pub const PEAK_TAIL_THRUST: usize = 3;
    /// Peak |a|, rad.
    pub const PEAK_FLAP_A: usize = 4;
    /// Peak |b|, rad.
    pub const PEAK_FLAP_B: usize = 5;
}
