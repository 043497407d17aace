//! Nonlinear disturbance observers of Eq. (7) (forces, d1) and Eq. (9) (moments, d2).
//!
//! Both have the form d̂ = δ + L·(measured momentum-like quantity), δ̇ = −L(model + d̂), which
//! gives the error dynamics d̃̇ = −L d̃ + ḋ of Eq. (8) and Eq. (10). Each observer is the
//! pair of pure functions below on its state δ; the controller owns δ.

use crate::math::skew;
use crate::num::{Real, V3};

/// Eq. (7): d̂1 = δ1 + L1 x2, δ̇1 = −L1 (x3 + d̂1), with L1 = l1 I.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceObserver<T = f64> {
    /// Observer gain l1, 1/s.
    pub gain_per_s: T,
}

impl<T: Real> ForceObserver<T> {
    /// d̂1 (m/s²) from δ1 and x2.
    #[inline(always)]
    pub fn estimate(&self, delta: &V3<T>, x2: &V3<T>) -> V3<T> {
        delta + x2 * self.gain_per_s
    }

    /// δ̇1, Eq. (7).
    #[inline(always)]
    pub fn derivative(&self, x3: &V3<T>, estimate: &V3<T>) -> V3<T> {
        -(x3 + estimate) * self.gain_per_s
    }

    /// δ1(0) = −L1 x2(0), so that d̂1(0) = 0.
    #[inline(always)]
    pub fn initial_state(&self, x2: &V3<T>) -> V3<T> {
        -x2 * self.gain_per_s
    }
}

/// Eq. (9): d̂2 = δ2 + L2 J ω, δ̇2 = −L2 (−ω×Jω + τ + d̂2), with L2 = l2 I.
///
/// The printed `J W(t)` of Eq. (9) is J ω: see `docs/derivation.md`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentObserver<T: Real = f64> {
    /// Observer gain l2, 1/s.
    pub gain_per_s: T,
    /// The controller's model of (j_xx, j_yy, j_zz), kg·m².
    pub inertia_kg_m2: V3<T>,
}

impl<T: Real> MomentObserver<T> {
    /// d̂2 (N·m) from δ2 and ω.
    #[inline(always)]
    pub fn estimate(&self, delta: &V3<T>, body_rate: &V3<T>) -> V3<T> {
        delta + self.inertia_kg_m2.component_mul(body_rate) * self.gain_per_s
    }

    /// δ̇2, Eq. (9), with τ the moment actually commanded.
    #[inline(always)]
    pub fn derivative(&self, body_rate: &V3<T>, torque_n_m: &V3<T>, estimate: &V3<T>) -> V3<T> {
        let jw = self.inertia_kg_m2.component_mul(body_rate);
        -(-skew(body_rate) * jw + torque_n_m + estimate) * self.gain_per_s
    }

    /// δ2(0) = −L2 J ω(0), so that d̂2(0) = 0.
    #[inline(always)]
    pub fn initial_state(&self, body_rate: &V3<T>) -> V3<T> {
        -self.inertia_kg_m2.component_mul(body_rate) * self.gain_per_s
    }
}
