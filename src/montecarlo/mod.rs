//! Monte Carlo: many runs of one scenario with sampled parameters, in parallel, with
//! results that do not depend on the thread count, the shard split or the order.
//!
//! A scenario's `[montecarlo]` table lists what varies: each `[[montecarlo.vary]]` names a
//! numeric key of the scenario by its dotted path (`initial.position_m[0]`,
//! `disturbance.force_m_s2.x[0].amplitude`, `controller_model.mass_kg`, …) and a
//! distribution (`uniform`, `normal`, `log-uniform`, or `choice` among values). With
//! `relative = true` the draw multiplies the scenario's value (parameter mismatch: ±10 % is
//! `uniform` on [0.9, 1.1]). Run i draws from a ChaCha8 generator seeded by (seed, i) alone;
//! its turbulence and sensor seeds derive from the same pair, and each source draws from its
//! own stream of its seed ([`crate::streams`]): none is correlated with another.

mod fly;
mod merge;
mod rows;
mod spec;
mod study;
mod summary;
mod tails;
mod template;
mod worst;

pub use fly::{fly_into, fly_to, resume_to, Outcome, StudyConfig};
pub use merge::{merge_to, Merged};
pub use rows::{
    flatten, from_csv, header, metric_columns, row_of_record, sha256_hex, to_csv, to_csv_with,
    RowWriter, RunRow,
};
pub use spec::{run_seed, Distribution, MonteCarloSpec, Variation};
pub use study::{read_study, Study, SummaryFile};
pub use summary::{
    summarize, summary_value, ControllerTally, ExclusiveSuccesses, Summary, SummaryBuilder,
    DISTRIBUTIONS,
};
pub use tails::RefusedTail;
pub use worst::{worst_directory, WorstRuns};

use crate::control::Controller;
use crate::experiment::{batches_of, run_metrics, run_metrics_of, run_metrics_padded};
use crate::output::metrics::{RunMetrics, Status};
use crate::scenario::{check_feasibility, BuiltController, Scenario, ScenarioError};
use crate::sim::lanes::{TimeTable, LANES};
use anyhow::Context;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};

/// Which of the scenario's controllers each run flies.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Controllers {
    /// Every controller the scenario lists (the paper pair without `[[controllers]]`).
    #[default]
    All,
    /// These, by name (flown in the scenario's order).
    Named(Vec<String>),
}

impl Controllers {
    /// The indices in `scenario.controllers` of the controllers flown, in its order; an
    /// unknown name is an error that lists the scenario's.
    pub fn select(&self, scenario: &Scenario) -> anyhow::Result<Vec<usize>> {
        let all = &scenario.controllers;
        match self {
            Controllers::All => Ok((0..all.len()).collect()),
            Controllers::Named(names) => {
                if let Some(unknown) = names
                    .iter()
                    .find(|n| scenario.controller_named(n).is_none())
                {
                    let known: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
                    anyhow::bail!(
                        "controllers: the scenario has no controller `{unknown}` (it has {})",
                        known.join(", ")
                    );
                }
                if names.is_empty() {
                    anyhow::bail!("controllers: name at least one");
                }
                Ok((0..all.len())
                    .filter(|&i| names.contains(&all[i].name))
                    .collect())
            }
        }
    }

    /// The name of the controller whose worst runs are kept and that the summary compares
    /// the others with: the first BLF flown, else the first flown.
    pub fn primary(&self, scenario: &Scenario) -> anyhow::Result<String> {
        let flown = self.select(scenario)?;
        let first = flown
            .iter()
            .find(|&&i| scenario.controllers[i].is_blf())
            .or(flown.first())
            .context("controllers: none flies")?;
        Ok(scenario.controllers[*first].name.clone())
    }
}

/// Which runs a shard does: `index`-th (1-based) of `count` contiguous blocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// All runs.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// The run indices of this shard among `runs`.
    pub fn range(&self, runs: u64) -> std::ops::Range<u64> {
        // In u128: runs × index does not overflow for any u64 values.
        let at = |k: u64| (u128::from(runs) * u128::from(k) / u128::from(self.count.max(1))) as u64;
        at(self.index.saturating_sub(1))..at(self.index)
    }
}

