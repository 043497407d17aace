//! The experiment: a scenario's controllers (the proposed BLF and the baseline unless it
//! lists others) on one flight, with metrics, verdicts and the files of `helictl run`.

use crate::control::{Backstepping, Controller, Timing};
use crate::output::metrics::{LaneAccumulator, MetricsAccumulator, RunMetrics};
use crate::output::timeseries::TimeseriesWriter;
use crate::scenario::Scenario;
use crate::sim::lanes::BatchClass;
use crate::sim::{lanes, simulate, simulate_with, ClosedLoop, Flow, RunResult, SimulationSettings};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

mod compare;
mod files;
mod table;
mod warnings;

pub use compare::{
    reference_index, run_comparison, run_comparison_into, run_comparison_until, Comparison,
    PairDifference, PositionDifference, SampledComparison,
};
pub use files::{run_to, sampled_directory, write_outputs, write_outputs_into};
pub use table::summary_table;
pub use warnings::run_warnings;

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
        Some(b) => MetricsAccumulator::new(&b.gains, b.barrier, &scenario.metrics),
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
    match run_streamed(scenario, controller.name(), controller, None, true, halt) {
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

/// `controller` on `scenario`, its log and metrics under `name`.
fn run_streamed(
    scenario: &Scenario,
    name: &str,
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
    result.controller = name.to_string();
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
    let acc = MetricsAccumulator::new(&controller.gains, controller.barrier, &scenario.metrics);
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

/// `runs` split into batches that fly together: runs of one [`BatchClass`] and the same
/// simulation settings, at most [`lanes::LANES`] a batch, each batch in the order its runs
/// come and the batches in the order of their first runs; a run of no batch class is a
/// batch of its own. Indices into `runs`, each in exactly one batch.
pub fn batches_of(runs: &[(&Scenario, &dyn Controller)]) -> Vec<Vec<usize>> {
    let mut batches: Vec<((BatchClass, SimulationSettings), Vec<usize>)> = Vec::new();
    for (i, (scenario, controller)) in runs.iter().enumerate() {
        let settings = scenario.simulation;
        let cl = closed_loop(scenario, *controller);
        let key = (
            BatchClass::of(&cl, controller.real_law(), &settings),
            settings,
        );
        let open = key.0.batches().then(|| {
            batches
                .iter_mut()
                .find(|(k, batch)| *k == key && batch.len() < lanes::LANES)
        });
        match open.flatten() {
            Some((_, batch)) => batch.push(i),
            None => batches.push((key, vec![i])),
        }
    }
    batches.into_iter().map(|(_, batch)| batch).collect()
}

/// [`run_metrics`] of `LANES` runs advanced together in SIMD lanes
/// ([`crate::sim::lanes`]): the same metrics, bit for bit, in less time. `None` (nothing
/// run) unless every run is [`lanes::eligible`] with the same simulation settings.
/// `table`: the time grid's trigonometry, computed once for many batches
/// ([`lanes::TimeTable`]; the same metrics with or without).
pub fn run_metrics_lanes(
    scenarios: [&Scenario; lanes::LANES],
    controllers: [&dyn Controller; lanes::LANES],
    table: Option<&lanes::TimeTable>,
) -> Option<[RunMetrics; lanes::LANES]> {
    let settings = scenarios[0].simulation;
    let same_settings = scenarios.iter().all(|s| s.simulation == settings);
    if same_settings && controllers.iter().all(|c| c.timing() == Timing::Discrete) {
        return run_metrics_held(scenarios, controllers, table);
    }
    let laws: Vec<_> = controllers
        .iter()
        .map(|c| c.real_law())
        .collect::<Option<_>>()?;
    let loops: [ClosedLoop; lanes::LANES] =
        std::array::from_fn(|i| closed_loop(scenarios[i], controllers[i]));
    let runs: [lanes::LaneRun; lanes::LANES] = std::array::from_fn(|i| lanes::LaneRun {
        closed_loop: &loops[i],
        controller: laws[i],
        initial: &scenarios[i].initial,
    });
    if !same_settings || !lanes::batchable(&runs, &settings) {
        return None;
    }
    let shared = shared_of(&scenarios, table);
    let accs: [MetricsAccumulator; lanes::LANES] =
        std::array::from_fn(|i| accumulator_for(scenarios[i], controllers[i]));
    let (results, accs) = match LaneAccumulator::gather(accs) {
        Ok(mut on_lanes) => (
            lanes::simulate_lanes_into(&runs, &settings, shared, &mut on_lanes),
            on_lanes.finish(),
        ),
        Err(mut accs) => {
            let results = into_accumulators(&mut accs, |sinks| {
                lanes::simulate_lanes(&runs, &settings, shared, sinks)
            });
            (results, accs)
        }
    };
    finished(&results, accs)
}

/// [`run_metrics_lanes`] of a batch of `runs`: as many as a batch has lanes, or fewer but
/// more than half as many, the lanes left over flying copies of the last run (their metrics
/// dropped; a batch of four costs about two runs on one lane). `None` (nothing run) for
/// fewer or more runs, or where [`run_metrics_lanes`] refuses them.
pub fn run_metrics_padded(
    runs: &[(&Scenario, &dyn Controller)],
    table: Option<&lanes::TimeTable>,
) -> Option<Vec<RunMetrics>> {
    if runs.len() * 2 <= lanes::LANES || runs.len() > lanes::LANES {
        return None;
    }
    let lane = |i: usize| runs[i.min(runs.len() - 1)];
    let scenarios = std::array::from_fn(|i| lane(i).0);
    let controllers = std::array::from_fn(|i| lane(i).1);
    let metrics = run_metrics_lanes(scenarios, controllers, table)?;
    Some(metrics.into_iter().take(runs.len()).collect())
}

/// What the runs of a batch share: the reference, when they follow one, and `table`.
fn shared_of<'a>(
    scenarios: &[&'a Scenario; lanes::LANES],
    table: Option<&'a lanes::TimeTable>,
) -> lanes::Shared<'a> {
    let first = &scenarios[0].reference;
    lanes::Shared {
        reference: scenarios
            .iter()
            .all(|s| s.reference == *first)
            .then_some(first),
        table,
    }
}

/// `fly` with one sink per accumulator, each pushing every point it is handed into its own.
fn into_accumulators<R>(
    accs: &mut [MetricsAccumulator; lanes::LANES],
    fly: impl FnOnce(&mut [&mut crate::sim::Sink; lanes::LANES]) -> R,
) -> R {
    let mut pushes = accs.each_mut().map(|acc| {
        move |s: &crate::sim::LogSample| {
            acc.push(s);
            Flow::Continue(())
        }
    });
    fly(&mut pushes.each_mut().map(|p| p as &mut crate::sim::Sink))
}

/// Each run's metrics, from its result and its accumulator.
fn finished(
    results: &[RunResult; lanes::LANES],
    accs: [MetricsAccumulator; lanes::LANES],
) -> Option<[RunMetrics; lanes::LANES]> {
    let metrics: Vec<RunMetrics> = results
        .iter()
        .zip(accs)
        .map(|(r, acc)| acc.finish(&r.controller, &r.status, r.rhs_evaluations))
        .collect();
    metrics.try_into().ok()
}

/// [`run_metrics_lanes`] for discrete-time controllers: the runs' held steps on the lanes
/// (`lanes::simulate_held`), every point to its run's accumulator.
fn run_metrics_held(
    scenarios: [&Scenario; lanes::LANES],
    controllers: [&dyn Controller; lanes::LANES],
    table: Option<&lanes::TimeTable>,
) -> Option<[RunMetrics; lanes::LANES]> {
    let loops: [ClosedLoop; lanes::LANES] =
        std::array::from_fn(|i| closed_loop(scenarios[i], controllers[i]));
    let loops = loops.each_ref();
    let settings = &scenarios[0].simulation;
    let mut accs: [MetricsAccumulator; lanes::LANES] =
        std::array::from_fn(|i| accumulator_for(scenarios[i], controllers[i]));
    let (shared, initial) = (shared_of(&scenarios, table), scenarios.map(|s| &s.initial));
    let every = crate::sim::run::Points::Every;
    let results = into_accumulators(&mut accs, |sinks| {
        lanes::simulate_held(&loops, initial, settings, shared, every, sinks)
    })?;
    finished(&results, accs)
}

/// Simulates `controller`, streaming every point the integrator accepts into `acc` (folded
/// on one lane when the run flies on the lanes, as a batch folds its runs').
fn metrics_into(
    scenario: &Scenario,
    controller: &dyn Controller,
    acc: MetricsAccumulator,
) -> RunMetrics {
    let cl = closed_loop(scenario, controller);
    let settings = &scenario.simulation;
    let on_a_lane = controller.real_law().map(|law| lanes::LaneRun {
        closed_loop: &cl,
        controller: law,
        initial: &scenario.initial,
    });
    let (result, [acc]) = match on_a_lane.filter(|run| lanes::eligible(run, settings)) {
        Some(run) => match LaneAccumulator::gather([acc]) {
            Ok(mut on_lane) => {
                let shared = lanes::Shared::default();
                let [result] = lanes::simulate_lanes_into(&[run], settings, shared, &mut on_lane);
                (result, on_lane.finish())
            }
            Err([acc]) => scalar_metrics_into(&cl, scenario, acc),
        },
        None => scalar_metrics_into(&cl, scenario, acc),
    };
    acc.finish(&result.controller, &result.status, result.rhs_evaluations)
}

/// `cl` with every point's sample pushed into `acc`.
fn scalar_metrics_into(
    cl: &ClosedLoop,
    scenario: &Scenario,
    mut acc: MetricsAccumulator,
) -> (RunResult, [MetricsAccumulator; 1]) {
    let result = simulate_with(cl, &scenario.initial, &scenario.simulation, &mut |s| {
        acc.push(s);
        Flow::Continue(())
    });
    (result, [acc])
}
