//! The lane engine gives every run the scalar engine's results, bit for bit: the log, the
//! status (stop time and cause), the evaluation count, the metrics folded on the lanes —
//! failures included.

mod common;

use helictl::control::{Controller, RealLaw};
use helictl::experiment::{baseline_controller, closed_loop, proposed_controller};
use helictl::output::metrics::{LaneAccumulator, MetricsAccumulator, RunMetrics};
use helictl::scenario::Scenario;
use helictl::scenario::{BuiltController, ControllerEntry, ControllerKind};
use helictl::scenario::{LINEAR_POLES_PER_S, LINEAR_YAW_POLES_PER_S};
use helictl::sim::lanes::{eligible, simulate_lanes_counted, simulate_lanes_into};
use helictl::sim::lanes::{LaneRun, Shared, TimeTable, LANES};
use helictl::sim::run::Points;
use helictl::sim::{simulate, simulate_reference, simulate_reference_with, LogSample, RunStatus};

fn draws(horizon_s: f64) -> Vec<Scenario> {
    draws_at(horizon_s, 1000.0)
}

fn draws_at(horizon_s: f64, controller_rate_hz: f64) -> Vec<Scenario> {
    draws_with(horizon_s, controller_rate_hz, "")
}

/// The Monte Carlo draws of `scenarios/montecarlo-paper.toml` with `extra` TOML appended.
fn draws_with(horizon_s: f64, controller_rate_hz: f64, extra: &str) -> Vec<Scenario> {
    common::monte_carlo_draws(horizon_s, controller_rate_hz, extra, 5)
}

/// Compares lanes and scalar runs; returns the steps the scalar path redid per lane.
fn compare(scenarios: &[Scenario], baseline: bool, shared_reference: bool) -> [u64; LANES] {
    let controllers: Vec<_> = scenarios
        .iter()
        .map(|s| {
            if baseline {
                baseline_controller(s)
            } else {
                proposed_controller(s)
            }
        })
        .collect();
    let controllers: Vec<&dyn Controller> = controllers.iter().map(|c| c as _).collect();
    compare_controllers(scenarios, &controllers, shared_reference)
}

/// [`compare`] with any controllers whose law is written over `Real`.
fn compare_controllers(
    scenarios: &[Scenario],
    controllers: &[&dyn Controller],
    shared_reference: bool,
) -> [u64; LANES] {
    let loops: Vec<_> = scenarios
        .iter()
        .zip(controllers)
        .map(|(s, c)| closed_loop(s, *c))
        .collect();
    let runs: [LaneRun; LANES] = std::array::from_fn(|i| LaneRun {
        closed_loop: &loops[i],
        controller: controllers[i].real_law().unwrap(),
        initial: &scenarios[i].initial,
    });
    let settings = scenarios[0].simulation;
    assert!(runs.iter().all(|r| eligible(r, &settings)));
    // Without and with the time grid's trigonometry table (as a Monte Carlo shares it).
    let bank = helictl::disturbance::SinusoidBank::new(&scenarios[0].disturbance.sinusoids);
    let table = TimeTable::new(&settings, &scenarios[0].reference, bank.frequencies());
    assert!(table.is_some());
    let mut redone_each = Vec::new();
    for table in [None, table.as_ref()] {
        let shared = Shared {
            reference: shared_reference.then_some(&scenarios[0].reference),
            table,
        };
        redone_each.push(compare_with(&runs, &loops, scenarios, &settings, shared));
    }
    assert_eq!(redone_each[0], redone_each[1]);
    redone_each[0]
}

