//! Scalar functions for the core: the platform's `f64` methods with `std`, `libm` without.
//!
//! The core calls these instead of `f64::sin` so that it builds as `#![no_std]`.

/// Fixed-size 3-vector of `f64`.
pub type Vec3 = nalgebra::Vector3<f64>;
/// Fixed-size 3×3 matrix of `f64`.
pub type Mat3 = nalgebra::Matrix3<f64>;

/// Sine and cosine of `x` (radians).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(feature = "std")]
    {
        x.sin_cos()
    }
    #[cfg(not(feature = "std"))]
    {
        (libm::sin(x), libm::cos(x))
    }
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

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.ln()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::log(x)
    }
}

/// The cross-product matrix `w×` of the paper, Eq. (1): `skew(w) * v == w.cross(&v)`.
#[inline]
pub fn skew(w: &Vec3) -> Mat3 {
    Mat3::new(0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0)
}
