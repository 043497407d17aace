//! One scenario's controllers flown side by side (in parallel), the first BLF judged
//! against each other one: verdicts, position differences and warnings.

use super::warnings::{sampled_warning, warnings_of};
use super::{run_streamed, ControllerRun, Halt, Interrupted, StoppedBeside};
use crate::output::verdicts::{self, Verdict};
use crate::scenario::{check_feasibility, BuiltController, Feasibility, Scenario, ScenarioError};
use crate::sim::{Integrator, SimulationSettings};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Every controller of a scenario on the same flight.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The scenario.
    pub scenario: Scenario,
    /// Constrained errors at t = 0.
    pub feasibility: Feasibility,
    /// Each controller's run, in the scenario's order (`scenario.controllers`).
    pub runs: Vec<ControllerRun>,
    /// Verdicts on the paper's claims: the first BLF alone, then against each other
    /// controller (none when the scenario flies no BLF).
    pub verdicts: Vec<Verdict>,
    /// The first BLF (else the first controller) as sampled data, when the scenario asks.
    pub sampled: Option<SampledComparison>,
    /// P of the first BLF (else the first controller) − P of each other controller.
    pub position_differences: Vec<PairDifference>,
    /// Plain-words warnings (stops, barrier crossings, unmet theorem conditions).
    pub warnings: Vec<String>,
    /// The time series went straight to files (`run_comparison_into`); the runs' `samples`
    /// are empty.
    pub streamed: bool,
}

impl Comparison {
    /// The run of the controller named `name`.
    pub fn run(&self, name: &str) -> Option<&ControllerRun> {
        self.runs.iter().find(|r| r.metrics.controller == name)
    }

    /// The run the others are compared with: the first BLF's, else the first.
    pub fn reference_run(&self) -> &ControllerRun {
        &self.runs[reference_index(&self.scenario)]
    }
}

/// The controller the others are compared with: the first BLF, else the first.
pub fn reference_index(scenario: &Scenario) -> usize {
    scenario.first_blf().unwrap_or(0)
}

/// A controller run as sampled data next to its continuous run.
#[derive(Debug, Clone)]
pub struct SampledComparison {
    /// Controller rate, Hz.
    pub controller_rate_hz: f64,
    /// The sampled run.
    pub run: ControllerRun,
    /// max over samples and axes of |P_sampled − P_continuous|, m.
    pub max_position_difference_m: f64,
    /// The same after the settling time, m; `None` when the runs share no sample there
    /// (one stopped before it, or the horizon is shorter).
    pub max_position_difference_after_settling_m: Option<f64>,
}

/// |P_a − P_b| of two position logs at their common samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PositionDifference {
    /// Largest |P_a − P_b| per axis, m.
    pub max_m: [f64; 3],
    /// When each axis reaches it, s.
    pub at_s: [f64; 3],
    /// Largest over the axes after the settling time, m (`None`: no common sample there).
    pub max_after_settling_m: Option<f64>,
    /// The last common sample, s.
    pub compared_until_s: f64,
}

/// `of` − `minus`, two controllers by name.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairDifference {
    /// The controller whose position is the minuend.
    pub of: String,
    /// The controller whose position is subtracted.
    pub minus: String,
    /// The difference.
    #[serde(flatten)]
    pub difference: PositionDifference,
}

impl PositionDifference {
    /// Of `a` − `b`, compared up to their first differing time.
    pub fn of(a: &[(f64, [f64; 3])], b: &[(f64, [f64; 3])], settling_time_s: f64) -> Self {
        let mut d = Self {
            max_m: [0.0; 3],
            at_s: [0.0; 3],
            max_after_settling_m: None,
            compared_until_s: 0.0,
        };
        for ((ta, pa), (tb, pb)) in a.iter().zip(b) {
            if (ta - tb).abs() > 1e-9 {
                break;
            }
            d.compared_until_s = *ta;
            for i in 0..3 {
                let e = (pa[i] - pb[i]).abs();
                if e > d.max_m[i] {
                    (d.max_m[i], d.at_s[i]) = (e, *ta);
                }
                if *ta >= settling_time_s {
                    let after = d.max_after_settling_m.get_or_insert(0.0);
                    *after = after.max(e);
                }
            }
        }
        d
    }

