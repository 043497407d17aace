//! Metrics do not depend on the log rate: they are taken at every point the integrator
//! accepts, with time means and interpolated crossings, not at the rows of the log.

mod common;

use helictl::experiment::{baseline_controller, proposed_controller, run_metrics};
use helictl::output::metrics::RunMetrics;

/// Both controllers' metrics of the paper scenario over `horizon_s` with `integrator`
/// settings, logged at `rate_hz`.
fn metrics_at(integrator: &str, horizon_s: f64, rate_hz: f64) -> Vec<RunMetrics> {
    let s = common::paper_with(&format!(
        "horizon_s = {horizon_s}\noutput_rate_hz = {rate_hz}\n{integrator}"
    ));
    vec![
        run_metrics(&s, &proposed_controller(&s)),
        run_metrics(&s, &baseline_controller(&s)),
    ]
}

const RATES_HZ: [f64; 3] = [20.0, 100.0, 1000.0];

#[test]
fn fixed_step_metrics_are_the_same_bits_at_every_log_rate() {
    let rk4 = "integrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 500.0";
    let json = |rate| serde_json::to_string(&metrics_at(rk4, 6.0, rate)).unwrap();
    let reference = json(RATES_HZ[0]);
    for rate in &RATES_HZ[1..] {
        assert_eq!(json(*rate), reference, "{rate} Hz");
    }
}

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * a.abs().max(b.abs()),
        "{what}: {a} vs {b} (relative tolerance {rel})"
    );
}

#[test]
fn adaptive_step_metrics_agree_to_the_integrator_resolution_at_every_log_rate() {
    let dop853 = "integrator = \"dop853\"";
    let runs: Vec<Vec<RunMetrics>> = RATES_HZ
        .iter()
        .map(|r| metrics_at(dop853, 25.0, *r))
        .collect();
    for (rate, at_rate) in RATES_HZ.iter().zip(&runs).skip(1) {
        for (m, m0) in at_rate.iter().zip(&runs[0]) {
            let what = |name: &str| format!("{} {name} at {rate} Hz", m.controller);
            for i in 0..2 {
                close(
                    m.peak_flapping_rad[i],
                    m0.peak_flapping_rad[i],
                    2e-3,
                    &what("peak flapping"),
                );
            }
            for i in 0..3 {
                close(m.rmse_e1_m[i], m0.rmse_e1_m[i], 1e-5, &what("RMSE"));
                close(
                    m.max_abs_e1_m[i],
                    m0.max_abs_e1_m[i],
                    1e-6,
                    &what("max |e1|"),
                );
            }
            close(m.max_usage, m0.max_usage, 1e-6, &what("max usage"));
            let (t, t0) = (
                m.time_to_tolerance_s.unwrap(),
                m0.time_to_tolerance_s.unwrap(),
            );
            assert!(
                (t - t0).abs() < 1e-4,
                "{}: {t} vs {t0}",
                what("time to tolerance")
            );
        }
    }
}

/// At the default 100 Hz log the BLF's peak flapping |b| is the true peak (0.0650 rad near
/// t ≈ 0.007 s), not the 0.0630 of the nearest rows.
#[test]
fn a_peak_between_rows_is_measured() {
    let [blf, _] = &metrics_at("integrator = \"dop853\"", 1.0, 100.0)[..] else {
        panic!("two runs");
    };
    assert!(
        blf.peak_flapping_rad[1] > 0.0645,
        "peak |b| = {}",
        blf.peak_flapping_rad[1]
    );
}
