//! The paper's experiment: the proposed controller and the baseline on one scenario, with
//! metrics, verdicts and the files of `helictl run`.

use crate::control::{Backstepping, Controller};
use crate::output::metrics::{MetricsAccumulator, RunMetrics};
use crate::output::timeseries::TimeseriesWriter;
use crate::output::verdicts::{self, Verdict};
use crate::scenario::{check_feasibility, Feasibility, Scenario, ScenarioError};
use crate::sim::{lanes, simulate, simulate_with, ClosedLoop, Flow, RunResult};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

mod files;
mod table;

pub use files::{run_to, sampled_directory, write_outputs, write_outputs_into};
pub use table::summary_table;

/// One controller's run and its metrics.
#[derive(Debug, Clone)]
pub struct ControllerRun {
    /// The log and status.
    pub result: RunResult,
    /// Its metrics.
    pub metrics: RunMetrics,
    /// The first (t, altitude) in s and m at which the run flew outside the Dryden
    /// low-altitude model's 10–1000 ft with its turbulence in the loop (σ and L then hold
    /// the nearer end's values), if it did.
    pub left_turbulence_model: Option<(f64, f64)>,
}

/// Proposed vs baseline on one scenario.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The scenario.
    pub scenario: Scenario,
    /// Constrained errors at t = 0.
    pub feasibility: Feasibility,
    /// The proposed BLF controller.
    pub proposed: ControllerRun,
    /// The baseline backstepping controller.
    pub baseline: ControllerRun,
    /// Verdicts on the paper's claims.
    pub verdicts: Vec<Verdict>,
    /// The proposed controller as sampled data, when the scenario asks for it.
    pub sampled: Option<SampledComparison>,
    /// P_proposed − P_baseline at their common logged samples.
    pub position_difference: PositionDifference,
    /// Plain-words warnings (stops, barrier crossings, unmet theorem conditions).
    pub warnings: Vec<String>,
    /// The time series went straight to files (`run_comparison_into`); the runs' `samples`
    /// are empty.
    pub streamed: bool,
}

/// The proposed controller run as sampled data next to its continuous run.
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

/// The proposed controller of a scenario.
pub fn proposed_controller(scenario: &Scenario) -> Backstepping {
    scenario.proposed_controller()
}

/// The baseline controller of a scenario.
pub fn baseline_controller(scenario: &Scenario) -> Backstepping {
    Backstepping {
        barrier: scenario.controller.baseline,
        ..Backstepping::baseline(scenario.controller.model, scenario.controller.gains)
    }
}

/// `controller` wired to the scenario's plant, reference and disturbances.
pub fn closed_loop<'a>(scenario: &'a Scenario, controller: &'a dyn Controller) -> ClosedLoop<'a> {
    scenario.closed_loop(controller)
}

/// Simulates `controller` on the scenario's plant, reference and disturbances.
pub fn run_controller(scenario: &Scenario, controller: &dyn Controller) -> RunResult {
    simulate(
        &closed_loop(scenario, controller),
        &scenario.initial,
        &scenario.simulation,
    )
}

/// A run stopped because a run beside it failed to write its output.
#[derive(Debug, thiserror::Error)]
#[error("stopped: a run beside it failed to write its output")]
struct StoppedBeside;

/// What stops the runs of one comparison: a failed write in any of them, or the caller.
#[derive(Clone, Copy)]
struct Halt<'a> {
    failed: &'a AtomicBool,
    stop: &'a AtomicBool,
}

impl Halt<'_> {
    fn now(&self) -> bool {
        self.failed.load(Ordering::Relaxed) || self.stop.load(Ordering::Relaxed)
    }
}

