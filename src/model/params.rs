//! Physical parameters of the helicopter (Table 1 of the paper).

use crate::math::{Mat3, Vec3};

/// Which force model Eq. (1) uses for `f`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(rename_all = "kebab-case"))]
pub enum ForceModel {
    /// The paper's simplification `f = [0, 0, -T_M]` (Section 2, after Eq. (3)).
    #[default]
    Simplified,
    /// The unsimplified Eq. (2), with flapping angles and tail-rotor side force.
    Flapping,
}

/// Physical parameters of the plant. Defaults are Table 1 of the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(deny_unknown_fields, default))]
pub struct HelicopterParams {
    /// Mass m, kg.
    pub mass_kg: f64,
    /// Principal moments of inertia (j_xx, j_yy, j_zz), kg·m².
    pub inertia_kg_m2: [f64; 3],
    /// Main-rotor pitch moment intensity factor c_ma, N·m/rad.
    pub c_ma_n_m_per_rad: f64,
    /// Main-rotor roll moment intensity factor c_mb, N·m/rad.
    pub c_mb_n_m_per_rad: f64,
    /// Main-rotor torque factor c_mq in Q_m = c_mq T_M^1.5 + d_mq, m·N^-1/2.
    pub c_mq_m_per_sqrt_n: f64,
    /// Main-rotor torque offset d_mq, N·m.
    pub d_mq_n_m: f64,
    /// Main-rotor hub offset x_m from the centre of mass (body x), m. Not used by Eq. (3).
    pub x_m_m: f64,
    /// Main-rotor hub offset z_m (body z), m.
    pub z_m_m: f64,
    /// Tail-rotor offset x_t (body x), m.
    pub x_t_m: f64,
    /// Tail-rotor offset z_t (body z), m.
    pub z_t_m: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity_m_s2: f64,
    /// Force model of Eq. (1): `simplified` (the paper's) or `flapping` (Eq. (2)).
    pub force_model: ForceModel,
}

impl Default for HelicopterParams {
    fn default() -> Self {
        Self {
            mass_kg: 8.0,
            inertia_kg_m2: [0.26, 0.35, 0.29],
            c_ma_n_m_per_rad: 107.0,
            c_mb_n_m_per_rad: 199.0,
            c_mq_m_per_sqrt_n: 0.0044,
            d_mq_n_m: 0.6304,
            x_m_m: 0.0,
            z_m_m: 0.284,
            x_t_m: 0.915,
            z_t_m: 0.104,
            gravity_m_s2: 9.81,
            force_model: ForceModel::Simplified,
        }
    }
}

impl HelicopterParams {
    /// Inertia matrix J = diag(j_xx, j_yy, j_zz), kg·m².
    pub fn inertia(&self) -> Mat3 {
        Mat3::from_diagonal(&Vec3::from(self.inertia_kg_m2))
    }

    /// J⁻¹ (diagonal), 1/(kg·m²).
    pub fn inertia_inverse(&self) -> Mat3 {
        let j = self.inertia_kg_m2;
        Mat3::from_diagonal(&Vec3::new(1.0 / j[0], 1.0 / j[1], 1.0 / j[2]))
    }

    /// Hover thrust m g, N.
    pub fn hover_thrust_n(&self) -> f64 {
        self.mass_kg * self.gravity_m_s2
    }
}
