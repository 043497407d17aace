//! Where a `normal` variation's draws make an invalid scenario. `MonteCarloSpec::check`
//! holds a normal to a valid scenario at its mean only (its draws are unbounded); a run
//! whose draw the scenario refuses is recorded as `infeasible`. These are the share of runs
//! that will be, said before anything flies.

use super::spec::{Distribution, MonteCarloSpec};
use crate::math::Short;
use crate::scenario::Scenario;

/// How far from the mean a tail is searched, in standard deviations (beyond it lie 2e-9 of
/// the draws on each side).
const SEARCHED_SD: f64 = 6.0;

/// A side of a normal variation where draws make an invalid scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct RefusedTail {
    /// Index of the variation in `[[montecarlo.vary]]`.
    pub index: usize,
    /// Its key.
    pub key: String,
    /// The draw multiplies the scenario's value.
    pub relative: bool,
    /// Draws below (`false`) or above (`true`) `boundary` are refused.
    pub above: bool,
    /// The last valid draw before the refused ones (to the bit: the bisection is over the
    /// doubles between the mean and 6 sd).
    pub boundary: f64,
    /// The share of draws beyond it, under the normal distribution.
    pub fraction: f64,
}

impl core::fmt::Display for RefusedTail {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "montecarlo.vary[{}] (`{}`, normal{}): draws {} {:.4} make an invalid scenario; \
             {} of the runs are expected to draw one and be recorded as infeasible",
            self.index,
            self.key,
            if self.relative { ", relative" } else { "" },
            if self.above { "above" } else { "below" },
            Short(self.boundary),
            percent(self.fraction)
        )
    }
}

