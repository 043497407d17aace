//! The paper's experiment in closed loop: claims, baseline, sampled data, the Eq. (28) typo.

mod common;

use helictl::control::{Backstepping, Eq28Form};
use helictl::experiment::{
    baseline_controller, proposed_controller, run_comparison, run_controller,
};
use helictl::output::metrics;
use helictl::scenario::Scenario;
use helictl::sim::{RunResult, RunStatus};

fn max_e1_after(run: &RunResult, t0: f64) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for s in run.samples.iter().filter(|s| s.t_s >= t0) {
        for (i, v) in s
            .evaluated
            .evaluation
            .telemetry
            .errors
            .e1
            .iter()
            .enumerate()
        {
            m[i] = m[i].max(v.abs());
        }
    }
    m
}

/// With the default scenario the proposed controller completes, keeps every |e|/kb < 1 and
/// holds max |e1| < 1 cm per axis after 20 s; the baseline crosses some bound of e2..e4.
#[test]
fn paper_scenario_claims_and_the_baseline_crossing() {
    let scenario = Scenario::paper();
    let c = run_comparison(&scenario).unwrap();
    let p = c.run("blf").unwrap();
    assert_eq!(p.result.status, RunStatus::Completed);
    assert_eq!(p.result.samples.len(), 6001, "100 Hz over 60 s");
    assert!(p.metrics.max_usage < 1.0, "usage {}", p.metrics.max_usage);
    for v in p.metrics.max_abs_e1_after_settling_m {
        assert!(v < 1e-2, "max |e1| after 20 s = {v}");
    }
    let b = &c.run("backstepping").unwrap().metrics;
    assert_eq!(
        c.run("backstepping").unwrap().result.status,
        RunStatus::Completed
    );
    let crossed: Vec<&str> = b
        .barriers
        .iter()
        .filter(|r| r.max_usage > 1.0)
        .map(|r| r.error.as_str())
        .collect();
    assert!(
        crossed
            .iter()
            .any(|e| e.starts_with("e2") || e.starts_with("e3") || e.starts_with("e4")),
        "baseline crossings: {crossed:?}"
    );
    assert!(
        c.verdicts[0].holds() && c.verdicts[1].holds(),
        "{:?}",
        c.verdicts
    );
    // V(t) of Eq. (37) starts at the barrier terms of the initial errors and stays finite.
    assert!(p.metrics.lyapunov_initial_and_max[1].is_finite());
}

/// Continuous-time (Dop853) and sampled-data (RK4, 1 kHz, zero-order hold) runs agree after
/// the transient to ~1e-4 m.
#[test]
fn sampled_data_at_1khz_agrees_with_continuous_time() {
    let continuous = Scenario::paper();
    let sampled =
        common::paper_with("integrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 1000.0");
    let c = proposed_controller(&continuous);
    let a = run_controller(&continuous, &c);
    let b = run_controller(&sampled, &c);
    assert_eq!(a.samples.len(), b.samples.len());
    let mut worst = 0.0f64;
    for (sa, sb) in a.samples.iter().zip(&b.samples) {
        assert!((sa.t_s - sb.t_s).abs() < 1e-9);
        if sa.t_s >= 20.0 {
            worst = worst.max((sa.state.fixed_rows::<3>(0) - sb.state.fixed_rows::<3>(0)).amax());
        }
    }
    assert!(
        worst < 1e-4,
        "max position difference after 20 s: {worst} m"
    );
    assert!(worst > 0.0, "the two runs must differ (the hold is real)");
}

/// A slow controller (50 Hz) differs visibly from the continuous one: the hold is applied.
#[test]
fn controller_rate_changes_the_result() {
    let slow = common::paper_with(
        "integrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 50.0\nhorizon_s = 10.0",
    );
    let fast = common::paper_with(
        "integrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 1000.0\nhorizon_s = 10.0",
    );
    let c = proposed_controller(&fast);
    let (a, b) = (run_controller(&slow, &c), run_controller(&fast, &c));
    let last = |r: &RunResult| r.samples.last().map(|s| s.state).unwrap();
    assert!((last(&a) - last(&b)).fixed_rows::<3>(0).amax() > 1e-5);
}

/// Eq. (28) as printed (β1 dropped) is visibly worse than the corrected law.
#[test]
fn literal_eq28_is_visibly_worse() {
    let scenario = Scenario::paper();
    let corrected = proposed_controller(&scenario);
    let literal = Backstepping {
        eq28: Eq28Form::AsPrinted,
        ..corrected
    };
    let good = max_e1_after(&run_controller(&scenario, &corrected), 20.0);
    let bad = run_controller(&scenario, &literal);
    let bad_e1 = max_e1_after(&bad, 20.0);
    let worst = |a: [f64; 3]| a.iter().copied().fold(0.0, f64::max);
    assert!(
        bad.status != RunStatus::Completed || worst(bad_e1) > 10.0 * worst(good),
        "literal {bad_e1:?} vs corrected {good:?}"
    );
}