fn compare_with(
    runs: &[LaneRun; LANES],
    loops: &[helictl::sim::ClosedLoop],
    scenarios: &[Scenario],
    settings: &helictl::sim::SimulationSettings,
    shared: Shared,
) -> [u64; LANES] {
    let (results, redone, logs) = fly_lanes(runs, settings, shared, Points::Every);
    // A sink that takes the rows alone gets the same rows of the same runs.
    let (row_results, row_redone, rows) = fly_lanes(runs, settings, shared, Points::Rows);
    for i in 0..LANES {
        assert_eq!(row_results[i].status, results[i].status, "lane {i}");
        assert_eq!(row_results[i].rhs_evaluations, results[i].rhs_evaluations);
        assert_eq!(row_results[i].steps, results[i].steps, "lane {i}");
        assert_eq!(row_redone[i], redone[i], "lane {i}");
        let every_row: Vec<&LogSample> = logs[i].iter().filter(|s| s.row).collect();
        assert_eq!(rows[i].len(), every_row.len(), "lane {i}");
        assert!(
            rows[i].iter().all(|s| s.row),
            "lane {i}: a point between rows"
        );
        for (r, e) in rows[i].iter().zip(every_row) {
            same_sample(r, e);
        }
    }
    let lane_metrics = metrics_on_lanes(runs, settings, shared, scenarios);
    for i in 0..LANES {
        // Every point, rows of the log or not.
        let mut points = Vec::new();
        let mut scalar =
            simulate_reference_with(&loops[i], &scenarios[i].initial, settings, &mut |s| {
                points.push(*s);
                helictl::sim::Flow::Continue(())
            });
        scalar.samples = points;
        assert_eq!(results[i].status, scalar.status, "lane {i}");
        // A run that flies through never leaves the lanes; one that stops is redone by the
        // scalar path in the step it stops in at most.
        let limit = u64::from(scalar.status != RunStatus::Completed);
        assert!(redone[i] <= limit, "lane {i}: {} steps redone", redone[i]);
        assert_eq!(
            results[i].rhs_evaluations, scalar.rhs_evaluations,
            "lane {i}"
        );
        assert_eq!(results[i].steps, scalar.steps, "lane {i}");
        assert_eq!(logs[i].len(), scalar.samples.len(), "lane {i}");
        // The metrics folded on the lanes are those of the scalar run's points.
        let mut acc = accumulator(&scenarios[i], runs[i].controller);
        scalar.samples.iter().for_each(|s| acc.push(s));
        let scalar_metrics = acc.finish(&scalar.controller, &scalar.status, scalar.rhs_evaluations);
        assert_eq!(
            format!("{:?}", lane_metrics[i]),
            format!("{scalar_metrics:?}"),
            "lane {i}: metrics"
        );
        for (l, s) in logs[i].iter().zip(&scalar.samples) {
            assert_eq!(l.t_s.to_bits(), s.t_s.to_bits());
            for j in 0..l.state.len() {
                assert_eq!(
                    l.state[j].to_bits(),
                    s.state[j].to_bits(),
                    "lane {i}, t = {} s, state {j}",
                    s.t_s
                );
            }
            same_sample(l, s);
        }
    }
    redone
}

/// The metrics accumulator `helictl` gives a run of `controller` on `s`.
fn accumulator(s: &Scenario, controller: RealLaw) -> MetricsAccumulator {
    match controller.backstepping() {
        Some(b) => MetricsAccumulator::new(&b.gains, b.barrier, &s.metrics),
        None => MetricsAccumulator::for_any_controller(&s.controller.gains.bounds, &s.metrics),
    }
}

/// Each lane's metrics, folded on the lanes ([`LaneAccumulator`]).
fn metrics_on_lanes(
    runs: &[LaneRun; LANES],
    settings: &helictl::sim::SimulationSettings,
    shared: Shared,
    scenarios: &[Scenario],
) -> [RunMetrics; LANES] {
    let accs = std::array::from_fn(|i| accumulator(&scenarios[i], runs[i].controller));
    let Ok(mut on_lanes) = LaneAccumulator::gather(accs) else {
        panic!("the draws share their metrics settings");
    };
    let results = simulate_lanes_into(runs, settings, shared, &mut on_lanes);
    let accs = on_lanes.finish();
    std::array::from_fn(|i| {
        let r = &results[i];
        accs[i]
            .clone()
            .finish(&r.controller, &r.status, r.rhs_evaluations)
    })
}

