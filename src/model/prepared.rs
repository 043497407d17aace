//! [`HelicopterParams`] as the core computes with them: over any [`Real`], one parameter set
//! per lane, with the reciprocals the equations divide by taken once.

use super::{ForceModel, HelicopterParams};
use crate::num::{Real, V3};

/// A helicopter's parameters over `T`: lane i holds the i-th of the sets it was gathered from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prepared<T> {
    /// m, kg.
    pub mass_kg: T,
    /// 1/m, 1/kg.
    pub inv_mass: T,
    /// (j_xx, j_yy, j_zz), kg·m².
    pub inertia_kg_m2: V3<T>,
    /// Their reciprocals.
    pub inv_inertia: V3<T>,
    /// g, m/s².
    pub gravity_m_s2: T,
    /// c_ma, N·m/rad.
    pub c_ma: T,
    /// c_mb, N·m/rad.
    pub c_mb: T,
    /// c_mq, m·N^-1/2.
    pub c_mq: T,
    /// d_mq, N·m.
    pub d_mq: T,
    /// z_m, m.
    pub z_m: T,
    /// x_t, m.
    pub x_t: T,
    /// z_t, m.
    pub z_t: T,
    /// The force model of Eq. (1), one for all lanes.
    pub force_model: ForceModel,
}

impl Prepared<f64> {
    /// One parameter set.
    #[inline(always)]
    pub fn of(params: &HelicopterParams) -> Self {
        Self::gather(|_| params)
    }
}

impl<T: Real> Prepared<T> {
    /// Lane i from `params(i)`; the force model is lane 0's (only [`dynamics::plant`]
    /// reads it, and a batch of plants is homogeneous in it: `sim::lanes::batchable`).
    ///
    /// [`dynamics::plant`]: super::dynamics::plant
    #[inline(always)]
    pub fn gather<'a>(params: impl Fn(usize) -> &'a HelicopterParams) -> Self {
        let force_model = params(0).force_model;
        let g = |f: &dyn Fn(&HelicopterParams) -> f64| T::from_fn(|i| f(params(i)));
        let inertia = V3::new(
            g(&|p| p.inertia_kg_m2[0]),
            g(&|p| p.inertia_kg_m2[1]),
            g(&|p| p.inertia_kg_m2[2]),
        );
        Self {
            mass_kg: g(&|p| p.mass_kg),
            inv_mass: g(&|p| 1.0 / p.mass_kg),
            inertia_kg_m2: inertia,
            inv_inertia: inertia.map(|j| T::one() / j),
            gravity_m_s2: g(&|p| p.gravity_m_s2),
            c_ma: g(&|p| p.c_ma_n_m_per_rad),
            c_mb: g(&|p| p.c_mb_n_m_per_rad),
            c_mq: g(&|p| p.c_mq_m_per_sqrt_n),
            d_mq: g(&|p| p.d_mq_n_m),
            z_m: g(&|p| p.z_m_m),
            x_t: g(&|p| p.x_t_m),
            z_t: g(&|p| p.z_t_m),
            force_model,
        }
    }
}
