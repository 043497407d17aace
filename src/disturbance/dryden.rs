//! Dryden turbulence, MIL-F-8785C low-altitude model (10 ft < h < 1000 ft).
//!
//! Intensities and scales from the altitude h (ft) and the wind speed at 20 ft, W20:
//! σ_w = 0.1 W20, σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4,
//! L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2; W20 = 15, 30, 45 knots for light,
//! moderate, severe. Shaping filters, with V the speed at which the frozen turbulence field
//! is swept past the vehicle:
//!
//! ```text
//! H_u(s) = σ_u √(2L_u/(πV)) / (1 + (L_u/V) s)
//! H_v(s) = σ_v √(L_v/(πV)) (1 + √3 (L_v/V) s) / (1 + (L_v/V) s)²      (H_w likewise)
//! ```
//!
//! driven by white noise of (two-sided) intensity π, which gives variances σ². u is drawn as
//! the exact discrete Gauss–Markov process; v and w integrate their filters with RK4 over a
//! held noise sample. The series is drawn once, from a seed, before the run (deterministic),
//! and linearly interpolated in time.

use crate::math::Vec3;
use crate::streams::standard_normal;

const FT: f64 = 0.3048;
const KNOT: f64 = 0.514_444;

/// Turbulence level: W20 = 15, 30 or 45 knots, or the scenario's own mean wind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Severity {
    /// W20 = 15 kt.
    Light,
    /// W20 = 30 kt.
    Moderate,
    /// W20 = 45 kt.
    Severe,
    /// W20 = the mean wind at 20 ft (`wind.speed_20ft_m_s`): the intensity the
    /// specification's low-altitude model gives for that wind.
    FromMeanWind,
}

impl Severity {
    /// Wind speed at 20 ft that sets the intensities, m/s, given the scenario's mean wind
    /// at 20 ft.
    pub fn w20_m_s(self, mean_wind_20ft_m_s: f64) -> f64 {
        match self {
            Severity::Light => 15.0 * KNOT,
            Severity::Moderate => 30.0 * KNOT,
            Severity::Severe => 45.0 * KNOT,
            Severity::FromMeanWind => mean_wind_20ft_m_s,
        }
    }
}

/// The turbulence model and its random draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenTurbulence {
    /// W20, the wind speed at 20 ft that sets the intensities (σ_w = 0.1 W20), m/s: a
    /// [`Severity`]'s.
    pub w20_m_s: f64,
    /// Altitude above ground the scales are taken at, m (clamped to 10..1000 ft).
    pub altitude_m: f64,
    /// Speed V at which the field is swept past the vehicle, m/s.
    pub transport_speed_m_s: f64,
    /// Seed of the white noise.
    pub seed: u64,
    /// Interval of the drawn series, s.
    pub sample_interval_s: f64,
}

/// A drawn series of (u, v, w): along-wind, cross-wind and vertical (up) gust velocities.
#[derive(Debug, Clone, PartialEq)]
pub struct TurbulenceSeries {
    /// Sample interval, s.
    pub interval_s: f64,
    /// Samples at k·interval.
    pub samples: Vec<Vec3>,
}

impl TurbulenceSeries {
    /// (u, v, w) at `t_s`, linearly interpolated (held after the last sample).
    pub fn at(&self, t_s: f64) -> Vec3 {
        let Some(last) = self.samples.last() else {
            return Vec3::zeros();
        };
        let x = (t_s / self.interval_s).max(0.0);
        let k = x.floor() as usize;
        if k + 1 >= self.samples.len() {
            return *last;
        }
        let s = x - k as f64;
        self.samples[k] * (1.0 - s) + self.samples[k + 1] * s
    }
}

