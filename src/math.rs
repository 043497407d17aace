//! Scalar functions for the core.
//!
//! The core calls these instead of `f64::sin` so that it builds as `#![no_std]`. The
//! trigonometry is the `libm` crate (a port of musl) in every build, with or without `std`:
//! the same bits on every platform and C library (glibc's results differ between versions),
//! inlinable, and faster than glibc's on this machine (see `benches/speed.rs`).

/// Fixed-size 3-vector of `f64`.
pub type Vec3 = nalgebra::Vector3<f64>;
/// Fixed-size 3×3 matrix of `f64`.
pub type Mat3 = nalgebra::Matrix3<f64>;

/// Sine and cosine of `x` (radians).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Sine of `x` (radians).
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// Cosine of `x` (radians).
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// The angle of the point (`x`, `y`), in (−π, π] (libm's, as the trigonometry).
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// Arc sine of `x` in [−π/2, π/2] (libm's).
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// √(x² + y²) without overflow (libm's, the same bits everywhere; the C library's
/// `hypot` differs between platforms).
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// Square root.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// Natural logarithm (libm's in every build, as the trigonometry: the C library's differs
/// between platforms and versions).
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// A number as a message prints it: plain decimals for ordinary magnitudes, else the
/// shortest scientific form (`1e308`, not 309 digits; `1e-300`, not 300 zeros). Every
/// error and warning that quotes a value prints it through this (`format!("{}", Short(v))`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl core::fmt::Display for Short {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let v = self.0;
        if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// The cross-product matrix `w×` of the paper, Eq. (1): `skew(w) * v == w.cross(&v)`.
#[inline(always)]
pub fn skew<T: crate::num::Real>(w: &crate::num::V3<T>) -> crate::num::M3<T> {
    let zero = T::zero();
    crate::num::M3::new(zero, -w[2], w[1], w[2], zero, -w[0], -w[1], w[0], zero)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Messages quote ordinary numbers as decimals, extreme ones in the shortest scientific
    /// form.
    #[test]
    fn short_numbers() {
        let cases = [
            (60.0, "60"),
            (0.001, "0.001"),
            (-2.5, "-2.5"),
            (0.0, "0"),
            (999_999.5, "999999.5"),
            (1e6, "1e6"),
            (1e-300, "1e-300"),
            (-1e308, "-1e308"),
            (0.000_25, "2.5e-4"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (v, shown) in cases {
            assert_eq!(Short(v).to_string(), shown, "{v:e}");
        }
    }

    /// `sin_cos` replaces a `sin` and a `cos` of the same angle (one argument reduction):
    /// it must give their bits, from the tiny-angle branches through the reduced ranges.
    #[test]
    fn sin_cos_is_sin_and_cos_bit_for_bit() {
        let mut angles = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            1e-300,
            2f64.powi(-27),
            2f64.powi(-26),
        ];
        for k in -3000..=3000 {
            angles.push(k as f64 * 0.0137);
        }
        let mut x = 1.0e-12f64;
        while x < 1.0e6 {
            angles.extend([x, -x, x * (1.0 + f64::EPSILON), x * 0.999_999_9]);
            x *= 1.0 + 1.0 / 64.0;
        }
        for a in angles {
            let (s, c) = sin_cos(a);
            assert_eq!(s.to_bits(), sin(a).to_bits(), "sin({a:e})");
            assert_eq!(c.to_bits(), cos(a).to_bits(), "cos({a:e})");
        }
    }
}
