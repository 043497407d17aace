//! `Lanes<N>`: one `f64` per run, for N runs advanced together. Every operation works lane
//! by lane with the same IEEE operation as the `f64` build, so each lane computes the bits
//! its run computes alone; the loops compile to SIMD instructions.

// Indexed loops over the lanes are the form the compiler vectorizes.
#![allow(clippy::needless_range_loop)]

use super::mask::LaneMask;
use super::Real;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// One value per lane, aligned as a vector register of N lanes is ([`SupportedLaneCount`]).
#[derive(Clone, Copy, PartialEq)]
pub struct Lanes<const N: usize>(
    pub [f64; N],
    [<LaneCount<N> as SupportedLaneCount>::Align; 0],
)
where
    LaneCount<N>: SupportedLaneCount;

/// A lane count N, for the bound `LaneCount<N>: SupportedLaneCount` (as `core::simd` has it).
pub struct LaneCount<const N: usize>;

/// The lane counts helictl compiles, each with the alignment of its [`Lanes`]: N values on
/// N × 8 bytes, so a batch's four lanes are one 32-byte AVX load or store that never crosses
/// a cache line (batches about 3 % faster here, CONTRIBUTING.md); one lane stays an `f64` of
/// 8 bytes (aligned on 32, a single run is 1.36× slower). Alignment changes no arithmetic.
pub trait SupportedLaneCount {
    /// A zero-sized field of this type gives `Lanes<N>` its alignment.
    type Align: Copy + PartialEq;
}

macro_rules! lane_counts {
    ($($n:literal => $align:ident, $bytes:literal;)*) => {$(
        #[doc = concat!("The alignment of ", stringify!($n), " lanes.")]
        #[derive(Clone, Copy, PartialEq)]
        #[repr(align($bytes))]
        pub struct $align;
        impl SupportedLaneCount for LaneCount<$n> {
            type Align = $align;
        }
    )*};
}
lane_counts! {
    1 => Align1, 8;
    2 => Align2, 16;
    4 => Align4, 32;
    8 => Align8, 64;
}

impl<const N: usize> Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The lanes holding `values`.
    #[inline(always)]
    pub const fn new(values: [f64; N]) -> Self {
        Lanes(values, [])
    }
}

impl<const N: usize> core::fmt::Debug for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_tuple("Lanes").field(&self.0).finish()
    }
}

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const N: usize> $trait for Lanes<N>
        where
            LaneCount<N>: SupportedLaneCount,
        {
            type Output = Lanes<N>;
            #[inline(always)]
            fn $method(self, rhs: Lanes<N>) -> Lanes<N> {
                let mut out = [0.0; N];
                for i in 0..N {
                    out[i] = self.0[i] $op rhs.0[i];
                }
                Lanes::new(out)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

macro_rules! lanewise_assign {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const N: usize> $trait for Lanes<N>
        where
            LaneCount<N>: SupportedLaneCount,
        {
            #[inline(always)]
            fn $method(&mut self, rhs: Lanes<N>) {
                for i in 0..N {
                    self.0[i] $op rhs.0[i];
                }
            }
        }
    };
}
lanewise_assign!(AddAssign, add_assign, +=);
lanewise_assign!(SubAssign, sub_assign, -=);
lanewise_assign!(MulAssign, mul_assign, *=);
lanewise_assign!(DivAssign, div_assign, /=);

impl<const N: usize> Default for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn default() -> Self {
        Lanes::new([0.0; N])
    }
}

impl<const N: usize> num_traits::Zero for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    #[inline(always)]
    fn zero() -> Self {
        Lanes::new([0.0; N])
    }
    fn is_zero(&self) -> bool {
        self.0.iter().all(|v| *v == 0.0)
    }
}

impl<const N: usize> num_traits::One for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    #[inline(always)]
    fn one() -> Self {
        Lanes::new([1.0; N])
    }
}

impl<const N: usize> Neg for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    type Output = Lanes<N>;
    #[inline(always)]
    fn neg(self) -> Lanes<N> {
        self.map(|v| -v)
    }
}

impl<const N: usize> Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// `f` applied lane by lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = f(self.0[i]);
        }
        Lanes::new(out)
    }

    /// `f` applied lane by lane to the pairs of `self` and `other`.
    #[inline(always)]
    pub fn zip_with(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = f(self.0[i], other.0[i]);
        }
        Lanes::new(out)
    }

    /// Where `fails(lane value)` holds.
    #[inline(always)]
    pub fn mask(self, fails: impl Fn(f64) -> bool) -> LaneMask<N> {
        let mut out = [0; N];
        for i in 0..N {
            out[i] = LaneMask::<N>::word(fails(self.0[i]));
        }
        LaneMask(out)
    }
}

