//! The per-point part of the metrics, written once over [`Real`]: one run at `f64`
//! ([`super::MetricsAccumulator`]) or one run per lane at `Lanes<N>` (`super::lanes`), each
//! lane the bits of its run alone. Every point folds into maxima, minima, time integrals and
//! the first times of a few events; an event not yet seen is NaN.

use super::point::{amax3, MetricPoint};
use super::MetricsSettings;
use crate::num::{clamp01, Mask, Real, V3};

/// The time mean of `K` signals over the points pushed: the trapezoidal integral over the
/// span, or the single value when the span is empty.
#[derive(Debug, Clone, Copy)]
pub(super) struct TimeMean<T: Real, const K: usize> {
    pub(super) start_s: Option<f64>,
    last_s: f64,
    last: [T; K],
    integral: [T; K],
}

impl<T: Real, const K: usize> TimeMean<T, K> {
    pub(super) fn new() -> Self {
        Self {
            start_s: None,
            last_s: 0.0,
            last: [T::zero(); K],
            integral: [T::zero(); K],
        }
    }

    fn push(&mut self, t_s: f64, values: [T; K]) {
        if self.start_s.is_some() {
            let half_dt = T::splat(0.5 * (t_s - self.last_s));
            for (i, v) in values.iter().enumerate() {
                self.integral[i] += half_dt * (self.last[i] + *v);
            }
        } else {
            self.start_s = Some(t_s);
        }
        self.last_s = t_s;
        self.last = values;
    }

    fn lane(&self, i: usize) -> TimeMean<f64, K> {
        TimeMean {
            start_s: self.start_s,
            last_s: self.last_s,
            last: self.last.map(|v| v.lane(i)),
            integral: self.integral.map(|v| v.lane(i)),
        }
    }
}

impl<const K: usize> TimeMean<f64, K> {
    /// `None` when nothing was pushed.
    pub(super) fn mean(&self) -> Option<[f64; K]> {
        let span = self.last_s - self.start_s?;
        Some(if span > 0.0 {
            self.integral.map(|v| v / span)
        } else {
            self.last
        })
    }
}

/// When a signal going from `v0` at `t0` to `v1` at `t1` passes `level` (linear
/// interpolation, within [t0, t1]; `t1` where the interval is flat or not finite).
pub(super) fn crossing_time<T: Real>(t0: f64, v0: T, t1: f64, v1: T, level: T) -> T {
    let fraction = (v0 - level) / (v0 - v1);
    let (t0, t1) = (T::splat(t0), T::splat(t1));
    T::select(
        T::any_not_finite(&[fraction]),
        t1,
        t0 + clamp01(fraction) * (t1 - t0),
    )
}

/// Below this |e1(0)| (m) or |x2(0)| (m/s) an initial error has no side to overshoot from
/// (rounding of a reference that starts on the state gives 1e-14).
const NO_SIDE: f64 = 1e-9;

/// The side of an initial error: ±1, or 0 within [`NO_SIDE`] of zero.
pub(super) fn side<T: Real>(v: T) -> T {
    let no_side = T::splat(NO_SIDE);
    T::select(
        no_side.lt(v),
        T::one(),
        T::select(v.lt(-no_side), -T::one(), T::zero()),
    )
}

/// How far `v` is past zero on the side opposite to `side` (any side when `side` is 0).
pub(super) fn past<T: Real>(side: T, v: T) -> T {
    let zero = T::zero();
    T::select(side.ge(zero).and(side.le(zero)), v.abs(), -side * v)
}

/// Theorem 1's state-dependent conditions: the smallest k_j with k_j ≥ 1/(kb_ji² − e_ji²)
/// for every component i of step j, given the 14 `bounds` and `errors` (infinite at or
/// beyond a barrier).
pub fn theorem1_need<T: Real>(bounds: &[T; 14], errors: &[T; 14]) -> [T; 6] {
    let gap = |i: usize| bounds[i] * bounds[i] - errors[i] * errors[i];
    let step = |j: usize| need_of([gap(3 * j), gap(3 * j + 1), gap(3 * j + 2)]);
    // Written out, not `array::from_fn` over index slices: that form was left a loop of
    // calls in some builds of the Monte Carlo batch (+60 % for this fold).
    [
        step(0),
        step(1),
        step(2),
        step(3),
        need_of([gap(12)]),
        need_of([gap(13)]),
    ]
}

/// The smallest k with k ≥ 1/gap_i for every `gaps` (infinite where a gap is not positive).
/// max_i 1/gap_i is 1/min_i gap_i, bit for bit, when every gap is positive (division rounds
/// monotonically): one division a step instead of one a component.
#[inline(always)]
fn need_of<T: Real, const K: usize>(gaps: [T; K]) -> T {
    let (smallest, closed) = gaps.iter().fold(
        (T::splat(f64::INFINITY), T::Mask::splat(false)),
        |(smallest, closed), &gap| (smallest.min(gap), closed.or(T::zero().lt(gap).not())),
    );
    T::select(closed, T::splat(f64::INFINITY), T::one() / smallest)
}

