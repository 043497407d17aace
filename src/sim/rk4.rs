//! The classical fixed-step fourth-order Runge–Kutta method, written once over any state
//! [`RkState`]: a closed-loop state of any dimension `D` (fixed-size, allocation-free, or
//! `Dyn` for a controller of many states) and a batch of runs on SIMD lanes. The right-hand
//! side may fail, which ends the step with its error.

use crate::num::Real;
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, OVector};

/// A state RK4 can step: components of a number type [`Real`], combined component by
/// component in place.
pub trait RkState: Clone {
    /// The number type of a component (`f64`, or one value per lane).
    type Scalar: Real;
    /// `self_j = y_j + k_j h` for every component j: a stage's state.
    fn set_stage(&mut self, y: &Self, k: &Self, h: Self::Scalar);
    /// `self_j = f(self_j, [k1_j, k2_j, k3_j, k4_j])` for every component j.
    fn update_with_stages(
        &mut self,
        k: [&Self; 4],
        f: impl Fn(Self::Scalar, [Self::Scalar; 4]) -> Self::Scalar,
    );
}

impl<D: Dim> RkState for OVector<f64, D>
where
    DefaultAllocator: Allocator<D>,
{
    type Scalar = f64;
    #[inline(always)]
    fn set_stage(&mut self, y: &Self, k: &Self, h: f64) {
        let pairs = y.as_slice().iter().zip(k.as_slice());
        for (o, (y, k)) in self.as_mut_slice().iter_mut().zip(pairs) {
            *o = y + k * h;
        }
    }
    #[inline(always)]
    fn update_with_stages(&mut self, k: [&Self; 4], f: impl Fn(f64, [f64; 4]) -> f64) {
        let [k1, k2, k3, k4] = k.map(|k| k.as_slice());
        let stages = k1.iter().zip(k2).zip(k3).zip(k4);
        for (o, (((k1, k2), k3), k4)) in self.as_mut_slice().iter_mut().zip(stages) {
            *o = f(*o, [*k1, *k2, *k3, *k4]);
        }
    }
}

/// The lanes' closed-loop state (`sim::lanes`: one array of lanes per component). The
/// three stages' states share one copy of their code (`set_stage` is not inlined): a batch's
/// step runs the kernel between them, and the whole step's code must fit the instruction
/// cache.
impl<T: Real, const M: usize> RkState for [T; M] {
    type Scalar = T;
    #[inline(never)]
    fn set_stage(&mut self, y: &Self, k: &Self, h: T) {
        for j in 0..M {
            self[j] = y[j] + k[j] * h;
        }
    }
    #[inline(always)]
    fn update_with_stages(&mut self, k: [&Self; 4], f: impl Fn(T, [T; 4]) -> T) {
        for j in 0..M {
            self[j] = f(self[j], [k[0][j], k[1][j], k[2][j], k[3][j]]);
        }
    }
}

/// One RK4 step of size `h_s` from (`t_s`, `y`) for ẏ = f(t, y).
pub fn rk4_step<S: RkState, E>(
    t_s: f64,
    y: &S,
    h_s: f64,
    f: impl FnMut(f64, &S) -> Result<S, E>,
) -> Result<S, E> {
    rk4_step_between(t_s, t_s + h_s, y, None, f)
}

/// One RK4 step from `t0_s` to exactly `t1_s` (the last stage is evaluated at `t1_s` itself,
/// so a caller stepping on a grid meets the same time values again), optionally with the
/// first stage `k1 = f(t0, y)` already known: [`rk4_in_place`] on a copy of `y`.
pub fn rk4_step_between<S: RkState, E>(
    t0_s: f64,
    t1_s: f64,
    y: &S,
    k1: Option<&S>,
    mut f: impl FnMut(f64, &S) -> Result<S, E>,
) -> Result<S, E> {
    let first;
    let k1 = match k1 {
        Some(k) => k,
        None => {
            first = f(t0_s, y)?;
            &first
        }
    };
    let mut next = y.clone();
    let mut work = [y.clone(), y.clone(), y.clone(), y.clone()];
    rk4_in_place(t0_s, t1_s, &mut next, k1, &mut work, |t, at, out| {
        *out = f(t, at)?;
        Ok(())
    })?;
    Ok(next)
}

/// The RK4 step from (`t0_s`, `y`) to exactly `t1_s`, into `y`, with its first stage `k1`
/// known; `work` holds a stage's state and k2..k4, evaluated in that order (k2, k3 at the
/// step's middle, k4 at its end) by `f(t, state, derivative out)`. On an error `y` is left
/// as it was. [`rk4_stages`] then [`rk4_finish`].
#[inline(always)]
pub fn rk4_in_place<S: RkState, E>(
    t0_s: f64,
    t1_s: f64,
    y: &mut S,
    k1: &S,
    work: &mut [S; 4],
    f: impl FnMut(f64, &S, &mut S) -> Result<(), E>,
) -> Result<(), E> {
    rk4_stages(t0_s, t1_s, y, k1, work, f)?;
    rk4_finish(t0_s, t1_s, y, k1, work);
    Ok(())
}

/// The stages of [`rk4_in_place`]: k2..k4 into `work[1..]` (`work[0]` a stage's state),
/// `y` untouched, so a caller can keep what it needs of the start state before
/// [`rk4_finish`] (a batch keeps only the lanes a stage flagged).
#[inline(always)]
pub fn rk4_stages<S: RkState, E>(
    t0_s: f64,
    t1_s: f64,
    y: &S,
    k1: &S,
    work: &mut [S; 4],
    mut f: impl FnMut(f64, &S, &mut S) -> Result<(), E>,
) -> Result<(), E> {
    let h = t1_s - t0_s;
    let mid = t0_s + 0.5 * h;
    let (half, whole) = (S::Scalar::splat(0.5 * h), S::Scalar::splat(h));
    let [stage, k2, k3, k4] = work;
    stage.set_stage(y, k1, half);
    f(mid, stage, k2)?;
    stage.set_stage(y, k2, half);
    f(mid, stage, k3)?;
    stage.set_stage(y, k3, whole);
    f(t1_s, stage, k4)
}

/// The end of [`rk4_in_place`]: `y` stepped to `t1_s` with `k1` and the stages
/// [`rk4_stages`] left in `work`, y + h/6 (k1 + 2 (k2 + k3) + k4).
#[inline(always)]
pub fn rk4_finish<S: RkState>(t0_s: f64, t1_s: f64, y: &mut S, k1: &S, work: &[S; 4]) {
    let h = t1_s - t0_s;
    let [_, k2, k3, k4] = work;
    let (two, sixth) = (S::Scalar::splat(2.0), S::Scalar::splat(h / 6.0));
    y.update_with_stages([k1, k2, k3, k4], |y, [k1, k2, k3, k4]| {
        y + (k1 + (k2 + k3) * two + k4) * sixth
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Harmonic oscillator: RK4's global error falls as h⁴.
    #[test]
    fn fourth_order_convergence_on_the_harmonic_oscillator() {
        let error = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = Vector2::new(1.0, 0.0);
            for k in 0..n {
                y = rk4_step(k as f64 * h, &y, h, |_, y| {
                    Ok::<_, ()>(Vector2::new(y[1], -y[0]))
                })
                .unwrap();
            }
            (y - Vector2::new(1f64.cos(), -1f64.sin())).norm()
        };
        let ratio = error(50) / error(100);
        assert!((ratio - 16.0).abs() < 0.5, "ratio {ratio}");
    }
}
