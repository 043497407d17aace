//! Sums of sinusoids per axis: the paper's Section 5 disturbance.

use crate::math::Vec3;

/// One term `amplitude · sin(ω t + phase)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    /// Amplitude, in the unit of the signal (m/s² for d1, N·m for d2).
    pub amplitude: f64,
    /// Angular frequency ω, rad/s.
    pub angular_rate_rad_s: f64,
    /// Phase, rad.
    #[serde(default)]
    pub phase_rad: f64,
}

impl Sinusoid {
    fn value(&self, t_s: f64) -> f64 {
        self.amplitude * crate::math::sin(self.angular_rate_rad_s * t_s + self.phase_rad)
    }
    fn rate(&self, t_s: f64) -> f64 {
        self.amplitude
            * self.angular_rate_rad_s
            * crate::math::cos(self.angular_rate_rad_s * t_s + self.phase_rad)
    }
}

/// A sum of sinusoids on each axis of d1 and d2.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SinusoidalDisturbance {
    /// Terms of d1 per axis (x, y, z), m/s².
    pub force_m_s2: [Vec<Sinusoid>; 3],
    /// Terms of d2 per axis (x, y, z), N·m.
    pub moment_n_m: [Vec<Sinusoid>; 3],
}

fn sum(terms: &[Vec<Sinusoid>; 3], t_s: f64, f: fn(&Sinusoid, f64) -> f64) -> Vec3 {
    Vec3::from_fn(|i, _| terms[i].iter().map(|s| f(s, t_s)).sum())
}

impl SinusoidalDisturbance {
    /// Section 5: d1 = [1.5 sin 0.5t, 0.8 sin 0.4t, 1.3 sin 0.6t],
    /// d2 = [0.5 sin 0.45t, 0.6 sin 0.5t, 0.6 sin 0.4t].
    pub fn paper() -> Self {
        let s = |amplitude, angular_rate_rad_s| {
            vec![Sinusoid {
                amplitude,
                angular_rate_rad_s,
                phase_rad: 0.0,
            }]
        };
        Self {
            force_m_s2: [s(1.5, 0.5), s(0.8, 0.4), s(1.3, 0.6)],
            moment_n_m: [s(0.5, 0.45), s(0.6, 0.5), s(0.6, 0.4)],
        }
    }

    /// d1(t), m/s².
    pub fn force_m_s2(&self, t_s: f64) -> Vec3 {
        sum(&self.force_m_s2, t_s, Sinusoid::value)
    }

    /// d2(t), N·m.
    pub fn moment_n_m(&self, t_s: f64) -> Vec3 {
        sum(&self.moment_n_m, t_s, Sinusoid::value)
    }

    /// Bounds on ‖ḋ1‖ and ‖ḋ2‖ (Assumption 1's D1, D2) at `t_s`.
    pub fn rates(&self, t_s: f64) -> (Vec3, Vec3) {
        (
            sum(&self.force_m_s2, t_s, Sinusoid::rate),
            sum(&self.moment_n_m, t_s, Sinusoid::rate),
        )
    }
}

/// The largest number of distinct sine arguments a [`SinusoidBank`] shares; beyond it each
/// term takes its own sine.
const SHARED_ARGUMENTS: usize = 16;

/// [`SinusoidalDisturbance`] laid out for evaluation at many times: flat, allocation-free per
/// call, and each distinct argument `ω t + phase` takes one sine for every term that uses it
/// (the paper's six terms have four). The sums are `force_m_s2`'s and `moment_n_m`'s bit for
/// bit: the same products, added in the same order.
#[derive(Debug, Clone, PartialEq)]
pub struct SinusoidBank {
    /// The distinct (ω rad/s, phase rad) pairs.
    arguments: Vec<(f64, f64)>,
    /// Per axis of d1 then d2, the terms as (amplitude, index into `arguments`).
    terms: [Vec<(f64, usize)>; 6],
}

impl SinusoidBank {
    /// The bank of `d`.
    pub fn new(d: &SinusoidalDisturbance) -> Self {
        let mut arguments: Vec<(f64, f64)> = Vec::new();
        let mut terms: [Vec<(f64, usize)>; 6] = Default::default();
        let axes = d.force_m_s2.iter().chain(d.moment_n_m.iter());
        for (axis, list) in terms.iter_mut().zip(axes) {
            for s in list {
                let key = (s.angular_rate_rad_s, s.phase_rad);
                let same = |a: &(f64, f64)| {
                    a.0.to_bits() == key.0.to_bits() && a.1.to_bits() == key.1.to_bits()
                };
                let index = match arguments.iter().position(same) {
                    Some(i) => i,
                    None => {
                        arguments.push(key);
                        arguments.len() - 1
                    }
                };
                axis.push((s.amplitude, index));
            }
        }
        Self { arguments, terms }
    }

    /// How many distinct arguments `ω t + phase` its terms have.
    pub fn distinct_arguments(&self) -> usize {
        self.arguments.len()
    }

    /// (d1 m/s², d2 N·m) at `t_s`.
    pub fn evaluate(&self, t_s: f64) -> (Vec3, Vec3) {
        let sine = |&(rate, phase): &(f64, f64)| crate::math::sin(rate * t_s + phase);
        if self.arguments.len() > SHARED_ARGUMENTS {
            return self.sum(|i| sine(&self.arguments[i]));
        }
        let mut shared = [0.0; SHARED_ARGUMENTS];
        for (value, argument) in shared.iter_mut().zip(&self.arguments) {
            *value = sine(argument);
        }
        self.sum(|i| shared[i])
    }

    /// Per axis, the terms' amplitude × `sine(argument index)` summed in order.
    #[inline(always)]
    fn sum(&self, sine: impl Fn(usize) -> f64) -> (Vec3, Vec3) {
        let axis = |k: usize| -> f64 {
            self.terms[k]
                .iter()
                .map(|&(amplitude, i)| amplitude * sine(i))
                .sum()
        };
        (
            Vec3::new(axis(0), axis(1), axis(2)),
            Vec3::new(axis(3), axis(4), axis(5)),
        )
    }
}