/// A sink that keeps every sample it is handed in `log`.
fn keep(log: &mut Vec<LogSample>) -> impl FnMut(&LogSample) -> helictl::sim::Flow + '_ {
    move |s: &LogSample| {
        log.push(*s);
        helictl::sim::Flow::Continue(())
    }
}

/// The lanes' results, redone steps and the samples each sink was handed.
fn fly_lanes(
    runs: &[LaneRun; LANES],
    settings: &helictl::sim::SimulationSettings,
    shared: Shared,
    points: Points,
) -> (
    [helictl::sim::RunResult; LANES],
    [u64; LANES],
    [Vec<LogSample>; LANES],
) {
    let mut logs: [Vec<LogSample>; LANES] = std::array::from_fn(|_| Vec::new());
    let [a, b, c, d] = &mut logs;
    let (results, redone) = {
        let (mut sa, mut sb, mut sc, mut sd) = (keep(a), keep(b), keep(c), keep(d));
        simulate_lanes_counted(
            runs,
            settings,
            shared,
            points,
            &mut [&mut sa, &mut sb, &mut sc, &mut sd],
        )
    };
    (results, redone, logs)
}

/// Every field of two logged samples, bit for bit (`{:?}` of an `f64` is its shortest
/// round-trip form: two values print alike exactly when their bits agree, NaN aside).
fn same_sample(a: &LogSample, b: &LogSample) {
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "t = {} s", b.t_s);
}

#[test]
fn lanes_equal_scalar_runs_on_monte_carlo_draws() {
    compare(&draws(3.0), false, true);
    compare(&draws(3.0), true, true);
    compare(&draws(3.0), false, false);
}

/// A controller sampled every fourth step (the hold spans RK4 steps), and runs that follow
/// different references.
#[test]
fn lanes_equal_scalar_runs_with_a_slower_controller_and_own_references() {
    compare(&draws_at(2.0, 250.0), false, true);
    let mut s = draws(2.0);
    if let helictl::reference::ReferenceKind::Helix(h) = &mut s[3].reference {
        h.radius_m = 9.0;
    }
    compare(&s, false, false);
    compare(&s, true, false);
}

/// The disturbance sums on the lanes: a lane without a phase where the others have one,
/// steps and a constant in some lanes, and (falling back to per-lane sums) a lane with an
/// extra term — each lane's d1, d2 (logged) and flight as its scalar run.
#[test]
fn lanes_sum_each_runs_disturbance() {
    use helictl::disturbance::{Sinusoid, StepDisturbance};
    let mut s = draws(1.0);
    s[0].disturbance.sinusoids.force_m_s2[0][0].phase_rad = 0.0;
    s[1].disturbance.steps = vec![
        StepDisturbance {
            time_s: 0.0,
            force_m_s2: [0.1, 0.0, -0.2],
            moment_n_m: [0.0, 0.01, 0.0],
        },
        StepDisturbance {
            time_s: 0.5,
            force_m_s2: [0.3, 0.2, 0.0],
            moment_n_m: [0.02, 0.0, -0.01],
        },
    ];
    s[3].disturbance.steps = vec![StepDisturbance {
        time_s: 0.25,
        force_m_s2: [0.0, -0.4, 0.0],
        moment_n_m: [0.0, 0.0, 0.03],
    }];
    compare(&s, false, true);
    s[2].disturbance.sinusoids.moment_n_m[1].push(Sinusoid {
        amplitude: 0.1,
        angular_rate_rad_s: 2.0,
        phase_rad: 0.3,
    });
    compare(&s, false, true);
    // The first lane without any sinusoid, the others with theirs.
    s[0].disturbance.sinusoids = Default::default();
    compare(&s, false, true);
}

