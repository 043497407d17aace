//! Timed waypoints joined by minimum-snap polynomials: P_d and ψ_d pass through each
//! waypoint at its time, minimizing ∫ |P_d⁽⁴⁾|² dt (and ∫ ψ_d⁽⁴⁾² dt) over piecewise
//! polynomials of degree 9 that are continuous to the 4th derivative, start and end at rest
//! (derivatives 1 to 4 zero) and hold the first and last waypoint before and after.
//!
//! Segment i runs from t_i to t_{i+1} (T_i = t_{i+1} − t_i) as p_i(τ) = Σ_k c_ik τ^k with
//! τ = (t − t_i)/T_i ∈ [0, 1], so that d^k/dt^k = T_i^−k d^k/dτ^k. The coefficients are the
//! solution of the equality-constrained quadratic program's KKT system (`docs/derivation.md`
//! §9), solved once per scenario with nalgebra's LU.

use super::{Reference, ReferenceSample};
use crate::math::Vec3;

/// Most segments (one fewer than the waypoints) a reference may have.
pub const MAX_SEGMENTS: usize = 16;
/// Coefficients per polynomial: degree 9.
const COEFFICIENTS: usize = 10;
/// x, y, z and ψ.
const AXES: usize = 4;

/// A minimum-snap trajectory through timed waypoints (see the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoints {
    segments: usize,
    /// t_0 … t_M, s.
    times_s: [f64; MAX_SEGMENTS + 1],
    /// c_ik per segment and axis (x, y, z in m, ψ in rad).
    coefficients: [[[f64; COEFFICIENTS]; AXES]; MAX_SEGMENTS],
}

/// k-th derivative factor of τ^j: j! / (j − k)!.
fn falling(j: usize, k: usize) -> f64 {
    (0..k).map(|i| (j - i) as f64).product()
}

impl Waypoints {
    /// Number of segments (waypoints − 1).
    pub fn segments(&self) -> usize {
        self.segments
    }

    /// The waypoints' times, s.
    pub fn times_s(&self) -> &[f64] {
        &self.times_s[..=self.segments]
    }

    /// d^k/dt^k of `axis` at `t_s`, k = 0..=4.
    fn derivatives(&self, axis: usize, t_s: f64) -> [f64; 5] {
        let times = self.times_s();
        let (first, last) = (times[0], times[self.segments]);
        // Before the first and after the last time: the end waypoint, at rest.
        let (i, tau) = if t_s <= first {
            (0, 0.0)
        } else if t_s >= last {
            (self.segments - 1, 1.0)
        } else {
            let i = times.partition_point(|&t| t <= t_s).clamp(1, self.segments) - 1;
            (i, (t_s - times[i]) / (times[i + 1] - times[i]))
        };
        let c = &self.coefficients[i][axis];
        let duration = times[i + 1] - times[i];
        let mut out = [0.0; 5];
        let mut scale = 1.0;
        for (k, o) in out.iter_mut().enumerate() {
            // Horner on the k-th derivative's coefficients.
            let mut v = 0.0;
            for j in (k..COEFFICIENTS).rev() {
                v = v * tau + c[j] * falling(j, k);
            }
            *o = v * scale;
            scale /= duration;
        }
        if !(first..last).contains(&t_s) {
            out[1..].fill(0.0);
        }
        out
    }
}

impl Reference for Waypoints {
    fn sample(&self, t_s: f64) -> ReferenceSample {
        let [x, y, z, yaw] = core::array::from_fn(|a| self.derivatives(a, t_s));
        let mut position = [Vec3::zeros(); 5];
        for (k, p) in position.iter_mut().enumerate() {
            *p = Vec3::new(x[k], y[k], z[k]);
        }
        ReferenceSample {
            position,
            yaw: [yaw[0], yaw[1], yaw[2]],
        }
    }
}

