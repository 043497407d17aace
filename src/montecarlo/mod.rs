//! Monte Carlo: many runs of one scenario with sampled parameters, in parallel, with
//! results that do not depend on the thread count, the shard split or the order.
//!
//! A scenario's `[montecarlo]` table lists what varies: each `[[montecarlo.vary]]` names a
//! numeric key of the scenario by its dotted path (`initial.position_m[0]`,
//! `disturbance.force_m_s2.x[0].amplitude`, `controller_model.mass_kg`, …) and a
//! distribution (`uniform`, `normal`, `log-uniform`, or `choice` among values). With
//! `relative = true` the draw multiplies the scenario's value (parameter mismatch: ±10 % is
//! `uniform` on [0.9, 1.1]). Run i draws from a ChaCha8 generator seeded by (seed, i) alone;
//! its turbulence and sensor seeds derive from the same pair.

mod spec;
mod summary;

pub use spec::{run_seed, Distribution, MonteCarloSpec, Variation};
pub use summary::{summarize, summary_value, worst_error_after_settling, Summary};

use crate::control::Backstepping;
use crate::control::Controller;
use crate::experiment::{
    baseline_controller, proposed_controller, run_metrics, run_metrics_lanes, run_metrics_of,
};
use crate::output::metrics::RunMetrics;
use crate::scenario::{check_feasibility, Scenario, ScenarioError};
use crate::sim::lanes::{TimeTable, LANES};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// One row of `runs.csv`: a run of one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Run index.
    pub run: u64,
    /// The run's seed.
    pub seed: u64,
    /// Controller name.
    pub controller: String,
    /// Sampled values, by path, in the spec's order.
    pub sampled: Vec<(String, String)>,
    /// `completed`, `stopped` or `infeasible`.
    pub status: String,
    /// Completed with every barrier held (|e|/kb < 1 throughout).
    pub success: bool,
    /// Flattened metrics (name → value), empty when infeasible.
    pub metrics: BTreeMap<String, String>,
}

/// Which controllers each run flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Controllers {
    /// The proposed BLF controller and the baseline, on the same sampled case.
    #[default]
    Both,
    /// The proposed BLF controller only (half the work).
    Proposed,
    /// The baseline only.
    Baseline,
}

impl Controllers {
    fn proposed(self) -> bool {
        self != Controllers::Baseline
    }

    fn baseline(self) -> bool {
        self != Controllers::Proposed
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
        let lo = runs * (self.index - 1) / self.count;
        let hi = runs * self.index / self.count;
        lo..hi
    }
}

/// Flattens a metrics record to `name → value` columns (arrays get `_0`, `_1`, … suffixes;
/// barrier records become `usage_<error>` and `margin_<error>`).
pub fn flatten(m: &RunMetrics) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let value = serde_json::to_value(m).unwrap_or(serde_json::Value::Null);
    let Some(obj) = value.as_object() else {
        return out;
    };
    for (k, v) in obj {
        match (k.as_str(), v) {
            ("controller" | "status", _) => {}
            ("barriers", serde_json::Value::Array(bs)) => {
                for b in bs {
                    let e = b["error"].as_str().unwrap_or("?").replace(['[', ']'], "");
                    out.insert(format!("usage_{e}"), b["max_usage"].to_string());
                    out.insert(format!("margin_{e}"), b["min_margin"].to_string());
                }
            }
            ("theorem1", _) => {}
            (_, serde_json::Value::Array(a)) => {
                for (i, x) in a.iter().enumerate() {
                    out.insert(format!("{k}_{i}"), x.to_string());
                }
            }
            (_, serde_json::Value::String(s)) => {
                out.insert(k.clone(), s.clone());
            }
            (_, x) => {
                out.insert(k.clone(), x.to_string());
            }
        }
    }
    out
}

/// One run's draw: its scenario and sampled values, or the rows of a run that cannot start.
enum Draw {
    Feasible {
        run: u64,
        seed: u64,
        scenario: Box<Scenario>,
        sampled: Vec<(String, String)>,
    },
    Infeasible(Vec<RunRow>),
}