/// One RK4 step of `dt` of the v, w shaping filter x1' = x2, x2' = (n − x1 − 2b x2)/b²
/// with the noise `n` held (the series and the in-loop field both step with it).
pub(super) fn filter_step(x: [f64; 2], b: f64, n: f64, dt: f64) -> [f64; 2] {
    let f = |x: [f64; 2]| [x[1], (n - x[0] - 2.0 * b * x[1]) / (b * b)];
    let add = |x: [f64; 2], k: [f64; 2], s: f64| [x[0] + k[0] * s, x[1] + k[1] * s];
    let k1 = f(x);
    let k2 = f(add(x, k1, dt / 2.0));
    let k3 = f(add(x, k2, dt / 2.0));
    let k4 = f(add(x, k3, dt));
    [
        x[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        x[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
    ]
}

/// The altitudes the low-altitude model is specified for, ft.
pub const MODEL_ALTITUDE_FT: [f64; 2] = [10.0, 1000.0];

/// Whether `altitude_m` lies where the low-altitude model is specified (10–1000 ft); outside,
/// σ and L are those of the nearer end.
pub fn within_model(altitude_m: f64) -> bool {
    (MODEL_ALTITUDE_FT[0]..=MODEL_ALTITUDE_FT[1]).contains(&(altitude_m / FT))
}

/// The altitude of the low-altitude model, ft: clamped to its 10–1000 ft.
fn model_altitude_ft(altitude_m: f64) -> f64 {
    (altitude_m / FT).clamp(MODEL_ALTITUDE_FT[0], MODEL_ALTITUDE_FT[1])
}

/// (σ_u, σ_v, σ_w) at `altitude_m` for the wind `w20_m_s` at 20 ft, m/s.
pub fn intensities_m_s(w20_m_s: f64, altitude_m: f64) -> Vec3 {
    let h = model_altitude_ft(altitude_m);
    let sigma_w = 0.1 * w20_m_s;
    let sigma_uv = sigma_w / libm::pow(0.177 + 0.000823 * h, 0.4);
    Vec3::new(sigma_uv, sigma_uv, sigma_w)
}

/// (L_u, L_v, L_w) at `altitude_m`, m.
pub fn scales_m(altitude_m: f64) -> Vec3 {
    let h = model_altitude_ft(altitude_m);
    let l_uv = h / libm::pow(0.177 + 0.000823 * h, 1.2);
    Vec3::new(l_uv, l_uv, h) * FT
}

impl DrydenTurbulence {
    /// (σ_u, σ_v, σ_w), m/s.
    pub fn intensities_m_s(&self) -> Vec3 {
        intensities_m_s(self.w20_m_s, self.altitude_m)
    }

    /// (L_u, L_v, L_w), m.
    pub fn scales_m(&self) -> Vec3 {
        scales_m(self.altitude_m)
    }

    /// Samples [`generate`](Self::generate) draws for `duration_s` (the series and the run-in
    /// of the shaping filters), as a float so that no input overflows it.
    pub fn samples_for(&self, duration_s: f64) -> f64 {
        let scale = self.scales_m();
        let b = scale[1].max(scale[2]) / self.transport_speed_m_s;
        (duration_s / self.sample_interval_s).ceil()
            + 2.0
            + (5.0 * b / self.sample_interval_s).ceil()
    }

    /// Draws the series over `duration_s`.
    pub fn generate(&self, duration_s: f64) -> TurbulenceSeries {
        let dt = self.sample_interval_s;
        let n = (duration_s / dt).ceil() as usize + 2;
        let v = self.transport_speed_m_s;
        let sigma = self.intensities_m_s();
        let scale = self.scales_m();
        let mut rng = crate::streams::stream(self.seed, crate::streams::Source::Turbulence);
        let mut normal = move || -> f64 { standard_normal(&mut rng) };

        // u: exact first-order Gauss–Markov, correlation time L_u / V.
        let a = libm::exp(-dt * v / scale[0]);
        let mut u = sigma[0] * normal();

        // v, w: x1' = x2, x2' = (n − x1 − 2b x2)/b², y = K (x1 + √3 b x2), K = σ √(b/π),
        // n held over dt with variance π/dt (white noise of intensity π).
        let filters: [(f64, f64); 2] = [1, 2].map(|i| {
            let b = scale[i] / v;
            (b, sigma[i] * (b / std::f64::consts::PI).sqrt())
        });
        // Start each filter in its stationary distribution (approximately: at rest, then
        // run in for 5 correlation times).
        let mut states = [[0.0f64; 2]; 2];
        let noise_sd = (std::f64::consts::PI / dt).sqrt();
        let step = |x: [f64; 2], b: f64, input: f64| filter_step(x, b, input, dt);
        let warmup = (5.0 * filters[0].0.max(filters[1].0) / dt).ceil() as usize;
        for _ in 0..warmup {
            for (j, (b, _)) in filters.iter().enumerate() {
                states[j] = step(states[j], *b, noise_sd * normal());
            }
        }
        let mut samples = Vec::with_capacity(n);
        for _ in 0..n {
            let out = |j: usize| {
                let (b, k) = filters[j];
                k * (states[j][0] + 3f64.sqrt() * b * states[j][1])
            };
            samples.push(Vec3::new(u, out(0), out(1)));
            u = a * u + sigma[0] * (1.0 - a * a).sqrt() * normal();
            for (j, (b, _)) in filters.iter().enumerate() {
                states[j] = step(states[j], *b, noise_sd * normal());
            }
        }
        TurbulenceSeries {
            interval_s: dt,
            samples,
        }
    }
}

/// The ranges the scenario accepts, so that no series is absurd.
pub mod limits {
    /// Altitude of the low-altitude model, m (the model is specified for 10–1000 ft; a
    /// value outside it clamps in the formulas).
    pub const ALTITUDE_M: [f64; 2] = [0.1, 3000.0];
    /// Transport (air-relative) speed, m/s; below the floor the frozen-field model does
    /// not hold and the filters' time constants L/V grow without bound.
    pub const TRANSPORT_SPEED_M_S: [f64; 2] = [0.5, 300.0];
    /// Interval of the drawn series, s.
    pub const SAMPLE_INTERVAL_S: [f64; 2] = [1e-4, 1.0];
    /// Most samples a series may take (run-in included): 3 × 8 bytes each.
    pub const MAX_SAMPLES: f64 = 2e7;
}
