//! The discrete gust of MIL-F-8785C (§3.7.5): the "1 − cosine" shape.
//!
//! v(x) = 0 for x < 0, v_m/2 (1 − cos(π x/d_m)) for 0 ≤ x ≤ d_m, v_m for x > d_m, with x the
//! distance travelled into the gust. In time, with the gust met at `start_s` and its ramp
//! d_m crossed in `rise_time_s` (= d_m / airspeed), x/d_m = (t − start)/rise_time.

use crate::math::Vec3;

/// A 1 − cos gust of wind velocity (earth frame).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscreteGust {
    /// Time the gust is met, s.
    pub start_s: f64,
    /// Time to cross the ramp length d_m, s.
    pub rise_time_s: f64,
    /// Gust magnitude v_m per earth axis, m/s.
    pub amplitude_m_s: [f64; 3],
    /// If set, the gust falls back to zero (a full 1 − cos over 2 d_m) instead of staying.
    #[serde(default)]
    pub returns: bool,
}

impl DiscreteGust {
    /// Gust wind velocity at `t_s`, m/s.
    pub fn velocity_m_s(&self, t_s: f64) -> Vec3 {
        let x = (t_s - self.start_s) / self.rise_time_s;
        let shape = if x <= 0.0 {
            0.0
        } else if x <= 1.0 || (self.returns && x <= 2.0) {
            0.5 * (1.0 - crate::math::cos(std::f64::consts::PI * x))
        } else if self.returns {
            0.0
        } else {
            1.0
        };
        Vec3::from(self.amplitude_m_s) * shape
    }
}
