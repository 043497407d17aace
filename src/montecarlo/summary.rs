//! `summary.json`: success rate and percentiles per controller, from the rows alone (so a
//! merge of shards summarises exactly like one run).

use super::RunRow;
use crate::output::metrics::Status;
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
    /// The first controller of the rows (the scenario's first flown) against each other:
    /// runs where one succeeded and the other did not (empty when one controller flies).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub exclusive_successes: Vec<ExclusiveSuccesses>,
}

/// Runs where exactly one of two controllers succeeded.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ExclusiveSuccesses {
    /// The first controller.
    pub of: String,
    /// The other.
    pub against: String,
    /// Runs where `of` succeeded and `against` did not.
    pub only_of: usize,
    /// Runs where `against` succeeded and `of` did not.
    pub only_against: usize,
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

pub use crate::output::metrics::DISTRIBUTIONS;

/// One controller's counts and the values of its [`DISTRIBUTIONS`], run by run.
#[derive(Debug, Clone, Default)]
pub struct ControllerTally {
    runs: usize,
    completed: usize,
    infeasible: usize,
    successes: usize,
    stops: BTreeMap<String, usize>,
    /// Per entry of [`DISTRIBUTIONS`], one value per run (NaN where undefined).
    pub values: [Vec<f64>; DISTRIBUTIONS.len()],
}

/// The summary built row by row, keeping only what its statistics and figures need (seven
/// numbers per run and controller). Rows must come grouped by run (as a Monte Carlo writes
/// them); [`summarize`] sorts first.
#[derive(Debug, Clone, Default)]
pub struct SummaryBuilder {
    /// Per controller, in the order first seen.
    pub controllers: Vec<(String, ControllerTally)>,
    runs: usize,
    /// The current run and each controller's success in it (by index in `controllers`).
    current: Option<(u64, Vec<Option<bool>>)>,
    /// Per controller after the first: runs only the first, and only it, succeeded in.
    exclusive: Vec<(usize, usize)>,
}

impl SummaryBuilder {
    /// Each controller's name and values of the [`DISTRIBUTIONS`], in the order first seen
    /// (what the distribution figures draw).
    pub fn values(&self) -> Vec<(&str, &[Vec<f64>; DISTRIBUTIONS.len()])> {
        self.controllers
            .iter()
            .map(|(name, t)| (name.as_str(), &t.values))
            .collect()
    }

    /// Takes in one row.
    pub fn push(&mut self, r: &RunRow) {
        if self.current.as_ref().is_none_or(|(run, _)| *run != r.run) {
            self.settle();
            self.current = Some((r.run, Vec::new()));
            self.runs += 1;
        }
        let i = match self
            .controllers
            .iter()
            .position(|(n, _)| *n == r.controller)
        {
            Some(i) => i,
            None => {
                self.controllers
                    .push((r.controller.clone(), ControllerTally::default()));
                self.controllers.len() - 1
            }
        };
        if let Some((_, successes)) = self.current.as_mut() {
            if successes.len() <= i {
                successes.resize(i + 1, None);
            }
            successes[i] = Some(r.success);
        }
        let t = &mut self.controllers[i].1;
        t.runs += 1;
        t.completed += usize::from(r.status == Status::Completed);
        t.infeasible += usize::from(r.status == Status::Infeasible);
        t.successes += usize::from(r.success);
        if r.status != Status::Completed {
            let kind = r
                .metrics
                .get("stop_kind")
                .cloned()
                .unwrap_or_else(|| r.status.to_string());
            *t.stops.entry(kind).or_insert(0) += 1;
        }
        for (values, d) in t.values.iter_mut().zip(&DISTRIBUTIONS) {
            values.push(d.value(|column| num(r, column)));
        }
    }

    fn settle(&mut self) {
        let Some((_, successes)) = self.current.take() else {
            return;
        };
        let first = successes.first().copied().flatten();
        for (j, other) in successes.iter().enumerate().skip(1) {
            if self.exclusive.len() < j {
                self.exclusive.resize(j, (0, 0));
            }
            let tally = &mut self.exclusive[j - 1];
            tally.0 += usize::from(first == Some(true) && *other != Some(true));
            tally.1 += usize::from(*other == Some(true) && first != Some(true));
        }
    }

    /// The summary of the rows taken in.
    pub fn finish(&self) -> Summary {
        let mut this = self.clone();
        this.settle();
        let mut controllers = BTreeMap::new();
        for (name, t) in &this.controllers {
            let mut metrics = BTreeMap::new();
            for (d, v) in DISTRIBUTIONS.iter().zip(&t.values) {
                if let Some(p) = percentiles(v.clone()) {
                    metrics.insert(d.key(), p);
                }
            }
            controllers.insert(
                name.clone(),
                ControllerSummary {
                    runs: t.runs,
                    completed: t.completed,
                    infeasible: t.infeasible,
                    success_rate: t.successes as f64 / t.runs.max(1) as f64,
                    stops: t.stops.clone(),
                    metrics,
                },
            );
        }
        let exclusive_successes = this
            .exclusive
            .iter()
            .enumerate()
            .filter_map(|(j, &(only_of, only_against))| {
                Some(ExclusiveSuccesses {
                    of: this.controllers.first()?.0.clone(),
                    against: this.controllers.get(j + 1)?.0.clone(),
                    only_of,
                    only_against,
                })
            })
            .collect();
        Summary {
            runs: this.runs,
            controllers,
            exclusive_successes,
        }
    }
}

/// Summarises rows (any order).
pub fn summarize(rows: &[RunRow]) -> Summary {
    let mut sorted: Vec<&RunRow> = rows.iter().collect();
    sorted.sort_by_key(|r| r.run);
    let mut b = SummaryBuilder::default();
    for r in sorted {
        b.push(r);
    }
    b.finish()
}