/// Lanes that stop — a barrier reached in flight (draws 1 and 3 of seed 5 reach theirs
/// within 20 ms), a start the controller refuses — stop as the scalar runs do, and the others
/// fly on unchanged.
#[test]
fn lanes_that_fail_stop_as_scalar_runs_do() {
    let mut s = draws(2.0);
    // A barrier already crossed at t = 0: the initial state fails.
    s[2].controller.gains.bounds.kb1_m = [1.0, 10.0, 10.0];
    let redone = compare(&s, false, true);
    assert_eq!(
        redone,
        [0, 1, 0, 1],
        "in-flight stops are redone by the scalar path"
    );
    let status = |s: &Scenario| {
        let c = proposed_controller(s);
        simulate_reference(&closed_loop(s, &c), &s.initial, &s.simulation).status
    };
    assert!(matches!(status(&s[2]), RunStatus::Stopped { t_s, .. } if t_s == 0.0));
    assert_eq!(status(&s[0]), RunStatus::Completed);
}

/// A single sampled-data run goes through the kernel on one lane (`simulate`): the same
/// log, stop and counts as the reference path, for both controllers, a run that stops
/// included.
#[test]
fn single_runs_on_one_lane_equal_the_reference_path() {
    for s in draws(2.0) {
        for c in [proposed_controller(&s), baseline_controller(&s)] {
            one_lane_equals_reference(&s, &c);
        }
    }
}

/// Continuous-time control with Dop853 evaluates its right-hand side on one lane: the same
/// steps, log and counts as the scalar path, for the paper scenario.
#[test]
fn dop853_on_one_lane_equals_the_reference_path() {
    let mut s = Scenario::paper();
    s.simulation.horizon_s = 3.0;
    for c in [proposed_controller(&s), baseline_controller(&s)] {
        one_lane_equals_reference(&s, &c);
    }
}

/// `simulate` (one lane) and `simulate_reference` (the scalar path) give the same run.
fn one_lane_equals_reference(s: &Scenario, c: &helictl::control::Backstepping) {
    let cl = closed_loop(s, c);
    let (one, reference) = (
        simulate(&cl, &s.initial, &s.simulation),
        simulate_reference(&cl, &s.initial, &s.simulation),
    );
    assert_eq!(one.status, reference.status);
    assert_eq!(
        (one.rhs_evaluations, one.steps),
        (reference.rhs_evaluations, reference.steps)
    );
    assert_eq!(one.samples.len(), reference.samples.len());
    for (a, b) in one.samples.iter().zip(&reference.samples) {
        assert_eq!(a.state.as_slice(), b.state.as_slice(), "t = {} s", b.t_s);
        same_sample(a, b);
    }
}

/// The configuration branches fly on the lanes too: the unsimplified force model of Eq. (2)
/// and Eq. (28) as printed give every lane its scalar run, bit for bit.
#[test]
fn lanes_fly_the_flapping_plant_and_eq28_as_printed() {
    use helictl::control::Eq28Form;
    use helictl::model::ForceModel;
    let mut s = draws(1.0);
    for d in &mut s {
        d.plant.force_model = ForceModel::Flapping;
    }
    compare(&s, false, true);
    compare(&s, true, true);
    let mut s = draws(1.0);
    for d in &mut s {
        d.controller.eq28 = Eq28Form::AsPrinted;
    }
    compare(&s, false, true);
}

