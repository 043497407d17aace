//! `kind = "linear"`: the observers and linearization with linear feedback, against the
//! closed loop's transfer function (`docs/derivation.md` §10) and as a scenario's entry.

mod common;

use helictl::control::gains_of_poles;
use helictl::experiment::{run_comparison, run_kept};
use helictl::scenario::{ControllerKind, Scenario};
use nalgebra::Complex;
use std::sync::atomic::AtomicBool;

#[test]
fn gains_are_the_coefficients_of_the_pole_polynomial() {
    // (s + 1)(s + 2)(s + 3)(s + 4) = s⁴ + 10 s³ + 35 s² + 50 s + 24.
    assert_eq!(
        gains_of_poles(&[1.0, 2.0, 3.0, 4.0]),
        [24.0, 50.0, 35.0, 10.0]
    );
    assert_eq!(gains_of_poles(&[1.5; 2]), [2.25, 3.0]);
}

/// A hover at its setpoint under d1 = [A sin ωt, 0, 0] (no other disturbance), flown by
/// the linear controller alone with poles `p` and observer gain l1.
fn hover(amplitude: f64, rate: f64, poles: [f64; 4], l1: f64) -> String {
    let force = format!("[{{ amplitude = {amplitude}, angular_rate_rad_s = {rate} }}]");
    format!(
        r#"{}
[controller]
l1_per_s = {l1}

[[controllers]]
name = "linear"
kind = "linear"
poles_per_s = [{}, {}, {}, {}]

[simulation]
horizon_s = 60.0
"#,
        common::hover_at(-5.0, &force),
        poles[0],
        poles[1],
        poles[2],
        poles[3]
    )
}

/// The largest |x| after `from_s` of the run, m.
fn amplitude_after(scenario: &Scenario, from_s: f64) -> f64 {
    let built = scenario.controllers[0].build(scenario).unwrap();
    let run = run_kept(scenario, built.controller(), &AtomicBool::new(false)).unwrap();
    run.result
        .samples
        .iter()
        .filter(|s| s.t_s >= from_s)
        .map(|s| s.state[0].abs())
        .fold(0.0, f64::max)
}

/// With the model exact the feedback linearization makes the x channel linear:
/// P(s) X(s) = (k3 s + s² + k2 s/(s + l1)) D1(s), P(s) = Π(s + p_i). The steady sinusoid's
/// amplitude is that of the transfer function, to the sampling of the log.
#[test]
fn a_sinusoidal_force_leaves_the_error_its_transfer_function_gives() {
    for (rate, poles, l1) in [
        (0.5, [1.0; 4], 200.0),
        (1.3, [0.8, 1.2, 2.0, 3.0], 200.0),
        (0.5, [1.0; 4], 5.0),
    ] {
        let amplitude = 0.4;
        let scenario = Scenario::from_toml(&hover(amplitude, rate, poles, l1)).unwrap();
        let k = gains_of_poles(&poles);
        let s = Complex::new(0.0, rate);
        let p: Complex<f64> = poles.iter().map(|p| s + p).product();
        let numerator = s * k[3] + s * s + s * k[2] / (s + l1);
        let expected = amplitude * (numerator.norm_sqr() / p.norm_sqr()).sqrt();
        let measured = amplitude_after(&scenario, 40.0);
        assert!(
            (measured - expected).abs() <= 1e-5 * expected,
            "ω = {rate}, poles {poles:?}, l1 = {l1}: {measured} m, transfer function {expected} m"
        );
    }
}

/// A constant force is observed and compensated: no error is left.
#[test]
fn a_constant_force_leaves_no_error() {
    let text = hover(0.5, 0.0, [1.0; 4], 200.0).replace(
        "x = [{ amplitude = 0.5, angular_rate_rad_s = 0 }]",
        "x = []",
    ) + "\n[[disturbance.steps]]\ntime_s = 1.0\nforce_m_s2 = [0.5, -0.3, 0.2]\nmoment_n_m = [0.02, -0.01, 0.01]\n";
    let scenario = Scenario::from_toml(&text).unwrap();
    assert!(amplitude_after(&scenario, 50.0) < 1e-6);
}

/// The linear kind's keys are its own; its defaults fly the paper flight inside the
/// barriers.
#[test]
fn linear_entries_are_validated_and_fly_the_paper_flight() {
    let base = helictl::scenario::PAPER_SCENARIO_TOML;
    let bad = [
        (
            "poles_per_s = [1.0, 2.0]",
            "controllers[0].poles_per_s",
            "exactly 4",
        ),
        (
            "poles_per_s = [1.0, 2.0, -3.0, 4.0]",
            "controllers[0].poles_per_s[2]",
            "within",
        ),
        (
            "barrier = \"unit\"",
            "controllers[0].barrier",
            "backstepping",
        ),
        (
            "[controllers.gains]\nk = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]",
            "controllers[0].gains.k",
            "poles_per_s",
        ),
    ];
    for (extra, path, words) in bad {
        let text = format!("{base}\n[[controllers]]\nname = \"lin\"\nkind = \"linear\"\n{extra}\n");
        let e = Scenario::from_toml(&text).unwrap_err();
        assert_eq!(e.path, path, "{e}");
        assert!(e.line.is_some(), "{e}");
        assert!(e.message.contains(words), "{e}");
    }
    let e = Scenario::from_toml(&format!(
        "{base}\n[[controllers]]\nname = \"b\"\nkind = \"blf\"\npoles_per_s = [1.0, 1.0, 1.0, 1.0]\n"
    ))
    .unwrap_err();
    assert_eq!(e.path, "controllers[0].poles_per_s", "{e}");

    let text = format!(
        "{base}\n[[controllers]]\nname = \"blf\"\nkind = \"blf\"\n\n[[controllers]]\nname = \"linear\"\nkind = \"linear\"\n"
    );
    let scenario = Scenario::from_toml(&text).unwrap();
    assert!(matches!(
        scenario.controllers[1].kind,
        ControllerKind::Linear { .. }
    ));
    let c = run_comparison(&scenario).unwrap();
    let linear = c.run("linear").unwrap();
    assert!(linear.metrics.stop_time_s.is_none());
    assert!(
        linear.metrics.max_usage < 1.0,
        "{}",
        linear.metrics.max_usage
    );
    // It is judged as any other controller beside the BLF, and has no Theorem 1.
    assert!(linear.metrics.theorem1.is_none());
    assert_eq!(c.verdicts.len(), 4);
    assert!(c.verdicts[2..]
        .iter()
        .all(|v| v.against.as_deref() == Some("linear")));
    // Its observers see the paper's disturbances as the BLF's do.
    assert!(linear.metrics.force_observer_rms_error_m_s2 < 0.05);
}