/// The metrics accumulator of `controller` on `scenario`: the BLF family's (with Theorem 1
/// and its barrier kind's Lyapunov terms) for a [`Backstepping`], any controller's otherwise.
fn accumulator_for(scenario: &Scenario, controller: &dyn Controller) -> MetricsAccumulator {
    match controller.as_backstepping() {
        Some(b) => {
            MetricsAccumulator::new(&scenario.controller.gains, b.barrier, &scenario.metrics)
        }
        None => MetricsAccumulator::for_any_controller(
            &scenario.controller.gains.bounds,
            &scenario.metrics,
        ),
    }
}

/// One run of `controller` on the scenario with its log kept in memory and its metrics
/// (those of [`run_metrics`] for a [`Backstepping`], of [`run_metrics_of`] otherwise). When
/// `stop` becomes true the run ends at once with an error: nothing is returned of it.
pub fn run_kept(
    scenario: &Scenario,
    controller: &dyn Controller,
    stop: &AtomicBool,
) -> anyhow::Result<ControllerRun> {
    let failed = AtomicBool::new(false);
    let halt = Halt {
        failed: &failed,
        stop,
    };
    match run_streamed(scenario, controller, None, true, halt) {
        Ok(s) => Ok(s.run),
        Err(_) if stop.load(Ordering::Relaxed) => Err(Interrupted.into()),
        Err(e) => Err(e),
    }
}

/// The runs were asked to stop before they were complete.
#[derive(Debug, thiserror::Error)]
#[error("interrupted: the runs were asked to stop")]
pub struct Interrupted;

/// One run streamed through the metrics, optionally into a CSV file and optionally kept.
struct Streamed {
    run: ControllerRun,
    positions: Vec<(f64, [f64; 3])>,
}

/// The first point (t, altitude) at which a run flew outside the Dryden low-altitude
/// model's 10–1000 ft while its turbulence followed the flight, if it did.
fn left_turbulence_model(
    scenario: &Scenario,
) -> impl FnMut(&crate::sim::LogSample) -> Option<(f64, f64)> {
    let in_loop = scenario.disturbance.wind.as_ref().is_some_and(|w| {
        matches!(
            w.turbulence,
            Some(crate::disturbance::Turbulence::InLoop(_))
        )
    });
    let mut first = None;
    move |s| {
        if in_loop && first.is_none() && !crate::disturbance::dryden::within_model(s.air.altitude_m)
        {
            first = Some((s.t_s, s.air.altitude_m));
        }
        first
    }
}

fn run_streamed(
    scenario: &Scenario,
    controller: &dyn Controller,
    csv: Option<&Path>,
    keep: bool,
    halt: Halt,
) -> anyhow::Result<Streamed> {
    let mut acc = accumulator_for(scenario, controller);
    let mut writer = csv.map(TimeseriesWriter::create).transpose()?;
    let mut write_error: Option<anyhow::Error> = None;
    let mut samples = Vec::new();
    let mut positions = Vec::new();
    let mut outside = left_turbulence_model(scenario);
    let mut left = None;
    let mut result = simulate_with(
        &closed_loop(scenario, controller),
        &scenario.initial,
        &scenario.simulation,
        &mut |s| {
            acc.push(s);
            left = outside(s);
            if s.row {
                if let Some(w) = writer.as_mut() {
                    if let Err(e) = w.push(s) {
                        write_error = Some(e);
                        halt.failed.store(true, Ordering::Relaxed);
                    }
                }
                if keep {
                    samples.push(*s);
                }
                positions.push((s.t_s, [s.state[0], s.state[1], s.state[2]]));
            }
            // The first failed write, here or in a run beside this one, or a stop request,
            // stops the run.
            if halt.now() {
                Flow::Break(())
            } else {
                Flow::Continue(())
            }
        },
    );
    if let Some(e) = write_error {
        return Err(e);
    }
    if halt.now() {
        return Err(StoppedBeside.into());
    }
    if let Some(w) = writer {
        w.finish()?;
    }
    result.samples = samples;
    let metrics = acc.finish(&result.controller, &result.status, result.rhs_evaluations);
    Ok(Streamed {
        run: ControllerRun {
            result,
            metrics,
            left_turbulence_model: left,
        },
        positions,
    })
}