/// The double nearest `bad` that `valid` accepts, between `good` (accepted) and `bad`
/// (refused), by bisection over the doubles in their order (at most 64 halvings).
fn last_valid(good: f64, bad: f64, valid: &impl Fn(f64) -> bool) -> f64 {
    // The doubles' bits as integers in the doubles' order (negatives mirrored).
    let key = |x: f64| {
        let i = x.to_bits() as i64;
        i ^ ((((i >> 63) as u64) >> 1) as i64)
    };
    let value = |k: i64| f64::from_bits((k ^ ((((k >> 63) as u64) >> 1) as i64)) as u64);
    let (mut good, mut bad) = (i128::from(key(good)), i128::from(key(bad)));
    while (bad - good).abs() > 1 {
        let mid = good + (bad - good) / 2;
        if valid(value(mid as i64)) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    value(good as i64)
}

/// `p` as a percentage with two significant digits ("16 %", "0.0013 %").
fn percent(p: f64) -> String {
    let pct = 100.0 * p;
    let digits = (1.0 - libm::floor(libm::log10(pct))).clamp(0.0, 12.0) as usize;
    format!("{pct:.digits$} %")
}

impl MonteCarloSpec {
    /// Every side of every `normal` variation (the others at their nominal values) where a
    /// draw within 6 sd of the mean makes an invalid scenario: its boundary, by bisection,
    /// and the share of draws beyond it. A variation whose mean is refused is not searched
    /// (`check` refuses it).
    pub fn refused_tails(&self, base: &Scenario) -> Vec<RefusedTail> {
        let nominal = self.nominal_values();
        let mut tails = Vec::new();
        for (i, v) in self.vary.iter().enumerate() {
            let Distribution::Normal { mean, sd } = v.distribution else {
                continue;
            };
            let valid = |x: f64| {
                let mut values = nominal[..=i].to_vec();
                values[i] = toml::Value::Float(x);
                self.representative(base, i, &values).is_ok()
            };
            if sd.is_nan() || sd <= 0.0 || !valid(mean) {
                continue;
            }
            for above in [false, true] {
                let reach = if above { SEARCHED_SD } else { -SEARCHED_SD };
                let far = (mean + reach * sd).clamp(-f64::MAX, f64::MAX);
                if valid(far) {
                    continue;
                }
                let boundary = last_valid(mean, far, &valid);
                let z = (boundary - mean).abs() / sd;
                tails.push(RefusedTail {
                    index: i,
                    key: v.key.clone(),
                    relative: v.relative,
                    above,
                    boundary,
                    fraction: 0.5 * libm::erfc(z / core::f64::consts::SQRT_2),
                });
            }
        }
        tails
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec_of(vary: &str) -> (Scenario, MonteCarloSpec) {
        let text = format!("name = \"tails\"\n{vary}");
        let base = Scenario::from_toml(&text).unwrap();
        let spec = MonteCarloSpec::from_toml(&text).unwrap();
        spec.check(&base, &text).unwrap();
        (base, spec)
    }

    /// A mass ~ N(8, 8²) is refused below 0 kg: Φ(−1) = 15.87 % of the runs, said with its
    /// boundary; the upper side and a uniform variation are not named.
    #[test]
    fn a_normal_mass_is_refused_below_zero() {
        let (base, spec) = spec_of(
            "[[montecarlo.vary]]\nkey = \"plant.mass_kg\"\ndistribution = \"normal\"\nmean = 8.0\nsd = 8.0\n\
             [[montecarlo.vary]]\nkey = \"plant.inertia_kg_m2[0]\"\ndistribution = \"uniform\"\nlow = 0.2\nhigh = 0.3\n",
        );
        let tails = spec.refused_tails(&base);
        assert_eq!(tails.len(), 1, "{tails:?}");
        let t = &tails[0];
        // The smallest positive double: the mass must be > 0.
        assert!(
            !t.above && t.index == 0 && t.boundary == f64::from_bits(1),
            "{t:?}"
        );
        assert!(
            (t.fraction - 0.158_655_253_9).abs() < 1e-6,
            "{}",
            t.fraction
        );
        let said = t.to_string();
        assert!(
            said.contains("draws below 0.0000") && said.contains("16 % of the runs"),
            "{said}"
        );
    }

    /// A relative normal on the mass, times 8 kg: refused below a factor 0; a normal whose
    /// 6 sd stay valid is not named.
    #[test]
    fn relative_and_safe_normals() {
        let (base, spec) = spec_of(
            "[[montecarlo.vary]]\nkey = \"plant.mass_kg\"\ndistribution = \"normal\"\nrelative = true\nmean = 1.0\nsd = 0.25\n\
             [[montecarlo.vary]]\nkey = \"initial.position_m[0]\"\ndistribution = \"normal\"\nmean = 2.0\nsd = 0.2\n",
        );
        let tails = spec.refused_tails(&base);
        assert_eq!(tails.len(), 1, "{tails:?}");
        assert!(tails[0].boundary == f64::from_bits(1) && tails[0].index == 0 && tails[0].relative);
        assert!(tails[0]
            .to_string()
            .contains("(`plant.mass_kg`, normal, relative)"));
        assert!(
            (tails[0].fraction - 3.167e-5).abs() < 1e-7,
            "{}",
            tails[0].fraction
        );
        assert_eq!(percent(tails[0].fraction), "0.0032 %");
    }

    /// The bisection finds the last accepted double to the bit, across signs and magnitudes,
    /// from either side.
    #[test]
    fn to_the_bit() {
        for (good, bad, edge) in [
            (8.0, -4.8e301, 0.0),
            (8.0, 1e300, 1e20),
            (-3.0, -1e10, -7.25),
            (1e-300, -1.0, -1e-310),
        ] {
            let valid = |x: f64| if bad < good { x > edge } else { x <= edge };
            let last = last_valid(good, bad, &valid);
            assert!(valid(last), "{last} of {edge}");
            let next = if bad < good {
                last.next_down()
            } else {
                last.next_up()
            };
            assert!(!valid(next), "{next} after {last} of {edge}");
        }
    }
}
