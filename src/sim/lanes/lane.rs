//! `Lanes<N>`: one `f64` per run, for N runs advanced together. Every operation works lane
//! by lane with the same IEEE operation as the scalar code, so each lane computes the same
//! bits as a scalar run would; the loops compile to SIMD instructions.

// Indexed loops over the lanes are the form the compiler vectorizes.
#![allow(clippy::needless_range_loop)]

use core::ops::{Add, Div, Mul, Neg, Sub};

/// Runs per Monte Carlo batch.
pub const LANES: usize = 4;

/// One value per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(align(32))]
pub struct Lanes<const N: usize>(pub [f64; N]);

/// A lane mask: true where a lane fails a check.
pub type Mask<const N: usize> = [bool; N];

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const N: usize> $trait for Lanes<N> {
            type Output = Lanes<N>;
            #[inline(always)]
            fn $method(self, rhs: Lanes<N>) -> Lanes<N> {
                let mut out = [0.0; N];
                for i in 0..N {
                    out[i] = self.0[i] $op rhs.0[i];
                }
                Lanes(out)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Lanes<N>;
    #[inline(always)]
    fn neg(self) -> Lanes<N> {
        self.map(|v| -v)
    }
}

impl<const N: usize> Lanes<N> {
    /// The same value in every lane.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Lanes([v; N])
    }

    /// Lane i of each value from `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        Lanes(core::array::from_fn(f))
    }

    /// `f` applied lane by lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = f(self.0[i]);
        }
        Lanes(out)
    }

    /// Where `fails(lane value)` holds.
    #[inline(always)]
    pub fn mask(self, fails: impl Fn(f64) -> bool) -> Mask<N> {
        let mut out = [false; N];
        for i in 0..N {
            out[i] = fails(self.0[i]);
        }
        out
    }

    /// (sin, cos) lane by lane, with the scalar core's `sin_cos`.
    #[inline(always)]
    pub fn sin_cos(self) -> (Self, Self) {
        let mut s = [0.0; N];
        let mut c = [0.0; N];
        for i in 0..N {
            (s[i], c[i]) = crate::math::sin_cos(self.0[i]);
        }
        (Lanes(s), Lanes(c))
    }
}

/// `a |= b` lane by lane.
#[inline(always)]
pub fn flag<const N: usize>(a: &mut Mask<N>, b: Mask<N>) {
    for i in 0..N {
        a[i] |= b[i];
    }
}

/// A 3-vector of lanes.
pub type V3<const N: usize> = [Lanes<N>; 3];

/// A 3×3 matrix of lanes, row-major.
pub type M3<const N: usize> = [Lanes<N>; 9];

#[inline(always)]
pub fn add<const N: usize>(a: &V3<N>, b: &V3<N>) -> V3<N> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub fn sub<const N: usize>(a: &V3<N>, b: &V3<N>) -> V3<N> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Component by component.
#[inline(always)]
pub fn mul<const N: usize>(a: &V3<N>, b: &V3<N>) -> V3<N> {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

#[inline(always)]
pub fn scale<const N: usize>(a: &V3<N>, k: Lanes<N>) -> V3<N> {
    [a[0] * k, a[1] * k, a[2] * k]
}

#[inline(always)]
pub fn neg<const N: usize>(a: &V3<N>) -> V3<N> {
    [-a[0], -a[1], -a[2]]
}

#[inline(always)]
pub fn dot<const N: usize>(a: &V3<N>, b: &V3<N>) -> Lanes<N> {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// M x, each row summed left to right (nalgebra's order).
#[inline(always)]
pub fn mat_vec<const N: usize>(m: &M3<N>, x: &V3<N>) -> V3<N> {
    [
        m[0] * x[0] + m[1] * x[1] + m[2] * x[2],
        m[3] * x[0] + m[4] * x[1] + m[5] * x[2],
        m[6] * x[0] + m[7] * x[1] + m[8] * x[2],
    ]
}

/// Mᵀ x.
#[inline(always)]
pub fn mat_t_vec<const N: usize>(m: &M3<N>, x: &V3<N>) -> V3<N> {
    [
        m[0] * x[0] + m[3] * x[1] + m[6] * x[2],
        m[1] * x[0] + m[4] * x[1] + m[7] * x[2],
        m[2] * x[0] + m[5] * x[1] + m[8] * x[2],
    ]
}