/// The metrics of one run, without keeping its history (Monte Carlo).
pub fn run_metrics(scenario: &Scenario, controller: &Backstepping) -> RunMetrics {
    let acc = MetricsAccumulator::new(
        &scenario.controller.gains,
        controller.barrier,
        &scenario.metrics,
    );
    metrics_into(scenario, controller, acc)
}

/// The metrics of any controller (your own, say) on the scenario's plant, reference,
/// disturbances and simulation settings: every metric of `helictl run`, from the
/// controller's telemetry (see [`crate::control::Telemetry::of_outputs`]), with barrier
/// usage against the scenario's bounds and without Theorem 1's conditions (those are the
/// BLF controller's). Its history is not kept.
pub fn run_metrics_of(scenario: &Scenario, controller: &dyn Controller) -> RunMetrics {
    let acc = MetricsAccumulator::for_any_controller(
        &scenario.controller.gains.bounds,
        &scenario.metrics,
    );
    metrics_into(scenario, controller, acc)
}

/// [`run_metrics`] of `LANES` runs advanced together in SIMD lanes
/// ([`crate::sim::lanes`]): the same metrics, bit for bit, in less time. `None` (nothing
/// run) unless every run is [`lanes::eligible`] with the same simulation settings.
/// `table`: the time grid's trigonometry, computed once for many batches
/// ([`lanes::TimeTable`]; the same metrics with or without).
pub fn run_metrics_lanes(
    scenarios: [&Scenario; lanes::LANES],
    controllers: [&Backstepping; lanes::LANES],
    table: Option<&lanes::TimeTable>,
) -> Option<[RunMetrics; lanes::LANES]> {
    let settings = scenarios[0].simulation;
    let loops: [ClosedLoop; lanes::LANES] =
        std::array::from_fn(|i| closed_loop(scenarios[i], controllers[i]));
    let runs: [lanes::LaneRun; lanes::LANES] = std::array::from_fn(|i| lanes::LaneRun {
        closed_loop: &loops[i],
        controller: controllers[i],
        initial: &scenarios[i].initial,
    });
    let same_settings = scenarios.iter().all(|s| s.simulation == settings);
    if !same_settings || !lanes::batchable(&runs, &settings) {
        return None;
    }
    let shared = lanes::Shared {
        reference: scenarios
            .iter()
            .all(|s| s.reference == scenarios[0].reference)
            .then_some(&scenarios[0].reference),
        table,
    };
    let mut accs: [MetricsAccumulator; lanes::LANES] = std::array::from_fn(|i| {
        MetricsAccumulator::new(
            &scenarios[i].controller.gains,
            controllers[i].barrier,
            &scenarios[i].metrics,
        )
    });
    let results = {
        let mut pushes = accs.each_mut().map(|acc| {
            move |s: &crate::sim::LogSample| {
                acc.push(s);
                Flow::Continue(())
            }
        });
        let mut sinks = pushes.each_mut().map(|p| p as &mut crate::sim::Sink);
        lanes::simulate_lanes(&runs, &settings, shared, &mut sinks)
    };
    let metrics: Vec<RunMetrics> = results
        .iter()
        .zip(accs)
        .map(|(r, acc)| acc.finish(&r.controller, &r.status, r.rhs_evaluations))
        .collect();
    metrics.try_into().ok()
}

/// Simulates `controller`, streaming every point the integrator accepts into `acc`.
fn metrics_into(
    scenario: &Scenario,
    controller: &dyn Controller,
    mut acc: MetricsAccumulator,
) -> RunMetrics {
    let result = simulate_with(
        &closed_loop(scenario, controller),
        &scenario.initial,
        &scenario.simulation,
        &mut |s| {
            acc.push(s);
            Flow::Continue(())
        },
    );
    acc.finish(&result.controller, &result.status, result.rhs_evaluations)
}

