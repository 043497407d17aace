//! Tests of the fold: its helpers, and each lane of a fold on the lanes against its run's.

use super::*;
use crate::num::Lanes;

/// An overshoot is past zero opposite to the initial error; an initial error of rounding
/// size (or zero) has no side, and every excursion counts.
#[test]
fn overshoot_has_a_side_only_for_a_real_initial_error() {
    assert_eq!(
        (side(-8.0), side(2e-9), side(1e-14), side(-0.0)),
        (-1.0, 1.0, 0.0, 0.0)
    );
    assert_eq!((past(-1.0, 0.5), past(-1.0, -0.5)), (0.5, -0.5));
    assert_eq!((past(0.0, 0.5), past(0.0, -2.0)), (0.5, 2.0));
}

#[test]
fn the_time_mean_is_trapezoidal_over_uneven_points() {
    // v = t on [0, 1] at uneven points: mean 1/2 exactly; v = t²: trapezoid error known.
    let mut m = TimeMean::<f64, 2>::new();
    for t in [0.0, 0.1, 0.5, 0.55, 1.0] {
        m.push(t, [t, t * t]);
    }
    let [linear, square] = m.mean().unwrap();
    assert!((linear - 0.5).abs() < 1e-15);
    let trapezoid: f64 = [(0.0, 0.1), (0.1, 0.5), (0.5, 0.55), (0.55, 1.0)]
        .iter()
        .map(|(a, b): &(f64, f64)| 0.5 * (b - a) * (a * a + b * b))
        .sum();
    assert!((square - trapezoid).abs() < 1e-15);
    let mut one = TimeMean::<f64, 1>::new();
    assert!(one.mean().is_none());
    one.push(3.0, [7.0]);
    assert_eq!(one.mean(), Some([7.0]));
}

#[test]
fn crossings_are_interpolated_within_their_interval() {
    assert_eq!(crossing_time(1.0, 2.0, 2.0, 0.0, 1.0), 1.5);
    assert_eq!(crossing_time(0.0, 0.0, 1.0, 4.0, 1.0), 0.25);
    // A flat or non-finite interval gives its end.
    assert_eq!(crossing_time(0.0, 1.0, 1.0, 1.0, 1.0), 1.0);
    assert_eq!(crossing_time(0.0, f64::NAN, 1.0, 2.0, 1.0), 1.0);
}

/// Each lane of the helpers is its `f64` value, on the edges too (±0, the bounds, NaN,
/// a flat interval).
#[test]
fn every_lane_of_the_helpers_is_its_scalar_value() {
    let v = Lanes::new([-8.0, 2e-9, -0.0, f64::NAN]);
    let w = Lanes::new([0.5, -0.5, 3.0, 1.0]);
    let bits = |x: f64| x.to_bits();
    for i in 0..4 {
        assert_eq!(bits(side(v).0[i]), bits(side(v.0[i])));
        assert_eq!(
            bits(past(side(v), w).0[i]),
            bits(past(side(v.0[i]), w.0[i]))
        );
        let c = crossing_time(1.0, v, 2.0, w, Lanes::new([1.0; 4]));
        assert_eq!(
            bits(c.0[i]),
            bits(crossing_time(1.0, v.0[i], 2.0, w.0[i], 1.0))
        );
    }
    let e: [Lanes<4>; 14] = core::array::from_fn(|k| Lanes::new([0.1 * k as f64, 2.0, -0.0, 0.3]));
    let b: [Lanes<4>; 14] = [Lanes::new([1.0, 2.0, 0.5, 0.2]); 14];
    let need = theorem1_need(&b, &e);
    for i in 0..4 {
        let scalar = theorem1_need(&b.map(|x| x.0[i]), &e.map(|x| x.0[i]));
        assert_eq!(need.map(|x| bits(x.0[i])), scalar.map(bits));
    }
}

