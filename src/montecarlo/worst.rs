//! The worst runs of a study, ranked as rows arrive (at most `k` kept), and their full
//! outputs (`worst/run-<i>/`: time series, metrics, figures, report).

use super::fly::StudyConfig;
use super::{summary_value, RunRow};
use crate::output::metrics::Status;
use anyhow::Result;
use std::path::{Path, PathBuf};

/// The `k` worst runs of the primary controller so far: stopped first, then by barrier
/// usage (largest first), then by run index.
#[derive(Debug, Clone)]
pub struct WorstRuns {
    k: usize,
    primary: String,
    best: Vec<(bool, f64, u64)>,
}

impl WorstRuns {
    /// Ranks the runs of the controller named `primary` ([`super::Controllers::primary`]).
    pub fn new(k: usize, primary: String) -> Self {
        Self {
            k,
            primary,
            best: Vec::with_capacity(k.min(1024) + 1),
        }
    }

    /// Takes in one row.
    pub fn push(&mut self, r: &RunRow) {
        if self.k == 0 || r.controller != self.primary || r.status == Status::Infeasible {
            return;
        }
        let c = (
            r.status == Status::Stopped,
            summary_value(r, "max_usage"),
            r.run,
        );
        let at = self
            .best
            .partition_point(|b| order(b, &c) == std::cmp::Ordering::Less);
        if at < self.k {
            self.best.insert(at, c);
            self.best.truncate(self.k);
        }
    }

    /// The kept runs, worst first.
    pub fn runs(&self) -> Vec<u64> {
        self.best.iter().map(|c| c.2).collect()
    }

    /// Reruns the kept runs with full outputs into `dir/worst/run-<i>/`.
    pub fn keep_into(&self, dir: &Path, cfg: &StudyConfig) -> Result<Vec<u64>> {
        let mut kept = Vec::new();
        for run in self.runs() {
            let Ok((scenario, _)) = cfg.spec.sample(cfg.base, cfg.seed, run) else {
                continue;
            };
            let sub = dir.join(worst_directory(run));
            crate::experiment::run_comparison_into(&scenario, &sub)?;
            crate::plot::plot_into(&sub)?;
            kept.push(run);
        }
        Ok(kept)
    }
}

/// Where run `run` is kept, relative to the study's directory.
pub fn worst_directory(run: u64) -> PathBuf {
    Path::new("worst").join(format!("run-{run}"))
}

fn order(a: &(bool, f64, u64), b: &(bool, f64, u64)) -> std::cmp::Ordering {
    b.0.cmp(&a.0).then(b.1.total_cmp(&a.1)).then(a.2.cmp(&b.2))
}
