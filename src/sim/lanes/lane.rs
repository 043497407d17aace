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

    /// (sin, cos) lane by lane, bit for bit the scalar core's `sin_cos` (`libm::sincos`).
    /// When every lane lies where libm evaluates its polynomial kernels directly
    /// (2⁻²⁷·√2 ≤ |x| ≲ π/4, told by the high word as libm tells it — attitude angles), the
    /// kernels run here on all lanes at once; otherwise libm runs lane by lane.
    #[inline(always)]
    pub fn sin_cos(self) -> (Self, Self) {
        let in_kernel_range = self.0.iter().all(|x| {
            let high = ((x.to_bits() >> 32) as u32) & 0x7fff_ffff;
            (0x3e46_a09e..=0x3fe9_21fb).contains(&high)
        });
        if in_kernel_range {
            return (self.kernel_sin(), self.kernel_cos());
        }
        let mut s = [0.0; N];
        let mut c = [0.0; N];
        for i in 0..N {
            (s[i], c[i]) = crate::math::sin_cos(self.0[i]);
        }
        (Lanes(s), Lanes(c))
    }

    /// libm's `k_sin(x, 0, 0)` (FreeBSD's `__kernel_sin`), lane by lane; the coefficients
    /// by their bits, as libm lists them.
    #[inline(always)]
    fn kernel_sin(self) -> Self {
        const S1: f64 = f64::from_bits(0xbfc5_5555_5555_5549);
        const S2: f64 = f64::from_bits(0x3f81_1111_1110_f8a6);
        const S3: f64 = f64::from_bits(0xbf2a_01a0_19c1_61d5);
        const S4: f64 = f64::from_bits(0x3ec7_1de3_57b1_fe7d);
        const S5: f64 = f64::from_bits(0xbe5a_e5e6_8a2b_9ceb);
        const S6: f64 = f64::from_bits(0x3de5_d93a_5acf_d57c);
        self.map(|x| {
            let z = x * x;
            let w = z * z;
            let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
            let v = z * x;
            x + v * (S1 + z * r)
        })
    }

    /// libm's `k_cos(x, 0)` (FreeBSD's `__kernel_cos`), lane by lane.
    #[inline(always)]
    fn kernel_cos(self) -> Self {
        const C1: f64 = f64::from_bits(0x3fa5_5555_5555_554c);
        const C2: f64 = f64::from_bits(0xbf56_c16c_16c1_5177);
        const C3: f64 = f64::from_bits(0x3efa_01a0_19cb_1590);
        const C4: f64 = f64::from_bits(0xbe92_7e4f_809c_52ad);
        const C5: f64 = f64::from_bits(0x3e21_ee9e_bdb4_b1c4);
        const C6: f64 = f64::from_bits(0xbda8_fae9_be88_38d4);
        self.map(|x| {
            let z = x * x;
            let w = z * z;
            let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
            let hz = 0.5 * z;
            let w = 1.0 - hz;
            w + (((1.0 - w) - hz) + (z * r - x * 0.0))
        })
    }
}

/// `a |= b` lane by lane.
#[inline(always)]
pub fn flag<const N: usize>(a: &mut Mask<N>, b: Mask<N>) {
    for i in 0..N {
        a[i] |= b[i];
    }
}

/// Lanes where any of `values` is infinite or NaN (`!f64::is_finite`), from the exponent
/// bits: all ones there, and only there, carry into the sign bit when one more is added.
#[inline(always)]
pub fn any_not_finite<const N: usize>(values: &[Lanes<N>]) -> Mask<N> {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    const EXPONENT_ONE: u64 = 1 << 52;
    let mut carried = [0u64; N];
    for v in values {
        for i in 0..N {
            carried[i] |= (v.0[i].to_bits() & EXPONENT) + EXPONENT_ONE;
        }
    }
    carried.map(|c| c >> 63 == 1)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The lane sine and cosine are libm's, bit for bit, across and beyond the kernel range
    /// (its edges, tiny, huge and non-finite angles, mixed lanes).
    #[test]
    fn sin_cos_is_libm_bit_for_bit() {
        let edges = [
            f64::from_bits(0x3e46_a09e_0000_0000),
            f64::from_bits(0x3e46_a09d_ffff_ffff),
            f64::from_bits(0x3fe9_21fb_ffff_ffff),
            f64::from_bits(0x3fe9_21fc_0000_0000),
            core::f64::consts::FRAC_PI_4,
            1e-300,
            0.0,
            -0.0,
            3.0,
            -1e6,
            f64::NAN,
            f64::INFINITY,
        ];
        let mut values: Vec<f64> = edges.iter().flat_map(|&x| [x, -x]).collect();
        let mut x = 0.123_456_789_f64;
        for _ in 0..20_000 {
            // A deterministic walk over [-0.9, 0.9], most of it inside the kernel range.
            x = (x * 3.987_654_321 + 0.271_828).rem_euclid(1.8) - 0.9;
            values.push(x);
        }
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for chunk in values.chunks_exact(4) {
            let lanes = Lanes::<4>::from_fn(|i| chunk[i]);
            let (s, c) = lanes.sin_cos();
            for i in 0..4 {
                let (s0, c0) = libm::sincos(chunk[i]);
                assert!(
                    same(s.0[i], s0),
                    "sin({:e}): {:e} vs {:e}",
                    chunk[i],
                    s.0[i],
                    s0
                );
                assert!(
                    same(c.0[i], c0),
                    "cos({:e}): {:e} vs {:e}",
                    chunk[i],
                    c.0[i],
                    c0
                );
            }
        }
        for &x in &values {
            let (s, c) = Lanes([x]).sin_cos();
            let (s0, c0) = libm::sincos(x);
            assert!(same(s.0[0], s0) && same(c.0[0], c0), "one lane at {x:e}");
        }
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
                let values = [Lanes([a, 1.0]), Lanes([2.0, b])];
                let expected = [!a.is_finite(), !b.is_finite()];
                assert_eq!(any_not_finite(&values), expected, "{a:e}, {b:e}");
            }
        }
    }
}
