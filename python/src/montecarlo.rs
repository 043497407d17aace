//! `helictl.montecarlo` and `helictl.merge`: the command line's studies, flown by the same
//! code (`montecarlo::fly_to` / `fly_into`), so the rows, their bytes and their rate are the
//! command line's.

use crate::controller::{PyController, Study};
use crate::errors::to_py;
use crate::interrupt::{detached_on, detached_or_interrupted};
use helictl::control::Controller;
use helictl::files::{read_bounded, MAX_TABLE_BYTES};
use helictl::montecarlo::{
    fly_into, fly_to, merge_to, Controllers, MonteCarloSpec, Shard, StudyConfig,
};
use helictl::montecarlo::{run_with_until, to_csv_with, RunRow};
use helictl::scenario::limits;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;

/// What both kinds of study check first, as `helictl montecarlo` does: the scenario, its
/// `[montecarlo]` table against it, the shard, and the limits on the work (`per_run`
/// controller runs per run).
struct Checked {
    scenario: crate::scenario::PyScenario,
    spec: MonteCarloSpec,
    shard: Shard,
}

#[allow(clippy::too_many_arguments)]
fn checked(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    runs: u64,
    shard: (u64, u64),
    per_run: &dyn Fn(&helictl::scenario::Scenario) -> PyResult<usize>,
    keep: usize,
    threads: usize,
    allow_large: bool,
) -> PyResult<Checked> {
    let scenario = crate::scenario::scenario_of(py, scenario)?;
    let base = &scenario.scenario;
    let per_run = per_run(base)?;
    let spec = MonteCarloSpec::from_toml(&base.source)
        .and_then(|spec| spec.check(base, &base.source).map(|()| spec))
        .map_err(|e| crate::errors::scenario_error(py, &e))?;
    // Draws the scenario refuses (a normal's tails): a warning each, as the command line's.
    for tail in spec.refused_tails(base) {
        let message =
            std::ffi::CString::new(tail.to_string().replace('\0', "")).unwrap_or_default();
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        PyErr::warn(py, &category, &message, 2)?;
    }
    let shard = Shard::parse(&format!("{}/{}", shard.0, shard.1)).map_err(|e| to_py(py, e))?;
    let flown = {
        let r = shard.range(runs.min(limits::MAX_RUNS));
        r.end - r.start
    };
    let bounds = spec.work_bounds(base);
    let bounds = bounds.iter().map(|(name, s)| (name.as_str(), s.as_ref()));
    limits::check_montecarlo(bounds, runs, flown, per_run, keep, threads, allow_large)
        .map_err(|e| to_py(py, e))?;
    Ok(Checked {
        scenario,
        spec,
        shard,
    })
}

/// Flies `runs` runs of the scenario's `[montecarlo]` study (this job's `shard` of them,
/// `(index, count)`, 1-based) and returns the bytes of its `runs.csv`. With `out` the whole
/// study directory is written there, as `helictl montecarlo --out` writes it (a transaction:
/// an interrupt commits the complete runs as a partial study, which `--resume` finishes);
/// without, it is flown in a temporary directory that is then removed.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed = 0, controllers = "all", threads = 0, shard = (1, 1), out = None, keep = 0, allow_large = false))]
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
    let controllers = Controllers::parse(controllers).map_err(|e| to_py(py, e))?;
    let per_run = |s: &helictl::scenario::Scenario| {
        controllers
            .select(s)
            .map(|flown| flown.len())
            .map_err(|e| to_py(py, e))
    };
    let c = checked(
        py,
        scenario,
        runs,
        shard,
        &per_run,
        keep,
        threads,
        allow_large,
    )?;
    let (base, spec, shard) = (&c.scenario.scenario, c.spec, c.shard);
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

/// The rows of `runs.csv` (its bytes) for controllers written in Python, `{name: object}`,
/// on the draws of `montecarlo_study` (`montecarlo::run_with`: the same runs, seeds and
/// sampled values), and the first exception any of them raised (or `None`). Each run asks
/// its object for `initial_state()` again; evaluations take the interpreter on the worker
/// threads in turn.
#[pyfunction]
#[pyo3(signature = (scenario, runs, controllers, seed = 0, threads = 0, shard = (1, 1), allow_large = false))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo_python<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    runs: u64,
    controllers: &Bound<'py, PyDict>,
    seed: u64,
    threads: usize,
    shard: (u64, u64),
    allow_large: bool,
) -> PyResult<(Bound<'py, PyBytes>, Option<PyErr>)> {
    let per_run = controllers.len();
    let c = checked(
        py,
        scenario,
        runs,
        shard,
        &|_| Ok(per_run),
        0,
        threads,
        allow_large,
    )?;
    let (base, spec, shard) = (&c.scenario.scenario, c.spec, c.shard);
    let mut objects: Vec<(String, Py<PyAny>)> = Vec::new();
    for (name, object) in controllers.iter() {
        let name: String = name.extract()?;
        // Checked once here, so that a malformed object raises before the study.
        PyController::new(py, &name, &object, base)?;
        objects.push((name, object.unbind()));
    }
    let study = Study::default();
    let sampled: Vec<String> = spec.vary.iter().map(|v| v.key.clone()).collect();
    let cfg = StudyConfig {
        base,
        spec: &spec,
        runs,
        seed,
        shard,
        threads,
        controllers: Controllers::All,
        keep: 0,
    };
    let (flown, interrupt) = detached_on(py, &study.stop.clone(), |stop| {
        let mut rows: Vec<RunRow> = Vec::new();
        for (name, object) in &objects {
            let make = |s: &helictl::scenario::Scenario| -> Box<dyn Controller> {
                Box::new(PyController::for_study(name, object, s, &study))
            };
            rows.extend(run_with_until(&cfg, &make, &|| {}, stop)?);
        }
        // By run, then in the caller's order of controllers (a stable sort).
        rows.sort_by_key(|r| r.run);
        to_csv_with(&rows, &sampled)
    })?;
    if let Some(interrupt) = interrupt {
        return Err(interrupt);
    }
    let bytes = flown.map_err(|e| to_py(py, e))?;
    let first = study
        .first_error
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .take();
    Ok((PyBytes::new(py, &bytes), first))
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