/// Runs both controllers (in parallel) after checking feasibility at t = 0, keeping the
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
/// [`write_outputs_into`]. `dir` is a directory being written (new files only: a staging
/// directory of [`crate::output::transaction::OutputDir`]); [`run_to`] is the whole
/// transaction. The first failed write stops every run.
pub fn run_comparison_into(scenario: &Scenario, dir: &Path) -> anyhow::Result<Comparison> {
    let feasibility = check_feasibility(scenario)?;
    let comparison = compare(scenario, feasibility, Some(dir), &AtomicBool::new(false))?;
    write_outputs_into(dir, &comparison)?;
    Ok(comparison)
}

fn compare(
    scenario: &Scenario,
    feasibility: Feasibility,
    dir: Option<&Path>,
    stop: &AtomicBool,
) -> anyhow::Result<Comparison> {
    let proposed = proposed_controller(scenario);
    let baseline = baseline_controller(scenario);
    let sampled_scenario = scenario.sampled_comparison.map(|settings| Scenario {
        simulation: settings,
        ..scenario.clone()
    });
    let csv = |name: String| dir.map(|d| d.join(name).join("timeseries.csv"));
    let keep = dir.is_none();
    let (p_csv, b_csv) = (
        csv(proposed.name().to_string()),
        csv(baseline.name().to_string()),
    );
    let s_csv = csv(sampled_directory(proposed.name()));
    let failed = AtomicBool::new(false);
    let halt = Halt {
        failed: &failed,
        stop,
    };
    let (p, b, sampled) = std::thread::scope(|s| {
        let baseline_run =
            s.spawn(|| run_streamed(scenario, &baseline, b_csv.as_deref(), keep, halt));
        let sampled_run = s.spawn(|| {
            sampled_scenario
                .as_ref()
                .map(|sc| run_streamed(sc, &proposed, s_csv.as_deref(), keep, halt))
        });
        let p = run_streamed(scenario, &proposed, p_csv.as_deref(), keep, halt);
        (p, baseline_run.join(), sampled_run.join())
    });
    let panicked = || anyhow::anyhow!("a simulation thread panicked");
    let b = b.unwrap_or_else(|_| Err(panicked()));
    let sampled = sampled.unwrap_or_else(|_| Some(Err(panicked())));
    // The write that failed first is the cause; the runs it stopped only say so.
    let cause = {
        let errors = [p.as_ref().err(), b.as_ref().err()]
            .into_iter()
            .chain(sampled.as_ref().map(|r| r.as_ref().err()))
            .flatten();
        let mut first = None;
        for e in errors {
            if !e.is::<StoppedBeside>() {
                first = Some(format!("{e:#}"));
                break;
            }
            first.get_or_insert_with(|| format!("{e:#}"));
        }
        first
    };
    match cause {
        // No write failed: the runs stopped because they were asked to.
        Some(_) if stop.load(Ordering::Relaxed) && !failed.load(Ordering::Relaxed) => {
            return Err(Interrupted.into())
        }
        Some(e) => anyhow::bail!(e),
        None => {}
    }
    let (p, b) = (p?, b?);
    let sampled = sampled.transpose()?;
    let settings = &scenario.metrics;
    let sampled = match (sampled, scenario.sampled_comparison) {
        (
            Some(run),
            Some(crate::sim::SimulationSettings {
                integrator:
                    crate::sim::Integrator::Rk4 {
                        step_s,
                        controller_period_steps: Some(n),
                        ..
                    },
                ..
            }),
        ) => {
            let d = PositionDifference::of(&run.positions, &p.positions, settings.settling_time_s);
            Some(SampledComparison {
                controller_rate_hz: 1.0 / (step_s * f64::from(n)),
                run: run.run,
                max_position_difference_m: d.max(),
                max_position_difference_after_settling_m: d.max_after_settling_m,
            })
        }
        _ => None,
    };
    let position_difference =
        PositionDifference::of(&p.positions, &b.positions, settings.settling_time_s);
    let (proposed, baseline) = (p.run, b.run);
    let verdicts = verdicts::verdicts(&proposed.metrics, &baseline.metrics, settings);
    let mut warnings = scenario.notes.clone();
    warnings.extend(warnings_of(&proposed, &baseline));
    if let Some(sc) = &sampled {
        if let (Some(t), Some(reason)) = (sc.run.metrics.stop_time_s, &sc.run.metrics.stop_reason) {
            warnings.push(format!(
                "the sampled-data {} run at {} Hz STOPPED at t = {t:.4} s: {reason}; its difference from the continuous run is measured up to the stop only{}",
                sc.run.metrics.controller,
                sc.controller_rate_hz,
                if sc.max_position_difference_after_settling_m.is_none() {
                    ", and not after the settling time"
                } else {
                    ""
                }
            ));
        }
    }
    Ok(Comparison {
        scenario: scenario.clone(),
        feasibility,
        proposed,
        baseline,
        verdicts,
        sampled,
        position_difference,
        warnings,
        streamed: dir.is_some(),
    })
}

