//! Discrete-time controllers in a batch (`sim::lanes::simulate_held`): each run's held RK4
//! stages on the lanes, the rest of it on the scalar path, give every run the results of
//! the scalar engine alone, bit for bit — every sample, the status, the counts — through
//! wind and in-loop turbulence, noisy sensors, actuator limits (told or not, rates), a
//! computation delay, and a run that stops.

mod common;

use helictl::control::{Command, Controller, Measurement};
use helictl::experiment::closed_loop;
use helictl::linearization::ExtendedInput;
use helictl::scenario::{BuiltController, ControllerEntry, ControllerKind, Scenario};
use helictl::sim::lanes::{held_batchable, simulate_held, Shared, TimeTable};
use helictl::sim::run::Points;
use helictl::sim::{simulate_reference_with, ClosedLoop, Flow, LogSample, RunStatus};

const LANES: usize = 4;

/// Four draws of `scenarios/montecarlo-paper.toml` (`extra` appended) at `rate_hz`.
fn draws(horizon_s: f64, rate_hz: f64, extra: &str) -> Vec<Scenario> {
    common::monte_carlo_draws(horizon_s, rate_hz, extra, 9)
}

/// The cascade PID of `s`, its default gains and limits.
fn cascade_pid(s: &Scenario) -> helictl::control::CascadePid {
    let entry = ControllerEntry {
        name: "cascade-pid".into(),
        kind: ControllerKind::CascadePid {
            gains: Default::default(),
            limits: Default::default(),
        },
        gains: Default::default(),
    };
    match entry.build(s).unwrap() {
        BuiltController::CascadePid(c) => c,
        _ => unreachable!("a cascade-pid entry builds a cascade PID"),
    }
}

/// A discrete-time attitude hold commanding the extended input [T_M2; τ]: at each sample
/// τ = −0.5 Θ − 0.1 ω (N·m, per axis) and T_M2 = 0.5 v_z − 2 T_M1, held until the next.
fn extended_hold(scenario: &Scenario) -> impl Controller {
    common::DiscreteTest {
        name: "extended-hold",
        scenario: scenario.clone(),
        states: 4,
        update: |_: f64, m: &Measurement, _: &[f64], _: f64, next: &mut [f64]| {
            next[0] = 0.5 * m.plant.velocity_m_s[2] - 2.0 * m.thrust.thrust_rate_n_s;
            for k in 0..3 {
                next[1 + k] = -0.5 * m.plant.attitude_rad[k] - 0.1 * m.plant.body_rate_rad_s[k];
            }
        },
        held: |s: &[f64]| {
            Command::Extended(ExtendedInput {
                thrust_accel_n_s2: s[0],
                torque_n_m: nalgebra::Vector3::new(s[1], s[2], s[3]),
            })
        },
    }
}

/// [`compare_controllers`] with each draw's cascade PID.
fn compare(scenarios: &[Scenario]) -> Vec<RunStatus> {
    let controllers: Vec<_> = scenarios.iter().map(cascade_pid).collect();
    let controllers: Vec<&dyn Controller> = controllers.iter().map(|c| c as _).collect();
    compare_controllers(scenarios, &controllers)
}

/// Every run of the batch against its scalar run, without and with the time table, and
/// with the reference they share; returns the batch's statuses.
fn compare_controllers(scenarios: &[Scenario], controllers: &[&dyn Controller]) -> Vec<RunStatus> {
    let loops: Vec<ClosedLoop> = scenarios
        .iter()
        .zip(controllers)
        .map(|(s, c)| closed_loop(s, *c))
        .collect();
    let loops: [&ClosedLoop; LANES] = std::array::from_fn(|i| &loops[i]);
    let settings = scenarios[0].simulation;
    assert!(held_batchable(&loops, &settings));
    let bank = helictl::disturbance::SinusoidBank::new(&scenarios[0].disturbance.sinusoids);
    let table = TimeTable::new(&settings, &scenarios[0].reference, bank.frequencies());
    assert!(table.is_some());
    let mut statuses = Vec::new();
    let shares_reference = scenarios
        .iter()
        .all(|s| s.reference == scenarios[0].reference);
    let shared_reference = shares_reference.then_some(&scenarios[0].reference);
    let sources = [None, table.as_ref()].map(|table| (None, table));
    let shared = [(shared_reference, table.as_ref())];
    for (reference, table) in sources.into_iter().chain(shared) {
        let shared = Shared { reference, table };
        let mut logs: [Vec<LogSample>; LANES] = Default::default();
        let results = {
            let mut keeps = logs.each_mut().map(|log| {
                move |s: &LogSample| {
                    log.push(*s);
                    Flow::Continue(())
                }
            });
            let mut sinks = keeps.each_mut().map(|k| k as &mut helictl::sim::run::Sink);
            let initial = std::array::from_fn(|i| &scenarios[i].initial);
            simulate_held(
                &loops,
                initial,
                &settings,
                shared,
                Points::Every,
                &mut sinks,
            )
            .unwrap()
        };
        statuses = results.iter().map(|r| r.status.clone()).collect();
        for i in 0..LANES {
            let mut points = Vec::new();
            let alone =
                simulate_reference_with(loops[i], &scenarios[i].initial, &settings, &mut |s| {
                    points.push(*s);
                    Flow::Continue(())
                });
            assert_eq!(results[i].status, alone.status, "run {i}");
            assert_eq!(results[i].rhs_evaluations, alone.rhs_evaluations, "run {i}");
            assert_eq!(results[i].steps, alone.steps, "run {i}");
            assert_eq!(logs[i].len(), points.len(), "run {i}");
            for (b, a) in logs[i].iter().zip(&points) {
                assert_eq!(
                    format!("{b:?}"),
                    format!("{a:?}"),
                    "run {i}, t = {} s",
                    a.t_s
                );
            }
        }
    }
    statuses
}