/// The quadratic baseline equals the BLF law for small errors: near a setpoint both give
/// nearly the same command.
#[test]
fn baseline_matches_blf_for_small_errors() {
    use helictl::control::Controller;
    use helictl::reference::Reference;
    let text = helictl::scenario::PAPER_SCENARIO_TOML
        .replace(
            "position_m = [2.0, 2.0, 1.5]",
            "position_m = [0.02, -0.01, -5.01]",
        )
        .replace(
            "attitude_rad = [0.0, 0.0, -0.1]",
            "attitude_rad = [0.0, 0.0, 0.003]",
        );
    let text = common::replace_table(
        &text,
        "reference",
        "kind = \"setpoint\"\nposition_m = [0.0, 0.0, -5.0]",
    );
    let s = Scenario::from_toml(&text).unwrap();
    let r = s.reference.sample(0.0);
    let (p, b) = (proposed_controller(&s), baseline_controller(&s));
    let (mut sp, mut sb) = ([0.0; 16], [0.0; 16]);
    p.initial_state(0.0, &s.initial, &r, &mut sp).unwrap();
    b.initial_state(0.0, &s.initial, &r, &mut sb).unwrap();
    let mut derivative = [0.0; 16];
    let cp = p
        .evaluate(0.0, &s.initial, &r, &sp, None, &mut derivative)
        .unwrap();
    let cb = b
        .evaluate(0.0, &s.initial, &r, &sb, None, &mut derivative)
        .unwrap();
    let rel = (cp.command.torque_n_m - cb.command.torque_n_m).norm() / cp.command.torque_n_m.norm();
    assert!(rel < 1e-2, "relative torque difference {rel}");
    let rel_t = (cp.command.thrust_accel_n_s2 - cb.command.thrust_accel_n_s2).abs()
        / cp.command.thrust_accel_n_s2.abs();
    assert!(rel_t < 1e-2, "relative T_M2 difference {rel_t}");
}

/// A 5 Hz sampled-data controller drives e6 through its barrier: the BLF run stops with
/// the cause and keeps the data up to the stop.
#[test]
fn reaching_a_barrier_stops_the_run_and_keeps_the_data() {
    let scenario =
        common::paper_with("integrator = \"rk4\"\ncontroller_rate_hz = 5.0\nhorizon_s = 10.0");
    let run = run_controller(&scenario, &proposed_controller(&scenario));
    let RunStatus::Stopped { t_s, cause } = &run.status else {
        panic!("expected a stop, got {:?}", run.status);
    };
    assert_eq!(cause.kind(), "barrier", "{cause}");
    assert!(cause.to_string().contains("e6"), "{cause}");
    assert!(*t_s > 0.0 && *t_s < 10.0);
    let last = run.samples.last().unwrap().t_s;
    assert!(
        last <= *t_s && last >= t_s - 0.011,
        "data kept up to {last}, stop at {t_s}"
    );
    let m = metrics::compute(
        &run,
        &scenario.controller.gains,
        helictl::control::BarrierKind::Logarithmic,
        &scenario.metrics,
    );
    assert_eq!(m.status, "stopped");
    assert_eq!(m.stop_kind.as_deref(), Some("barrier"));
}

/// The same scenario twice gives bit-identical logs.
#[test]
fn runs_are_deterministic() {
    let s = common::paper_with("horizon_s = 5.0");
    let c = proposed_controller(&s);
    let (a, b) = (run_controller(&s, &c), run_controller(&s, &c));
    assert_eq!(a.samples.len(), b.samples.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert_eq!(x.state.as_slice(), y.state.as_slice());
    }
}

/// A 4 Hz baseline loses thrust (T_M ≤ 0): a typed stop, not a panic or NaN.
#[test]
fn non_positive_thrust_stops_the_baseline() {
    let scenario =
        common::paper_with("integrator = \"rk4\"\ncontroller_rate_hz = 4.0\nhorizon_s = 2.0");
    let run = run_controller(&scenario, &baseline_controller(&scenario));
    let RunStatus::Stopped { cause, .. } = &run.status else {
        panic!("expected a stop, got {:?}", run.status);
    };
    assert_eq!(cause.kind(), "thrust", "{cause}");
    assert!(!run.samples.is_empty());
}