/// What the warnings say of one run alone, calling it `name`: that its turbulence left the
/// Dryden model's altitudes, and that it stopped (when and why).
pub fn run_warnings(name: &str, run: &ControllerRun) -> Vec<String> {
    let mut w = Vec::new();
    if let Some((t, altitude)) = run.left_turbulence_model {
        w.push(format!(
            "the {name} run flew {altitude:.3} m above ground at t = {t:.3} s, outside the Dryden low-altitude model's 10–1000 ft (3.05–305 m): from there its turbulence takes σ and L of the nearer end"
        ));
    }
    if let (Some(t), Some(reason)) = (run.metrics.stop_time_s, &run.metrics.stop_reason) {
        w.push(format!(
            "the {name} run STOPPED at t = {t:.4} s: {reason} (data up to the stop is kept)"
        ));
    }
    w
}

fn warnings_of(proposed: &ControllerRun, baseline: &ControllerRun) -> Vec<String> {
    let mut w: Vec<String> = [proposed, baseline]
        .into_iter()
        .flat_map(|run| run_warnings(&run.metrics.controller, run))
        .collect();
    for b in &proposed.metrics.barriers {
        if let Some(t) = b.first_crossing_s {
            w.push(format!(
                "the proposed controller's {} reached its barrier kb = {} at t = {t:.3} s",
                b.error, b.bound
            ));
        }
    }
    let crossed: Vec<String> = baseline
        .metrics
        .barriers
        .iter()
        .filter(|b| b.max_usage >= 1.0)
        .map(|b| format!("{} ({:.2}×kb)", b.error, b.max_usage))
        .collect();
    if !crossed.is_empty() {
        w.push(format!(
            "the baseline ({}) exceeds the bounds of {}",
            baseline.metrics.controller,
            crossed.join(", ")
        ));
    }
    if let Some(th) = &proposed.metrics.theorem1 {
        if !th.constant_conditions_hold {
            w.push(format!(
                "Theorem 1's constant conditions fail: sup k̄7..k̄12 = {:?}",
                th.kbar_7_to_12_sup
            ));
        }
        let failing: Vec<String> = th
            .state_condition_min_margin
            .iter()
            .enumerate()
            .filter(|(_, m)| **m < 0.0)
            .map(|(j, _)| format!("k{}", j + 1))
            .collect();
        if !failing.is_empty() {
            w.push(format!(
                "Theorem 1's state-dependent conditions k_j ≥ 1/(kb_j² − e_j²) fail for {} (the run is not covered by the theorem's proof)",
                failing.join(", ")
            ));
        }
    }
    w
}