#[test]
fn held_batches_equal_scalar_runs_on_monte_carlo_draws() {
    for rate_hz in [1000.0, 100.0] {
        let statuses = compare(&draws(2.0, rate_hz, ""));
        assert!(statuses.iter().all(|s| *s == RunStatus::Completed));
    }
}

/// Wind with in-loop turbulence (its grid drawn at each run's own altitude and airspeed),
/// and the series model, a gust, noisy sensors, limits on magnitudes and the T_M rate (the
/// observers told and not), per-sample rate limits, and a computation delay.
#[test]
fn held_batches_fly_the_realistic_loop() {
    let wind = |model: &str| {
        format!(
            "\n[wind]\nspeed_20ft_m_s = 5.0\ndirection_rad = 0.8\nground_z_m = 20.0\n\
             [wind.turbulence]\nseverity = \"moderate\"\nmodel = \"{model}\"\nseed = 3\n\
             sample_interval_s = 0.01\n\
             [wind.gust]\nstart_s = 0.3\nrise_time_s = 0.4\namplitude_m_s = [2.0, -1.0, 0.5]\n\
             [wind.drag]\narea_m2 = [0.2, 0.5, 0.7]\n"
        )
    };
    let imperfect = |told: bool| {
        format!(
            "\n[sensors]\nseed = 3\nposition_noise_m = [0.002, 0.002, 0.002]\n\
             attitude_noise_rad = [0.0002, 0.0002, 0.0002]\n\
             [actuators]\ntold = {told}\nthrust_n = [20.0, 95.0]\nthrust_rate_n_s = 20.0\n\
             flap_a_rad = [-0.01, 0.01]\nflap_rate_rad_s = 0.3\ntail_thrust_rate_n_s = 40.0\n"
        )
    };
    for model in ["in-loop", "series"] {
        for told in [true, false] {
            let extra = format!("{}{}", wind(model), imperfect(told));
            compare(&draws(1.5, 250.0, &extra));
        }
    }
    let mut delayed = draws(
        1.5,
        1000.0,
        &format!("{}{}", wind("in-loop"), imperfect(true)),
    );
    for s in &mut delayed {
        if let helictl::sim::Integrator::Rk4 { delay_samples, .. } = &mut s.simulation.integrator {
            *delay_samples = 3;
        }
    }
    compare(&delayed);
}

/// A run whose plant loses its thrust stops where its scalar run stops, with the same cause,
/// and the others fly on.
#[test]
fn a_run_that_stops_leaves_the_others_flying() {
    let mut s = draws(1.0, 1000.0, "");
    s[2].initial.thrust.thrust_n = 1e-3;
    s[2].initial.thrust.thrust_rate_n_s = -50.0;
    let statuses = compare(&s);
    assert!(
        matches!(statuses[2], RunStatus::Stopped { .. }),
        "{statuses:?}"
    );
    for i in [0, 1, 3] {
        assert_eq!(statuses[i], RunStatus::Completed, "run {i}");
    }
}

/// A discrete-time controller holding the extended input [T_M2; τ] (turned into rotor inputs
/// at the plant's T_M, through the limits) flies its held stages on the lanes too; in a batch
/// of both kinds, the lanes take the first run's kind and the others step on the scalar path.
#[test]
fn held_batches_fly_extended_inputs_and_mixed_kinds() {
    let limits = "\n[actuators]\ntold = true\nthrust_n = [20.0, 95.0]\nthrust_rate_n_s = 20.0\n\
                  flap_a_rad = [-0.01, 0.01]\n";
    for extra in ["", limits] {
        let s = draws(1.5, 250.0, extra);
        let holds: Vec<_> = s.iter().map(extended_hold).collect();
        let pids: Vec<_> = s.iter().map(cascade_pid).collect();
        let extended: Vec<&dyn Controller> = holds.iter().map(|c| c as _).collect();
        let statuses = compare_controllers(&s, &extended);
        assert!(
            statuses.iter().all(|s| *s == RunStatus::Completed),
            "{statuses:?}"
        );
        let mixed: Vec<&dyn Controller> = vec![&holds[0], &pids[1], &holds[2], &pids[3]];
        compare_controllers(&s, &mixed);
        let mixed: Vec<&dyn Controller> = vec![&pids[0], &holds[1], &pids[2], &holds[3]];
        compare_controllers(&s, &mixed);
    }
}