/// One run's draw: its scenario, sampled values and flown controllers, or the rows of a
/// run that cannot start.
enum Draw {
    Feasible {
        run: u64,
        seed: u64,
        scenario: Box<Scenario>,
        sampled: Vec<(String, String)>,
        /// The flown controllers, built for this draw.
        built: Vec<BuiltController>,
    },
    Infeasible(Vec<RunRow>),
}

fn draw(base: &Scenario, spec: &MonteCarloSpec, seed: u64, run: u64, flown: &[usize]) -> Draw {
    let names: Vec<&str> = flown
        .iter()
        .map(|&i| base.controllers[i].name.as_str())
        .collect();
    let s = run_seed(seed, run);
    let (scenario, sampled) = match spec.sample(base, seed, run) {
        Ok(x) => x,
        Err((sampled, e)) => return Draw::Infeasible(infeasible(run, s, sampled, &e, &names)),
    };
    if let Err(e) = check_feasibility(&scenario) {
        return Draw::Infeasible(infeasible(run, s, sampled, &e, &names));
    }
    let mut built = Vec::with_capacity(flown.len());
    for &i in flown {
        match scenario.controllers[i].build(&scenario) {
            Ok(c) => built.push(c),
            Err(message) => {
                let e = ScenarioError {
                    path: format!("controllers[{i}].params"),
                    line: None,
                    message,
                };
                return Draw::Infeasible(infeasible(run, s, sampled, &e, &names));
            }
        }
    }
    Draw::Feasible {
        run,
        seed: s,
        scenario: Box::new(scenario),
        sampled,
        built,
    }
}

/// The rows of the runs `runs` (in order; each run's rows in the scenario's controller
/// order). `flown`: indices into the scenario's controllers ([`Controllers::select`]).
/// The feasible runs fly in batches of one class ([`batches_of`]: a Monte Carlo that draws a
/// configuration, a barrier kind or a force model, say, still fills its batches) on the SIMD
/// lanes, a batch of more than half the lanes with the lanes left over padded
/// ([`run_metrics_padded`]); the rest one by one. Either way the rows are the same. `None`
/// once `halt()` is true before a batch (an interrupt waits for one batch, not a unit).
pub(crate) fn rows_for_unit(
    base: &Scenario,
    spec: &MonteCarloSpec,
    seed: u64,
    runs: &[u64],
    flown: &[usize],
    table: Option<&TimeTable>,
    halt: &dyn Fn() -> bool,
) -> Option<Vec<RunRow>> {
    let draws: Vec<Draw> = runs
        .iter()
        .map(|&run| draw(base, spec, seed, run, flown))
        .collect();
    let feasible: Vec<(&Scenario, &[BuiltController])> = draws
        .iter()
        .filter_map(|d| match d {
            Draw::Feasible {
                scenario, built, ..
            } => Some((scenario.as_ref(), built.as_slice())),
            Draw::Infeasible(_) => None,
        })
        .collect();
    // metrics[controller][feasible index]
    let mut metrics: Vec<Vec<RunMetrics>> = Vec::with_capacity(flown.len());
    for (k, &c) in flown.iter().enumerate() {
        let runs: Vec<(&Scenario, &dyn Controller)> = feasible
            .iter()
            .map(|(s, built)| (*s, built[k].controller() as &dyn Controller))
            .collect();
        let mut out: Vec<(usize, RunMetrics)> = Vec::with_capacity(runs.len());
        for batch in batches_of(&runs) {
            if halt() {
                return None;
            }
            let together: Vec<_> = batch.iter().map(|&i| runs[i]).collect();
            match run_metrics_padded(&together, table) {
                Some(m) => out.extend(batch.into_iter().zip(m)),
                None => out.extend(batch.into_iter().map(|i| {
                    let (s, built) = feasible[i];
                    (i, metrics_of(s, &built[k]))
                })),
            }
        }
        out.sort_by_key(|(i, _)| *i);
        let name = &base.controllers[c].name;
        metrics.push(
            out.into_iter()
                .map(|(_, mut m)| {
                    m.controller = name.clone();
                    m
                })
                .collect(),
        );
    }
    let mut rows = Vec::new();
    let mut next_feasible = 0;
    for d in draws {
        match d {
            Draw::Infeasible(r) => rows.extend(r),
            Draw::Feasible {
                run, seed, sampled, ..
            } => {
                for per_controller in &metrics {
                    rows.push(row_of(
                        run,
                        seed,
                        sampled.clone(),
                        &per_controller[next_feasible],
                    ));
                }
                next_feasible += 1;
            }
        }
    }
    Some(rows)
}

