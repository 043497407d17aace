//! The random streams of a run: every stochastic source draws from its own ChaCha8 stream of
//! the seed it is given, so that no two sources are correlated (even when a scenario gives
//! them the same seed, as a Monte Carlo run does) and adding a source changes no other.

mod normal;
mod ziggurat_tables;

pub use normal::standard_normal;
use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;

/// A stochastic source; its number is its ChaCha stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The parameters a Monte Carlo run draws (`[[montecarlo.vary]]`).
    Variations = 0,
    /// The white noise driving the Dryden turbulence filters.
    Turbulence = 1,
    /// The sensor noise.
    SensorNoise = 2,
}

/// The generator of `source` for `seed`.
pub fn stream(seed: u64, source: Source) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(source as u64);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    /// Two sources with the same seed draw uncorrelated normals (|r| below 4/√n, four
    /// standard errors), and the variations' stream is the plain generator of the seed.
    #[test]
    fn sources_with_one_seed_are_uncorrelated() {
        let n = 100_000;
        let draws = |source| -> Vec<f64> {
            let mut rng = stream(7, source);
            (0..n).map(|_| standard_normal(&mut rng)).collect()
        };
        let (a, b) = (draws(Source::Turbulence), draws(Source::SensorNoise));
        let r: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>() / n as f64;
        assert!(r.abs() < 4.0 / (n as f64).sqrt(), "correlation {r}");
        let mut plain = ChaCha8Rng::seed_from_u64(7);
        let mut variations = stream(7, Source::Variations);
        for _ in 0..10 {
            assert_eq!(plain.random::<u64>(), variations.random::<u64>());
        }
    }
}