/// A batch is homogeneous in what the core holds once per batch: mixing force models, forms
/// of Eq. (28), barrier kinds, sensors with ideal ones or winds of other shapes is refused
/// (each run then flies alone), one kind is taken.
#[test]
fn a_batch_mixing_configuration_branches_is_refused() {
    use helictl::control::{BarrierKind, Eq28Form};
    use helictl::model::ForceModel;
    use helictl::sim::lanes::batchable;
    let batch_of = |s: &[Scenario], mix: &dyn Fn(usize, &mut helictl::control::Backstepping)| {
        let mut controllers: Vec<_> = s.iter().map(proposed_controller).collect();
        for (i, c) in controllers.iter_mut().enumerate() {
            mix(i, c);
        }
        let loops: Vec<_> = s
            .iter()
            .zip(&controllers)
            .map(|(s, c)| closed_loop(s, c))
            .collect();
        let runs: Vec<LaneRun> = (0..LANES)
            .map(|i| LaneRun {
                closed_loop: &loops[i],
                controller: RealLaw::Backstepping(&controllers[i]),
                initial: &s[i].initial,
            })
            .collect();
        batchable(&runs, &s[0].simulation)
    };
    let s = draws(1.0);
    assert!(batch_of(&s, &|_, _| ()));
    assert!(!batch_of(&s, &|i, c| if i == 2 {
        c.barrier = BarrierKind::Quadratic
    }));
    assert!(!batch_of(&s, &|i, c| if i == 1 {
        c.eq28 = Eq28Form::AsPrinted
    }));
    let mut mixed = draws(1.0);
    mixed[3].plant.force_model = ForceModel::Flapping;
    assert!(!batch_of(&mixed, &|_, _| ()));
    let mut mixed = draws(1.0);
    mixed[1].sensors = Some(Default::default());
    assert!(!batch_of(&mixed, &|_, _| ()));
    // Winds of other shapes: a shear of another kind, a gust beside none.
    let windy = draws_with(1.0, 1000.0, "\n[wind]\nspeed_20ft_m_s = 4.0\n");
    assert!(batch_of(&windy, &|_, _| ()));
    let mut mixed = windy.clone();
    mixed[2].disturbance.wind.as_mut().unwrap().mean.shear = helictl::disturbance::Shear::Linear {
        gradient_per_s: 0.1,
    };
    assert!(!batch_of(&mixed, &|_, _| ()));
    let mut mixed = windy.clone();
    mixed[0].disturbance.wind.as_mut().unwrap().gust = Some(helictl::disturbance::DiscreteGust {
        start_s: 0.1,
        rise_time_s: 0.2,
        amplitude_m_s: [1.0, 0.0, 0.0],
        returns: false,
    });
    assert!(!batch_of(&mixed, &|_, _| ()));
    // The linear baseline beside the BLF: two laws, two batches.
    let s = draws(1.0);
    let (blf, linear) = (proposed_controller(&s[0]), linear_of(&s[1]));
    let (a, b) = (closed_loop(&s[0], &blf), closed_loop(&s[1], &linear));
    let run = |closed_loop, controller| LaneRun {
        closed_loop,
        controller,
        initial: &s[0].initial,
    };
    let linears = [
        run(&b, RealLaw::Linear(&linear)),
        run(&b, RealLaw::Linear(&linear)),
    ];
    assert!(batchable(&linears, &s[0].simulation));
    let mixed = [
        run(&a, RealLaw::Backstepping(&blf)),
        run(&b, RealLaw::Linear(&linear)),
    ];
    assert!(!batchable(&mixed, &s[0].simulation));
}

/// The scenario's linear baseline (`kind = "linear"`, its default poles).
fn linear_of(s: &Scenario) -> helictl::control::LinearFeedback {
    let entry = ControllerEntry {
        name: "linear".into(),
        kind: ControllerKind::Linear {
            poles_per_s: LINEAR_POLES_PER_S,
            yaw_poles_per_s: LINEAR_YAW_POLES_PER_S,
        },
        gains: Default::default(),
    };
    match entry.build(s).unwrap() {
        BuiltController::Linear(l) => l,
        _ => unreachable!("a linear entry builds a linear controller"),
    }
}

