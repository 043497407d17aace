//! `[wind]` as written: the mean wind, shear, gust, drag and the Dryden turbulence.

use crate::disturbance::{DiscreteGust, Drag, Severity, Shear};
use serde::{Deserialize, Serialize};

/// `[wind]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawWind {
    /// Mean wind speed at 20 ft, m/s.
    pub speed_20ft_m_s: f64,
    /// Direction the wind blows toward, rad from +x toward +y.
    pub direction_rad: f64,
    /// z of the ground (z down), m.
    pub ground_z_m: f64,
    /// Shear profile.
    pub shear: Shear,
    /// `[wind.gust]`.
    pub gust: Option<DiscreteGust>,
    /// `[wind.turbulence]`.
    pub turbulence: Option<RawTurbulence>,
    /// `[wind.drag]`.
    pub drag: Drag,
}

impl Default for RawWind {
    fn default() -> Self {
        Self {
            speed_20ft_m_s: 0.0,
            direction_rad: 0.0,
            ground_z_m: 20.0,
            shear: Shear::None {},
            gust: None,
            turbulence: None,
            drag: Drag::default(),
        }
    }
}

/// `[wind.turbulence]`: Dryden, MIL-F-8785C.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawTurbulence {
    /// light, moderate, severe or from-mean-wind.
    pub severity: Severity,
    /// in-loop (following the flight) or series (drawn once before it).
    #[serde(default)]
    pub model: TurbulenceModel,
    /// Seed of the white noise.
    #[serde(default)]
    pub seed: u64,
    /// series: altitude the scales are taken at, m (default: above ground at the start).
    pub altitude_m: Option<f64>,
    /// series: speed the field is swept past at, m/s (default: the mean wind there, at
    /// least 1).
    pub transport_speed_m_s: Option<f64>,
    /// Interval of the noise grid (in-loop) or of the drawn series, s.
    #[serde(default = "turbulence_interval")]
    pub sample_interval_s: f64,
    /// in-loop: floor of the airspeed in the filters' time constants L/V, m/s.
    #[serde(default = "turbulence_min_airspeed")]
    pub min_airspeed_m_s: f64,
}

/// How turbulence meets the flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurbulenceModel {
    /// Shaping filters advanced with the run at its altitude and airspeed.
    #[default]
    InLoop,
    /// A series drawn once at one altitude and transport speed, read by time.
    Series,
}

fn turbulence_interval() -> f64 {
    0.01
}

fn turbulence_min_airspeed() -> f64 {
    1.0
}
