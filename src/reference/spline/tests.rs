use super::*;

/// A quintic polynomial is reproduced exactly (to rounding), derivatives included, on
/// uneven sites: the spline space holds it.
#[test]
fn reproduces_a_quintic_with_its_derivatives() {
    let p = |t: f64| [1.0 - 2.0 * t + 0.5 * t.powi(3) - 0.1 * t.powi(5)];
    let dp = |t: f64, k: usize| match k {
        0 => p(t)[0],
        1 => -2.0 + 1.5 * t * t - 0.5 * t.powi(4),
        2 => 3.0 * t - 2.0 * t.powi(3),
        3 => 3.0 - 6.0 * t * t,
        _ => -12.0 * t,
    };
    let sites: Vec<f64> = (0..13)
        .map(|i| i as f64 * 0.25 + 0.01 * (i % 3) as f64)
        .collect();
    let values: Vec<[f64; 1]> = sites.iter().map(|t| p(*t)).collect();
    let s = Spline::interpolate(&sites, &values).unwrap();
    for i in 0..=300 {
        let t = sites[0] + (sites[12] - sites[0]) * i as f64 / 300.0;
        let d = s.derivatives(t)[0];
        for (k, v) in d.iter().enumerate() {
            assert!((v - dp(t, k)).abs() < 1e-9, "t = {t}, derivative {k}: {v}");
        }
    }
}

/// It passes through every point and is C⁶: the 4th derivative is continuous at a knot.
#[test]
fn interpolates_and_is_c4_at_knots() {
    let sites: Vec<f64> = (0..20).map(|i| (i as f64).powf(1.3)).collect();
    let values: Vec<[f64; 2]> = sites.iter().map(|t| [t.sin(), (0.3 * t).cos()]).collect();
    let s = Spline::interpolate(&sites, &values).unwrap();
    for (t, v) in sites.iter().zip(&values) {
        let d = s.derivatives(*t);
        assert!((d[0][0] - v[0]).abs() < 1e-12 && (d[1][0] - v[1]).abs() < 1e-12);
    }
    for knot in &sites[4..16] {
        let (below, above) = (s.derivatives(knot - 1e-9), s.derivatives(knot + 1e-9));
        for axis in 0..2 {
            let jump = (below[axis][4] - above[axis][4]).abs();
            assert!(jump < 1e-5, "4th derivative jumps by {jump} at {knot}");
        }
    }
}

#[test]
fn refuses_what_gives_no_spline() {
    let ok = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
    let v = [[0.0]; 8];
    assert_eq!(
        Spline::interpolate(&ok[..7], &v[..7]),
        Err(SplineError::Count {
            sites: 7,
            values: 7
        })
    );
    let mut back = ok;
    back[3] = 2.0;
    assert_eq!(
        Spline::interpolate(&back, &v),
        Err(SplineError::Sites { index: 3 })
    );
    let mut nan = v;
    nan[4] = [f64::NAN];
    assert_eq!(
        Spline::interpolate(&ok, &nan),
        Err(SplineError::Value { index: 4 })
    );
}

/// A cubic has no 4th derivative: smoothing keeps it exactly (to rounding), derivatives
/// included, at any time scale, on uneven sites.
#[test]
fn smoothing_keeps_a_cubic() {
    let p = |t: f64| [1.0 - 2.0 * t + 0.7 * t * t + 0.5 * t.powi(3)];
    let sites: Vec<f64> = (0..40)
        .map(|i| i as f64 * 0.1 + 0.004 * (i % 3) as f64)
        .collect();
    let values: Vec<[f64; 1]> = sites.iter().map(|t| p(*t)).collect();
    for tau in [0.05, 0.5, 3.0] {
        let s = Spline::smooth(&sites, &values, tau).unwrap();
        for i in 0..=200 {
            let t = sites[0] + (sites[39] - sites[0]) * i as f64 / 200.0;
            let d = s.derivatives(t)[0];
            let exact = [
                p(t)[0],
                -2.0 + 1.4 * t + 1.5 * t * t,
                1.4 + 3.0 * t,
                3.0,
                0.0,
            ];
            for k in 0..=4 {
                let off = (d[k] - exact[k]).abs();
                assert!(off < 1e-6, "τ = {tau}, t = {t}: d{k} off by {off}");
            }
        }
    }
}

/// The smoother's gain at angular rate ω is 1 / (1 + (ωτ)⁸) away from the ends: a sine
/// at ω = 1/τ comes out at half its amplitude, one at 1/(2τ) nearly whole, one at 2/τ
/// nearly gone (within 2 % of the amplitude).
#[test]
fn smoothing_passes_waves_with_its_gain() {
    let h = 0.01;
    let sites: Vec<f64> = (0..6001).map(|i| i as f64 * h).collect();
    let tau = 0.5;
    for w_tau in [0.5, 1.0, 2.0] {
        let w = w_tau / tau;
        let values: Vec<[f64; 1]> = sites.iter().map(|t| [(w * t).sin()]).collect();
        let s = Spline::smooth(&sites, &values, tau).unwrap();
        let gain = 1.0 / (1.0 + f64::powi(w_tau, 8));
        let worst = sites[1500..4500]
            .iter()
            .map(|t| (s.derivatives(*t)[0][0] - gain * (w * t).sin()).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 0.02,
            "ω τ = {w_tau}: off the gain {gain} by {worst}"
        );
    }
}
