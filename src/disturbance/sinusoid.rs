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
