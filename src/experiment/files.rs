//! The files of `helictl run`: `DIR/<controller>/timeseries.csv`, `DIR/metrics.json`,
//! `DIR/scenario.toml`, figures and report, written as one transaction.

use super::{Comparison, RunResult};
use crate::files::write_new;
use crate::output::metrics::RunMetrics;
use crate::output::timeseries;
use crate::output::transaction::OutputDir;
use crate::output::verdicts::Verdict;
use serde::Serialize;
use std::path::Path;

#[derive(Serialize)]
struct MetricsFile<'a> {
    scenario: &'a str,
    provenance: crate::output::provenance::Provenance,
    settings: &'a crate::output::metrics::MetricsSettings,
    controllers: Vec<&'a RunMetrics>,
    /// The controller the others are compared with (the first BLF, else the first).
    reference_controller: &'a str,
    verdicts: &'a [Verdict],
    warnings: &'a [String],
    position_differences: &'a [super::PairDifference],
    #[serde(skip_serializing_if = "Option::is_none")]
    sampled_comparison: Option<SampledFile<'a>>,
}

#[derive(Serialize)]
struct SampledFile<'a> {
    directory: String,
    controller_rate_hz: f64,
    max_position_difference_m: f64,
    max_position_difference_after_settling_m: Option<f64>,
    metrics: &'a RunMetrics,
}

/// Directory name of the sampled comparison run.
pub fn sampled_directory(controller: &str) -> String {
    format!("{controller}-sampled")
}

/// Runs the scenario into `dir` as one transaction: the time series, metrics.json,
/// scenario.toml and (with `plots`) the figures and report.html are written into a staging
/// directory and swapped into place together; on any failure or interrupt `dir` keeps what
/// it held (see [`crate::output::transaction`]).
pub fn run_to(
    scenario: &crate::scenario::Scenario,
    dir: &Path,
    plots: bool,
) -> anyhow::Result<Comparison> {
    let tx = OutputDir::begin(dir)?;
    let comparison = tx.within(|dir| {
        let comparison = super::run_comparison_into(scenario, dir)?;
        if plots {
            crate::plot::plot_into(dir)?;
        }
        Ok(comparison)
    })?;
    tx.commit()?;
    Ok(comparison)
}

/// Writes the files of a comparison kept in memory ([`super::run_comparison`]) into `dir`,
/// as one transaction.
pub fn write_outputs(dir: &Path, comparison: &Comparison) -> anyhow::Result<()> {
    let tx = OutputDir::begin(dir)?;
    tx.within(|dir| write_outputs_into(dir, comparison))?;
    tx.commit()
}

/// Writes `DIR/<controller>/timeseries.csv` (unless they were streamed there),
/// `DIR/metrics.json` (with what made it), `DIR/scenario.toml` (the file as given, overrides
/// applied) and `DIR/scenario.resolved.toml` (every key, defaults filled in) into `dir`, a
/// directory being written.
pub fn write_outputs_into(dir: &Path, comparison: &Comparison) -> anyhow::Result<()> {
    let mut series: Vec<(String, &RunResult)> = comparison
        .runs
        .iter()
        .map(|r| (r.result.controller.clone(), &r.result))
        .collect();
    if let Some(s) = &comparison.sampled {
        series.push((sampled_directory(&s.run.result.controller), &s.run.result));
    }
    if !comparison.streamed {
        for (name, run) in series {
            let path = dir.join(&name).join("timeseries.csv");
            write_new(&path, &timeseries::to_csv(&run.samples)?)?;
        }
    }
    let file = MetricsFile {
        scenario: &comparison.scenario.name,
        provenance: crate::output::provenance::Provenance::of_this_process(),
        settings: &comparison.scenario.metrics,
        controllers: comparison.runs.iter().map(|r| &r.metrics).collect(),
        reference_controller: &comparison.reference_run().metrics.controller,
        verdicts: &comparison.verdicts,
        warnings: &comparison.warnings,
        position_differences: &comparison.position_differences,
        sampled_comparison: comparison.sampled.as_ref().map(|s| SampledFile {
            directory: sampled_directory(&s.run.result.controller),
            controller_rate_hz: s.controller_rate_hz,
            max_position_difference_m: s.max_position_difference_m,
            max_position_difference_after_settling_m: s.max_position_difference_after_settling_m,
            metrics: &s.run.metrics,
        }),
    };
    write_new(
        &dir.join("metrics.json"),
        &serde_json::to_vec_pretty(&file)?,
    )?;
    write_new(
        &dir.join("scenario.toml"),
        comparison.scenario.source.as_bytes(),
    )?;
    write_new(
        &dir.join("scenario.resolved.toml"),
        comparison.scenario.resolved_toml()?.as_bytes(),
    )?;
    Ok(())
}
