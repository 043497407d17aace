//! The number types the core is written over: `f64` for one run, [`Lanes<N>`] for N runs
//! advanced together, one per SIMD lane.
//!
//! The model, the linearization, the observers and the controller are written once over
//! [`Real`]; the scalar build and the lane build are two instantiations of the same code, so
//! each lane computes the bits its run computes alone. A check that the scalar code answers
//! with an error (`?`) is a [`Checks::flag`] here, in the same place: the `f64` build keeps
//! the first cause ([`FirstCause`], turned into the `Result` of the public functions), the
//! lane build ORs the lanes that failed ([`LaneFlags`]), which the caller redoes through the
//! `f64` build, which names the cause.
//!
//! The trigonometry, logarithms and square roots are libm's on every lane and in every build
//! (the same bits on every platform): the trait is the project's own rather than simba's,
//! whose functions call std under `std` and compute sine and cosine apart. A data branch is
//! a [`Real::select`] on a [`Mask`].

mod lanes;
mod libm_lanes;
mod mask;

pub use lanes::{LaneCount, Lanes, SupportedLaneCount};
pub use mask::{LaneFlags, LaneMask};

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A 3-vector over `T`.
pub type V3<T> = nalgebra::Vector3<T>;
/// A 3×3 matrix over `T`.
pub type M3<T> = nalgebra::Matrix3<T>;

/// Mᵀ v without building Mᵀ: the products and sums of `m.transpose() * v` in nalgebra's
/// order (row j of Mᵀ against v, left to right), so the bits are the same.
#[inline(always)]
pub fn tr_mul<T: Real>(m: &M3<T>, v: &V3<T>) -> V3<T> {
    V3::from_fn(|j, _| m[(0, j)] * v[0] + m[(1, j)] * v[1] + m[(2, j)] * v[2])
}

/// |v|² as nalgebra's `norm_squared` computes it for a 3-vector, (x² + y²) + z², the same
/// bits at `f64`.
#[inline(always)]
pub fn norm_squared<T: Real>(v: &V3<T>) -> T {
    v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
}

/// `f64::clamp(v, 0, 1)`'s bits (NaN stays NaN, −0 stays −0), lane by lane.
#[inline(always)]
pub fn clamp01<T: Real>(v: T) -> T {
    let (zero, one) = (T::zero(), T::one());
    T::select(v.lt(zero), zero, T::select(one.lt(v), one, v))
}

/// A real number, or one per lane: IEEE `f64` arithmetic lane by lane.
pub trait Real:
    Copy
    + Debug
    + PartialEq
    + Default
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + num_traits::Zero
    + num_traits::One
{
    /// One truth value per lane: true where a lane fails a check.
    type Mask: Mask;

    /// How many runs one value holds.
    const LANES: usize;

    /// `v` in every lane.
    fn splat(v: f64) -> Self;
    /// Lane `i` from `f(i)`.
    fn from_fn(f: impl Fn(usize) -> f64) -> Self;
    /// The value of lane `i`.
    fn lane(self, i: usize) -> f64;
    /// (sin, cos), libm's `sincos` lane by lane.
    fn sin_cos(self) -> (Self, Self);
    /// Square root (libm's without `std`, the correctly rounded one either way).
    fn sqrt(self) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// `f64::max` lane by lane.
    fn max(self, other: Self) -> Self;
    /// `f64::min` lane by lane.
    fn min(self, other: Self) -> Self;
    /// ln x, libm's lane by lane (`math::ln`).
    fn ln(self) -> Self;
    /// Lane by lane `if mask { yes } else { no }`.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    /// Lanes where `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// Lanes where `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// Lanes where `self >= other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// Lanes where `!(self > other)` (NaN included).
    fn not_gt(self, other: Self) -> Self::Mask;
    /// Lanes holding NaN.
    fn is_nan(self) -> Self::Mask;
    /// Lanes where any of `values` is infinite or NaN.
    fn any_not_finite(values: &[Self]) -> Self::Mask;
}

/// One truth value per lane.
pub trait Mask: Copy + Debug {
    /// Lane by lane `self || other`.
    fn or(self, other: Self) -> Self;
    /// Lane by lane `self && other`.
    fn and(self, other: Self) -> Self;
    /// Lane by lane `!self`.
    fn not(self) -> Self;
    /// Whether any lane is true.
    fn any(self) -> bool;
    /// Whether lane `i` is true.
    fn lane(self, i: usize) -> bool;
    /// `holds` in every lane.
    fn splat(holds: bool) -> Self;
}

/// Where the core reports a failed check: exactly where the scalar code has a `?`.
pub trait Checks<T: Real, C> {
    /// The lanes in `fails` failed a check whose cause (for a scalar run) is `cause()`.
    fn flag(&mut self, fails: T::Mask, cause: impl FnOnce() -> C);
}

/// The `f64` build's checks: the first cause flagged (what an early return would give).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstCause<E>(Option<E>);

impl<E> Default for FirstCause<E> {
    fn default() -> Self {
        Self(None)
    }
}

impl<E> FirstCause<E> {
    /// No check failed yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// `value`, or the first cause flagged while computing it.
    pub fn result<V>(self, value: V) -> Result<V, E> {
        match self.0 {
            None => Ok(value),
            Some(e) => Err(e),
        }
    }
}

impl<C, E: From<C>> Checks<f64, C> for FirstCause<E> {
    #[inline(always)]
    fn flag(&mut self, fails: bool, cause: impl FnOnce() -> C) {
        if fails && self.0.is_none() {
            self.0 = Some(cause().into());
        }
    }
}

impl Mask for bool {
    #[inline(always)]
    fn or(self, other: bool) -> bool {
        self | other
    }
    #[inline(always)]
    fn and(self, other: bool) -> bool {
        self & other
    }
    #[inline(always)]
    fn not(self) -> bool {
        !self
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
    #[inline(always)]
    fn lane(self, _: usize) -> bool {
        self
    }
    #[inline(always)]
    fn splat(holds: bool) -> bool {
        holds
    }
}

impl Real for f64 {
    type Mask = bool;
    const LANES: usize = 1;

    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> f64 {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        crate::math::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        crate::math::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, other: f64) -> f64 {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: f64) -> f64 {
        f64::min(self, other)
    }
    #[inline(always)]
    fn ln(self) -> f64 {
        crate::math::ln(self)
    }
    #[inline(always)]
    fn select(mask: bool, yes: f64, no: f64) -> f64 {
        if mask {
            yes
        } else {
            no
        }
    }
    #[inline(always)]
    fn lt(self, other: f64) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: f64) -> bool {
        self <= other
    }
    #[inline(always)]
    fn ge(self, other: f64) -> bool {
        self >= other
    }
    // NaN is not greater: the negated comparison is the point.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    #[inline(always)]
    fn not_gt(self, other: f64) -> bool {
        !(self > other)
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
    #[inline(always)]
    fn any_not_finite(values: &[f64]) -> bool {
        !values.iter().all(|v| v.is_finite())
    }
}
