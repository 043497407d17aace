//! A sink that takes the log's rows alone (`Points::Rows`, what `simulate` keeps) gets the
//! rows a sink of every point gets, from the same run bit for bit (status, counts), on
//! every loop: the scalar RK4 loop (a discrete-time controller, a delay and noisy sensors,
//! a run that stops), the scalar and one-lane Dop853 (with in-loop turbulence, whose grid
//! points are metric points, not rows).

mod common;

use helictl::experiment::{closed_loop, proposed_controller};
use helictl::scenario::Scenario;
use helictl::sim::run::{simulate_points, Points};
use helictl::sim::{simulate_reference, simulate_reference_with, Flow, LogSample, RunResult};

/// Every field of two samples, bit for bit (`{:?}` prints an `f64` in its shortest
/// round-trip form).
fn same(a: &LogSample, b: &LogSample) {
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "t = {} s", b.t_s);
}

/// The run with `points`, on the default path (`simulate_points`), and what it handed out.
fn fly(
    s: &Scenario,
    controller: &dyn helictl::control::Controller,
    points: Points,
) -> (RunResult, Vec<LogSample>) {
    let cl = closed_loop(s, controller);
    let mut handed = Vec::new();
    let result = simulate_points(&cl, &s.initial, &s.simulation, points, &mut |p| {
        handed.push(*p);
        Flow::Continue(())
    });
    (result, handed)
}

/// Rows and every point give the same run and the same rows (a row every 50 ms).
fn rows_agree(s: &Scenario, controller: &dyn helictl::control::Controller) -> RunResult {
    let mut s = s.clone();
    s.simulation.output_interval_s = 0.05;
    let s = &s;
    let (every, all) = fly(s, controller, Points::Every);
    let (rows_only, rows) = fly(s, controller, Points::Rows);
    assert_eq!(rows_only.status, every.status);
    assert_eq!(rows_only.rhs_evaluations, every.rhs_evaluations);
    assert_eq!(rows_only.steps, every.steps);
    assert!(rows.iter().all(|p| p.row), "a point between rows");
    eprintln!("status {:?} points {}", every.status, all.len());
    let every_row: Vec<&LogSample> = all.iter().filter(|p| p.row).collect();
    assert!(
        all.len() > every_row.len(),
        "the run has points between its rows"
    );
    assert_eq!(rows.len(), every_row.len());
    for (r, e) in rows.iter().zip(every_row) {
        same(r, e);
    }
    // The scalar reference path, rows alone (`simulate_reference`) and every point, too.
    let cl = closed_loop(s, controller);
    let mut scalar_all = Vec::new();
    let reference = simulate_reference_with(&cl, &s.initial, &s.simulation, &mut |p| {
        scalar_all.push(*p);
        Flow::Continue(())
    });
    let scalar_rows = simulate_reference(&cl, &s.initial, &s.simulation);
    assert_eq!(reference.status, every.status);
    assert_eq!(scalar_rows.status, reference.status);
    assert_eq!(scalar_rows.rhs_evaluations, reference.rhs_evaluations);
    assert_eq!(scalar_rows.steps, reference.steps);
    let scalar_every_row: Vec<&LogSample> = scalar_all.iter().filter(|p| p.row).collect();
    assert_eq!(scalar_rows.samples.len(), scalar_every_row.len());
    for (r, e) in scalar_rows.samples.iter().zip(scalar_every_row) {
        same(r, e);
    }
    every
}

#[test]
fn rows_alone_on_the_scalar_rk4_loop() {
    let text = std::fs::read_to_string("scenarios/four-controllers.toml").unwrap();
    let mut s = Scenario::from_toml(&text).unwrap();
    s.simulation.horizon_s = 2.0;
    let cascade = s
        .controllers
        .iter()
        .find(|c| c.kind.label() == "cascade-pid")
        .unwrap()
        .build(&s)
        .unwrap();
    rows_agree(&s, cascade.controller());
    // A delay of two samples and noisy sensors.
    let noisy = text.clone() + "\n[sensors]\nseed = 3\nposition_noise_m = [0.002, 0.002, 0.002]\n";
    let mut s = Scenario::from_toml(&noisy).unwrap();
    s.simulation.horizon_s = 2.0;
    if let helictl::sim::Integrator::Rk4 { delay_samples, .. } = &mut s.simulation.integrator {
        *delay_samples = 2;
    }
    let cascade = s.controllers[3].build(&s).unwrap();
    rows_agree(&s, cascade.controller());
    // A run that stops in flight: at 100 Hz, 80 ms of delay take the BLF to a barrier.
    let mut s =
        common::paper_with("integrator = \"rk4\"\ncontroller_rate_hz = 100.0\nhorizon_s = 20.0");
    if let helictl::sim::Integrator::Rk4 { delay_samples, .. } = &mut s.simulation.integrator {
        *delay_samples = 8;
    }
    let run = rows_agree(&s, &proposed_controller(&s));
    assert!(
        matches!(run.status, helictl::sim::RunStatus::Stopped { t_s, .. } if t_s > 0.0),
        "{:?}",
        run.status
    );
}

#[test]
fn rows_alone_on_dop853_with_in_loop_turbulence() {
    let text = std::fs::read_to_string("scenarios/dryden-moderate-helix.toml").unwrap();
    let mut s = Scenario::from_toml(&text).unwrap();
    s.simulation.horizon_s = 2.0;
    s.simulation.integrator = helictl::sim::Integrator::Dop853 {
        rtol: 1e-8,
        atol: 1e-8,
        max_steps: 1_000_000,
    };
    // One lane (the BLF) and the scalar path (the linear baseline is on lanes too; a
    // biased sensor keeps the BLF off OneLane's ideal-sensor path).
    rows_agree(&s, &proposed_controller(&s));
    let mut biased = s.clone();
    biased.sensors = Some(helictl::sim::digital::SensorModel {
        bias: helictl::model::PlantState {
            position_m: helictl::math::Vec3::new(0.01, 0.0, 0.0),
            ..Default::default()
        },
        ..Default::default()
    });
    rows_agree(&biased, &proposed_controller(&biased));
}