/// The last point pushed: what interpolated crossings need (with `Fold::last_abs_errors`).
#[derive(Debug, Clone, Copy)]
struct Previous<T: Real> {
    t_s: f64,
    e1_inf_m: T,
}

/// Everything the points of a run fold into (one run per lane at `Lanes<N>`; all lanes take
/// the same times).
#[derive(Debug, Clone, Copy)]
pub struct Fold<T: Real> {
    pub(super) settings: MetricsSettings,
    pub(super) bounds: [T; 14],
    /// k1..k6 of the BLF controller whose Theorem 1 state condition is checked, if any.
    pub(super) theorem1_k: Option<[T; 6]>,
    previous: Option<Previous<T>>,
    /// |e| of each constrained error at the last point, overwritten in place as each error
    /// of the next is folded (read only where a barrier is first reached).
    last_abs_errors: [T; 14],
    pub(super) simulated_until_s: f64,
    e1_sign0: V3<T>,
    x2_sign0: V3<T>,
    pub(super) lyapunov_initial_and_max: [T; 2],
    /// max |e| of each constrained error (e1..e6 in the order of `TrackingErrors::to_array`;
    /// −∞ before a point with a number): its usage |e|/kb and margin kb − |e| at the end
    /// (`usage`, `margin`), since both round monotonically in |e|: their extremes over the
    /// points are those of max |e|, bit for bit.
    pub(super) max_abs_error: [T; 14],
    pub(super) max_abs_e1_after_settling_m: [T; 3],
    pub(super) overshoot_m: [T; 3],
    pub(super) overshoot_after_settling_m: [T; 3],
    pub(super) velocity_overshoot_m_s: [T; 3],
    pub(super) peak_velocity_error_m_s: [T; 3],
    pub(super) peak_attitude_rad: [T; 3],
    pub(super) thrust_range_n: [T; 2],
    pub(super) peak_tail_thrust_n: T,
    pub(super) peak_flapping_rad: [T; 2],
    pub(super) peak_thrust_accel_n_s2: T,
    pub(super) peak_torque_n_m: T,
    /// The first (interpolated) crossing of each barrier; NaN before.
    pub(super) first_crossing_s: [T; 14],
    /// e1² per axis.
    pub(super) e1_sq: TimeMean<T, 3>,
    /// After the settling time: e1² per axis, ‖d1 − d̂1‖², ‖d2 − d̂2‖².
    pub(super) after: TimeMean<T, 5>,
    /// Whether ‖e1‖∞ was ever at or above the tolerance.
    pub(super) ever_outside: T::Mask,
    /// Since when ‖e1‖∞ has stayed below it (interpolated); NaN while outside.
    pub(super) inside_since_s: T,
    pub(super) theorem_margin: [T; 6],
    /// Per step of Theorem 1: 1 where its state condition holds, else 0.
    pub(super) theorem_holds: TimeMean<T, 6>,
}

impl<T: Real> Fold<T> {
    /// Nothing folded yet: usage against `bounds`, Theorem 1 with the gains `theorem1_k`.
    pub fn new(bounds: [T; 14], theorem1_k: Option<[T; 6]>, settings: &MetricsSettings) -> Self {
        let zero3 = [T::zero(); 3];
        Self {
            settings: *settings,
            bounds,
            theorem1_k,
            previous: None,
            last_abs_errors: [T::zero(); 14],
            simulated_until_s: 0.0,
            e1_sign0: V3::zeros(),
            x2_sign0: V3::zeros(),
            lyapunov_initial_and_max: [T::zero(); 2],
            max_abs_error: [T::splat(f64::NEG_INFINITY); 14],
            max_abs_e1_after_settling_m: zero3,
            overshoot_m: zero3,
            overshoot_after_settling_m: zero3,
            velocity_overshoot_m_s: zero3,
            peak_velocity_error_m_s: zero3,
            peak_attitude_rad: zero3,
            thrust_range_n: [T::splat(f64::INFINITY), T::splat(f64::NEG_INFINITY)],
            peak_tail_thrust_n: T::zero(),
            peak_flapping_rad: [T::zero(); 2],
            peak_thrust_accel_n_s2: T::zero(),
            peak_torque_n_m: T::zero(),
            first_crossing_s: [T::splat(f64::NAN); 14],
            e1_sq: TimeMean::new(),
            after: TimeMean::new(),
            ever_outside: T::Mask::splat(false),
            inside_since_s: T::splat(f64::NAN),
            theorem_margin: [T::splat(f64::INFINITY); 6],
            theorem_holds: TimeMean::new(),
        }
    }