    /// Largest over the axes, m.
    pub fn max(&self) -> f64 {
        self.max_m.iter().copied().fold(0.0, f64::max)
    }
}

/// Runs every controller (in parallel) after checking feasibility at t = 0, keeping the
/// logs in memory.
pub fn run_comparison(scenario: &Scenario) -> Result<Comparison, ScenarioError> {
    let feasibility = check_feasibility(scenario)?;
    compare(scenario, feasibility, None, &AtomicBool::new(false)).map_err(|e| ScenarioError {
        path: String::new(),
        line: None,
        message: e.to_string(),
    })
}

/// [`run_comparison`] that ends early when `stop` becomes true, with [`Interrupted`] (the
/// Python package's Ctrl-C). A scenario that cannot start is a [`ScenarioError`].
pub fn run_comparison_until(scenario: &Scenario, stop: &AtomicBool) -> anyhow::Result<Comparison> {
    let feasibility = check_feasibility(scenario)?;
    compare(scenario, feasibility, None, stop)
}

/// Like [`run_comparison`], but the time series stream into `DIR/<controller>/timeseries.csv`
/// as the runs go (memory does not grow with the horizon); then writes the other files of
/// [`super::write_outputs_into`]. `dir` is a directory being written (new files only: a
/// staging directory of [`crate::output::transaction::OutputDir`]); [`super::run_to`] is
/// the whole transaction. The first failed write stops every run.
pub fn run_comparison_into(scenario: &Scenario, dir: &Path) -> anyhow::Result<Comparison> {
    let feasibility = check_feasibility(scenario)?;
    let comparison = compare(scenario, feasibility, Some(dir), &AtomicBool::new(false))?;
    super::write_outputs_into(dir, &comparison)?;
    Ok(comparison)
}

/// The controller rate of sampled-data settings, Hz.
fn controller_rate_hz(settings: &SimulationSettings) -> Option<f64> {
    match settings.integrator {
        Integrator::Rk4 {
            step_s,
            controller_period_steps: Some(n),
            ..
        } => Some(1.0 / (step_s * f64::from(n))),
        _ => None,
    }
}

/// The first error of `results` that caused the others (a failed write, not a run it
/// stopped).
fn first_cause<T>(results: &[&anyhow::Result<T>]) -> Option<String> {
    let mut first = None;
    for e in results.iter().filter_map(|r| r.as_ref().err()) {
        if !e.is::<StoppedBeside>() {
            return Some(format!("{e:#}"));
        }
        first.get_or_insert_with(|| format!("{e:#}"));
    }
    first
}

/// Every controller's run (each in its thread, its time series into `dir` when given) and
/// the sampled-data run of the reference controller.
type Flown = (
    Vec<anyhow::Result<super::Streamed>>,
    Option<anyhow::Result<super::Streamed>>,
);

fn fly(
    scenario: &Scenario,
    controllers: &[(&str, BuiltController)],
    dir: Option<&Path>,
    halt: Halt,
) -> Flown {
    let reference = reference_index(scenario);
    let sampled_scenario = scenario.sampled_comparison.map(|settings| Scenario {
        simulation: settings,
        ..scenario.clone()
    });
    let csv = |name: &str| dir.map(|d| d.join(name).join("timeseries.csv"));
    let keep = dir.is_none();
    let sampled_name = super::sampled_directory(controllers[reference].0);
    std::thread::scope(|s| {
        let handles: Vec<_> = controllers
            .iter()
            .map(|(name, c)| {
                let path = csv(name);
                s.spawn(move || {
                    run_streamed(scenario, name, c.controller(), path.as_deref(), keep, halt)
                })
            })
            .collect();
        let sampled = sampled_scenario.as_ref().map(|sc| {
            let (name, c) = &controllers[reference];
            let path = csv(&sampled_name);
            run_streamed(sc, name, c.controller(), path.as_deref(), keep, halt)
        });
        let runs = handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("a simulation thread panicked")))
            })
            .collect();
        (runs, sampled)
    })
}