proptest::proptest! {
    /// Each step's need is the largest 1/(kb² − e²) of its components (∞ where a gap is not
    /// positive), bit for bit: as computed from the smallest gap.
    #[test]
    fn theorem1_need_is_the_largest_reciprocal_gap(
        bounds in proptest::collection::vec(
            proptest::prop_oneof![8 => 0.0..3.0f64, 1 => proptest::strategy::Just(0.5)],
            14,
        ),
        errors in proptest::collection::vec(
            proptest::prop_oneof![
                8 => -3.0..3.0f64,
                1 => proptest::strategy::Just(-0.5),
                1 => proptest::strategy::Just(f64::NAN),
            ],
            14,
        ),
    ) {
        let b: [f64; 14] = core::array::from_fn(|i| bounds[i]);
        let e: [f64; 14] = core::array::from_fn(|i| errors[i]);
        let steps: [&[usize]; 6] = [&[0, 1, 2], &[3, 4, 5], &[6, 7, 8], &[9, 10, 11], &[12], &[13]];
        let need = theorem1_need(&b, &e);
        for (j, step) in steps.iter().enumerate() {
            let largest = step
                .iter()
                .map(|&i| {
                    let gap = b[i] * b[i] - e[i] * e[i];
                    if gap > 0.0 { 1.0 / gap } else { f64::INFINITY }
                })
                .fold(0.0, f64::max);
            proptest::prop_assert_eq!(need[j].to_bits(), largest.to_bits(), "step {}", j + 1);
        }
    }
}

mod lanes_equal_scalar {
    use super::*;
    use crate::num::Lanes;
    use proptest::prelude::*;

    const VALUES: usize = 31;

    /// A point whose numbers are `v` in field order (x2, attitude, errors, the observer
    /// errors, V, thrust, tail thrust, flapping, T_M2, τ).
    fn point<T: Real>(v: &[T]) -> MetricPoint<T> {
        let v3 = |k: usize| V3::new(v[k], v[k + 1], v[k + 2]);
        MetricPoint {
            x2_m_s: v3(0),
            attitude_rad: [v[3], v[4], v[5]],
            errors: core::array::from_fn(|k| v[6 + k]),
            force_error_sq: v[20],
            moment_error_sq: v[21],
            lyapunov: v[22],
            main_thrust_n: v[23],
            tail_thrust_n: v[24],
            flap_rad: [v[25], v[26]],
            thrust_accel_n_s2: v[27],
            torque_n_m: v3(28),
        }
    }

    /// Mostly ordinary numbers around the barriers and the tolerance, and the edges: ±0, 1
    /// (a barrier), NaN, ∞.
    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -2.0..2.0f64,
            1 => Just(0.0),
            1 => Just(-0.0),
            1 => Just(1.0),
            1 => Just(0.5),
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
        ]
    }

    fn runs() -> impl Strategy<Value = Vec<[Vec<f64>; 4]>> {
        let lane = || prop::collection::vec(value(), VALUES);
        prop::collection::vec([lane(), lane(), lane(), lane()], 1..24)
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// Four runs folded on the lanes give each lane the fold of its run alone, bit for
        /// bit, whatever the points hold: crossings back and forth, NaN, ±0, infinities.
        #[test]
        fn each_lane_is_its_run_folded_alone(
            points in runs(),
            bounds in prop::collection::vec(0.1..3.0f64, 14 * 4),
            k in prop::collection::vec(0.0..5.0f64, 6 * 4),
        ) {
            let settings = MetricsSettings { settling_time_s: 1.0, tolerance_m: 0.5 };
            let bounds_of = |i: usize| -> [f64; 14] { core::array::from_fn(|j| bounds[14 * i + j]) };
            let k_of = |i: usize| -> [f64; 6] { core::array::from_fn(|j| k[6 * i + j]) };
            let mut lanes = Fold::<Lanes<4>>::new(
                core::array::from_fn(|j| Lanes::from_fn(|i| bounds_of(i)[j])),
                Some(core::array::from_fn(|j| Lanes::from_fn(|i| k_of(i)[j]))),
                &settings,
            );
            let mut alone: Vec<Fold<f64>> =
                (0..4).map(|i| Fold::new(bounds_of(i), Some(k_of(i)), &settings)).collect();
            for (n, values) in points.iter().enumerate() {
                let t_s = 0.25 * n as f64;
                let on_lanes: Vec<Lanes<4>> =
                    (0..VALUES).map(|v| Lanes::from_fn(|i| values[i][v])).collect();
                lanes.push(t_s, &point(&on_lanes));
                for (i, fold) in alone.iter_mut().enumerate() {
                    fold.push(t_s, &point(&values[i]));
                }
            }
            for (i, fold) in alone.iter().enumerate() {
                prop_assert_eq!(format!("{:?}", lanes.lane(i)), format!("{fold:?}"), "lane {}", i);
            }
        }
    }
}

