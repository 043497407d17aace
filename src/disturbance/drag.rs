//! Aerodynamic drag on the velocity relative to the air.
//!
//! In body axes, F_i = −½ ρ C_d A_i |v_i| v_i with v = Rᵀ (V − W) the air-relative velocity
//! and A_i the area projected on body axis i; d1 = R F / m, and d2 = r_cp × F for a centre
//! of pressure r_cp (body frame) away from the centre of mass.

use crate::math::{Mat3, Vec3};
use crate::num::{Real, M3, V3};

/// The drag model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Drag {
    /// Air density ρ, kg/m³.
    pub density_kg_m3: f64,
    /// Drag coefficient C_d.
    pub drag_coefficient: f64,
    /// Projected areas on body x, y, z, m².
    pub area_m2: [f64; 3],
    /// Centre of pressure relative to the centre of mass, body frame, m.
    pub center_of_pressure_m: [f64; 3],
    /// Mass the force is divided by to give d1, kg (the plant's mass).
    #[serde(skip)]
    pub mass_kg: f64,
}

impl Default for Drag {
    fn default() -> Self {
        Self {
            density_kg_m3: 1.225,
            drag_coefficient: 1.0,
            area_m2: [0.2, 0.5, 0.7],
            center_of_pressure_m: [0.0, 0.0, 0.0],
            mass_kg: 8.0,
        }
    }
}

impl Drag {
    /// (d1 contribution in m/s², earth frame; d2 contribution in N·m, body frame) for the
    /// air-relative velocity `relative_m_s` (earth frame) and rotation `r`.
    pub fn force_and_moment(&self, relative_m_s: &Vec3, r: &Mat3) -> (Vec3, Vec3) {
        DragOf::of(self).force_and_moment(relative_m_s, r)
    }
}

/// The drag model's numbers over any [`Real`] (one run's, or one per lane): the one home of
/// the drag's arithmetic, for [`Drag::force_and_moment`] and the SIMD lanes.
#[derive(Debug, Clone, Copy)]
pub struct DragOf<T: Real> {
    /// ½ ρ C_d, kg/m³.
    pub half_rho_cd: T,
    /// A_x, A_y, A_z, m².
    pub area_m2: V3<T>,
    /// r_cp, m.
    pub center_of_pressure_m: V3<T>,
    /// m, kg.
    pub mass_kg: T,
}

impl DragOf<f64> {
    /// `drag`'s numbers.
    #[inline(always)]
    pub fn of(drag: &Drag) -> Self {
        Self {
            half_rho_cd: 0.5 * drag.density_kg_m3 * drag.drag_coefficient,
            area_m2: Vec3::from(drag.area_m2),
            center_of_pressure_m: Vec3::from(drag.center_of_pressure_m),
            mass_kg: drag.mass_kg,
        }
    }
}

impl<T: Real> DragOf<T> {
    /// F = −½ ρ C_d A_i |v_i| v_i (v = Rᵀ (V − W) in body axes): (R F / m, r_cp × F).
    #[inline(always)]
    pub fn force_and_moment(&self, relative_m_s: &V3<T>, r: &M3<T>) -> (V3<T>, V3<T>) {
        let v = crate::num::tr_mul(r, relative_m_s);
        let k = self.half_rho_cd;
        let f_body = V3::from_fn(|i, _| -k * self.area_m2[i] * v[i].abs() * v[i]);
        let moment = self.center_of_pressure_m.cross(&f_body);
        (r * f_body / self.mass_kg, moment)
    }
}