/// The linear baseline ("NDO + feedback linearization") flies on the lanes too: the
/// Monte Carlo draws, then through wind and turbulence with noisy sensors, actuator limits,
/// a computation delay and rate limits — every lane bit for bit its scalar run.
#[test]
fn lanes_fly_the_linear_baseline() {
    let fly = |scenarios: &[Scenario]| {
        let linear: Vec<_> = scenarios.iter().map(linear_of).collect();
        let controllers: Vec<&dyn Controller> = linear.iter().map(|c| c as _).collect();
        compare_controllers(scenarios, &controllers, false)
    };
    assert_eq!(fly(&draws(3.0)), [0; LANES]);
    let realistic = "\n[wind]\nspeed_20ft_m_s = 5.0\ndirection_rad = 0.8\nground_z_m = 20.0\n\
        [wind.turbulence]\nseverity = \"from-mean-wind\"\nseed = 1\n\
        [wind.drag]\narea_m2 = [0.2, 0.5, 0.7]\n\
        [sensors]\nseed = 3\nposition_noise_m = [0.002, 0.002, 0.002]\n\
        attitude_noise_rad = [0.0002, 0.0002, 0.0002]\n\
        [actuators]\nthrust_n = [20.0, 160.0]\nflap_a_rad = [-0.3, 0.3]\n\
        flap_rate_rad_s = 2.0\n";
    let mut scenarios = draws_with(3.0, 250.0, realistic);
    for s in &mut scenarios {
        if let helictl::sim::Integrator::Rk4 { delay_samples, .. } = &mut s.simulation.integrator {
            *delay_samples = 2;
        }
    }
    assert_eq!(
        fly(&scenarios),
        [0; LANES],
        "the realistic runs fly through"
    );
}

/// Wind flies on the lanes: each lane's drag at its own state, its in-loop Dryden filters
/// advanced at its own altitude and airspeed (or the drawn series), its gust and shear —
/// every logged sample (wind columns included) bit for bit its scalar run.
#[test]
fn lanes_fly_through_wind_and_in_loop_turbulence() {
    let wind = |model: &str| {
        format!(
            "\n[wind]\nspeed_20ft_m_s = 5.0\ndirection_rad = 0.8\nground_z_m = 20.0\n\
             shear = {{ kind = \"logarithmic\", roughness_m = 0.0457 }}\n\
             [wind.turbulence]\nseverity = \"moderate\"\nmodel = \"{model}\"\nseed = 3\n\
             [wind.drag]\narea_m2 = [0.2, 0.5, 0.7]\n"
        )
    };
    for model in ["in-loop", "series"] {
        let s = draws_with(2.0, 1000.0, &wind(model));
        assert!(s.iter().all(|d| d.disturbance.wind.is_some()));
        compare(&s, false, true);
        compare(&s, true, false);
    }
    // A slower controller: held stages in wind.
    compare(&draws_with(1.0, 250.0, &wind("in-loop")), false, true);
    // Linear shear and a gust in the loop's time (the air's velocity on the lanes).
    let gusty = "\n[wind]\nspeed_20ft_m_s = 4.0\ndirection_rad = -2.1\nground_z_m = 5.0\n\
                 shear = { kind = \"linear\", gradient_per_s = 0.08 }\n\
                 [wind.gust]\nstart_s = 0.3\nrise_time_s = 0.4\namplitude_m_s = [2.0, -1.0, 0.5]\n\
                 [wind.drag]\narea_m2 = [0.2, 0.5, 0.7]\n";
    compare(&draws_with(1.5, 1000.0, gusty), false, true);
    let no_shear = gusty.replace(
        "{ kind = \"linear\", gradient_per_s = 0.08 }",
        "{ kind = \"none\" }",
    );
    assert_ne!(no_shear, gusty);
    compare(&draws_with(1.5, 1000.0, &no_shear), true, true);
}

/// Biased, noisy sensors fly on the lanes: each lane's noise drawn at each sample from its
/// own stream, the controller reading the offset state, the plant the true one — bit for bit
/// each scalar run, with wind and a slower controller too.
#[test]
fn lanes_fly_with_biased_noisy_sensors() {
    let sensors = "\n[sensors]\nseed = 3\nposition_bias_m = [0.01, -0.02, 0.0]\n\
                   position_noise_m = [0.005, 0.005, 0.005]\n\
                   velocity_noise_m_s = [0.005, 0.005, 0.005]\n\
                   attitude_noise_rad = [0.0005, 0.0005, 0.0005]\n\
                   body_rate_noise_rad_s = [0.001, 0.001, 0.001]\n";
    let s = draws_with(1.0, 1000.0, sensors);
    assert!(s.iter().all(|d| d.sensors.is_some()));
    compare(&s, false, true);
    compare(&s, true, true);
    let wind = "\n[wind]\nspeed_20ft_m_s = 4.0\nground_z_m = 20.0\n\
                [wind.turbulence]\nseverity = \"light\"\nseed = 2\n\
                [wind.drag]\narea_m2 = [0.2, 0.5, 0.7]\n";
    compare(
        &draws_with(1.0, 250.0, &format!("{sensors}{wind}")),
        false,
        true,
    );
}

