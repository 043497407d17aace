//! libm's elementary functions on all lanes at once, bit for bit: where every lane takes
//! libm's main path (its polynomial kernels with no special case), that path runs here on
//! the lanes (it vectorizes); otherwise libm runs lane by lane. The constants are libm's,
//! by their bits.

// Indexed loops over the lanes are the form the compiler vectorizes.
#![allow(clippy::needless_range_loop)]

use super::lanes::{LaneCount, SupportedLaneCount};
use super::Lanes;

impl<const N: usize> Lanes<N>
where
    LaneCount<N>: SupportedLaneCount,
{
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
        (Lanes::new(s), Lanes::new(c))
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

    /// ln x lane by lane, bit for bit the scalar core's `ln` (`libm::log`). When every lane
    /// is a positive normal finite number (libm's path without a special case: x = 1 there
    /// gives +0 as its own case does), libm's reduction into [√2/2, √2] and its polynomial
    /// run here on all lanes at once; otherwise libm runs lane by lane.
    #[inline(always)]
    pub fn ln(self) -> Self {
        let normal = self.0.iter().all(|x| {
            let high = x.to_bits() >> 32;
            (0x0010_0000..0x7ff0_0000).contains(&high)
        });
        if !normal {
            return self.map(crate::math::ln);
        }
        const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
        const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
        const LG1: f64 = f64::from_bits(0x3fe5_5555_5555_5593);
        const LG2: f64 = f64::from_bits(0x3fd9_9999_9997_fa04);
        const LG3: f64 = f64::from_bits(0x3fd2_4924_9422_9359);
        const LG4: f64 = f64::from_bits(0x3fcc_71c5_1d8e_78af);
        const LG5: f64 = f64::from_bits(0x3fc7_4664_96cb_03de);
        const LG6: f64 = f64::from_bits(0x3fc3_9a09_d078_c69f);
        const LG7: f64 = f64::from_bits(0x3fc2_f112_df3e_5244);
        // k as f64 through the bits of 2⁵² + (k + 2048): exact, and vectorizes (AVX2 has no
        // conversion of 64-bit integers).
        const TWO_52: u64 = 0x4330_0000_0000_0000;
        let mut out = [0.0; N];
        for i in 0..N {
            let bits = self.0[i].to_bits();
            let high = (bits >> 32) + (0x3ff0_0000 - 0x3fe6_a09e);
            let k_plus_2048 = (high >> 20) + (2048 - 0x3ff);
            let high = (high & 0x000f_ffff) + 0x3fe6_a09e;
            let x = f64::from_bits((high << 32) | (bits & 0xffff_ffff));
            let dk = f64::from_bits(TWO_52 + k_plus_2048) - f64::from_bits(TWO_52 + 2048);
            let f = x - 1.0;
            let hfsq = 0.5 * f * f;
            let s = f / (2.0 + f);
            let z = s * s;
            let w = z * z;
            let t1 = w * (LG2 + w * (LG4 + w * LG6));
            let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
            let r = t2 + t1;
            out[i] = s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI;
        }
        Lanes::new(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::Real;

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
            let (s, c) = Lanes::new([x]).sin_cos();
            let (s0, c0) = libm::sincos(x);
            assert!(same(s.0[0], s0) && same(c.0[0], c0), "one lane at {x:e}");
        }
    }

    /// The lane logarithm is libm's, bit for bit: on 1 and its neighbours, the normal range's
    /// ends, a walk over many magnitudes, and the special cases (mixed with normal lanes).
    #[test]
    fn ln_is_libm_bit_for_bit() {
        let mut values = vec![
            1.0,
            f64::from_bits(1.0f64.to_bits() + 1),
            f64::from_bits(1.0f64.to_bits() - 1),
            core::f64::consts::SQRT_2,
            core::f64::consts::FRAC_1_SQRT_2,
            2.0,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::from_bits(1),
            f64::from_bits(0x000f_ffff_ffff_ffff),
            0.0,
            -0.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut bits = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..40_000 {
            // A deterministic walk over the positive normal numbers, every binade.
            bits = bits.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let exponent = (bits >> 53) % 2046 + 1;
            values.push(f64::from_bits(
                (exponent << 52) | (bits & 0x000f_ffff_ffff_ffff),
            ));
        }
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for chunk in values.chunks_exact(4) {
            let ln = Lanes::<4>::from_fn(|i| chunk[i]).ln();
            for i in 0..4 {
                let ln0 = libm::log(chunk[i]);
                assert!(
                    same(ln.0[i], ln0),
                    "ln({:e}): {:e} vs {:e}",
                    chunk[i],
                    ln.0[i],
                    ln0
                );
            }
        }
        for &x in &values {
            assert!(
                same(Lanes::new([x]).ln().0[0], libm::log(x)),
                "one lane at {x:e}"
            );
        }
    }
}
