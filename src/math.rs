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
/// With a precision (`{:.4}`, for times and measured values) it prints that many decimals
/// below 1e6 in magnitude, as `{:.4}` of the number does, and scientific form with that
/// many above (`1.0000e300`, not 300 digits and four zeros).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

/// Where a message's numbers leave plain decimals for scientific form (in magnitude).
const SHORT_LARGE: f64 = 1e6;

impl Short {
    /// The number in its short form, at `precision` decimals when given.
    fn write_to(
        self,
        out: &mut impl core::fmt::Write,
        precision: Option<usize>,
    ) -> core::fmt::Result {
        let v = self.0;
        let large = v.is_finite() && v.abs() >= SHORT_LARGE;
        match precision {
            Some(p) if large => write!(out, "{v:.p$e}"),
            Some(p) => write!(out, "{v:.p$}"),
            None if v == 0.0 || !v.is_finite() || (1e-3..SHORT_LARGE).contains(&v.abs()) => {
                write!(out, "{v}")
            }
            None => write!(out, "{v:e}"),
        }
    }
}

/// A short number's text, on the stack (no_std: no `String`), for padding to a width.
struct ShortText {
    bytes: [u8; 64],
    len: usize,
}

impl core::fmt::Write for ShortText {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        let room = self.bytes.get_mut(self.len..end).ok_or(core::fmt::Error)?;
        room.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl core::fmt::Display for Short {
    /// Honours a width, fill and alignment (`{:<6}`, `{:>11.5}`; right-aligned as numbers
    /// are by default) and a precision (above).
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let mut text = ShortText {
            bytes: [0; 64],
            len: 0,
        };
        let (Some(width), Ok(())) = (f.width(), self.write_to(&mut text, f.precision())) else {
            return self.write_to(f, f.precision());
        };
        // Written from `&str`s only, so valid UTF-8 (a failed write was refused above).
        let shown = core::str::from_utf8(&text.bytes[..text.len]).map_err(|_| core::fmt::Error)?;
        let pad = width.saturating_sub(shown.chars().count());
        let (before, after) = match f.align() {
            Some(core::fmt::Alignment::Left) => (0, pad),
            Some(core::fmt::Alignment::Center) => (pad / 2, pad - pad / 2),
            Some(core::fmt::Alignment::Right) | None => (pad, 0),
        };
        let fill = f.fill();
        for _ in 0..before {
            core::fmt::Write::write_char(f, fill)?;
        }
        f.write_str(shown)?;
        for _ in 0..after {
            core::fmt::Write::write_char(f, fill)?;
        }
        Ok(())
    }
}

/// A text as a message quotes it: whole, except that a run of more than [`BRIEF_RUN`]
/// characters without whitespace (a megabyte-long key, name or cell echoed back) keeps its
/// first [`BRIEF_KEPT`] and says how many it leaves out. The binary prints every error
/// through this, and the Python package raises it, so no input makes a message huge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brief<'a>(pub &'a str);

/// The longest run without whitespace a message shows whole (a long path fits).
pub const BRIEF_RUN: usize = 512;
/// How many characters of a longer run it shows.
pub const BRIEF_KEPT: usize = 160;

impl core::fmt::Display for Brief<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        for piece in self.0.split_inclusive(char::is_whitespace) {
            let (word, space) = match piece.char_indices().last() {
                Some((i, c)) if c.is_whitespace() => (&piece[..i], &piece[i..]),
                _ => (piece, ""),
            };
            let count = word.chars().count();
            if count > BRIEF_RUN {
                let cut = word
                    .char_indices()
                    .nth(BRIEF_KEPT)
                    .map_or(word.len(), |(i, _)| i);
                write!(
                    f,
                    "{}…[{} more characters]",
                    &word[..cut],
                    count - BRIEF_KEPT
                )?;
            } else {
                f.write_str(word)?;
            }
            f.write_str(space)?;
        }
        Ok(())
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

    /// A message keeps its words and whitespace; only a run past `BRIEF_RUN` characters
    /// is cut, to its first `BRIEF_KEPT` (counted in characters, not bytes).
    #[test]
    fn brief_texts_cut_only_huge_runs() {
        let plain = "unknown field `mass`, expected\tone of `mass_kg`\n  line 2 ";
        assert_eq!(Brief(plain).to_string(), plain);
        let fits = "p".repeat(BRIEF_RUN);
        assert_eq!(Brief(&fits).to_string(), fits);
        let key = "é".repeat(1_000_000);
        let text = format!("unknown field `{key}`, expected one of `mass_kg`");
        let shown = Brief(&text).to_string();
        let kept = format!("`{}", "é".repeat(BRIEF_KEPT - 1));
        let left = 1_000_003 - BRIEF_KEPT; // the run is `…`, with its backticks and comma
        assert_eq!(
            shown,
            format!("unknown field {kept}…[{left} more characters] expected one of `mass_kg`")
        );
        assert!(shown.len() < 1000);
    }

    /// With a precision, numbers below 1e6 in magnitude print as the number's own `{:.p}`
    /// (times and measured values in messages and files keep their form), larger ones in
    /// scientific form with that many decimals.
    #[test]
    fn short_numbers_with_a_precision() {
        let cases = [
            (12.34567, "12.3457"),
            (0.0005, "0.0005"),
            (0.0, "0.0000"),
            (-999_999.0, "-999999.0000"),
            (1e6, "1.0000e6"),
            (-1e300, "-1.0000e300"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "NaN"),
        ];
        for (v, shown) in cases {
            assert_eq!(format!("{:.4}", Short(v)), shown, "{v:e}");
            if v.abs() < 1e6 {
                assert_eq!(format!("{:.4}", Short(v)), format!("{v:.4}"));
                assert_eq!(format!("{:>11.5}", Short(v)), format!("{v:>11.5}"));
                assert_eq!(
                    format!("{:<8}", Short(v)),
                    format!("{:<8}", Short(v).to_string())
                );
            }
        }
        assert_eq!(format!("[{:<8}]", Short(1e300)), "[1e300   ]");
        assert_eq!(format!("[{:>9.1}]", Short(-1e300)), "[ -1.0e300]");
        assert_eq!(format!("[{:^7}]", Short(2.5)), "[  2.5  ]");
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