    /// Folds in the point `p` at `t_s` (points in time order). `#[inline]` (with
    /// `MetricPoint::new` and V's sums): a copy in the codegen unit of the lanes' point
    /// loop, which inlines it; else rustc may place it in another unit, out of reach.
    #[inline]
    pub fn push(&mut self, t_s: f64, p: &MetricPoint<T>) {
        let e1_inf_m = amax3(&p.e1());
        if self.previous.is_none() {
            self.e1_sign0 = p.e1().map(side);
            self.x2_sign0 = p.x2_m_s.map(side);
            self.lyapunov_initial_and_max[0] = p.lyapunov;
        }
        self.simulated_until_s = t_s;
        self.tolerance(t_s, e1_inf_m);
        self.position(t_s, p);
        self.barriers(t_s, &p.errors);
        self.theorem1(t_s, &p.errors);
        self.actuation(p);
        self.previous = Some(Previous { t_s, e1_inf_m });
    }

    /// Time to tolerance: the last crossing into ‖e1‖∞ < tolerance.
    fn tolerance(&mut self, t_s: f64, e1_inf_m: T) {
        let tolerance = T::splat(self.settings.tolerance_m);
        let outside = e1_inf_m.ge(tolerance);
        self.ever_outside = self.ever_outside.or(outside);
        let entering = outside.not().and(self.inside_since_s.is_nan());
        if entering.any() {
            let at = match self.previous {
                Some(p) => T::select(
                    p.e1_inf_m.ge(tolerance),
                    crossing_time(p.t_s, p.e1_inf_m, t_s, e1_inf_m, tolerance),
                    T::splat(t_s),
                ),
                None => T::splat(t_s),
            };
            self.inside_since_s = T::select(entering, at, self.inside_since_s);
        }
        self.inside_since_s = T::select(outside, T::splat(f64::NAN), self.inside_since_s);
    }

    /// Position and velocity errors, overshoot, attitude, observer errors, V.
    fn position(&mut self, t_s: f64, p: &MetricPoint<T>) {
        let settling_s = self.settings.settling_time_s;
        let e1 = &p.e1();
        let overshoot = if t_s <= settling_s {
            &mut self.overshoot_m
        } else {
            &mut self.overshoot_after_settling_m
        };
        for i in 0..3 {
            overshoot[i] = overshoot[i].max(past(self.e1_sign0[i], e1[i]));
            self.velocity_overshoot_m_s[i] =
                self.velocity_overshoot_m_s[i].max(past(self.x2_sign0[i], p.x2_m_s[i]));
        }
        let e1_sq = [e1[0] * e1[0], e1[1] * e1[1], e1[2] * e1[2]];
        self.e1_sq.push(t_s, e1_sq);
        if t_s >= settling_s {
            for i in 0..3 {
                self.max_abs_e1_after_settling_m[i] =
                    self.max_abs_e1_after_settling_m[i].max(e1[i].abs());
            }
            let (d1, d2) = (p.force_error_sq, p.moment_error_sq);
            self.after.push(t_s, [e1_sq[0], e1_sq[1], e1_sq[2], d1, d2]);
        }
        for i in 0..3 {
            self.peak_velocity_error_m_s[i] =
                self.peak_velocity_error_m_s[i].max(p.x2_m_s[i].abs());
            self.peak_attitude_rad[i] = self.peak_attitude_rad[i].max(p.attitude_rad[i].abs());
        }
        self.lyapunov_initial_and_max[1] = self.lyapunov_initial_and_max[1].max(p.lyapunov);
    }

    /// max |e| and the first (interpolated) crossing of every barrier. The usage |e|/kb
    /// reaches 1 where |e| ≥ kb and nowhere else (kb > 0): division rounds monotonically,
    /// and the largest double below kb over kb is at most 1 − 2⁻⁵³ (the fold's tests), so
    /// only there is it computed. Each |e| then replaces the last point's.
    fn barriers(&mut self, t_s: f64, errors: &[T; 14]) {
        for (i, e) in errors.iter().enumerate() {
            let abs = e.abs();
            self.max_abs_error[i] = self.max_abs_error[i].max(abs);
            let reached = abs.ge(self.bounds[i]);
            if reached.and(self.first_crossing_s[i].is_nan()).any() {
                self.first_crossing(i, t_s, abs);
            }
            self.last_abs_errors[i] = abs;
        }
    }

