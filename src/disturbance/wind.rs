//! Wind: mean wind with shear, a discrete gust and turbulence, acting through drag.
//!
//! Altitude above ground is h = ground_z − z (z points down). Shear profiles (MIL-F-8785C):
//! logarithmic W(h) = W20 ln(h/z0)/ln(20 ft/z0) with roughness z0, or linear
//! W(h) = W20 + (dW/dh)(h − 20 ft). The mean wind blows horizontally toward `direction_rad`
//! (0 = +x, π/2 = +y). Turbulence (u, v, w) is along-wind, cross-wind and up.

use super::{DiscreteGust, Drag, DrydenFieldSpec, TurbulenceSeries};
use crate::math::Vec3;
use crate::num::{Real, V3};

const TWENTY_FT_M: f64 = 6.096;

/// What the runs of a batch on SIMD lanes must share of their wind ([`Wind::shape`]): the
/// shear's kind and whether a gust blows.
pub type WindShape = (core::mem::Discriminant<Shear>, bool);

/// Shear profile of the mean wind.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Shear {
    /// The same at every altitude. (A struct variant, so that `deny_unknown_fields`
    /// refuses another kind's keys beside it: serde lets them pass a unit variant.)
    None {},
    /// W(h) = W20 + gradient (h − 20 ft).
    Linear {
        /// dW/dh, 1/s.
        gradient_per_s: f64,
    },
    /// W(h) = W20 ln(h/z0)/ln(20 ft/z0).
    Logarithmic {
        /// Surface roughness z0, m (MIL-F-8785C: 0.15 ft = 0.0457 m for approach).
        roughness_m: f64,
    },
}

/// The mean wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanWind {
    /// W20, the mean wind speed at 20 ft, m/s.
    pub speed_20ft_m_s: f64,
    /// Direction the wind blows toward, rad from +x toward +y.
    pub direction_rad: f64,
    /// Shear.
    pub shear: Shear,
    /// z of the ground (z points down), m.
    pub ground_z_m: f64,
}

impl MeanWind {
    /// Mean wind speed at altitude `h_m` above ground, m/s (never negative).
    pub fn speed_at(&self, h_m: f64) -> f64 {
        ShearOf::of(&self.shear).speed_at(self.speed_20ft_m_s, h_m)
    }

    /// Unit vector of the wind direction (earth frame).
    pub fn direction(&self) -> Vec3 {
        let (s, c) = crate::math::sin_cos(self.direction_rad);
        Vec3::new(c, s, 0.0)
    }
}

/// A shear profile's numbers over any [`Real`] (one run's, or one per lane; the kind is one
/// for all lanes): the one home of the profiles' arithmetic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShearOf<T: Real> {
    /// [`Shear::None`].
    None,
    /// [`Shear::Linear`], dW/dh in 1/s.
    Linear(T),
    /// [`Shear::Logarithmic`], z0 in m.
    Logarithmic(T),
}

impl ShearOf<f64> {
    /// The numbers of `shear`.
    pub fn of(shear: &Shear) -> Self {
        match *shear {
            Shear::None {} => ShearOf::None,
            Shear::Linear { gradient_per_s } => ShearOf::Linear(gradient_per_s),
            Shear::Logarithmic { roughness_m } => ShearOf::Logarithmic(roughness_m),
        }
    }
}

impl<T: Real> ShearOf<T> {
    /// The mean wind speed at altitude `h_m` with `w20` at 20 ft, m/s (never negative):
    /// W20, W20 + (dW/dh)(h − 20 ft), or W20 ln(h/z0)/ln(20 ft/z0) (0 at or below z0).
    pub fn speed_at(&self, w20: T, h_m: T) -> T {
        match *self {
            ShearOf::None => w20,
            ShearOf::Linear(gradient_per_s) => w20 + gradient_per_s * (h_m - T::splat(TWENTY_FT_M)),
            ShearOf::Logarithmic(roughness_m) => T::select(
                h_m.le(roughness_m),
                T::zero(),
                w20 * (h_m / roughness_m).ln() / (T::splat(TWENTY_FT_M) / roughness_m).ln(),
            ),
        }
        .max(T::zero())
    }
}

/// The mean wind's numbers over any [`Real`] (one run's, or one per lane): the one home of
/// the air velocity's arithmetic, for [`Wind::velocity_m_s`] and the SIMD lanes.
#[derive(Debug, Clone, Copy)]
pub struct WindOf<T: Real> {
    /// The direction the wind blows toward (earth frame, horizontal unit vector).
    pub along: V3<T>,
    /// z of the ground, m.
    pub ground_z_m: T,
    /// W20, m/s.
    pub speed_20ft_m_s: T,
    /// The shear profile.
    pub shear: ShearOf<T>,
}

impl WindOf<f64> {
    /// The numbers of `wind`.
    pub fn of(wind: &Wind) -> Self {
        Self {
            along: wind.along(),
            ground_z_m: wind.mean.ground_z_m,
            speed_20ft_m_s: wind.mean.speed_20ft_m_s,
            shear: ShearOf::of(&wind.mean.shear),
        }
    }
}

impl<T: Real> WindOf<T> {
    /// Air velocity (earth frame) at `position_m` with the gust's velocity `gust_m_s` (if
    /// the wind has one) and the turbulence `uvw` (along the mean wind, across it, up), m/s.
    pub fn velocity_m_s(&self, position_m: &V3<T>, gust_m_s: Option<&V3<T>>, uvw: &V3<T>) -> V3<T> {
        let h = self.ground_z_m - position_m[2];
        let speed = self.shear.speed_at(self.speed_20ft_m_s, h);
        let along = &self.along;
        let cross = [-along[1], along[0], T::zero()];
        // (0, 0, 1) w: the zero terms too, for the bits of a vector expression.
        let up = [T::zero(), T::zero(), T::one()];
        V3::from_fn(|k, _| {
            let mut v = along[k] * speed;
            if let Some(g) = gust_m_s {
                v += g[k];
            }
            v + along[k] * uvw[0] + cross[k] * uvw[1] - up[k] * uvw[2]
        })
    }
}

