//! Dryden turbulence that follows the flight: at a fixed altitude and airspeed its
//! statistics are MIL-F-8785C's (σ and the autocorrelations of the u and w filters), and in
//! a climb they follow the altitude.

use approx::assert_relative_eq;
use helictl::disturbance::dryden::{intensities_m_s, scales_m};
use helictl::disturbance::{DrydenField, DrydenFieldSpec};

const DT: f64 = 0.05;

fn spec(seed: u64, interval_s: f64) -> DrydenFieldSpec {
    DrydenFieldSpec {
        w20_m_s: 7.7,
        seed,
        interval_s,
        min_airspeed_m_s: 1.0,
    }
}

/// (u, v, w) at the grid points (interval `dt`) of a flight at `altitude(t)` and
/// `airspeed_m_s`.
fn record_at(
    dt: f64,
    n: usize,
    altitude: impl Fn(f64) -> f64,
    airspeed_m_s: f64,
    seed: u64,
) -> Vec<[f64; 3]> {
    let mut field = DrydenField::start(spec(seed, dt), altitude(0.0), airspeed_m_s);
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * dt;
        let uvw = field.at(t);
        out.push([uvw[0], uvw[1], uvw[2]]);
        field.reach_grid_point(altitude(t + dt), airspeed_m_s);
    }
    out
}

fn record(n: usize, altitude: impl Fn(f64) -> f64, airspeed_m_s: f64, seed: u64) -> Vec<[f64; 3]> {
    record_at(DT, n, altitude, airspeed_m_s, seed)
}

/// The two-sided power spectral density of `x` (interval `dt`) at `omega` rad/s, averaged
/// over segments of `segment` samples (periodograms by direct summation).
fn psd(x: &[f64], dt: f64, segment: usize, omega: f64) -> f64 {
    let segments = x.len() / segment;
    let mut total = 0.0;
    for s in 0..segments {
        let (mut re, mut im) = (0.0, 0.0);
        for (k, v) in x[s * segment..(s + 1) * segment].iter().enumerate() {
            let phase = omega * k as f64 * dt;
            re += v * phase.cos();
            im -= v * phase.sin();
        }
        total += (re * re + im * im) * dt / segment as f64;
    }
    total / segments as f64
}

/// The spectra are the Dryden forms (two-sided, R(τ) = (1/2π)∫S e^{iωτ}dω):
/// S_u = 2bσ²/(1 + b²ω²) and S_w = bσ²(1 + 3b²ω²)/(1 + b²ω²)², b = L/V, within 1 dB at
/// ω = 0.3/b, 1/b and 3/b, at two altitudes (400 segments of 40 b each).
#[test]
fn spectra_match_the_dryden_forms() {
    let airspeed_m_s = 12.0;
    for altitude_m in [10.0, 100.0] {
        let sigma = intensities_m_s(7.7, altitude_m);
        let b = scales_m(altitude_m) / airspeed_m_s;
        for axis in [0usize, 2] {
            let dt = b[axis] / 20.0;
            let segment = 800;
            let series = record_at(dt, 400 * segment, |_| altitude_m, airspeed_m_s, 21);
            let x: Vec<f64> = series.iter().map(|s| s[axis]).collect();
            for f in [0.3, 1.0, 3.0] {
                let omega = f / b[axis];
                let bw = b[axis] * omega;
                let expected = if axis == 0 {
                    2.0 * b[axis] * sigma[0] * sigma[0] / (1.0 + bw * bw)
                } else {
                    b[axis] * sigma[2] * sigma[2] * (1.0 + 3.0 * bw * bw)
                        / ((1.0 + bw * bw) * (1.0 + bw * bw))
                };
                let db = 10.0 * (psd(&x, dt, segment, omega) / expected).log10();
                assert!(
                    db.abs() < 1.0,
                    "h = {altitude_m} m, axis {axis}, ω b = {f}: {db:+.2} dB"
                );
            }
        }
    }
}

