//! Plant state, dynamic extension and rotor inputs.

use super::HelicopterParams;
use crate::math::Vec3;
use crate::num::{Real, V3};

/// The 12 rigid-body states of Eq. (1): P, V, Ω = (φ, θ, ψ), ω = (p, q, r).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantState<T: Real = f64> {
    /// Position P = (x, y, z), m (z down).
    pub position_m: V3<T>,
    /// Velocity V = (v_x, v_y, v_z), m/s.
    pub velocity_m_s: V3<T>,
    /// Euler angles Ω = (φ, θ, ψ), rad.
    pub attitude_rad: V3<T>,
    /// Body rates ω = (p, q, r), rad/s.
    pub body_rate_rad_s: V3<T>,
}

impl<T: Real> PlantState<T> {
    /// From `[x, y, z, vx, vy, vz, φ, θ, ψ, p, q, r]`.
    #[inline(always)]
    pub fn from_slice(s: &[T]) -> Self {
        Self {
            position_m: V3::new(s[0], s[1], s[2]),
            velocity_m_s: V3::new(s[3], s[4], s[5]),
            attitude_rad: V3::new(s[6], s[7], s[8]),
            body_rate_rad_s: V3::new(s[9], s[10], s[11]),
        }
    }

    /// `self + offset`, component by component (what biased, noisy sensors read).
    #[inline(always)]
    pub fn offset_by(&self, offset: &Self) -> Self {
        Self {
            position_m: self.position_m + offset.position_m,
            velocity_m_s: self.velocity_m_s + offset.velocity_m_s,
            attitude_rad: self.attitude_rad + offset.attitude_rad,
            body_rate_rad_s: self.body_rate_rad_s + offset.body_rate_rad_s,
        }
    }

    /// Writes `[x, y, z, vx, vy, vz, φ, θ, ψ, p, q, r]` into `out[..12]`.
    #[inline(always)]
    pub fn write_to(&self, out: &mut [T]) {
        out[0..3].copy_from_slice(self.position_m.as_slice());
        out[3..6].copy_from_slice(self.velocity_m_s.as_slice());
        out[6..9].copy_from_slice(self.attitude_rad.as_slice());
        out[9..12].copy_from_slice(self.body_rate_rad_s.as_slice());
    }
}

impl PlantState {
    /// Number of scalar states.
    pub const DIM: usize = 12;
    /// Where φ, θ, ψ are in the scalar states.
    pub const ATTITUDE: usize = 6;

    /// At rest and level at `position_m` with yaw `yaw_rad`.
    pub fn at_rest(position_m: [f64; 3], yaw_rad: f64) -> Self {
        Self {
            position_m: Vec3::from(position_m),
            attitude_rad: Vec3::new(0.0, 0.0, yaw_rad),
            ..Self::default()
        }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.position_m.iter().all(|v| v.is_finite())
            && self.velocity_m_s.iter().all(|v| v.is_finite())
            && self.attitude_rad.iter().all(|v| v.is_finite())
            && self.body_rate_rad_s.iter().all(|v| v.is_finite())
    }
}

/// The dynamic extension of Eq. (4): main-rotor thrust and its rate are states, T_M2 the input.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ThrustState<T = f64> {
    /// Main-rotor thrust T_M, N.
    pub thrust_n: T,
    /// T_M1 = Ṫ_M, N/s.
    pub thrust_rate_n_s: T,
}

impl ThrustState {
    /// Hover trim: T_M = m g, T_M1 = 0.
    pub fn hover(params: &HelicopterParams) -> Self {
        Self {
            thrust_n: params.hover_thrust_n(),
            thrust_rate_n_s: 0.0,
        }
    }
}

/// The physical inputs of the paper: [T_M, T_T, a, b].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RotorInputs<T = f64> {
    /// Main-rotor thrust T_M, N.
    pub main_thrust_n: T,
    /// Tail-rotor thrust T_T, N.
    pub tail_thrust_n: T,
    /// Longitudinal flapping angle a, rad.
    pub flap_a_rad: T,
    /// Lateral flapping angle b, rad.
    pub flap_b_rad: T,
}