/// Why waypoints give no trajectory.
#[cfg(feature = "std")]
#[derive(Debug, Clone, PartialEq)]
pub enum WaypointError {
    /// Fewer than two, or more than [`MAX_SEGMENTS`] + 1 waypoints.
    Count(usize),
    /// The lists of times, positions and yaws differ in length.
    Lengths,
    /// Time `index` does not follow the one before it (or is not finite).
    Times(usize),
    /// The solve failed: a singular system in double precision, for intervals so short, so
    /// long or so unequal (the shortest and longest, s) that the powers the system holds
    /// (T^−4, (T_min/T)^7) vanish or overflow.
    Singular {
        /// The shortest interval between waypoints, s.
        shortest_s: f64,
        /// The longest, s.
        longest_s: f64,
    },
}

#[cfg(feature = "std")]
impl core::fmt::Display for WaypointError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            WaypointError::Count(n) => write!(
                f,
                "{n} waypoints: a trajectory needs 2 to {} of them",
                MAX_SEGMENTS + 1
            ),
            WaypointError::Lengths => write!(f, "times, positions and yaws differ in length"),
            WaypointError::Times(i) => write!(
                f,
                "time [{i}] does not follow time [{}]: times must increase strictly",
                i.saturating_sub(1)
            ),
            WaypointError::Singular {
                shortest_s,
                longest_s,
            } => write!(
                f,
                "the minimum-snap system is singular in double precision: its intervals run from {} s to {} s, far too short, too long or too unequal for the powers the system holds (T^−4, (T_min/T)^7)",
                crate::math::Short(*shortest_s),
                crate::math::Short(*longest_s)
            ),
        }
    }
}

#[cfg(feature = "std")]
impl Waypoints {
    /// The minimum-snap trajectory through `positions_m` (and `yaws_rad`) at `times_s`.
    pub fn new(
        times_s: &[f64],
        positions_m: &[[f64; 3]],
        yaws_rad: &[f64],
    ) -> Result<Self, WaypointError> {
        let n = times_s.len();
        if !(2..=MAX_SEGMENTS + 1).contains(&n) {
            return Err(WaypointError::Count(n));
        }
        if positions_m.len() != n || yaws_rad.len() != n {
            return Err(WaypointError::Lengths);
        }
        if let Some(i) =
            (0..n).find(|&i| !times_s[i].is_finite() || (i > 0 && times_s[i] <= times_s[i - 1]))
        {
            return Err(WaypointError::Times(i));
        }
        let values: Vec<[f64; AXES]> = positions_m
            .iter()
            .zip(yaws_rad)
            .map(|(p, y)| [p[0], p[1], p[2], *y])
            .collect();
        let durations: Vec<f64> = times_s.windows(2).map(|w| w[1] - w[0]).collect();
        let solution = solve(&durations, &values).ok_or_else(|| WaypointError::Singular {
            shortest_s: durations.iter().copied().fold(f64::INFINITY, f64::min),
            longest_s: durations.iter().copied().fold(0.0, f64::max),
        })?;
        let mut w = Self {
            segments: n - 1,
            times_s: [0.0; MAX_SEGMENTS + 1],
            coefficients: [[[0.0; COEFFICIENTS]; AXES]; MAX_SEGMENTS],
        };
        w.times_s[..n].copy_from_slice(times_s);
        for (i, seg) in w.coefficients.iter_mut().take(n - 1).enumerate() {
            for (a, c) in seg.iter_mut().enumerate() {
                for (k, v) in c.iter_mut().enumerate() {
                    *v = solution[(COEFFICIENTS * i + k, a)];
                }
            }
        }
        Ok(w)
    }
}

