//! Dryden turbulence in the closed loop: a 6,000 s hover at 10 m in light turbulence logs
//! the specification's σ and autocorrelations (issue #19's numbers). The field alone is
//! tested in `tests/dryden_field.rs`; here the helicopter flies through it.

mod common;

use helictl::disturbance::dryden::{intensities_m_s, scales_m};
use helictl::experiment::run_kept;
use helictl::scenario::Scenario;
use std::sync::atomic::AtomicBool;

/// The hover, in a mean wind of 8 m/s at 20 ft, flown by the baseline (which has no
/// barrier to stop at in the gusts of a long flight).
fn hover() -> String {
    common::hover_at(10.0, "[]")
        + r#"
[wind]
speed_20ft_m_s = 8.0
direction_rad = 0.0
ground_z_m = 20.0

[wind.turbulence]
severity = "light"
model = "in-loop"
seed = 5
sample_interval_s = 0.01

[[controllers]]
name = "backstepping"
kind = "backstepping"

[simulation]
integrator = "rk4"
step_s = 0.01
horizon_s = 6000.0
output_rate_hz = 10.0
"#
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn sigma(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
}

/// The normalized autocorrelation at `lag` samples.
fn autocorrelation(x: &[f64], lag: usize) -> f64 {
    let m = mean(x);
    let n = x.len() - lag;
    let c: f64 = (0..n).map(|i| (x[i] - m) * (x[i + lag] - m)).sum::<f64>() / n as f64;
    c / (sigma(x) * sigma(x))
}

#[test]
fn a_long_hover_logs_the_specifications_statistics() {
    let scenario = Scenario::from_toml(&hover()).unwrap();
    let built = scenario.controllers[0].build(&scenario).unwrap();
    let run = run_kept(&scenario, built.controller(), &AtomicBool::new(false)).unwrap();
    assert!(
        run.metrics.stop_time_s.is_none(),
        "{:?}",
        run.metrics.stop_reason
    );
    let rows: Vec<_> = run.result.samples.iter().filter(|s| s.row).collect();
    assert_eq!(rows.len(), 60_001);
    let column =
        |k: usize| -> Vec<f64> { rows.iter().map(|s| s.air.turbulence_uvw_m_s[k]).collect() };
    let (u, v, w) = (column(0), column(1), column(2));
    let altitude = mean(&rows.iter().map(|s| s.air.altitude_m).collect::<Vec<_>>());
    let airspeed = mean(&rows.iter().map(|s| s.air.airspeed_m_s).collect::<Vec<_>>());
    assert!(
        (altitude - 10.0).abs() < 0.01,
        "it hovers at 10 m: {altitude}"
    );
    // Light: W20 = 15 kt; σ and L of the low-altitude model at 10 m.
    let expected = intensities_m_s(15.0 * 0.514_444, altitude);
    for (name, x, s) in [
        ("u", &u, expected[0]),
        ("v", &v, expected[1]),
        ("w", &w, expected[2]),
    ] {
        let measured = sigma(x);
        assert!(
            (measured / s - 1.0).abs() < 0.05,
            "σ_{name} = {measured} m/s, the specification's {s} m/s"
        );
    }
    // Autocorrelations: exp(−Vτ/L_u) for u, (1 − Vτ/(2 L_w)) exp(−Vτ/L_w) for w (L_w = h),
    // at the mean airspeed (the time constants follow the flight's).
    let l = scales_m(altitude);
    for lag in [10, 50, 100] {
        let tau = lag as f64 * 0.1;
        let analytic = (-airspeed * tau / l[0]).exp();
        let measured = autocorrelation(&u, lag);
        assert!(
            (measured - analytic).abs() < 0.04,
            "u at {tau} s: {measured} vs {analytic}"
        );
    }
    for lag in [5, 13, 25] {
        let tau = lag as f64 * 0.1;
        let x = airspeed * tau / l[2];
        let analytic = (1.0 - x / 2.0) * (-x).exp();
        let measured = autocorrelation(&w, lag);
        assert!(
            (measured - analytic).abs() < 0.04,
            "w at {tau} s: {measured} vs {analytic}"
        );
    }
}
