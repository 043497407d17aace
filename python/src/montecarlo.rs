//! `helictl.montecarlo` and `helictl.merge`: the command line's studies, flown by the same
//! code (`montecarlo::fly_to` / `fly_into`), so the rows, their bytes and their rate are the
//! command line's.

use crate::errors::to_py;
use crate::interrupt::detached_or_interrupted;
use helictl::montecarlo::{
    fly_into, fly_to, merge_to, Controllers, MonteCarloSpec, Shard, StudyConfig,
};
use helictl::output::files::{read_bounded, MAX_TABLE_BYTES};
use helictl::output::limits;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::path::PathBuf;

/// Flies `runs` runs of the scenario's `[montecarlo]` study (this job's `shard` of them,
/// `(index, count)`, 1-based) and returns the bytes of its `runs.csv`. With `out` the whole
/// study directory is written there, as `helictl montecarlo --out` writes it (a transaction:
/// an interrupt commits the complete runs as a partial study, which `--resume` finishes);
/// without, it is flown in a temporary directory that is then removed.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed = 0, controllers = "both", threads = 0, shard = (1, 1), out = None, keep = 0, allow_large = false))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo_study<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    runs: u64,
    seed: u64,
    controllers: &str,
    threads: usize,
    shard: (u64, u64),
    out: Option<PathBuf>,
    keep: usize,
    allow_large: bool,
) -> PyResult<Bound<'py, PyBytes>> {
    let scenario = crate::scenario::scenario_of(py, scenario)?;
    let base = &scenario.scenario;
    let spec = MonteCarloSpec::from_toml(&base.source)
        .map_err(|e| crate::errors::scenario_error(py, &e))?;
    let shard = Shard::parse(&format!("{}/{}", shard.0, shard.1)).map_err(|e| to_py(py, e))?;
    let controllers = Controllers::parse(controllers).map_err(|e| to_py(py, e))?;
    let flown = {
        let r = shard.range(runs.min(limits::MAX_RUNS));
        r.end - r.start
    };
    let per_run = if controllers == Controllers::Both {
        2
    } else {
        1
    };
    limits::check_montecarlo(base, runs, flown, per_run, keep, threads, allow_large)
        .map_err(|e| to_py(py, e))?;
    let cfg = StudyConfig {
        base,
        spec: &spec,
        runs,
        seed,
        shard,
        threads,
        controllers,
        keep,
    };
    let (flown, interrupt) =
        detached_or_interrupted(py, |stop| -> anyhow::Result<(bool, Vec<u8>)> {
            let (outcome, csv) = match &out {
                Some(dir) => {
                    let outcome = fly_to(dir, &cfg, &|_| {}, stop)?;
                    (outcome, dir.join("runs.csv"))
                }
                None => {
                    let tmp = tempfile::tempdir()?;
                    let outcome = fly_into(tmp.path(), &cfg, None, &|_| {}, stop)?;
                    let bytes = std::fs::read(tmp.path().join("runs.csv"))?;
                    return Ok((outcome.study.complete, bytes));
                }
            };
            let text = read_bounded(&csv, MAX_TABLE_BYTES)?;
            Ok((outcome.study.complete, text.into_bytes()))
        })?;
    let (complete, bytes) = match (flown, interrupt) {
        (Ok(flown), _) => flown,
        (Err(_), Some(interrupt)) => return Err(interrupt),
        (Err(e), None) => return Err(to_py(py, e)),
    };
    if !complete {
        return Err(PyKeyboardInterrupt::new_err(match &out {
            Some(dir) => format!(
                "interrupted: the complete runs are in {} as a partial study; finish it with `helictl montecarlo --resume {}`",
                dir.display(),
                dir.display()
            ),
            None => "interrupted: the study was not finished".to_string(),
        }));
    }
    Ok(PyBytes::new(py, &bytes))
}

/// Merges shard directories into `out` (`helictl merge`); with `partial`, missing shards
/// are allowed and the result says so. Returns the merged `runs.csv`'s bytes.
#[pyfunction]
#[pyo3(signature = (dirs, out, partial = false))]
pub fn merge<'py>(
    py: Python<'py>,
    dirs: Vec<PathBuf>,
    out: PathBuf,
    partial: bool,
) -> PyResult<Bound<'py, PyBytes>> {
    let bytes = py
        .detach(|| -> anyhow::Result<Vec<u8>> {
            merge_to(&dirs, &out, partial)?;
            Ok(read_bounded(&out.join("runs.csv"), MAX_TABLE_BYTES)?.into_bytes())
        })
        .map_err(|e| to_py(py, e))?;
    Ok(PyBytes::new(py, &bytes))
}