fn compare(
    scenario: &Scenario,
    feasibility: Feasibility,
    dir: Option<&Path>,
    stop: &AtomicBool,
) -> anyhow::Result<Comparison> {
    let mut controllers = Vec::with_capacity(scenario.controllers.len());
    for (i, e) in scenario.controllers.iter().enumerate() {
        let built = e
            .build(scenario)
            .map_err(|why| anyhow::anyhow!("`controllers[{i}]` ({}): {why}", e.name))?;
        controllers.push((e.name.as_str(), built));
    }
    let failed = AtomicBool::new(false);
    let halt = Halt {
        failed: &failed,
        stop,
    };
    let (runs, sampled) = fly(scenario, &controllers, dir, halt);
    let all: Vec<&anyhow::Result<_>> = runs.iter().chain(sampled.as_ref()).collect();
    match first_cause(&all) {
        // No write failed: the runs stopped because they were asked to.
        Some(_) if stop.load(Ordering::Relaxed) && !failed.load(Ordering::Relaxed) => {
            return Err(Interrupted.into())
        }
        Some(e) => anyhow::bail!(e),
        None => {}
    }
    let flown: Vec<super::Streamed> = runs.into_iter().collect::<anyhow::Result<_>>()?;
    let mut comparison = conclude(scenario, feasibility, flown, sampled.transpose()?);
    comparison.streamed = dir.is_some();
    Ok(comparison)
}

/// What the runs show: the reference controller's position against each other one's and
/// its sampled-data run's, the verdicts, the warnings.
fn conclude(
    scenario: &Scenario,
    feasibility: Feasibility,
    flown: Vec<super::Streamed>,
    sampled: Option<super::Streamed>,
) -> Comparison {
    let reference = reference_index(scenario);
    let settling_s = scenario.metrics.settling_time_s;
    let sampled = match (sampled, scenario.sampled_comparison.as_ref()) {
        (Some(run), Some(settings)) => controller_rate_hz(settings).map(|rate| {
            let d = PositionDifference::of(&run.positions, &flown[reference].positions, settling_s);
            SampledComparison {
                controller_rate_hz: rate,
                run: run.run,
                max_position_difference_m: d.max(),
                max_position_difference_after_settling_m: d.max_after_settling_m,
            }
        }),
        _ => None,
    };
    let name = |j: usize| scenario.controllers[j].name.clone();
    let position_differences = (0..flown.len())
        .filter(|&j| j != reference)
        .map(|j| PairDifference {
            of: name(reference),
            minus: name(j),
            difference: PositionDifference::of(
                &flown[reference].positions,
                &flown[j].positions,
                settling_s,
            ),
        })
        .collect();
    let runs: Vec<ControllerRun> = flown.into_iter().map(|f| f.run).collect();
    let verdicts = match scenario.first_blf() {
        Some(p) => {
            let others: Vec<_> = (0..runs.len())
                .filter(|&j| j != p)
                .map(|j| &runs[j].metrics)
                .collect();
            verdicts::verdicts(&runs[p].metrics, &others, &scenario.metrics)
        }
        None => Vec::new(),
    };
    let mut warnings = scenario.notes.clone();
    warnings.extend(warnings_of(scenario, &runs));
    if let Some(sc) = &sampled {
        warnings.extend(sampled_warning(sc));
    }
    Comparison {
        scenario: scenario.clone(),
        feasibility,
        runs,
        verdicts,
        sampled,
        position_differences,
        warnings,
        streamed: false,
    }
}
