//! `summary.json`: success rate and percentiles per controller, from the rows alone (so a
//! merge of shards summarises exactly like one run).

use super::RunRow;
use serde::Serialize;
use std::collections::BTreeMap;

/// Percentiles of one metric over the runs where it is defined.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Percentiles {
    /// Runs with a finite value.
    pub count: usize,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

fn percentiles(mut v: Vec<f64>) -> Option<Percentiles> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((q * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
    Some(Percentiles {
        count: v.len(),
        p5: at(0.05),
        p50: at(0.5),
        p95: at(0.95),
        max: v[v.len() - 1],
    })
}

/// One controller's summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ControllerSummary {
    /// Runs.
    pub runs: usize,
    /// Completed runs.
    pub completed: usize,
    /// Runs refused at t = 0 (infeasible barrier or invalid draw).
    pub infeasible: usize,
    /// Completed with every barrier held, as a fraction of all runs.
    pub success_rate: f64,
    /// Stop causes and their counts.
    pub stops: BTreeMap<String, usize>,
    /// Percentiles by metric.
    pub metrics: BTreeMap<String, Percentiles>,
}

/// The whole summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// Number of runs (each with the controllers asked for).
    pub runs: usize,
    /// Per controller.
    pub controllers: BTreeMap<String, ControllerSummary>,
    /// Runs where the proposed controller succeeded and the baseline did not, and the reverse
    /// (absent unless both controllers ran).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub proposed_only_successes: Option<usize>,
    /// See `proposed_only_successes`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline_only_successes: Option<usize>,
}

/// A metric of a row as a number (NaN when absent).
pub fn summary_value(row: &RunRow, key: &str) -> f64 {
    num(row, key)
}

fn num(row: &RunRow, key: &str) -> f64 {
    row.metrics
        .get(key)
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

/// Worst axis of max |e1| after the settling time, m.
pub fn worst_error_after_settling(row: &RunRow) -> f64 {
    (0..3)
        .map(|i| num(row, &format!("max_abs_e1_after_settling_m_{i}")))
        .fold(f64::NAN, f64::max)
}

const METRICS: [&str; 6] = [
    "max_usage",
    "peak_thrust_accel_n_s2",
    "peak_tail_thrust_n",
    "peak_flapping_rad_0",
    "peak_flapping_rad_1",
    "peak_torque_n_m",
];

/// Summarises rows (any order).
pub fn summarize(rows: &[RunRow]) -> Summary {
    let mut by: BTreeMap<String, Vec<&RunRow>> = BTreeMap::new();
    for r in rows {
        by.entry(r.controller.clone()).or_default().push(r);
    }
    let mut controllers = BTreeMap::new();
    for (name, rs) in &by {
        let mut metrics = BTreeMap::new();
        if let Some(p) = percentiles(rs.iter().map(|r| worst_error_after_settling(r)).collect()) {
            metrics.insert("max_abs_e1_after_settling_worst_axis_m".to_string(), p);
        }
        for m in METRICS {
            if let Some(p) = percentiles(rs.iter().map(|r| num(r, m)).collect()) {
                metrics.insert(m.to_string(), p);
            }
        }
        let mut stops = BTreeMap::new();
        for r in rs.iter().filter(|r| r.status != "completed") {
            let kind = r
                .metrics
                .get("stop_kind")
                .cloned()
                .unwrap_or_else(|| r.status.clone());
            *stops.entry(kind).or_insert(0) += 1;
        }
        controllers.insert(
            name.clone(),
            ControllerSummary {
                runs: rs.len(),
                completed: rs.iter().filter(|r| r.status == "completed").count(),
                infeasible: rs.iter().filter(|r| r.status == "infeasible").count(),
                success_rate: rs.iter().filter(|r| r.success).count() as f64
                    / rs.len().max(1) as f64,
                stops,
                metrics,
            },
        );
    }
    let success = |c: &str| -> BTreeMap<u64, bool> {
        rows.iter()
            .filter(|r| r.controller == c)
            .map(|r| (r.run, r.success))
            .collect()
    };
    let (p, b) = (success("blf"), success("backstepping"));
    let both = !p.is_empty() && !b.is_empty();
    let only = |x: &BTreeMap<u64, bool>, y: &BTreeMap<u64, bool>| {
        both.then(|| {
            x.iter()
                .filter(|(i, s)| **s && !y.get(i).copied().unwrap_or(false))
                .count()
        })
    };
    let (proposed_only_successes, baseline_only_successes) = (only(&p, &b), only(&b, &p));
    let runs: std::collections::BTreeSet<u64> = rows.iter().map(|r| r.run).collect();
    Summary {
        runs: runs.len(),
        controllers,
        proposed_only_successes,
        baseline_only_successes,
    }
}
