//! Rotation matrix R and attitude matrix H of Eq. (1), from one evaluation of the trigonometry.

use super::ModelError;
use crate::math::{sin_cos, Mat3, Vec3};

/// |cos| below which an Euler angle is treated as singular (θ or φ within ~0.06° of ±90°).
pub const SINGULAR_COS: f64 = 1e-3;

/// Sines and cosines of (φ, θ, ψ), computed once and shared by every map that needs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    /// sin φ
    pub s_phi: f64,
    /// cos φ
    pub c_phi: f64,
    /// sin θ
    pub s_theta: f64,
    /// cos θ
    pub c_theta: f64,
    /// sin ψ
    pub s_psi: f64,
    /// cos ψ
    pub c_psi: f64,
}

impl Attitude {
    /// Trigonometry of `(φ, θ, ψ)`; no singularity check.
    pub fn new(attitude_rad: &Vec3) -> Self {
        let (s_phi, c_phi) = sin_cos(attitude_rad[0]);
        let (s_theta, c_theta) = sin_cos(attitude_rad[1]);
        let (s_psi, c_psi) = sin_cos(attitude_rad[2]);
        Self {
            s_phi,
            c_phi,
            s_theta,
            c_theta,
            s_psi,
            c_psi,
        }
    }

    /// Like [`Attitude::new`], but refuses |cos θ| < [`SINGULAR_COS`] (H and sec θ undefined)
    /// and |θ| ≥ 90° (an integrator step that jumped over the singularity).
    pub fn checked(attitude_rad: &Vec3) -> Result<Self, ModelError> {
        if !attitude_rad.iter().all(|v| v.is_finite()) {
            return Err(ModelError::NotFinite { what: "attitude" });
        }
        let att = Self::new(attitude_rad);
        if att.c_theta.abs() < SINGULAR_COS || attitude_rad[1].abs() >= core::f64::consts::FRAC_PI_2
        {
            return Err(ModelError::SingularPitch {
                theta_rad: attitude_rad[1],
            });
        }
        Ok(att)
    }

    /// Rotation matrix R of the body frame relative to the earth frame, Eq. (1).
    pub fn rotation(&self) -> Mat3 {
        let (sf, cf, st, ct, sp, cp) = (
            self.s_phi,
            self.c_phi,
            self.s_theta,
            self.c_theta,
            self.s_psi,
            self.c_psi,
        );
        Mat3::new(
            ct * cp,
            st * sf * cp - cf * sp,
            cf * st * cp + sf * sp,
            ct * sp,
            sf * st * sp + cf * cp,
            cf * st * sp - sf * cp,
            -st,
            sf * ct,
            cf * ct,
        )
    }

    /// Attitude matrix H with Ω̇ = H ω, Eq. (1). Requires cos θ ≠ 0.
    pub fn attitude_matrix(&self) -> Mat3 {
        let t = self.s_theta / self.c_theta;
        let sec = 1.0 / self.c_theta;
        Mat3::new(
            1.0,
            self.s_phi * t,
            self.c_phi * t,
            0.0,
            self.c_phi,
            -self.s_phi,
            0.0,
            self.s_phi * sec,
            self.c_phi * sec,
        )
    }

    /// Third row of H, `[0, sin φ sec θ, cos φ sec θ]`: the row vector the paper calls α₁(t)
    /// in Eq. (5) (not the virtual control α₁ of Eq. (13)). ψ̇ = `yaw_row · ω`.
    pub fn yaw_row(&self) -> Vec3 {
        Vec3::new(0.0, self.s_phi / self.c_theta, self.c_phi / self.c_theta)
    }
}
