//! Dryden turbulence that follows the flight (MIL-F-8785C low altitude, as the continuous
//! Dryden blocks of MATLAB's Aerospace Blockset and JSBSim's turbulence do): the shaping
//! filters of [`super::dryden`] advance with the run, driven by seeded white noise held on a
//! fixed grid of interval Δ. Each interval [t_k, t_k+1] takes σ and L at the altitude of the
//! vehicle at t_k and the time constants L/V from its airspeed V there (at least the floor
//! `min_airspeed_m_s`: near hover the frozen-field model behind L/V does not hold, and the
//! time constants would grow without bound). Between grid points the turbulence is linear in
//! time, so the integrators, which land on the grid, meet no jump.
//!
//! The filters run on unit-variance states scaled by σ at the output, so a change of
//! altitude changes the intensity at once and keeps the correlation:
//!
//! ```text
//! u:    û_k+1 = a û_k + √(1 − a²) n,  a = exp(−Δ V/L_u)           (exact)
//! v, w: x1' = x2,  x2' = (n − x1 − 2b x2)/b²,  b = L/V,  ŷ = √(b/π) (x1 + √3 b x2)
//!       (RK4 over Δ with n held, variance π/Δ: white noise of intensity π)
//! ```
//!
//! Started at t = 0 in the stationary distribution: û ~ N(0, 1); x1 ~ N(0, π/(4b)) and
//! x2 ~ N(0, π/(4b³)), independent (the solution of A P + P Aᵀ + B π Bᵀ = 0; then
//! var ŷ = (b/π)(P11 + 3b² P22) = 1; `docs/derivation.md`).

use super::dryden::{filter_step, intensities_m_s, scales_m};
use crate::math::Vec3;
use crate::num::{clamp01, Real, V3};
use crate::streams::standard_normal;
use rand::rngs::ChaCha8Rng;

/// What the in-loop turbulence is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenFieldSpec {
    /// W20, the wind at 20 ft that sets the intensities, m/s.
    pub w20_m_s: f64,
    /// Seed of the white noise (its own stream, [`crate::streams::Source::Turbulence`]).
    pub seed: u64,
    /// Grid interval Δ of the noise, s.
    pub interval_s: f64,
    /// Floor of the airspeed in the time constants L/V, m/s.
    pub min_airspeed_m_s: f64,
}

/// The in-loop turbulence of one run: its filter states and the two grid points around now.
#[derive(Debug)]
pub struct DrydenField {
    spec: DrydenFieldSpec,
    rng: ChaCha8Rng,
    /// Index of the grid point at the start of the current interval.
    k: u64,
    u_hat: f64,
    /// v and w filter states (x1, x2).
    x: [[f64; 2]; 2],
    /// (u, v, w) at grid points k and k + 1, m/s.
    at_k: Vec3,
    at_next: Vec3,
}

/// The normalized v or w output ŷ = √(b/π)(x1 + √3 b x2).
fn output(x: &[f64; 2], b: f64) -> f64 {
    (b / core::f64::consts::PI).sqrt() * (x[0] + 3f64.sqrt() * b * x[1])
}

impl DrydenField {
    /// The field at t = 0 for a vehicle at `altitude_m` flying at `airspeed_m_s`: its
    /// filters drawn from their stationary distribution, the first interval ahead.
    pub fn start(spec: DrydenFieldSpec, altitude_m: f64, airspeed_m_s: f64) -> Self {
        let mut rng = crate::streams::stream(spec.seed, crate::streams::Source::Turbulence);
        let b = Self::time_constants(&spec, altitude_m, airspeed_m_s);
        let mut normal = || -> f64 { standard_normal(&mut rng) };
        let pi = core::f64::consts::PI;
        let u_hat = normal();
        let x = [1, 2].map(|i| {
            let bi: f64 = b[i];
            [
                (pi / (4.0 * bi)).sqrt() * normal(),
                (pi / (4.0 * bi * bi * bi)).sqrt() * normal(),
            ]
        });
        let sigma = intensities_m_s(spec.w20_m_s, altitude_m);
        let mut field = Self {
            spec,
            rng,
            k: 0,
            u_hat,
            x,
            at_k: Vec3::zeros(),
            at_next: Vec3::zeros(),
        };
        field.at_k = field.outputs(&sigma, &b);
        field.step(altitude_m, airspeed_m_s);
        field
    }