/// Actuator limits fly on the lanes: magnitudes that saturate and a T_M rate limit, with
/// observers told and not told, alone and with sensors and wind — every lane its scalar run.
#[test]
fn lanes_fly_with_actuator_limits() {
    let limits = |told: bool| {
        format!(
            "\n[actuators]\ntold = {told}\nflap_a_rad = [-0.004, 0.004]\n\
             flap_b_rad = [-0.004, 0.004]\ntail_thrust_n = [-1.2, 1.2]\n\
             thrust_n = [60.0, 95.0]\nthrust_rate_n_s = 20.0\n"
        )
    };
    for told in [true, false] {
        let s = draws_with(1.0, 1000.0, &limits(told));
        assert!(s.iter().all(|d| d.actuators.is_some()));
        compare(&s, false, true);
        compare(&s, true, true);
    }
    let realistic = "\n[sensors]\nseed = 3\nposition_noise_m = [0.005, 0.005, 0.005]\n\
                     [wind]\nspeed_20ft_m_s = 4.0\nground_z_m = 20.0\n\
                     [wind.turbulence]\nseverity = \"light\"\nseed = 2\n\
                     [wind.drag]\narea_m2 = [0.2, 0.5, 0.7]\n";
    compare(
        &draws_with(1.0, 250.0, &format!("{}{realistic}", limits(true))),
        false,
        true,
    );
}

/// A computation delay flies on the lanes: each lane's commands wait in its own ring buffer
/// for 1 or 3 samples, with noisy sensors and actuator limits too — every lane its scalar
/// run, the evaluation counts (the sample's own evaluation and the point's) included; and a
/// delay that drives the BLF through a barrier stops each lane where its scalar run stops.
#[test]
fn lanes_fly_with_a_computation_delay() {
    let sensors = "\n[sensors]\nseed = 3\nposition_noise_m = [0.001, 0.001, 0.001]\n\
                   body_rate_noise_rad_s = [0.0002, 0.0002, 0.0002]\n";
    let limits = "\n[actuators]\ntold = true\nflap_a_rad = [-0.004, 0.004]\n\
                  thrust_n = [60.0, 95.0]\n";
    for delay in [1, 3] {
        let rk4 = |extra: &str| {
            draws_with(1.0, 1000.0, extra)
                .into_iter()
                .map(|mut s| {
                    if let helictl::sim::Integrator::Rk4 { delay_samples, .. } =
                        &mut s.simulation.integrator
                    {
                        *delay_samples = delay;
                    }
                    s
                })
                .collect::<Vec<_>>()
        };
        for extra in ["", sensors, limits] {
            let s = rk4(extra);
            compare(&s, false, true);
            compare(&s, true, true);
        }
    }
    // At 100 Hz eight samples (80 ms) of delay stop the BLF on e6 and the baseline at the
    // pitch singularity within a second.
    let mut slow = draws_at(1.0, 100.0);
    for s in &mut slow {
        if let helictl::sim::Integrator::Rk4 { delay_samples, .. } = &mut s.simulation.integrator {
            *delay_samples = 8;
        }
    }
    let redone = compare(&slow, false, true);
    assert!(redone.iter().all(|r| *r <= 1), "{redone:?}");
    compare(&slow, true, true);
    let c = proposed_controller(&slow[0]);
    let alone = simulate_reference(
        &closed_loop(&slow[0], &c),
        &slow[0].initial,
        &slow[0].simulation,
    );
    assert!(
        matches!(alone.status, RunStatus::Stopped { .. }),
        "{:?}",
        alone.status
    );
}

