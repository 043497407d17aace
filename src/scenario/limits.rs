//! Bounded work: what a scenario, a Monte Carlo or a replay asks for, estimated before
//! anything is simulated, and refused past documented limits with the key that asks for
//! it (`--allow-large` lifts these limits; the hard ones of the scenario's validation, such
//! as the turbulence series length, stay).

use super::Scenario;
use crate::sim::Integrator;
use anyhow::{bail, Result};

/// Integration steps one run may take.
pub const MAX_STEPS_PER_RUN: f64 = 1e8;
/// Logged rows one run may write.
pub const MAX_ROWS_PER_RUN: f64 = 2e6;
/// Bytes one `helictl run` may write (time series of every controller).
pub const MAX_OUTPUT_BYTES: f64 = 4.0 * (1u64 << 30) as f64;
/// Integration steps a whole Monte Carlo job may take.
pub const MAX_STUDY_STEPS: f64 = 1e12;
/// Runs a Monte Carlo study may have.
pub const MAX_RUNS: u64 = 100_000_000;
/// Worst runs a Monte Carlo may keep with full outputs.
pub const MAX_KEEP: usize = 1000;
/// Worker threads a Monte Carlo may ask for.
pub const MAX_THREADS: usize = 1024;
/// Integration steps a replay may take.
pub const MAX_REPLAY_STEPS: f64 = 1e9;
/// Bytes of one time-series row, about (shortest decimals of ~95 columns).
const ROW_BYTES: f64 = 1800.0;

/// What one run of a scenario asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Integration steps (RK4: horizon / step; Dop853: its step budget `max_steps`, and at
    /// least one step per logged row).
    pub steps: f64,
    /// Logged rows.
    pub rows: f64,
}

/// The estimate of one run of `scenario`.
pub fn estimate(scenario: &Scenario) -> Estimate {
    let s = &scenario.simulation;
    let rows = (s.horizon_s / s.output_interval_s).ceil() + 1.0;
    let steps = match s.integrator {
        Integrator::Rk4 { step_s, .. } => (s.horizon_s / step_s).ceil(),
        Integrator::Dop853 { max_steps, .. } => f64::from(max_steps).max(rows),
    };
    Estimate { steps, rows }
}

fn refuse(what: String, keys: &str) -> anyhow::Error {
    anyhow::anyhow!("{what} (set by {keys}); lower it, or pass --allow-large to insist")
}

/// Checks one run's steps and rows.
fn check_one(scenario: &Scenario) -> Result<Estimate> {
    let e = estimate(scenario);
    if e.rows > MAX_ROWS_PER_RUN {
        return Err(refuse(
            format!(
                "a run would log {:.3e} rows, more than the {MAX_ROWS_PER_RUN:e} allowed",
                e.rows
            ),
            "simulation.horizon_s × simulation.output_rate_hz",
        ));
    }
    if e.steps > MAX_STEPS_PER_RUN {
        let keys = match scenario.simulation.integrator {
            Integrator::Rk4 { .. } => "simulation.horizon_s / simulation.step_s",
            Integrator::Dop853 { .. } => "simulation.max_steps",
        };
        return Err(refuse(
            format!(
                "a run would take up to {:.3e} integration steps, more than the {MAX_STEPS_PER_RUN:e} allowed",
                e.steps
            ),
            keys,
        ));
    }
    Ok(e)
}

/// Checks `helictl run` of `scenario` (each of its `runs` controller runs); returns the
/// estimate of one.
pub fn check_run(scenario: &Scenario, runs: usize, allow_large: bool) -> Result<Estimate> {
    if allow_large {
        return Ok(estimate(scenario));
    }
    let e = check_one(scenario)?;
    let bytes = e.rows * ROW_BYTES * runs as f64;
    if bytes > MAX_OUTPUT_BYTES {
        return Err(refuse(
            format!(
                "the time series would take about {:.1} GiB, more than the {:.0} GiB allowed",
                bytes / (1u64 << 30) as f64,
                MAX_OUTPUT_BYTES / (1u64 << 30) as f64
            ),
            "simulation.horizon_s × simulation.output_rate_hz",
        ));
    }
    Ok(e)
}

/// Checks a Monte Carlo job: `runs` of the study (`flown` of them by this job), each with
/// `controllers` controller runs, keeping `keep` worst runs, on `threads` threads. Its runs'
/// work is bounded by that of the scenarios of `bounds` (the base scenario unnamed, then
/// the draws that bound the others', each named: `MonteCarloSpec::work_bounds`).
pub fn check_montecarlo<'a>(
    bounds: impl IntoIterator<Item = (&'a str, &'a Scenario)>,
    runs: u64,
    flown: u64,
    controllers: usize,
    keep: usize,
    threads: usize,
    allow_large: bool,
) -> Result<()> {
    if runs == 0 {
        bail!("--runs must be ≥ 1");
    }
    if runs > MAX_RUNS {
        bail!("--runs {runs} is more than the {MAX_RUNS} runs a study may have");
    }
    if threads > MAX_THREADS {
        bail!("--threads {threads} is more than the {MAX_THREADS} allowed");
    }
    if keep > MAX_KEEP {
        bail!("--keep {keep} is more than the {MAX_KEEP} runs that may be kept");
    }
    if allow_large {
        return Ok(());
    }
    let mut steps: f64 = 0.0;
    for (name, scenario) in bounds {
        let e = check_one(scenario).map_err(|e| match name {
            "" => e,
            name => e.context(name.to_string()),
        })?;
        steps = steps.max(e.steps);
    }
    let total = steps * flown as f64 * controllers as f64;
    if total > MAX_STUDY_STEPS {
        return Err(refuse(
            format!(
                "the job would take up to {total:.3e} integration steps, more than the {MAX_STUDY_STEPS:e} allowed"
            ),
            "--runs and simulation.horizon_s / simulation.step_s",
        ));
    }
    Ok(())
}

/// Checks a replay of `rows` input rows with `substeps` RK4 steps each.
pub fn check_replay(rows: usize, substeps: u32, allow_large: bool) -> Result<()> {
    let steps = rows as f64 * f64::from(substeps);
    if !allow_large && steps > MAX_REPLAY_STEPS {
        return Err(refuse(
            format!("the replay would take {steps:.3e} RK4 steps, more than the {MAX_REPLAY_STEPS:e} allowed"),
            "--substeps",
        ));
    }
    Ok(())
}