/// Dryden turbulence: following the flight, or a series drawn before it.
#[derive(Debug, Clone, PartialEq)]
pub enum Turbulence {
    /// Filters advanced with the run at the vehicle's altitude and airspeed
    /// ([`super::DrydenField`], owned by the run's closed loop).
    InLoop(DrydenFieldSpec),
    /// A series drawn once before the run at one altitude and transport speed, read by time.
    Series(TurbulenceSeries),
}

/// Wind and the drag through which it acts.
#[derive(Debug, Clone, PartialEq)]
pub struct Wind {
    /// Mean wind.
    pub mean: MeanWind,
    /// Discrete gust.
    pub gust: Option<DiscreteGust>,
    /// Turbulence.
    pub turbulence: Option<Turbulence>,
    /// Drag model.
    pub drag: Drag,
    /// The direction it was computed for, and [`MeanWind::direction`] (one `sin_cos` per
    /// wind, not per evaluation; recomputed if `mean.direction_rad` changes).
    along: (f64, Vec3),
}

/// The air a vehicle flies through at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AirSample {
    /// Total wind (mean, gust and turbulence), earth axes (z down), m/s.
    pub wind_m_s: Vec3,
    /// Turbulence (u, v, w): along the mean wind, across it, vertical (up), m/s.
    pub turbulence_uvw_m_s: Vec3,
    /// Air-relative speed |V − wind|, m/s.
    pub airspeed_m_s: f64,
    /// Altitude above ground, ground_z − z (z down); without a `[wind]`, −z, m.
    pub altitude_m: f64,
}

impl AirSample {
    /// Still air, the ground at z = 0.
    pub fn still(position_m: &Vec3, velocity_m_s: &Vec3) -> Self {
        Self {
            wind_m_s: Vec3::zeros(),
            turbulence_uvw_m_s: Vec3::zeros(),
            airspeed_m_s: velocity_m_s.norm(),
            altitude_m: -position_m[2],
        }
    }
}

impl Wind {
    /// The wind of `mean`, `gust`, `turbulence` and `drag`.
    pub fn new(
        mean: MeanWind,
        gust: Option<DiscreteGust>,
        turbulence: Option<Turbulence>,
        drag: Drag,
    ) -> Self {
        Self {
            along: (mean.direction_rad, mean.direction()),
            mean,
            gust,
            turbulence,
            drag,
        }
    }

    /// [`MeanWind::direction`] of `mean`.
    fn along(&self) -> Vec3 {
        match self.along {
            (rad, along) if rad.to_bits() == self.mean.direction_rad.to_bits() => along,
            _ => self.mean.direction(),
        }
    }

    /// The turbulence (u, v, w) at `t_s` that needs no flight: a drawn series', else none
    /// (in-loop turbulence comes from the run, [`crate::sim::ClosedLoop`]).
    pub fn series_turbulence(&self, t_s: f64) -> Vec3 {
        match &self.turbulence {
            Some(Turbulence::Series(series)) => series.at(t_s),
            _ => Vec3::zeros(),
        }
    }

    /// Air velocity (earth frame) at `t_s` and `position_m` with the turbulence `uvw`
    /// (along the mean wind, across it, up), m/s.
    pub fn velocity_m_s(&self, t_s: f64, position_m: &Vec3, uvw: &Vec3) -> Vec3 {
        let gust = self.gust.as_ref().map(|g| g.velocity_m_s(t_s));
        WindOf::of(self).velocity_m_s(position_m, gust.as_ref(), uvw)
    }

    /// Its [`WindShape`].
    pub fn shape(&self) -> WindShape {
        (
            core::mem::discriminant(&self.mean.shear),
            self.gust.is_some(),
        )
    }

    /// Altitude above ground of `position_m`, m.
    pub fn altitude_m(&self, position_m: &Vec3) -> f64 {
        self.mean.ground_z_m - position_m[2]
    }

    /// The air at `t_s` for a vehicle at `position_m` moving at `velocity_m_s`, with the
    /// turbulence `uvw`.
    pub fn air_at(
        &self,
        t_s: f64,
        position_m: &Vec3,
        velocity_m_s: &Vec3,
        uvw: &Vec3,
    ) -> AirSample {
        let wind_m_s = self.velocity_m_s(t_s, position_m, uvw);
        AirSample {
            wind_m_s,
            turbulence_uvw_m_s: *uvw,
            airspeed_m_s: (velocity_m_s - wind_m_s).norm(),
            altitude_m: self.altitude_m(position_m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direction is computed once, and again when `mean.direction_rad` changes.
    #[test]
    fn the_wind_blows_where_its_direction_says_now() {
        let mean = MeanWind {
            speed_20ft_m_s: 5.0,
            direction_rad: 0.8,
            shear: Shear::None {},
            ground_z_m: 0.0,
        };
        let mut wind = Wind::new(mean, None, None, Drag::default());
        let at = |w: &Wind| w.velocity_m_s(0.0, &Vec3::zeros(), &Vec3::zeros());
        assert_eq!(at(&wind), mean.direction() * 5.0);
        wind.mean.direction_rad = -2.0;
        let (s, c) = crate::math::sin_cos(-2.0);
        assert_eq!(at(&wind), Vec3::new(c, s, 0.0) * 5.0);
    }
}
