//! Standard normal draws: Doornik's ZIGNOR ziggurat (256 boxes; Doornik 2005, "An Improved
//! Ziggurat Method to Generate Normal Random Samples"), step for step as `rand_distr` 0.6's
//! `StandardNormal` takes it, over the same generator outputs and with its tables — with one
//! difference: the tail's logarithm and the wedge's exponential are libm's, where
//! `rand_distr` calls the platform's (`num-traits` with `std`). glibc's `log` and `exp` give
//! other bits on a CPU without FMA than on one with it (and the libm of macOS or musl others
//! again), so a noisy run drawn through `rand_distr` could differ from machine to machine.
//! These draws are (docs/derivation.md, "Normal draws").
//!
//! Every step draws one `u64` (the uniforms too), so a stream's outputs are consumed in the
//! order `rand_distr` consumes them.

use super::ziggurat_tables::{F, R, X};
use rand::Rng;

/// A standard normal draw from `rng`. 98.5 % of draws take one `u64` and return from the
/// first box test; the rest go on to the wedge test, the tail or a new draw.
#[inline(always)]
pub fn standard_normal<G: Rng + ?Sized>(rng: &mut G) -> f64 {
    let (i, u) = split(rng.next_u64());
    let x = u * X[i];
    if x.abs() < X[i + 1] {
        return x;
    }
    beyond_the_box(rng, i, u, x)
}

/// Box i and u ∈ [−1, 1) of a draw's bits: the low 8 bits choose the box, the top 52 are
/// the mantissa of a number in [2, 4), less 3 (the 4 bits between are not used).
#[inline(always)]
fn split(bits: u64) -> (usize, f64) {
    let i = (bits & 0xff) as usize;
    let u = f64::from_bits((bits >> 12) | (1024 << 52)) - 3.0;
    (i, u)
}

/// A draw whose x = u·x_i fell outside box i's rectangle: from the tail (the base box,
/// i = 0), or accepted under the density in the wedge, or drawn anew.
#[cold]
#[inline(never)]
fn beyond_the_box<G: Rng + ?Sized>(rng: &mut G, mut i: usize, mut u: f64, mut x: f64) -> f64 {
    loop {
        if i == 0 {
            return tail(rng, u);
        }
        let height = F[i + 1] + (F[i] - F[i + 1]) * uniform(rng.next_u64());
        if height < libm::exp(-x * x / 2.0) {
            return x;
        }
        (i, u) = split(rng.next_u64());
        x = u * X[i];
        if x.abs() < X[i + 1] {
            return x;
        }
    }
}

/// Marsaglia's tail beyond R, on the side of u's sign.
fn tail<G: Rng + ?Sized>(rng: &mut G, u: f64) -> f64 {
    let (mut x, mut y) = (1.0f64, 0.0f64);
    while -2.0 * y < x * x {
        let x_open = open01(rng.next_u64());
        let y_open = open01(rng.next_u64());
        x = libm::log(x_open) / R;
        y = libm::log(y_open);
    }
    if u < 0.0 {
        x - R
    } else {
        R - x
    }
}

/// A uniform number in [0, 1) from the top 53 bits (`rand`'s `StandardUniform` for f64).
#[inline(always)]
fn uniform(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform number in (0, 1) from the top 52 bits (`rand`'s `Open01` for f64).
#[inline(always)]
fn open01(bits: u64) -> f64 {
    f64::from_bits((bits >> 12) | (1023 << 52)) - (1.0 - f64::EPSILON / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::streams::{stream, Source};
    use rand::rngs::ChaCha8Rng;
    use rand::RngExt;
    use rand::SeedableRng;
    use rand_distr::StandardNormal;

    /// A generator at the same point of the same stream (ChaCha8Rng is not `Clone`).
    fn copy_of(rng: &ChaCha8Rng) -> ChaCha8Rng {
        let mut copy = ChaCha8Rng::from_seed(rng.get_seed());
        copy.set_stream(rng.get_stream());
        copy.set_word_pos(rng.get_word_pos());
        copy
    }

    /// Draw by draw, the same numbers as `rand_distr`'s `StandardNormal` from the same
    /// generator, consuming the same outputs — except tail draws (|x| ≥ R, which no other
    /// draw reaches), where only the logarithm may differ (then both go on from this
    /// sampler's generator). Two million draws of two streams: ~29,500 wedge draws, ~530
    /// tail draws.
    #[test]
    fn the_draws_of_rand_distr_with_libm() {
        let (mut tails, mut wedges, mut differ) = (0, 0, 0);
        for (seed, source) in [(7, Source::SensorNoise), (1, Source::Turbulence)] {
            let mut ours = stream(seed, source);
            for _ in 0..1_000_000 {
                let mut theirs = copy_of(&ours);
                let (i, u) = split(copy_of(&ours).next_u64());
                let x = standard_normal(&mut ours);
                let y: f64 = theirs.sample(StandardNormal);
                if x.abs() >= R {
                    tails += 1;
                    differ += usize::from(x.to_bits() != y.to_bits());
                    assert!(y.abs() >= R && (x - y).abs() <= 1e-12 * x.abs(), "{x} {y}");
                    continue;
                }
                wedges += usize::from((u * X[i]).abs() >= X[i + 1]);
                assert_eq!(x.to_bits(), y.to_bits(), "{x} against {y}");
                assert_eq!(ours.get_word_pos(), theirs.get_word_pos());
            }
        }
        assert!(
            tails > 400 && wedges > 15_000,
            "{tails} tails, {wedges} wedges"
        );
        eprintln!("{tails} tail draws ({differ} with other bits), {wedges} wedge draws");
    }

    /// The standard normal: mean, variance, both tails beyond R and the Kolmogorov–Smirnov
    /// distance to Φ over 400,000 draws, each within what a correct sampler meets (means
    /// within 5 standard errors, KS below its 0.1 % critical value 1.95/√n).
    #[test]
    fn a_standard_normal() {
        let n = 400_000;
        let mut rng = stream(3, Source::SensorNoise);
        let mut x: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let nf = n as f64;
        let mean = x.iter().sum::<f64>() / nf;
        let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (nf - 1.0);
        assert!(mean.abs() < 5.0 / nf.sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(),
            "variance {var}"
        );
        let p_tail = 0.5 * libm::erfc(R / core::f64::consts::SQRT_2);
        for side in [-1.0, 1.0] {
            let k = x.iter().filter(|v| side * **v > R).count() as f64;
            let sd = (nf * p_tail).sqrt();
            assert!(
                (k - nf * p_tail).abs() < 5.0 * sd,
                "{k} beyond {}",
                side * R
            );
        }
        x.sort_by(f64::total_cmp);
        let phi = |v: f64| 0.5 * libm::erfc(-v / core::f64::consts::SQRT_2);
        let ks = x
            .iter()
            .enumerate()
            .map(|(k, v)| {
                (phi(*v) - k as f64 / nf)
                    .abs()
                    .max((phi(*v) - (k + 1) as f64 / nf).abs())
            })
            .fold(0.0, f64::max);
        assert!(ks < 1.95 / nf.sqrt(), "KS distance {ks}");
    }
}
