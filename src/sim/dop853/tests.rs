use super::*;
use nalgebra::{Vector1, Vector2};

fn settings(tol: f64) -> Dop853Settings {
    Dop853Settings {
        rtol: tol,
        atol: tol,
        max_steps: 1_000_000,
    }
}

/// The tableau is consistent: each row of A sums to its node (c12 = 1), the weights b and
/// the 3rd-order weights sum to 1, the error weights to 0.
#[test]
fn tableau_rows_sum_to_their_nodes() {
    let rows: [(f64, f64); 11] = [
        (A21, C2),
        (A31 + A32, C3),
        (A41 + A43, C4),
        (A51 + A53 + A54, C5),
        (A61 + A64 + A65, C6),
        (A71 + A74 + A75 + A76, C7),
        (A81 + A84 + A85 + A86 + A87, C8),
        (A91 + A94 + A95 + A96 + A97 + A98, C9),
        (A101 + A104 + A105 + A106 + A107 + A108 + A109, C10),
        (A111 + A114 + A115 + A116 + A117 + A118 + A119 + A1110, C11),
        (
            A121 + A124 + A125 + A126 + A127 + A128 + A129 + A1210 + A1211,
            1.0,
        ),
    ];
    for (i, (sum, c)) in rows.iter().enumerate() {
        assert!((sum - c).abs() < 1e-14, "row {}: {sum} vs {c}", i + 2);
    }
    let b = B1 + B6 + B7 + B8 + B9 + B10 + B11 + B12;
    assert!((b - 1.0).abs() < 1e-14);
    assert!((BHH1 + BHH2 + BHH3 - 1.0).abs() < 1e-14);
    let e = ER1 + ER6 + ER7 + ER8 + ER9 + ER10 + ER11 + ER12;
    assert!(e.abs() < 1e-14, "{e}");
}

/// A time-dependent right-hand side (what c12 = 0 broke): ∫ cos 10t dt on [0, 1].
#[test]
fn integrates_a_time_dependent_right_hand_side_in_few_steps() {
    let mut s = Dop853::new(0.0, Vector1::new(0.0), settings(1e-9), 0.0);
    s.advance_to(1.0, |t, _| Ok::<_, ()>(Vector1::new((10.0 * t).cos())))
        .unwrap();
    let exact = (10.0f64).sin() / 10.0;
    assert!(
        (s.state()[0] - exact).abs() < 1e-11,
        "{}",
        s.state()[0] - exact
    );
    assert!(s.stats().accepted_steps < 40, "{:?}", s.stats());
}

/// Harmonic oscillator over many periods, logged at 20 output times: the error follows
/// the tolerance (tighter tolerance, smaller error), and landing on the output times
/// costs few extra steps.
#[test]
fn error_follows_the_tolerance_on_the_harmonic_oscillator() {
    let run = |tol: f64| {
        let mut s = Dop853::new(0.0, Vector2::new(1.0, 0.0), settings(tol), 0.0);
        for k in 1..=20 {
            s.advance_to(f64::from(k) * 2.0, |_, y| {
                Ok::<_, ()>(Vector2::new(y[1], -y[0]))
            })
            .unwrap();
        }
        let t = s.t_s();
        assert_eq!(t, 40.0);
        (
            (s.state() - Vector2::new(t.cos(), -t.sin())).norm(),
            s.stats(),
        )
    };
    let (e5, _) = run(1e-5);
    let (e10, stats) = run(1e-10);
    assert!(e10 < 1e-8 && e10 < e5 / 1000.0, "{e5} {e10}");
    assert!(stats.accepted_steps < 400, "{stats:?}");
}

/// Order 8: halving a fixed step (tolerance loose, steps forced by the output times)
/// divides the error by about 2⁸.
#[test]
fn eighth_order_convergence() {
    let error = |n: u32| {
        let mut s = Dop853::new(0.0, Vector2::new(1.0, 0.0), settings(1.0), 0.0);
        for k in 1..=n {
            s.advance_to(40.0 * f64::from(k) / f64::from(n), |_, y| {
                Ok::<_, ()>(Vector2::new(y[1], -y[0]))
            })
            .unwrap();
        }
        (s.state() - Vector2::new(40f64.cos(), -40f64.sin())).norm()
    };
    let ratio = error(40) / error(80);
    assert!(ratio > 200.0 && ratio < 320.0, "ratio {ratio}");
}

/// A failure that persists ahead makes the step underflow and is reported with the time
/// of the last good state; a failure the step can avoid is not.
#[test]
fn a_persistent_failure_is_reported_an_avoidable_one_is_not() {
    let mut s = Dop853::new(0.0, Vector1::new(0.0), settings(1e-9), 0.0);
    let result = s.advance_to(2.0, |t, _| {
        if t > 1.0 {
            Err("wall at t = 1")
        } else {
            Ok(Vector1::new(1.0))
        }
    });
    match result {
        Err(Dop853Error::Rhs { t_s, error }) => {
            assert_eq!(error, "wall at t = 1");
            assert!((t_s - 1.0).abs() < 1e-9, "{t_s}");
        }
        other => panic!("{other:?}"),
    }
    // A tiny step ahead fails once: shrinking avoids it, the run completes.
    let mut s = Dop853::new(0.0, Vector1::new(0.0), settings(1e-9), 0.5);
    let mut failed = false;
    s.advance_to(1.0, |t, _| {
        if t > 0.45 && !failed {
            failed = true;
            Err(())
        } else {
            Ok(Vector1::new(1.0))
        }
    })
    .unwrap();
    assert!((s.state()[0] - 1.0).abs() < 1e-12);
    assert!(s.stats().rejected_steps >= 1);
}