/// The metrics of one run of a built-in controller (a backstepping one with Theorem 1's
/// conditions, [`run_metrics`]).
fn metrics_of(scenario: &Scenario, c: &BuiltController) -> RunMetrics {
    match c.backstepping() {
        Some(b) => run_metrics(scenario, b),
        None => run_metrics_of(scenario, c.controller()),
    }
}

/// The row of one run and controller with metrics `m`.
fn row_of(run: u64, seed: u64, sampled: Vec<(String, String)>, m: &RunMetrics) -> RunRow {
    RunRow {
        run,
        seed,
        controller: m.controller.clone(),
        sampled,
        success: m.status == Status::Completed && m.max_usage < 1.0,
        status: m.status,
        metrics: flatten(m),
    }
}

/// The row of a run that could not start.
fn infeasible_row(
    run: u64,
    seed: u64,
    sampled: Vec<(String, String)>,
    e: &ScenarioError,
    controller: &str,
) -> RunRow {
    RunRow {
        run,
        seed,
        controller: controller.to_string(),
        sampled,
        status: Status::Infeasible,
        success: false,
        metrics: BTreeMap::from([("stop_reason".to_string(), e.to_string())]),
    }
}

fn infeasible(
    run: u64,
    seed: u64,
    sampled: Vec<(String, String)>,
    e: &ScenarioError,
    names: &[&str],
) -> Vec<RunRow> {
    names
        .iter()
        .map(|c| infeasible_row(run, seed, sampled.clone(), e, c))
        .collect()
}

/// Flies the study `cfg` in memory: its shard's runs on its threads (0: all cores), each
/// with its `controllers`, calling `progress` after each run (its `keep` is not used). Rows
/// come back ordered by run index, then controller; a run's rows for one controller are the
/// same whether the others fly too or not.
pub fn run(cfg: &StudyConfig, progress: &(dyn Fn() + Sync)) -> anyhow::Result<Vec<RunRow>> {
    let (base, spec, seed) = (cfg.base, cfg.spec, cfg.seed);
    let flown = cfg.controllers.select(base)?;
    let indices: Vec<u64> = cfg.shard.range(cfg.runs).collect();
    let unit = unit_runs(indices.len() as u64, cfg.threads) as usize;
    let units: Vec<&[u64]> = indices.chunks(unit).collect();
    // The time grid's trigonometry, computed once for every batch (when several share it).
    let table = (units.len() > 1)
        .then(|| {
            let bank = crate::disturbance::SinusoidBank::new(&base.disturbance.sinusoids);
            TimeTable::new(&base.simulation, &base.reference, bank.frequencies())
        })
        .flatten();
    let rows = in_parallel(&units, cfg.threads, |runs| {
        let rows = rows_for_unit(base, spec, seed, runs, &flown, table.as_ref(), &|| false);
        for _ in runs.iter() {
            progress();
        }
        rows.unwrap_or_default()
    })?;
    Ok(rows.into_iter().flatten().collect())
}

/// The worker threads a study asks for as `threads` fly it: 0 is every core, and at most
/// `scenario::limits::MAX_THREADS`.
pub fn threads_for(threads: usize) -> usize {
    match threads {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        t => t,
    }
    .min(crate::scenario::limits::MAX_THREADS)
}

/// How many runs a worker draws and flies at a time ([`rows_for_unit`]): four batches'
/// worth, which [`batches_of`] regroups by class, when the study gives every one of its
/// `threads` (0: all cores) four such units or more; else one batch's.
pub(crate) fn unit_runs(runs: u64, threads: usize) -> u64 {
    let four_batches = 4 * LANES as u64;
    if runs >= 4 * four_batches * threads_for(threads) as u64 {
        four_batches
    } else {
        LANES as u64
    }
}

/// `work(item)` for every item on `threads` threads (0: all cores); results in order.
fn in_parallel<I: Sync, T: Send>(
    items: &[I],
    threads: usize,
    work: impl Fn(&I) -> T + Sync,
) -> anyhow::Result<Vec<T>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    Ok(pool.install(|| items.par_iter().map(&work).collect()))
}