/// Batches take discrete-time controllers on sampled-data RK4 alone, of one plant shape.
#[test]
fn held_batches_take_what_the_lanes_hold_once() {
    let s = draws(1.0, 1000.0, "");
    let pid: Vec<_> = s.iter().map(cascade_pid).collect();
    let loops: Vec<ClosedLoop> = s.iter().zip(&pid).map(|(s, c)| closed_loop(s, c)).collect();
    let refs: Vec<&ClosedLoop> = loops.iter().collect();
    assert!(held_batchable(&refs, &s[0].simulation));
    let mut dop853 = s[0].simulation;
    dop853.integrator = helictl::sim::Integrator::Dop853 {
        rtol: 1e-9,
        atol: 1e-9,
        max_steps: 1000,
    };
    assert!(!held_batchable(&refs, &dop853));
    let blf = helictl::experiment::proposed_controller(&s[0]);
    let continuous = closed_loop(&s[0], &blf);
    assert!(!held_batchable(&[refs[0], &continuous], &s[0].simulation));
    let limited = draws(1.0, 1000.0, "\n[actuators]\nthrust_n = [20.0, 160.0]\n");
    let limited_pid = cascade_pid(&limited[0]);
    let with_limits = closed_loop(&limited[0], &limited_pid);
    assert!(!held_batchable(&[refs[0], &with_limits], &s[0].simulation));
    assert!(held_batchable(&[&with_limits], &limited[0].simulation));
}

/// A short batch (three runs: more than half the lanes) flies with its lanes padded, held or
/// continuous, and each run gets the metrics it has alone; fewer or more runs are refused.
#[test]
fn short_batches_fly_padded_with_each_runs_own_metrics() {
    let s = draws(2.0, 100.0, "");
    let pids: Vec<_> = s.iter().map(cascade_pid).collect();
    let blfs: Vec<_> = s
        .iter()
        .map(helictl::experiment::proposed_controller)
        .collect();
    let kinds: [Vec<&dyn Controller>; 2] = [
        pids.iter().map(|c| c as &dyn Controller).collect(),
        blfs.iter().map(|c| c as &dyn Controller).collect(),
    ];
    for controllers in kinds {
        let runs: Vec<_> = s.iter().zip(controllers.iter().copied()).collect();
        let padded = helictl::experiment::run_metrics_padded(&runs[..3], None).unwrap();
        assert_eq!(padded.len(), 3);
        for (i, m) in padded.iter().enumerate() {
            let alone = match controllers[i].as_backstepping() {
                Some(b) => helictl::experiment::run_metrics(&s[i], b),
                None => helictl::experiment::run_metrics_of(&s[i], controllers[i]),
            };
            assert_eq!(format!("{m:?}"), format!("{alone:?}"), "run {i}");
        }
        assert!(helictl::experiment::run_metrics_padded(&runs[..2], None).is_none());
        let five = [&runs[..], &runs[..1]].concat();
        assert!(helictl::experiment::run_metrics_padded(&five, None).is_none());
    }
}

/// `batches_of` splits mixed runs into batches of one class and one set of simulation
/// settings, at most four a batch, in the order the runs come; a run of no class (Dop853)
/// flies alone.
#[test]
fn batches_of_splits_mixed_runs_into_homogeneous_batches() {
    use helictl::experiment::{baseline_controller, batches_of, proposed_controller};
    let s = draws(1.0, 100.0, "");
    let mut dop = s[0].clone();
    dop.simulation.integrator = helictl::sim::Integrator::Dop853 {
        rtol: 1e-6,
        atol: 1e-6,
        max_steps: 100_000,
    };
    let (blf, base, pid) = (
        proposed_controller(&s[0]),
        baseline_controller(&s[0]),
        cascade_pid(&s[0]),
    );
    let (blf, base, pid) = (
        &blf as &dyn Controller,
        &base as &dyn Controller,
        &pid as &dyn Controller,
    );
    // The baseline's barrier (quadratic) is another configuration than the BLF's.
    let runs: Vec<(&Scenario, &dyn Controller)> = vec![
        (&s[0], blf),
        (&s[1], pid),
        (&s[2], base),
        (&s[3], blf),
        (&dop, blf),
        (&s[0], pid),
        (&s[1], blf),
        (&s[2], blf),
        (&s[3], blf),
        (&s[1], base),
    ];
    let batches = batches_of(&runs);
    assert_eq!(
        batches,
        vec![vec![0, 3, 6, 7], vec![1, 5], vec![2, 9], vec![4], vec![8]]
    );
}