fn autocovariance(x: &[f64], lag: usize) -> f64 {
    let n = x.len() - lag;
    (0..n).map(|i| x[i] * x[i + lag]).sum::<f64>() / n as f64
}

/// σ within 6 % and R(τ)/R(0) at τ = L/V within 0.06 of e⁻¹ (u) and ½e⁻¹ (v, w), at two
/// altitudes and two airspeeds, each over about 1,500 correlation times of u.
#[test]
fn statistics_match_the_specification_at_two_altitudes_and_two_speeds() {
    for altitude_m in [10.0, 100.0] {
        for airspeed_m_s in [3.0, 12.0] {
            let sigma = intensities_m_s(7.7, altitude_m);
            let scale = scales_m(altitude_m);
            let tau = scale / airspeed_m_s;
            let n = (1500.0 * tau[0] / DT) as usize;
            let series = record(n, |_| altitude_m, airspeed_m_s, 11);
            for axis in 0..3 {
                let x: Vec<f64> = series.iter().map(|s| s[axis]).collect();
                let var = autocovariance(&x, 0);
                let what = format!("h = {altitude_m} m, V = {airspeed_m_s} m/s, axis {axis}");
                assert_relative_eq!(var.sqrt(), sigma[axis], max_relative = 0.06);
                let lag = (tau[axis] / DT).round() as usize;
                let r = autocovariance(&x, lag) / var;
                let expected = if axis == 0 {
                    (-1f64).exp()
                } else {
                    0.5 * (-1f64).exp()
                };
                assert!((r - expected).abs() < 0.06, "{what}: R(τ)/R(0) = {r}");
            }
        }
    }
}

/// In a climb from 10 m to 300 m the intensity of u falls and the correlation time of w
/// grows with L_w = h, as the specification has them at each altitude.
#[test]
fn statistics_follow_the_altitude_in_a_climb() {
    let airspeed_m_s = 10.0;
    let duration_s = 60_000.0;
    let climb = |t: f64| 10.0 + 290.0 * (t / duration_s).min(1.0);
    let n = (duration_s / DT) as usize;
    let series = record(n, climb, airspeed_m_s, 5);
    let tenth = n / 10;
    for (part, range) in [("low", 0..tenth), ("high", n - tenth..n)] {
        let mid_t = (range.start + range.end) as f64 / 2.0 * DT;
        let h = climb(mid_t);
        let sigma = intensities_m_s(7.7, h);
        let u: Vec<f64> = series[range.clone()].iter().map(|s| s[0]).collect();
        let w: Vec<f64> = series[range].iter().map(|s| s[2]).collect();
        let var_u = autocovariance(&u, 0);
        assert_relative_eq!(var_u.sqrt(), sigma[0], max_relative = 0.12);
        let var_w = autocovariance(&w, 0);
        assert_relative_eq!(var_w.sqrt(), sigma[2], max_relative = 0.12);
        let lag = (h / airspeed_m_s / DT).round() as usize;
        let r = autocovariance(&w, lag) / var_w;
        assert!(
            (r - 0.5 * (-1f64).exp()).abs() < 0.08,
            "{part} (h = {h:.0} m): R_w(L_w/V)/R_w(0) = {r}"
        );
    }
    let (low, high) = (
        intensities_m_s(7.7, 10.0)[0],
        intensities_m_s(7.7, 300.0)[0],
    );
    assert!(high < 0.6 * low, "σ_u falls with altitude: {low} → {high}");
}

/// Between grid points the turbulence is linear in time, and continuous across them.
#[test]
fn the_turbulence_is_continuous_and_linear_between_grid_points() {
    let mut field = DrydenField::start(spec(3, DT), 20.0, 5.0);
    let before = field.at(DT);
    let mid = field.at(0.5 * DT);
    assert_relative_eq!(mid, (field.at(0.0) + before) * 0.5, epsilon = 1e-12);
    field.reach_grid_point(20.0, 5.0);
    assert_eq!(field.at(DT), before);
    assert_eq!(field.next_grid_s(), 2.0 * DT);
}