fn draw(base: &Scenario, spec: &MonteCarloSpec, seed: u64, run: u64, c: Controllers) -> Draw {
    let s = run_seed(seed, run);
    let (scenario, sampled) = match spec.sample(base, seed, run) {
        Ok(x) => x,
        Err((sampled, e)) => return Draw::Infeasible(infeasible(run, s, sampled, &e, c)),
    };
    if let Err(e) = check_feasibility(&scenario) {
        return Draw::Infeasible(infeasible(run, s, sampled, &e, c));
    }
    Draw::Feasible {
        run,
        seed: s,
        scenario: Box::new(scenario),
        sampled,
    }
}

/// The rows of the runs `runs` (in order; each run's proposed row, then its baseline row).
/// Groups of `LANES` feasible runs fly together in SIMD lanes when they can
/// ([`run_metrics_lanes`]); the rest one by one. Either way the rows are the same.
fn rows_for_batch(
    base: &Scenario,
    spec: &MonteCarloSpec,
    seed: u64,
    runs: &[u64],
    controllers: Controllers,
    table: Option<&TimeTable>,
) -> Vec<RunRow> {
    let draws: Vec<Draw> = runs
        .iter()
        .map(|&run| draw(base, spec, seed, run, controllers))
        .collect();
    let feasible: Vec<&Scenario> = draws
        .iter()
        .filter_map(|d| match d {
            Draw::Feasible { scenario, .. } => Some(scenario.as_ref()),
            Draw::Infeasible(_) => None,
        })
        .collect();
    let kinds: Vec<fn(&Scenario) -> Backstepping> = [
        controllers
            .proposed()
            .then_some(proposed_controller as fn(&Scenario) -> Backstepping),
        controllers
            .baseline()
            .then_some(baseline_controller as fn(&Scenario) -> Backstepping),
    ]
    .into_iter()
    .flatten()
    .collect();
    // metrics[kind][feasible index]
    let metrics: Vec<Vec<RunMetrics>> = kinds
        .iter()
        .map(|make| {
            let built: Vec<Backstepping> = feasible.iter().map(|s| make(s)).collect();
            let mut out = Vec::with_capacity(feasible.len());
            for (chunk, cs) in feasible.chunks(LANES).zip(built.chunks(LANES)) {
                let together = <[_; LANES]>::try_from(chunk).ok().and_then(|c| {
                    let cs: &[Backstepping; LANES] = cs.try_into().ok()?;
                    run_metrics_lanes(c, cs.each_ref(), table)
                });
                match together {
                    Some(m) => out.extend(m),
                    None => out.extend(chunk.iter().zip(cs).map(|(s, c)| run_metrics(s, c))),
                }
            }
            out
        })
        .collect();
    let mut rows = Vec::new();
    let mut next_feasible = 0;
    for d in draws {
        match d {
            Draw::Infeasible(r) => rows.extend(r),
            Draw::Feasible {
                run, seed, sampled, ..
            } => {
                for per_kind in &metrics {
                    rows.push(row_of(run, seed, sampled.clone(), &per_kind[next_feasible]));
                }
                next_feasible += 1;
            }
        }
    }
    rows
}

/// The row of one run and controller with metrics `m`.
fn row_of(run: u64, seed: u64, sampled: Vec<(String, String)>, m: &RunMetrics) -> RunRow {
    RunRow {
        run,
        seed,
        controller: m.controller.clone(),
        sampled,
        success: m.status == "completed" && m.max_usage < 1.0,
        status: m.status.clone(),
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
        status: "infeasible".into(),
        success: false,
        metrics: BTreeMap::from([("stop_reason".to_string(), e.to_string())]),
    }
}

fn infeasible(
    run: u64,
    seed: u64,
    sampled: Vec<(String, String)>,
    e: &ScenarioError,
    controllers: Controllers,
) -> Vec<RunRow> {
    let names = [
        controllers.proposed().then_some("blf"),
        controllers.baseline().then_some("backstepping"),
    ];
    names
        .iter()
        .flatten()
        .map(|c| infeasible_row(run, seed, sampled.clone(), e, c))
        .collect()
}

