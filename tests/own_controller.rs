//! A controller of one's own gets the metrics of `helictl run` (`run_metrics_of`), and the
//! example that shows how (`examples/own_controller.rs`) flies.

#[allow(dead_code)]
#[path = "../examples/own_controller.rs"]
mod own_controller;

use helictl::experiment::{proposed_controller, run_controller, run_metrics, run_metrics_of};
use helictl::scenario::Scenario;
use helictl::sim::RunStatus;
use own_controller::PolePlacement;

/// For the BLF controller the generic path is the built-in one, minus Theorem 1.
#[test]
fn run_metrics_of_the_blf_equals_its_built_in_metrics_without_theorem_1() {
    let mut s = Scenario::paper();
    s.simulation.horizon_s = 5.0;
    let blf = proposed_controller(&s);
    let mut built_in = run_metrics(&s, &blf);
    let generic = run_metrics_of(&s, &blf);
    assert!(built_in.theorem1.is_some() && generic.theorem1.is_none());
    built_in.theorem1 = None;
    assert_eq!(
        serde_json::to_string(&built_in).unwrap(),
        serde_json::to_string(&generic).unwrap()
    );
}

/// Linear feedback without observers: it completes, its usage is that of its outputs
/// x1..x6 against the scenario's bounds, and the unobserved disturbance leaves metres of
/// error where the BLF leaves millimetres.
#[test]
fn a_pole_placement_controller_gets_every_metric() {
    let s = Scenario::paper();
    let mine = PolePlacement::new(s.controller.model, s.controller.gains.bounds, 1.5, 3.0);
    let m = run_metrics_of(&s, &mine);
    assert_eq!(m.controller, "pole-placement");
    assert_eq!(m.status, "completed");
    let run = run_controller(&s, &mine);
    assert_eq!(run.status, RunStatus::Completed);
    let bounds = s.controller.gains.bounds.to_array();
    let mut usage = 0.0f64;
    for x in &run.samples {
        let o = &x.evaluated.evaluation.telemetry.outputs;
        let outputs = [
            o.x1[0], o.x1[1], o.x1[2], o.x2[0], o.x2[1], o.x2[2], o.x3[0], o.x3[1], o.x3[2],
            o.x4[0], o.x4[1], o.x4[2], o.x5, o.x6,
        ];
        for i in 0..14 {
            usage = usage.max(outputs[i].abs() / bounds[i]);
        }
    }
    assert_eq!(m.max_usage, usage);
    assert!(m.max_usage > 1.0, "{}", m.max_usage);
    let worst = m
        .max_abs_e1_after_settling_m
        .iter()
        .copied()
        .fold(0.0, f64::max);
    assert!(worst > 1.0, "{worst}");
}

/// Monte Carlo with one's own controller: the built-in controllers' draws, row by row, and
/// the same rows whatever the thread count; for the BLF it gives the built-in rows.
#[test]
fn monte_carlo_runs_ones_own_controller_on_the_same_draws() {
    use helictl::control::Controller;
    use helictl::montecarlo::{self, Controllers, MonteCarloSpec};
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
        .unwrap()
        .replace(
            "controller_rate_hz = 1000.0",
            "controller_rate_hz = 1000.0\nhorizon_s = 2.0",
        );
    let (base, spec) = (
        Scenario::from_toml(&text).unwrap(),
        MonteCarloSpec::from_toml(&text).unwrap(),
    );
    let mine = |s: &Scenario| -> Box<dyn Controller> {
        Box::new(PolePlacement::new(
            s.controller.model,
            s.controller.gains.bounds,
            1.5,
            3.0,
        ))
    };
    let run = |threads| {
        montecarlo::run_with(
            &montecarlo::StudyConfig {
                threads,
                ..montecarlo::StudyConfig::new(&base, &spec, 5, 3)
            },
            &mine,
            &|| {},
        )
        .unwrap()
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(
        montecarlo::to_csv(&one).unwrap(),
        montecarlo::to_csv(&two).unwrap()
    );
    let built_in = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 1,
            controllers: Controllers::Named(vec!["blf".into()]),
            ..montecarlo::StudyConfig::new(&base, &spec, 5, 3)
        },
        &|| {},
    )
    .unwrap();
    assert_eq!(one.len(), 5);
    let dir = std::env::temp_dir().join(format!("helictl-own-mc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let summary = montecarlo::write_rows(&dir, &one).unwrap();
    assert_eq!(summary.runs, 5);
    assert_eq!(
        summary.controllers.keys().collect::<Vec<_>>(),
        ["pole-placement"]
    );
    for f in ["mc_error_after_settling", "mc_max_usage", "mc_key_metrics"] {
        let svg = std::fs::read_to_string(dir.join("figures").join(format!("{f}.svg"))).unwrap();
        assert!(svg.contains("pole-placement"), "{f} names the controller");
    }
    let _ = std::fs::remove_dir_all(&dir);
    for (a, b) in one.iter().zip(&built_in) {
        assert_eq!((a.run, a.seed, &a.sampled), (b.run, b.seed, &b.sampled));
        assert_eq!(a.controller, "pole-placement");
    }
    // For the BLF itself the generic path gives the built-in rows (runs.csv has no Theorem 1
    // columns).
    let blf = |s: &Scenario| -> Box<dyn Controller> {
        Box::new(helictl::experiment::proposed_controller(s))
    };
    let generic = montecarlo::run_with(
        &montecarlo::StudyConfig {
            threads: 1,
            ..montecarlo::StudyConfig::new(&base, &spec, 5, 3)
        },
        &blf,
        &|| {},
    )
    .unwrap();
    for (a, b) in generic.iter().zip(&built_in) {
        if b.status == "infeasible" {
            continue; // the generic path makes no BLF feasibility check
        }
        assert_eq!(a.metrics, b.metrics, "run {}", a.run);
    }
}