/// [`run`] for a controller of your own: `make_controller` builds it from each run's sampled
/// scenario (so it can read the sampled `controller.model`, say), and each run's row holds
/// every metric of `helictl run` ([`crate::experiment::run_metrics_of`]). The draws are those
/// of [`run`]: the same runs, seeds and sampled values, comparable row by row with the
/// built-in controllers'. The barrier feasibility check at t = 0 is the BLF's and is not
/// made; success is still "completed with every usage below 1". `cfg`'s `controllers` and
/// `keep` are not used.
pub fn run_with(
    cfg: &StudyConfig,
    make_controller: &(dyn Fn(&Scenario) -> Box<dyn Controller> + Sync),
    progress: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<RunRow>> {
    run_with_until(cfg, make_controller, progress, &AtomicBool::new(false))
}

/// [`run_with`] of the study `cfg` (its `controllers` and `keep` are not used: the
/// controller is `make_controller`'s) that starts no run once `stop` is true: the rows are
/// then those of the runs started before, in order.
pub fn run_with_until(
    cfg: &StudyConfig,
    make_controller: &(dyn Fn(&Scenario) -> Box<dyn Controller> + Sync),
    progress: &(dyn Fn() + Sync),
    stop: &AtomicBool,
) -> anyhow::Result<Vec<RunRow>> {
    let (base, spec, seed) = (cfg.base, cfg.spec, cfg.seed);
    let indices: Vec<u64> = cfg.shard.range(cfg.runs).collect();
    let rows = in_parallel(&indices, cfg.threads, |&run| {
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let s = run_seed(seed, run);
        let row = match spec.sample(base, seed, run) {
            Ok((scenario, sampled)) => {
                let m = run_metrics_of(&scenario, make_controller(&scenario).as_ref());
                row_of(run, s, sampled, &m)
            }
            Err((sampled, e)) => {
                let name = make_controller(base).name().to_string();
                infeasible_row(run, s, sampled, &e, &name)
            }
        };
        progress();
        Some(row)
    })?;
    Ok(rows.into_iter().flatten().collect())
}

/// Writes rows flown by the library ([`run`], [`run_with`]) as `runs.csv`, `summary.json`
/// (the statistics alone: such an output records no study, so it cannot be merged or
/// resumed) and the distribution figures into `dir`, as one transaction. Returns the
/// summary.
pub fn write_rows(dir: &std::path::Path, rows: &[RunRow]) -> anyhow::Result<Summary> {
    let tx = crate::output::transaction::OutputDir::begin(dir)?;
    let summary = tx.within(|dir| {
        crate::files::write_new(&dir.join("runs.csv"), &to_csv(rows)?)?;
        let mut sorted: Vec<&RunRow> = rows.iter().collect();
        sorted.sort_by_key(|r| r.run);
        let mut builder = SummaryBuilder::default();
        for r in sorted {
            builder.push(r);
        }
        let summary = builder.finish();
        crate::files::write_new(
            &dir.join("summary.json"),
            &serde_json::to_vec_pretty(&summary)?,
        )?;
        crate::plot::montecarlo_figures(&builder.values(), &dir.join("figures"))?;
        Ok(summary)
    })?;
    tx.commit()?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit stops before its next batch once halted (its rows are dropped whole), and
    /// gives every row otherwise.
    #[test]
    fn a_halted_unit_stops_before_its_next_batch() {
        let text = include_str!("../../scenarios/montecarlo-paper.toml");
        let base = Scenario::from_toml_with(
            text,
            &[crate::scenario::Override::parse("simulation.horizon_s=0.05").unwrap()],
        )
        .unwrap();
        let spec = MonteCarloSpec::from_toml(text).unwrap();
        let flown = [0, 1];
        let runs: Vec<u64> = (0..9).collect();
        let unit =
            |halt: &dyn Fn() -> bool| rows_for_unit(&base, &spec, 3, &runs, &flown, None, halt);
        let rows = unit(&|| false).expect("not halted");
        assert_eq!(rows.len(), runs.len() * flown.len());
        assert!(unit(&|| true).is_none());
        // Halted after the first batch: the batches asked before the halt, then none.
        let asked = std::sync::atomic::AtomicUsize::new(0);
        let halted = unit(&|| asked.fetch_add(1, Ordering::Relaxed) >= 1);
        assert!(halted.is_none());
        assert_eq!(asked.load(Ordering::Relaxed), 2);
    }
}
