//! A Monte Carlo study flown into an output directory: rows stream to `runs.csv` in run
//! order as units of runs finish (a bounded reorder window), the summary keeps only what its
//! statistics need, and an interrupt leaves the complete rows as a partial study that
//! `--resume` finishes into the bytes one uninterrupted job writes.

use super::rows::{for_each_row, RowWriter};
use super::study::{read_study, Study, SummaryFile};
use super::summary::SummaryBuilder;
use super::worst::WorstRuns;
use super::{rows_for_unit, Controllers, MonteCarloSpec, RunRow, Shard, Summary};
use crate::files::{create_new, open_bounded, write_new, MAX_TABLE_BYTES};
use crate::output::transaction::OutputDir;
use crate::scenario::Scenario;
use crate::sim::lanes::TimeTable;
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Condvar, Mutex};

/// Units of runs (`unit_runs`) a worker may run ahead of the first one not yet written.
const WINDOW_UNITS: u64 = 64;

/// One study: the scenario, what varies, how many runs, and this job's share.
#[derive(Debug, Clone)]
pub struct StudyConfig<'a> {
    /// The scenario (overrides applied).
    pub base: &'a Scenario,
    /// Its `[montecarlo]` table.
    pub spec: &'a MonteCarloSpec,
    /// Runs in the whole study.
    pub runs: u64,
    /// Seed; run i draws from (seed, i) alone.
    pub seed: u64,
    /// This job's share.
    pub shard: Shard,
    /// Worker threads (0: all cores); results do not depend on it.
    pub threads: usize,
    /// Which controllers fly.
    pub controllers: Controllers,
    /// Keep full outputs of this many worst runs (`worst/run-<i>/`).
    pub keep: usize,
}

impl<'a> StudyConfig<'a> {
    /// `runs` runs of `base` varied by `spec` from `seed`: the whole study, on all cores,
    /// every controller, nothing kept. Set the other fields with struct update syntax,
    /// `StudyConfig { threads: 2, ..StudyConfig::new(&base, &spec, 100, 1) }`.
    pub fn new(base: &'a Scenario, spec: &'a MonteCarloSpec, runs: u64, seed: u64) -> Self {
        Self {
            base,
            spec,
            runs,
            seed,
            shard: Shard::WHOLE,
            threads: 0,
            controllers: Controllers::All,
            keep: 0,
        }
    }
}

/// What a study flown into a directory gave.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Its statistics.
    pub summary: Summary,
    /// Its identity and what it holds.
    pub study: Study,
    /// The runs kept in `worst/`.
    pub kept: Vec<u64>,
}

/// Flies `cfg` into `target` as one transaction (see [`crate::output::transaction`]).
/// `progress(n)` is called as n more runs are written. When `stop` becomes true the runs in
/// flight finish and the complete rows are kept as a partial study.
pub fn fly_to(
    target: &Path,
    cfg: &StudyConfig,
    progress: &(dyn Fn(u64) + Sync),
    stop: &AtomicBool,
) -> Result<Outcome> {
    let tx = OutputDir::begin(target)?;
    let outcome = tx.within(|dir| fly_into(dir, cfg, None, progress, stop))?;
    tx.commit()?;
    Ok(outcome)
}

/// Finishes the partial study in `previous` into `target` (which may be `previous`): the
/// bytes one uninterrupted job writes.
pub fn resume_to(
    previous: &Path,
    target: &Path,
    threads: usize,
    progress: &(dyn Fn(u64) + Sync),
    stop: &AtomicBool,
) -> Result<Outcome> {
    let study = read_study(previous)?;
    if study.complete {
        bail!(
            "{} holds a complete study: nothing to resume",
            previous.display()
        );
    }
    use crate::output::provenance::{GIT_COMMIT, VERSION};
    if (study.helictl_version.as_str(), study.git_commit.as_str()) != (VERSION, GIT_COMMIT) {
        bail!(
            "{} was flown by helictl {} (commit {}); this is {VERSION} (commit {GIT_COMMIT}): resume it with that build",
            previous.display(),
            study.helictl_version,
            study.git_commit
        );
    }
    let text = crate::files::read_bounded(
        &previous.join("scenario.toml"),
        crate::files::MAX_SCENARIO_BYTES,
    )?;
    if super::rows::sha256_hex(text.as_bytes()) != study.scenario_sha256 {
        bail!(
            "{}: scenario.toml is not the scenario the study was flown with",
            previous.display()
        );
    }
    let base = Scenario::from_toml(&text)
        .with_context(|| format!("{}", previous.join("scenario.toml").display()))?;
    let spec = MonteCarloSpec::from_toml(&base.source)?;
    let cfg = StudyConfig {
        base: &base,
        spec: &spec,
        runs: study.runs,
        seed: study.seed,
        shard: study.shard()?,
        threads,
        controllers: study.controllers()?,
        keep: study.keep,
    };
    let same_dir = same_directory(previous, target);
    let tx = OutputDir::begin(target)?;
    // Resuming in place: the staging directory reads the previous rows from the result
    // `tx` found, which stays in place until the commit.
    let source = if same_dir { tx.target() } else { previous };
    let outcome = tx.within(|dir| fly_into(dir, &cfg, Some((source, &study)), progress, stop))?;
    tx.commit()?;
    Ok(outcome)
}