/// Per-sample rate limits on T_T, a and b fly on the lanes: each lane slews its own inputs
/// from its last sample's, and evaluates the point again with the slewed command only when
/// the limits moved it (the scalar loop's evaluation counts) — alone, with a delay, with
/// noisy sensors, told and not — every lane its scalar run.
#[test]
fn lanes_fly_with_per_sample_rate_limits() {
    let rates = |told: bool| {
        format!(
            "\n[actuators]\ntold = {told}\nflap_rate_rad_s = 0.3\ntail_thrust_rate_n_s = 40.0\n"
        )
    };
    let sensors = "\n[sensors]\nseed = 3\nposition_noise_m = [0.001, 0.001, 0.001]\n";
    for told in [true, false] {
        for extra in [String::new(), sensors.to_string()] {
            let s = draws_with(1.0, 250.0, &format!("{}{extra}", rates(told)));
            assert!(s
                .iter()
                .all(|d| d.actuators.is_some_and(|a| a.has_rotor_rate_limits())));
            compare(&s, false, true);
            compare(&s, true, true);
        }
    }
    // The limits bite: the first draw flies otherwise without them.
    let limited = &draws_with(1.0, 250.0, &rates(true))[0];
    let free = &draws_at(1.0, 250.0)[0];
    let end = |s: &Scenario| {
        let c = proposed_controller(s);
        let r = simulate_reference(&closed_loop(s, &c), &s.initial, &s.simulation);
        r.samples.last().unwrap().state
    };
    assert!((end(limited) - end(free)).amax() > 1e-3);
    let mut delayed = draws_with(1.0, 1000.0, &rates(true));
    for s in &mut delayed {
        if let helictl::sim::Integrator::Rk4 { delay_samples, .. } = &mut s.simulation.integrator {
            *delay_samples = 2;
        }
    }
    compare(&delayed, false, true);
    compare(&delayed, true, true);
}

/// Runs whose metrics settings differ (the settling time, the tolerance) are not folded on
/// the lanes together; the batch then hands each lane's samples to its own accumulator, and
/// either way every run's metrics are those it has alone.
#[test]
fn runs_with_other_metrics_settings_get_their_own_metrics() {
    let mut s = draws(3.0);
    // (Draws 1 and 3 stop within 20 ms: draws 0 and 2 fly the 3 s.)
    s[0].metrics.settling_time_s = 1.0;
    s[2].metrics.tolerance_m = 5.0;
    let controllers: Vec<_> = s.iter().map(proposed_controller).collect();
    let accs: [MetricsAccumulator; LANES] =
        std::array::from_fn(|i| accumulator(&s[i], RealLaw::Backstepping(&controllers[i])));
    assert!(LaneAccumulator::gather(accs).is_err());
    let scenarios = std::array::from_fn(|i| &s[i]);
    let dyn_controllers = std::array::from_fn(|i| &controllers[i] as &dyn Controller);
    let lanes = helictl::experiment::run_metrics_lanes(scenarios, dyn_controllers, None).unwrap();
    for i in 0..LANES {
        let alone = helictl::experiment::run_metrics(&s[i], &controllers[i]);
        assert_eq!(format!("{:?}", lanes[i]), format!("{alone:?}"), "run {i}");
    }
    // Each run had its own settings: with the default ones, draws 0 and 2 read otherwise.
    let with_defaults = |i: usize| {
        let mut d = s[i].clone();
        d.metrics = s[1].metrics;
        helictl::experiment::run_metrics(&d, &controllers[i])
    };
    assert!(lanes[0].rmse_e1_after_settling_m[0].is_finite());
    assert!(with_defaults(0).rmse_e1_after_settling_m[0].is_nan());
    assert_ne!(
        lanes[2].time_to_tolerance_s,
        with_defaults(2).time_to_tolerance_s
    );
}