mod usage_of_every_point {
    use super::*;
    use proptest::prelude::*;

    /// A barrier's bound: ordinary, a power of two (whose largest double below is nearest),
    /// or an edge of the doubles (subnormal, the smallest normal, huge).
    fn bound() -> impl Strategy<Value = f64> {
        prop_oneof![
            6 => 0.1..3.0f64,
            1 => Just(0.5),
            1 => Just(2.0),
            1 => Just(f64::from_bits(1)),
            1 => Just(1e-310),
            1 => Just(f64::MIN_POSITIVE),
            1 => Just(1e300),
        ]
    }

    /// An error against its bound `kb`: a few ulps either side of ±kb, a fraction of kb, or
    /// an edge (NaN, ±∞, ±0).
    fn error_of(kb: f64, (kind, fraction, ulps): (u8, f64, i8)) -> f64 {
        let near = f64::from_bits(kb.to_bits().saturating_add_signed(i64::from(ulps)));
        match kind % 6 {
            0 => near,
            1 => -near,
            2 | 3 => kb * fraction,
            4 => kb * (1.0 - f64::EPSILON / 2.0) * fraction.signum(),
            _ => {
                [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0][ulps.rem_euclid(5) as usize]
            }
        }
    }

    /// The usage, margin and first crossing of each barrier as defined, point by point:
    /// max |e|/kb (from 0), min kb − |e| (from ∞), and the first point whose usage is 1 or
    /// more, interpolated from the last point's usage below 1.
    fn per_point(bounds: &[f64; 14], points: &[(f64, [f64; 14])]) -> [[f64; 3]; 14] {
        let mut out = [[0.0, f64::INFINITY, f64::NAN]; 14];
        let mut last: Option<(f64, [f64; 14])> = None;
        for (t_s, errors) in points {
            let usage: [f64; 14] = core::array::from_fn(|i| errors[i].abs() / bounds[i]);
            for (i, [max_usage, min_margin, first]) in out.iter_mut().enumerate() {
                *max_usage = max_usage.max(usage[i]);
                *min_margin = min_margin.min(bounds[i] - errors[i].abs());
                if usage[i] >= 1.0 && first.is_nan() {
                    *first = match last {
                        Some((t0, u0)) if u0[i] < 1.0 => {
                            crossing_time(t0, u0[i], *t_s, usage[i], 1.0)
                        }
                        _ => *t_s,
                    };
                }
            }
            last = Some((*t_s, usage));
        }
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        /// The fold's usage and margin (from max |e|) and its first crossings (looked at
        /// near the barrier only) are those of every point, bit for bit.
        #[test]
        fn usage_margin_and_crossings_are_those_of_every_point(
            bounds in prop::collection::vec(bound(), 14),
            points in prop::collection::vec(
                prop::collection::vec((any::<u8>(), -1.5..1.5f64, -3i8..=3), 14),
                0..12,
            ),
        ) {
            let bounds: [f64; 14] = core::array::from_fn(|i| bounds[i]);
            let points: Vec<(f64, [f64; 14])> = points
                .iter()
                .enumerate()
                .map(|(n, p)| (0.5 * n as f64, core::array::from_fn(|i| error_of(bounds[i], p[i]))))
                .collect();
            let settings = MetricsSettings { settling_time_s: 1.0, tolerance_m: 0.5 };
            let mut fold = Fold::new(bounds, None, &settings);
            for (t_s, errors) in &points {
                let zero3 = V3::zeros();
                fold.push(*t_s, &MetricPoint {
                    x2_m_s: zero3,
                    attitude_rad: [0.0; 3],
                    errors: *errors,
                    force_error_sq: 0.0,
                    moment_error_sq: 0.0,
                    lyapunov: 0.0,
                    main_thrust_n: 0.0,
                    tail_thrust_n: 0.0,
                    flap_rad: [0.0; 2],
                    thrust_accel_n_s2: 0.0,
                    torque_n_m: zero3,
                });
            }
            let bits = |v: [f64; 3]| v.map(f64::to_bits);
            for (i, expected) in per_point(&bounds, &points).iter().enumerate() {
                let got = [fold.usage(i), fold.margin(i), fold.first_crossing_s[i]];
                prop_assert_eq!(bits(got), bits(*expected), "barrier {}: {:?} against {:?}", i, got, expected);
            }
        }
    }
}