    /// L/V per axis, s.
    fn time_constants(spec: &DrydenFieldSpec, altitude_m: f64, airspeed_m_s: f64) -> Vec3 {
        scales_m(altitude_m) / airspeed_m_s.max(spec.min_airspeed_m_s)
    }

    fn outputs(&self, sigma: &Vec3, b: &Vec3) -> Vec3 {
        Vec3::new(
            sigma[0] * self.u_hat,
            sigma[1] * output(&self.x[0], b[1]),
            sigma[2] * output(&self.x[1], b[2]),
        )
    }

    /// Advances the filters over the interval starting now with the flight's parameters.
    fn step(&mut self, altitude_m: f64, airspeed_m_s: f64) {
        let dt = self.spec.interval_s;
        let b = Self::time_constants(&self.spec, altitude_m, airspeed_m_s);
        let sigma = intensities_m_s(self.spec.w20_m_s, altitude_m);
        let noise_sd = (core::f64::consts::PI / dt).sqrt();
        let a = libm::exp(-dt / b[0]);
        let n_u = standard_normal(&mut self.rng);
        self.u_hat = a * self.u_hat + (1.0 - a * a).sqrt() * n_u;
        for j in 0..2 {
            let n = standard_normal(&mut self.rng);
            self.x[j] = filter_step(self.x[j], b[j + 1], noise_sd * n, dt);
        }
        self.at_next = self.outputs(&sigma, &b);
    }

    /// Time of the next grid point, s.
    pub fn next_grid_s(&self) -> f64 {
        (self.k + 1) as f64 * self.spec.interval_s
    }

    /// Whether `t_s` reached the next grid point (within a millionth of an interval).
    #[inline]
    pub fn due(&self, t_s: f64) -> bool {
        t_s >= self.next_grid_s() - 1e-6 * self.spec.interval_s
    }

    /// The vehicle reached the next grid point at `altitude_m` and `airspeed_m_s`: the
    /// interval after it is drawn.
    pub fn reach_grid_point(&mut self, altitude_m: f64, airspeed_m_s: f64) {
        self.k += 1;
        self.at_k = self.at_next;
        self.step(altitude_m, airspeed_m_s);
    }

    /// (u, v, w) at `t_s` in the current interval (linear between its grid points; held
    /// outside it), m/s.
    pub fn at(&self, t_s: f64) -> Vec3 {
        self.segment().at(t_s)
    }

    /// The current interval: its start, length and the turbulence at its two grid points.
    pub fn segment(&self) -> Segment<f64> {
        let dt = self.spec.interval_s;
        Segment {
            start_s: self.k as f64 * dt,
            interval_s: dt,
            at_start_m_s: self.at_k,
            at_end_m_s: self.at_next,
        }
    }
}

/// One interval of the in-loop turbulence, over any [`Real`] (one per lane in a batch): the
/// turbulence is linear in time between its grid points and held outside them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment<T: Real> {
    /// The interval's first grid point t_k = k Δ, s.
    pub start_s: T,
    /// Δ, s.
    pub interval_s: T,
    /// (u, v, w) at t_k, m/s.
    pub at_start_m_s: V3<T>,
    /// (u, v, w) at t_k+1, m/s.
    pub at_end_m_s: V3<T>,
}

impl<T: Real> Segment<T> {
    /// (u, v, w) at `t_s`, m/s: (1 − s) u_k + s u_k+1, s = (t − t_k)/Δ within [0, 1].
    #[inline(always)]
    pub fn at(&self, t_s: T) -> V3<T> {
        let s = clamp01((t_s - self.start_s) / self.interval_s);
        let rest = T::one() - s;
        V3::from_fn(|k, _| self.at_start_m_s[k] * rest + self.at_end_m_s[k] * s)
    }
}