/// The KKT system [H Aᵀ; A 0] [c; λ] = [0; b] of min ½ cᵀ H c subject to A c = b, for every
/// axis at once (one right-hand side each); the coefficients are the first 10 M rows.
#[cfg(feature = "std")]
fn solve(durations: &[f64], values: &[[f64; AXES]]) -> Option<nalgebra::DMatrix<f64>> {
    use nalgebra::DMatrix;
    let m = durations.len();
    let unknowns = COEFFICIENTS * m;
    let rows = 6 * m + 4;
    let size = unknowns + rows;
    let mut kkt = DMatrix::<f64>::zeros(size, size);
    let mut rhs = DMatrix::<f64>::zeros(size, AXES);
    // H: ∫₀¹ (d⁴p/dt⁴)² T dt = T^−7 ∫₀¹ (d⁴p/dτ⁴)² dτ, scaled by the shortest T^7 (the same
    // minimizer, a better-conditioned system).
    let shortest = durations.iter().copied().fold(f64::INFINITY, f64::min);
    for (i, &t) in durations.iter().enumerate() {
        let weight = (shortest / t).powi(7);
        for j in 4..COEFFICIENTS {
            for k in 4..COEFFICIENTS {
                kkt[(COEFFICIENTS * i + j, COEFFICIENTS * i + k)] =
                    weight * falling(j, 4) * falling(k, 4) / (j + k - 7) as f64;
            }
        }
    }
    let mut row = unknowns;
    let mut constrain = |kkt: &mut DMatrix<f64>, terms: &[(usize, f64)], b: [f64; AXES]| {
        for &(col, v) in terms {
            kkt[(row, col)] += v;
            kkt[(col, row)] += v;
        }
        for (a, v) in b.iter().enumerate() {
            rhs[(row, a)] = *v;
        }
        row += 1;
    };
    // d^k p_i / dt^k at τ = 0 or 1, as terms of the unknowns.
    let at = |i: usize, k: usize, end: bool| -> Vec<(usize, f64)> {
        let scale = durations[i].powi(-(k as i32)) * shortest.powi(k as i32);
        (k..COEFFICIENTS)
            .filter(|&j| end || j == k)
            .map(|j| (COEFFICIENTS * i + j, falling(j, k) * scale))
            .collect()
    };
    for i in 0..m {
        constrain(&mut kkt, &at(i, 0, false), values[i]);
        constrain(&mut kkt, &at(i, 0, true), values[i + 1]);
    }
    for k in 1..=4 {
        constrain(&mut kkt, &at(0, k, false), [0.0; AXES]);
        constrain(&mut kkt, &at(m - 1, k, true), [0.0; AXES]);
    }
    for i in 1..m {
        for k in 1..=4 {
            let mut terms = at(i - 1, k, true);
            terms.extend(at(i, k, false).into_iter().map(|(c, v)| (c, -v)));
            constrain(&mut kkt, &terms, [0.0; AXES]);
        }
    }
    debug_assert_eq!(row, size);
    let x = kkt.lu().solve(&rhs)?;
    x.iter()
        .all(|v| v.is_finite())
        .then(|| x.rows(0, unknowns).into_owned())
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// `c` (coefficients in t − t0, seconds) and its derivatives at `tau_s`.
    fn poly(c: &[f64; 10], tau_s: f64) -> [f64; 5] {
        core::array::from_fn(|k| {
            (k..10)
                .map(|j| c[j] * falling(j, k) * tau_s.powi((j - k) as i32))
                .sum()
        })
    }

    fn close(a: f64, b: f64, what: &str) {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{what}: {a} vs {b}"
        );
    }

    /// One segment at rest at both ends: the degree-9 polynomial with p(0) = 0, p(T) = Δ
    /// and derivatives 1..4 zero at both ends, Δ (126 s⁵ − 420 s⁶ + 540 s⁷ − 315 s⁸ + 70 s⁹)
    /// with s = t/T (the only one: ten conditions, ten coefficients).
    #[test]
    fn one_segment_is_the_rest_to_rest_polynomial() {
        let w = Waypoints::new(
            &[2.0, 6.0],
            &[[1.0, -2.0, 5.0], [3.0, 2.0, 4.0]],
            &[0.0, 0.5],
        )
        .unwrap();
        let smooth = |s: f64| {
            126.0 * s.powi(5) - 420.0 * s.powi(6) + 540.0 * s.powi(7) - 315.0 * s.powi(8)
                + 70.0 * s.powi(9)
        };
        for i in 0..=40 {
            let t = 2.0 + 0.1 * f64::from(i);
            let r = w.sample(t);
            let s = smooth((t - 2.0) / 4.0);
            close(r.position[0][0], 1.0 + 2.0 * s, "x");
            close(r.position[0][1], -2.0 + 4.0 * s, "y");
            close(r.position[0][2], 5.0 - s, "z");
            close(r.yaw[0], 0.5 * s, "yaw");
        }
    }

    /// Two segments, t = [0, 1, 3], x = [0, 1, 0]: the minimizer solved exactly (sympy's
    /// Lagrange conditions in rational arithmetic, coefficients in t − t_i), reproduced to
    /// 1e-9 in the value and every derivative to the 4th, at and between the waypoints.
    #[test]
    fn two_segments_match_the_exact_minimum_snap_solution() {
        let first = [
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            51723.0 / 2752.0,
            -130053.0 / 2752.0,
            135829.0 / 2752.0,
            -68607.0 / 2752.0,
            3465.0 / 688.0,
        ];
        let second = [
            1.0,
            623.0 / 344.0,
            -399.0 / 344.0,
            -7567.0 / 2752.0,
            5705.0 / 2752.0,
            -18249.0 / 11008.0,
            49.0 / 16.0,
            -107129.0 / 44032.0,
            35721.0 / 44032.0,
            -17325.0 / 176128.0,
        ];
        let w = Waypoints::new(
            &[0.0, 1.0, 3.0],
            &[[0.0; 3], [1.0, 0.0, 0.0], [0.0; 3]],
            &[0.0; 3],
        )
        .unwrap();
        for i in 0..=60 {
            let t = 0.05 * f64::from(i);
            let exact = if t < 1.0 {
                poly(&first, t)
            } else {
                poly(&second, t - 1.0)
            };
            let r = w.sample(t);
            for (k, (got, want)) in r.position.iter().zip(exact).enumerate() {
                close(got[0], want, &format!("x^({k}) at t = {t}"));
                assert_eq!(got[1], 0.0);
            }
        }
    }

    /// Through many uneven waypoints: every waypoint is met, each derivative to the 4th is
    /// continuous at the knots, and outside [t_0, t_M] the end waypoint holds at rest (the
    /// derivatives there are zero on both sides).
    #[test]
    fn many_waypoints_are_met_and_continuous_to_the_fourth_derivative() {
        let times = [0.0, 3.0, 4.0, 9.0, 15.0, 16.5, 30.0];
        let p: Vec<[f64; 3]> = (0..7)
            .map(|i| {
                let x = f64::from(i);
                [10.0 * (0.7 * x).sin(), 5.0 * x, -2.0 + 0.3 * x * x]
            })
            .collect();
        let yaw = [0.0, 0.3, -0.2, 0.5, 0.5, 0.1, 0.0];
        let w = Waypoints::new(&times, &p, &yaw).unwrap();
        for (i, &t) in times.iter().enumerate() {
            let r = w.sample(t);
            for (got, want) in r.position[0].iter().zip(p[i]) {
                close(*got, want, "waypoint");
            }
            close(r.yaw[0], yaw[i], "yaw");
            let (before, after) = (w.sample(t - 1e-7), w.sample(t + 1e-7));
            for k in 0..5 {
                let jump = (after.position[k] - before.position[k]).norm();
                let scale = r.position[k].norm().max(1.0);
                assert!(
                    jump < 1e-4 * scale,
                    "derivative {k} jumps by {jump} at t = {t}"
                );
            }
        }
        for t in [-5.0, 30.0, 40.0] {
            let r = w.sample(t);
            for k in 1..5 {
                assert_eq!(r.position[k].norm(), 0.0, "t = {t}, derivative {k}");
            }
        }
    }

    #[test]
    fn bad_waypoints_are_refused() {
        let two = [[0.0; 3]; 2];
        assert_eq!(
            Waypoints::new(&[0.0], &two[..1], &[0.0]),
            Err(WaypointError::Count(1))
        );
        assert_eq!(
            Waypoints::new(&[0.0, 0.0], &two, &[0.0; 2]),
            Err(WaypointError::Times(1))
        );
        assert_eq!(
            Waypoints::new(&[0.0, 1.0], &two[..1], &[0.0; 2]),
            Err(WaypointError::Lengths)
        );
        let many: Vec<f64> = (0..=MAX_SEGMENTS + 1).map(|i| i as f64).collect();
        let at = vec![[0.0; 3]; many.len()];
        assert_eq!(
            Waypoints::new(&many, &at, &vec![0.0; many.len()]),
            Err(WaypointError::Count(MAX_SEGMENTS + 2))
        );
    }
}