/// Runs the shard's part of `runs` runs on `threads` threads (0: all cores), calling
/// `progress` after each run. Rows come back ordered by run index, then controller.
pub fn run(
    base: &Scenario,
    spec: &MonteCarloSpec,
    runs: u64,
    seed: u64,
    shard: Shard,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<RunRow>> {
    run_controllers(
        base,
        spec,
        runs,
        seed,
        shard,
        threads,
        Controllers::Both,
        progress,
    )
}

/// [`run`] with a choice of controllers: a run's rows for one controller are the same
/// whether the other flies too or not.
#[allow(clippy::too_many_arguments)]
pub fn run_controllers(
    base: &Scenario,
    spec: &MonteCarloSpec,
    runs: u64,
    seed: u64,
    shard: Shard,
    threads: usize,
    controllers: Controllers,
    progress: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<RunRow>> {
    let indices: Vec<u64> = shard.range(runs).collect();
    let batches: Vec<&[u64]> = indices.chunks(LANES).collect();
    // The time grid's trigonometry, computed once for every batch (when several share it).
    let table = (batches.len() > 1)
        .then(|| {
            let bank = crate::disturbance::SinusoidBank::new(&base.disturbance.sinusoids);
            TimeTable::new(&base.simulation, &base.reference, bank.frequencies())
        })
        .flatten();
    let rows = in_parallel(&batches, threads, |batch| {
        let rows = rows_for_batch(base, spec, seed, batch, controllers, table.as_ref());
        for _ in batch.iter() {
            progress();
        }
        rows
    })?;
    Ok(rows.into_iter().flatten().collect())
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
/// made; success is still "completed with every usage below 1".
#[allow(clippy::too_many_arguments)]
pub fn run_with(
    base: &Scenario,
    spec: &MonteCarloSpec,
    runs: u64,
    seed: u64,
    shard: Shard,
    threads: usize,
    make_controller: &(dyn Fn(&Scenario) -> Box<dyn Controller> + Sync),
    progress: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<RunRow>> {
    let indices: Vec<u64> = shard.range(runs).collect();
    in_parallel(&indices, threads, |&run| {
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
        row
    })
}

/// `runs.csv` text of `rows`.
pub fn to_csv(rows: &[RunRow]) -> Result<Vec<u8>, csv::Error> {
    let mut metric_names: Vec<String> = rows
        .iter()
        .flat_map(|r| r.metrics.keys().cloned())
        .collect();
    metric_names.sort();
    metric_names.dedup();
    let sampled_names: Vec<String> = rows
        .first()
        .map(|r| r.sampled.iter().map(|(k, _)| k.clone()).collect())
        .unwrap_or_default();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["run".to_string(), "seed".into(), "controller".into()];
    header.extend(sampled_names.iter().map(|n| format!("sampled:{n}")));
    header.extend(["status".to_string(), "success".into()]);
    header.extend(metric_names.iter().cloned());
    w.write_record(&header)?;
    for r in rows {
        let mut rec = vec![r.run.to_string(), r.seed.to_string(), r.controller.clone()];
        rec.extend(r.sampled.iter().map(|(_, v)| v.clone()));
        rec.extend([r.status.clone(), r.success.to_string()]);
        rec.extend(
            metric_names
                .iter()
                .map(|n| r.metrics.get(n).cloned().unwrap_or_default()),
        );
        w.write_record(&rec)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

/// Reads `runs.csv` back (for `helictl merge`).
pub fn from_csv(text: &str) -> anyhow::Result<Vec<RunRow>> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r.headers()?.iter().map(str::to_string).collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec?;
        let get = |name: &str| -> anyhow::Result<String> {
            let i = header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| anyhow::anyhow!("runs.csv has no column `{name}`"))?;
            Ok(rec.get(i).unwrap_or("").to_string())
        };
        let mut row = RunRow {
            run: get("run")?.parse()?,
            seed: get("seed")?.parse()?,
            controller: get("controller")?,
            sampled: Vec::new(),
            status: get("status")?,
            success: get("success")? == "true",
            metrics: BTreeMap::new(),
        };
        for (i, h) in header.iter().enumerate() {
            let v = rec.get(i).unwrap_or("").to_string();
            if let Some(name) = h.strip_prefix("sampled:") {
                row.sampled.push((name.to_string(), v));
            } else if !["run", "seed", "controller", "status", "success"].contains(&h.as_str())
                && !v.is_empty()
            {
                row.metrics.insert(h.clone(), v);
            }
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Writes `runs.csv`, `summary.json` and the distribution figures into `dir` (new, empty,
/// or holding a previous helictl output). Returns the summary.
pub fn write_outputs(dir: &std::path::Path, rows: &[RunRow]) -> anyhow::Result<Summary> {
    use crate::output::files::{prepare_run_directory, record_outputs, write_atomic};
    prepare_run_directory(dir)?;
    write_atomic(&dir.join("runs.csv"), &to_csv(rows)?)?;
    let summary = summarize(rows);
    write_atomic(
        &dir.join("summary.json"),
        &serde_json::to_vec_pretty(&summary)?,
    )?;
    let mut written: Vec<std::path::PathBuf> = vec!["runs.csv".into(), "summary.json".into()];
    for png in crate::plot::montecarlo_figures(rows, &dir.join("figures"))? {
        if let Ok(rel) = png.strip_prefix(dir) {
            written.push(rel.to_path_buf());
            written.push(rel.with_extension("svg"));
        }
    }
    record_outputs(dir, &written)?;
    Ok(summary)
}

/// Reruns the `k` worst runs (the proposed controller stopped, or used most of a barrier)
/// with full time series, figures and report into `dir/worst/run-<i>/`.
pub fn keep_worst(
    dir: &std::path::Path,
    base: &Scenario,
    spec: &MonteCarloSpec,
    seed: u64,
    rows: &[RunRow],
    k: usize,
) -> anyhow::Result<Vec<u64>> {
    // The worst runs of the proposed controller (of the baseline when it flew alone).
    let primary = if rows.iter().any(|r| r.controller == "blf") {
        "blf"
    } else {
        "backstepping"
    };
    let mut candidates: Vec<(bool, f64, u64)> = rows
        .iter()
        .filter(|r| r.controller == primary && r.status != "infeasible")
        .map(|r| (r.status == "stopped", summary_value(r, "max_usage"), r.run))
        .collect();
    // Stopped first, then by usage (largest first), then by run index.
    candidates.sort_by(|a, b| b.0.cmp(&a.0).then(b.1.total_cmp(&a.1)).then(a.2.cmp(&b.2)));
    let mut kept = Vec::new();
    let mut written = Vec::new();
    for &(_, _, run) in candidates.iter().take(k) {
        let Ok((scenario, _)) = spec.sample(base, seed, run) else {
            continue;
        };
        let sub = std::path::Path::new("worst").join(format!("run-{run}"));
        crate::experiment::run_comparison_to(&scenario, &dir.join(&sub))?;
        crate::plot::plot_directory(&dir.join(&sub))?;
        let manifest =
            std::fs::read_to_string(dir.join(&sub).join(crate::output::files::MANIFEST))?;
        written.extend(manifest.lines().map(|l| sub.join(l)));
        written.push(sub.join(crate::output::files::MANIFEST));
        kept.push(run);
    }
    crate::output::files::record_outputs(dir, &written)?;
    Ok(kept)
}

/// Joins the `runs.csv` of several shard directories (refusing a run that appears twice).
pub fn merge(dirs: &[std::path::PathBuf]) -> anyhow::Result<Vec<RunRow>> {
    let mut rows = Vec::new();
    for d in dirs {
        let path = d.join("runs.csv");
        let text = std::fs::read_to_string(&path)
            .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
        rows.extend(from_csv(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?);
    }
    rows.sort_by_key(|r| r.run);
    let mut seen = std::collections::BTreeSet::new();
    for r in &rows {
        if !seen.insert((r.run, r.controller.clone())) {
            anyhow::bail!(
                "run {} ({}) appears in more than one shard",
                r.run,
                r.controller
            );
        }
    }
    Ok(rows)
}
