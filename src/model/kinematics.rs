//! Rotation matrix R and attitude matrix H of Eq. (1), from one evaluation of the trigonometry.

use super::ModelError;
use crate::math::Vec3;
use crate::num::{Checks, FirstCause, Mask, Real, M3, V3};

/// |cos| below which an Euler angle is treated as singular (θ or φ within ~0.06° of ±90°).
pub const SINGULAR_COS: f64 = 1e-3;

/// Sines and cosines of (φ, θ, ψ), computed once and shared by every map that needs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude<T = f64> {
    /// sin φ
    pub s_phi: T,
    /// cos φ
    pub c_phi: T,
    /// sin θ
    pub s_theta: T,
    /// cos θ
    pub c_theta: T,
    /// sin ψ
    pub s_psi: T,
    /// cos ψ
    pub c_psi: T,
}

impl Attitude {
    /// Like [`Attitude::new`], but refuses |cos θ| < [`SINGULAR_COS`] (H and sec θ undefined)
    /// and |θ| ≥ 90° (an integrator step that jumped over the singularity).
    pub fn checked(attitude_rad: &Vec3) -> Result<Self, ModelError> {
        let mut checks = FirstCause::new();
        let att = Self::flagged(attitude_rad, &mut checks);
        checks.result(att)
    }
}

impl<T: Real> Attitude<T> {
    /// Trigonometry of `(φ, θ, ψ)`; no singularity check.
    #[inline(always)]
    pub fn new(attitude_rad: &V3<T>) -> Self {
        let (s_phi, c_phi) = attitude_rad[0].sin_cos();
        let (s_theta, c_theta) = attitude_rad[1].sin_cos();
        let (s_psi, c_psi) = attitude_rad[2].sin_cos();
        Self {
            s_phi,
            c_phi,
            s_theta,
            c_theta,
            s_psi,
            c_psi,
        }
    }

    /// [`Attitude::checked`] over any [`Real`] (the trigonometry of Eq. (1)): the failures
    /// flagged in `checks`.
    #[inline(always)]
    pub fn flagged(attitude_rad: &V3<T>, checks: &mut impl Checks<T, ModelError>) -> Self {
        checks.flag(T::any_not_finite(attitude_rad.as_slice()), || {
            ModelError::NotFinite { what: "attitude" }
        });
        let att = Self::new(attitude_rad);
        let theta = attitude_rad[1];
        let singular = att.c_theta.abs().lt(T::splat(SINGULAR_COS));
        let past = theta.abs().ge(T::splat(core::f64::consts::FRAC_PI_2));
        checks.flag(singular.or(past), || ModelError::SingularPitch {
            theta_rad: theta.lane(0),
        });
        att
    }

    /// Rotation matrix R of the body frame relative to the earth frame, Eq. (1).
    #[inline(always)]
    pub fn rotation(&self) -> M3<T> {
        let (sf, cf, st, ct, sp, cp) = (
            self.s_phi,
            self.c_phi,
            self.s_theta,
            self.c_theta,
            self.s_psi,
            self.c_psi,
        );
        M3::new(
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
    #[inline(always)]
    pub fn attitude_matrix(&self) -> M3<T> {
        let t = self.s_theta / self.c_theta;
        let sec = T::one() / self.c_theta;
        let (zero, one) = (T::zero(), T::one());
        M3::new(
            one,
            self.s_phi * t,
            self.c_phi * t,
            zero,
            self.c_phi,
            -self.s_phi,
            zero,
            self.s_phi * sec,
            self.c_phi * sec,
        )
    }

    /// Third row of H, `[0, sin φ sec θ, cos φ sec θ]`: the row vector the paper calls α₁(t)
    /// in Eq. (5) (not the virtual control α₁ of Eq. (13)). ψ̇ = `yaw_row · ω`.
    #[inline(always)]
    pub fn yaw_row(&self) -> V3<T> {
        V3::new(
            T::zero(),
            self.s_phi / self.c_theta,
            self.c_phi / self.c_theta,
        )
    }
}