    /// Where error `i`'s usage first reaches 1 at this point, its crossing time
    /// (interpolated from the last point's usage).
    fn first_crossing(&mut self, i: usize, t_s: f64, abs: T) {
        let (one, kb) = (T::one(), self.bounds[i]);
        let usage = abs / kb;
        let first = usage.ge(one).and(self.first_crossing_s[i].is_nan());
        let at = match self.previous {
            Some(q) => {
                let before = self.last_abs_errors[i] / kb;
                T::select(
                    before.lt(one),
                    crossing_time(q.t_s, before, t_s, usage, one),
                    T::splat(t_s),
                )
            }
            None => T::splat(t_s),
        };
        self.first_crossing_s[i] = T::select(first, at, self.first_crossing_s[i]);
    }

    /// max |e|/kb of error `i` over the points (0 before any).
    pub(super) fn usage(&self, i: usize) -> T {
        T::zero().max(self.max_abs_error[i] / self.bounds[i])
    }

    /// min kb − |e| of error `i` over the points (∞ before any).
    pub(super) fn margin(&self, i: usize) -> T {
        self.bounds[i] - self.max_abs_error[i]
    }

    /// Theorem 1: k_j ≥ 1/(kb_ji² − e_ji²) for every i of step j.
    fn theorem1(&mut self, t_s: f64, errors: &[T; 14]) {
        let Some(k) = &self.theorem1_k else {
            return;
        };
        let need = theorem1_need(&self.bounds, errors);
        let mut holds = [T::zero(); 6];
        for (j, need) in need.iter().enumerate() {
            let margin = k[j] - *need;
            self.theorem_margin[j] = self.theorem_margin[j].min(margin);
            holds[j] = T::select(margin.ge(T::zero()), T::one(), T::zero());
        }
        self.theorem_holds.push(t_s, holds);
    }

    /// Thrust, tail thrust, flapping, T_M2 and torque peaks.
    fn actuation(&mut self, p: &MetricPoint<T>) {
        let tm = p.main_thrust_n;
        self.thrust_range_n = [
            self.thrust_range_n[0].min(tm),
            self.thrust_range_n[1].max(tm),
        ];
        self.peak_tail_thrust_n = self.peak_tail_thrust_n.max(p.tail_thrust_n.abs());
        for i in 0..2 {
            self.peak_flapping_rad[i] = self.peak_flapping_rad[i].max(p.flap_rad[i].abs());
        }
        self.peak_thrust_accel_n_s2 = self.peak_thrust_accel_n_s2.max(p.thrust_accel_n_s2.abs());
        self.peak_torque_n_m = self.peak_torque_n_m.max(amax3(&p.torque_n_m));
    }

    /// Lane `i`'s fold: the run's own, as if it had been folded alone.
    pub fn lane(&self, i: usize) -> Fold<f64> {
        let l3 = |v: &[T; 3]| v.map(|x| x.lane(i));
        let l14 = |v: &[T; 14]| v.map(|x| x.lane(i));
        Fold {
            settings: self.settings,
            bounds: l14(&self.bounds),
            theorem1_k: self.theorem1_k.map(|k| k.map(|x| x.lane(i))),
            previous: self.previous.map(|p| Previous {
                t_s: p.t_s,
                e1_inf_m: p.e1_inf_m.lane(i),
            }),
            last_abs_errors: l14(&self.last_abs_errors),
            simulated_until_s: self.simulated_until_s,
            e1_sign0: self.e1_sign0.map(|x| x.lane(i)),
            x2_sign0: self.x2_sign0.map(|x| x.lane(i)),
            lyapunov_initial_and_max: self.lyapunov_initial_and_max.map(|x| x.lane(i)),
            max_abs_error: l14(&self.max_abs_error),
            max_abs_e1_after_settling_m: l3(&self.max_abs_e1_after_settling_m),
            overshoot_m: l3(&self.overshoot_m),
            overshoot_after_settling_m: l3(&self.overshoot_after_settling_m),
            velocity_overshoot_m_s: l3(&self.velocity_overshoot_m_s),
            peak_velocity_error_m_s: l3(&self.peak_velocity_error_m_s),
            peak_attitude_rad: l3(&self.peak_attitude_rad),
            thrust_range_n: self.thrust_range_n.map(|x| x.lane(i)),
            peak_tail_thrust_n: self.peak_tail_thrust_n.lane(i),
            peak_flapping_rad: self.peak_flapping_rad.map(|x| x.lane(i)),
            peak_thrust_accel_n_s2: self.peak_thrust_accel_n_s2.lane(i),
            peak_torque_n_m: self.peak_torque_n_m.lane(i),
            first_crossing_s: l14(&self.first_crossing_s),
            e1_sq: self.e1_sq.lane(i),
            after: self.after.lane(i),
            ever_outside: self.ever_outside.lane(i),
            inside_since_s: self.inside_since_s.lane(i),
            theorem_margin: self.theorem_margin.map(|x| x.lane(i)),
            theorem_holds: self.theorem_holds.lane(i),
        }
    }
}

#[cfg(test)]
#[path = "fold_tests.rs"]
mod tests;