/// Lanes where any of `values` is infinite or NaN (`!f64::is_finite`), from the exponent
/// bits: all ones there, and only there, carry into the sign bit when one more is added.
#[inline(always)]
fn any_not_finite<const N: usize>(values: &[Lanes<N>]) -> LaneMask<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    const EXPONENT_ONE: u64 = 1 << 52;
    let carry = |c: &mut [u64; N], v: &Lanes<N>| {
        for i in 0..N {
            c[i] |= (v.0[i].to_bits() & EXPONENT) + EXPONENT_ONE;
        }
    };
    // Two values a turn: one loop over values is vectorized across them (four values'
    // lanes transposed into registers, 5 % of a batch); a turn of two keeps each value's
    // lanes in one register.
    let mut carried = [[0u64; N]; 2];
    let mut pairs = values.chunks_exact(2);
    for pair in &mut pairs {
        carry(&mut carried[0], &pair[0]);
        carry(&mut carried[1], &pair[1]);
    }
    for v in pairs.remainder() {
        carry(&mut carried[0], v);
    }
    LaneMask(core::array::from_fn(|i| {
        LaneMask::<N>::word((carried[0][i] | carried[1][i]) >> 63 == 1)
    }))
}

impl<const N: usize> Real for Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    type Mask = LaneMask<N>;
    const LANES: usize = N;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes::new([v; N])
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        Lanes::new(core::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        Lanes::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(crate::math::sqrt)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        self.zip_with(other, f64::max)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        self.zip_with(other, f64::min)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        Lanes::ln(self)
    }
    #[inline(always)]
    fn select(mask: LaneMask<N>, yes: Self, no: Self) -> Self {
        // The mask's words are all ones or zero: a blend of the bits, branch-free.
        Lanes::from_fn(|i| {
            let m = mask.0[i];
            f64::from_bits((yes.0[i].to_bits() & m) | (no.0[i].to_bits() & !m))
        })
    }
    #[inline(always)]
    fn lt(self, other: Self) -> LaneMask<N> {
        LaneMask::from_fn(|i| self.0[i] < other.0[i])
    }
    #[inline(always)]
    fn le(self, other: Self) -> LaneMask<N> {
        LaneMask::from_fn(|i| self.0[i] <= other.0[i])
    }
    #[inline(always)]
    fn ge(self, other: Self) -> LaneMask<N> {
        LaneMask::from_fn(|i| self.0[i] >= other.0[i])
    }
    // NaN is not greater: the negated comparison is the point.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    #[inline(always)]
    fn not_gt(self, other: Self) -> LaneMask<N> {
        LaneMask::from_fn(|i| !(self.0[i] > other.0[i]))
    }
    #[inline(always)]
    fn is_nan(self) -> LaneMask<N> {
        self.mask(f64::is_nan)
    }
    #[inline(always)]
    fn any_not_finite(values: &[Self]) -> LaneMask<N> {
        any_not_finite(values)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::Mask;

    /// N lanes take N × 8 bytes, aligned on their size: a batch's four on 32 bytes.
    #[test]
    fn lanes_are_aligned_as_their_vector() {
        use core::mem::{align_of, size_of};
        assert_eq!((size_of::<Lanes<1>>(), align_of::<Lanes<1>>()), (8, 8));
        assert_eq!((size_of::<Lanes<2>>(), align_of::<Lanes<2>>()), (16, 16));
        assert_eq!((size_of::<Lanes<4>>(), align_of::<Lanes<4>>()), (32, 32));
        assert_eq!((size_of::<Lanes<8>>(), align_of::<Lanes<8>>()), (64, 64));
        // So every lane value of a state on the lanes starts a vector of its own.
        let y = [Lanes::<4>::splat(0.0); 30];
        assert!(y
            .iter()
            .all(|v| (v as *const Lanes<4> as usize).is_multiple_of(32)));
        assert_eq!(
            format!("{:?}", Lanes::new([1.0, -0.0])),
            "Lanes([1.0, -0.0])"
        );
    }

    /// `any_not_finite` is `!is_finite` lane by lane.
    #[test]
    fn any_not_finite_is_not_is_finite() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        for &a in &specials {
            for &b in &specials {
                let values = [Lanes::new([a, 1.0]), Lanes::new([2.0, b])];
                let expected = LaneMask::from_fn(|i| ![a, b][i].is_finite());
                assert_eq!(any_not_finite(&values), expected, "{a:e}, {b:e}");
                assert_eq!(expected.any(), !a.is_finite() || !b.is_finite());
            }
        }
    }
}