fn same_directory(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Hands the rows of the partial study in `dir` to `take` one by one (none is kept),
/// checked against its study.
fn previous_rows(
    dir: &Path,
    study: &Study,
    cfg: &StudyConfig,
    take: &mut dyn FnMut(&RunRow) -> Result<()>,
) -> Result<()> {
    let path = dir.join("runs.csv");
    let first = cfg.shard.range(cfg.runs).start;
    let (_, rows) = for_each_row(
        open_bounded(&path, MAX_TABLE_BYTES)?,
        &path,
        first..first + study.completed_runs,
        "the study's completed runs",
        take,
    )?;
    if rows != study.rows {
        bail!(
            "{}: {rows} rows where its summary records {}",
            path.display(),
            study.rows
        );
    }
    Ok(())
}

/// Shared between the workers and the writer: the next unit to take, and how many are
/// written (a worker waits while it is more than [`WINDOW_UNITS`] ahead).
struct Window {
    next: AtomicU64,
    written: Mutex<u64>,
    moved: Condvar,
}

/// Flies the study into `dir`, a directory being written; `resume` holds a partial study's
/// directory and identity to continue from.
pub fn fly_into(
    dir: &Path,
    cfg: &StudyConfig,
    resume: Option<(&Path, &Study)>,
    progress: &(dyn Fn(u64) + Sync),
    stop: &AtomicBool,
) -> Result<Outcome> {
    cfg.spec.check(cfg.base, &cfg.base.source)?;
    let sampled: Vec<String> = cfg.spec.vary.iter().map(|v| v.key.clone()).collect();
    let csv_path = dir.join("runs.csv");
    let writing = || format!("cannot write {}", csv_path.display());
    let file = std::io::BufWriter::new(create_new(&csv_path)?);
    let mut writer = RowWriter::new(file, &sampled)?;
    let mut summary = SummaryBuilder::default();
    let flown = cfg.controllers.select(cfg.base)?;
    let mut worst = WorstRuns::new(cfg.keep, cfg.controllers.primary(cfg.base)?);
    let range = cfg.shard.range(cfg.runs);
    let mut done_runs = 0u64;
    if let Some((previous, study)) = resume {
        previous_rows(previous, study, cfg, &mut |row| {
            take(row, &mut writer, &mut summary, &mut worst).with_context(writing)
        })?;
        if writer.digest_so_far().with_context(writing)? != study.runs_csv_sha256 {
            bail!(
                "{}: runs.csv does not match the checksum its summary records",
                previous.display()
            );
        }
        done_runs = study.completed_runs;
    }
    let start = range.start + done_runs;
    let todo = range.end - start;
    let unit = super::unit_runs(todo, cfg.threads);
    let units = todo.div_ceil(unit);
    let table = (units > 1)
        .then(|| {
            let bank = crate::disturbance::SinusoidBank::new(&cfg.base.disturbance.sinusoids);
            TimeTable::new(
                &cfg.base.simulation,
                &cfg.base.reference,
                bank.frequencies(),
            )
        })
        .flatten();
    let window = Window {
        next: AtomicU64::new(0),
        written: Mutex::new(0),
        moved: Condvar::new(),
    };
    let threads = super::threads_for(cfg.threads).min(units.max(1) as usize);
    let failed = AtomicBool::new(false);
    let halt = || stop.load(Ordering::Relaxed) || failed.load(Ordering::Relaxed);
    let mut write_error: Option<anyhow::Error> = None;
    let mut written_units = 0u64;
    std::thread::scope(|scope| {
        let (send, receive) = mpsc::channel::<(u64, Vec<RunRow>)>();
        for _ in 0..threads {
            let send = send.clone();
            let (window, table, halt, flown) = (&window, table.as_ref(), &halt, flown.as_slice());
            scope.spawn(move || loop {
                if halt() {
                    break;
                }
                let b = window.next.fetch_add(1, Ordering::Relaxed);
                if b >= units {
                    break;
                }
                {
                    let mut written = window.written.lock().unwrap_or_else(|p| p.into_inner());
                    while b >= *written + WINDOW_UNITS && !halt() {
                        written = window
                            .moved
                            .wait_timeout(written, std::time::Duration::from_millis(50))
                            .unwrap_or_else(|p| p.into_inner())
                            .0;
                    }
                }
                if halt() {
                    break;
                }
                let lo = start + b * unit;
                let hi = (lo + unit).min(range.end);
                let runs: Vec<u64> = (lo..hi).collect();
                let Some(rows) =
                    rows_for_unit(cfg.base, cfg.spec, cfg.seed, &runs, flown, table, halt)
                else {
                    break;
                };
                if send.send((b, rows)).is_err() {
                    break;
                }
            });
        }
        drop(send);
        let mut pending: BTreeMap<u64, Vec<RunRow>> = BTreeMap::new();
        for (b, rows) in receive {
            pending.insert(b, rows);
            while let Some(rows) = pending.remove(&written_units) {
                if write_error.is_none() {
                    for row in &rows {
                        if let Err(e) = take(row, &mut writer, &mut summary, &mut worst) {
                            write_error = Some(e);
                            failed.store(true, Ordering::Relaxed);
                            break;
                        }
                    }
                }
                let lo = start + written_units * unit;
                progress((lo + unit).min(range.end) - lo);
                written_units += 1;
                *window.written.lock().unwrap_or_else(|p| p.into_inner()) = written_units;
                window.moved.notify_all();
            }
        }
    });
    if let Some(e) = write_error {
        return Err(e.context(writing()));
    }
    let completed_runs = (done_runs + written_units * unit).min(range.end - range.start);
    let complete = completed_runs == range.end - range.start;
    let (rows, digest) = writer.finish_file(&csv_path)?;
    let study = Study {
        helictl_version: crate::output::provenance::VERSION.to_string(),
        git_commit: crate::output::provenance::GIT_COMMIT.to_string(),
        scenario_sha256: super::rows::sha256_hex(cfg.base.source.as_bytes()),
        seed: cfg.seed,
        runs: cfg.runs,
        shard: cfg.shard.to_string(),
        controllers: cfg.controllers.name(),
        keep: cfg.keep,
        complete,
        completed_runs,
        rows,
        runs_csv_sha256: digest,
    };
    let kept = if complete {
        worst.keep_into(dir, cfg)?
    } else {
        Vec::new()
    };
    let summary = write_study_files(dir, &study, &summary, &cfg.base.source)?;
    Ok(Outcome {
        summary,
        study,
        kept,
    })
}

/// One row into the file, the summary and the worst-run ranking.
fn take<W: std::io::Write>(
    row: &RunRow,
    writer: &mut RowWriter<W>,
    summary: &mut SummaryBuilder,
    worst: &mut WorstRuns,
) -> Result<()> {
    writer.push(row)?;
    summary.push(row);
    worst.push(row);
    Ok(())
}

/// `summary.json`, `scenario.toml` and the distribution figures of a study. Returns the
/// summary.
pub(super) fn write_study_files(
    dir: &Path,
    study: &Study,
    summary: &SummaryBuilder,
    scenario_toml: &str,
) -> Result<Summary> {
    let s = summary.finish();
    let file = SummaryFile { study, summary: &s };
    write_new(
        &dir.join("summary.json"),
        &serde_json::to_vec_pretty(&file)?,
    )?;
    write_new(&dir.join("scenario.toml"), scenario_toml.as_bytes())?;
    crate::plot::montecarlo_figures(&summary.values(), &dir.join("figures"))?;
    Ok(s)
}
