//! Input–output feedback linearization of the extended plant, Eq. (5)–(6).
//!
//! The outputs P and ψ of Eq. (4) have relative degree 4 and 2 in the inputs
//! `[T_M2, τ]`. With the coordinates x1..x6 of Eq. (5) (corrected, see
//! `docs/derivation.md`) the plant becomes the chain of integrators of Eq. (6):
//!
//! ```text
//! ẋ1 = x2, ẋ2 = x3 + d1, ẋ3 = x4, ẋ4 = u1 − (T_M/m) R β1 J⁻¹ d2,
//! ẋ5 = x6, ẋ6 = u2 + h3 J⁻¹ d2,
//! ```
//!
//! with `[u1; u2] = F + G [T_M2; τ]`. [`Linearization`] evaluates x1..x6, F and G at one
//! point and inverts the map in closed form.

use crate::math::{Mat3, Vec3};
use crate::model::{
    Attitude, HelicopterParams, ModelError, PlantState, Prepared, ThrustState, SINGULAR_COS,
};
use crate::num::{tr_mul, Checks, FirstCause, Mask, Real, M3, V3};
use crate::reference::ReferenceSample;

/// β1 of Eq. (6): `ω̇ × e3 = β1 ω̇` (β1 = −e3×).
pub const BETA1: Mat3 = Mat3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0);

/// Thrust below which the decoupling matrix G of Eq. (6) is treated as singular, N.
pub const MIN_THRUST_N: f64 = 1e-9;

/// The transformed coordinates x1..x6 of Eq. (5).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinearizedOutputs<T: Real = f64> {
    /// x1 = P − P_d, position error, m.
    pub x1: V3<T>,
    /// x2 = V − Ṗ_d, velocity error, m/s.
    pub x2: V3<T>,
    /// x3 = g e3 − (T_M/m) R e3 − P̈_d, acceleration error of the controllable force, m/s².
    pub x3: V3<T>,
    /// x4 = −(T_M1/m) R e3 − (T_M/m) R ω× e3 − P_d⁽³⁾, its rate, m/s³.
    pub x4: V3<T>,
    /// x5 = ψ − ψ_d, yaw error, rad.
    pub x5: T,
    /// x6 = h3 ω − ψ̇_d, yaw-rate error, rad/s.
    pub x6: T,
}

impl LinearizedOutputs {
    /// x1..x6 of Eq. (5) alone, from the trigonometry of the attitude (cos θ ≠ 0): all a
    /// held sampled-data stage needs (no F, G). The same bits as [`Linearization::new`]'s.
    #[inline]
    pub fn with_attitude(
        params: &HelicopterParams,
        plant: &PlantState,
        thrust: &ThrustState,
        reference: &ReferenceSample,
        attitude: &Attitude,
    ) -> Self {
        Self::of(&Prepared::of(params), plant, thrust, reference, attitude)
    }
}

impl<T: Real> LinearizedOutputs<T> {
    /// Eq. (5) over any [`Real`] ([`LinearizedOutputs::with_attitude`]).
    #[inline(always)]
    pub fn of(
        p: &Prepared<T>,
        plant: &PlantState<T>,
        thrust: &ThrustState<T>,
        reference: &ReferenceSample<T>,
        attitude: &Attitude<T>,
    ) -> Self {
        Self::from_rotation(p, plant, thrust, reference, attitude, &attitude.rotation())
    }

    /// Eq. (5) with R already formed. ω×e3 = [ω_y, −ω_x, 0], so R (ω×e3) = ω_y R₀ − ω_x R₁
    /// (R_i the columns of R): no general 3×3 product.
    #[inline(always)]
    fn from_rotation(
        p: &Prepared<T>,
        plant: &PlantState<T>,
        thrust: &ThrustState<T>,
        reference: &ReferenceSample<T>,
        attitude: &Attitude<T>,
        r: &M3<T>,
    ) -> Self {
        let inv_m = p.inv_mass;
        let sec_theta = T::one() / attitude.c_theta;
        let yaw_row = V3::new(
            T::zero(),
            attitude.s_phi * sec_theta,
            attitude.c_phi * sec_theta,
        );
        let w = plant.body_rate_rad_s;
        let (tm, tm1) = (thrust.thrust_n, thrust.thrust_rate_n_s);
        let (pd, psi) = (&reference.position, &reference.yaw);
        let (r0, r1, r_e3) = (
            r.column(0).into_owned(),
            r.column(1).into_owned(),
            r.column(2).into_owned(),
        );
        let scale = tm * inv_m;
        let r_wx_e3 = r0 * w[1] - r1 * w[0];
        LinearizedOutputs {
            x1: plant.position_m - pd[0],
            x2: plant.velocity_m_s - pd[1],
            x3: V3::new(T::zero(), T::zero(), p.gravity_m_s2) - r_e3 * scale - pd[2],
            x4: -r_e3 * (tm1 * inv_m) - r_wx_e3 * scale - pd[3],
            x5: plant.attitude_rad[2] - psi[0],
            x6: yaw_row.dot(&w) - psi[1],
        }
    }
}

/// The extended inputs of Eq. (4): T_M2 and the body moment τ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExtendedInput<T: Real = f64> {
    /// T_M2 = T̈_M, N/s².
    pub thrust_accel_n_s2: T,
    /// Body moment τ, N·m.
    pub torque_n_m: V3<T>,
}

/// Eq. (5)–(6) evaluated at one state and reference sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearization<T: Real = f64> {
    /// Trigonometry of the attitude.
    pub attitude: Attitude<T>,
    /// R.
    pub rotation: M3<T>,
    /// h3 = [0, sφ secθ, cφ secθ], the third row of H (the paper's α₁(t) of Eq. (5)).
    pub yaw_row: V3<T>,
    /// x1..x6.
    pub outputs: LinearizedOutputs<T>,
    /// F1: u1 at T_M2 = 0, τ = 0, m/s⁴.
    pub drift_u1: V3<T>,
    /// F2: u2 at τ = 0, rad/s².
    pub drift_u2: T,
    /// (T_M/m) R β1 J⁻¹, the gain from τ (and d2) to ẋ4, Eq. (6).
    pub torque_to_x4: M3<T>,
    /// h3 J⁻¹, the gain from τ (and d2) to ẋ6, Eq. (6).
    pub torque_to_x6: V3<T>,
    thrust_n: T,
    mass_kg: T,
    inertia_kg_m2: V3<T>,
}

impl Linearization {
    /// Evaluates Eq. (5) and the affine map of Eq. (6). Fails where cos θ ≈ 0.
    #[inline]
    pub fn new(
        params: &HelicopterParams,
        plant: &PlantState,
        thrust: &ThrustState,
        reference: &ReferenceSample,
    ) -> Result<Self, ModelError> {
        let mut checks = FirstCause::new();
        let lin = Self::flagged(&Prepared::of(params), plant, thrust, reference, &mut checks);
        checks.result(lin)
    }

    /// [`Linearization::new`] with the trigonometry of the attitude already computed (and
    /// checked: cos θ ≠ 0).
    #[inline(always)]
    pub fn with_attitude(
        params: &HelicopterParams,
        plant: &PlantState,
        thrust: &ThrustState,
        reference: &ReferenceSample,
        attitude: Attitude,
    ) -> Self {
        Self::at(&Prepared::of(params), plant, thrust, reference, attitude)
    }

    /// Closed-form inverse of Eq. (6): the [T_M2; τ] that produce (u1, u2).
    ///
    /// With v = m Rᵀ(u1 − F1) = [−T_M w_y, T_M w_x, −T_M2] and w = J⁻¹τ:
    /// T_M2 = −v_z, w_x = v_y/T_M, w_y = −v_x/T_M, w_z = (cθ (u2 − F2) − sφ w_y)/cφ.
    /// Singular where T_M ≤ 0 or cos φ ≈ 0 (cos θ ≈ 0 is refused by [`Linearization::new`]).
    pub fn inverse(&self, u1: &Vec3, u2: f64) -> Result<ExtendedInput, ModelError> {
        let mut checks = FirstCause::new();
        let input = self.inverse_flagged(u1, u2, &mut checks);
        checks.result(input)
    }
}

impl<T: Real> Linearization<T> {
    /// Eq. (5)–(6) over any [`Real`] ([`Linearization::new`]): a singular attitude is flagged.
    #[inline(always)]
    pub fn flagged(
        p: &Prepared<T>,
        plant: &PlantState<T>,
        thrust: &ThrustState<T>,
        reference: &ReferenceSample<T>,
        checks: &mut impl Checks<T, ModelError>,
    ) -> Self {
        let attitude = Attitude::flagged(&plant.attitude_rad, checks);
        Self::at(p, plant, thrust, reference, attitude)
    }

    /// Eq. (5)–(6) over any [`Real`] ([`Linearization::with_attitude`]).
    #[inline(always)]
    pub fn at(
        p: &Prepared<T>,
        plant: &PlantState<T>,
        thrust: &ThrustState<T>,
        reference: &ReferenceSample<T>,
        attitude: Attitude<T>,
    ) -> Self {
        let r = attitude.rotation();
        let outputs = LinearizedOutputs::from_rotation(p, plant, thrust, reference, &attitude, &r);
        let j = p.inertia_kg_m2;
        // One division each, shared by every term below (divisions dominate the cost).
        let inv_m = p.inv_mass;
        let inv_j = p.inv_inertia;
        let sec_theta = T::one() / attitude.c_theta;
        let tan_theta = attitude.s_theta * sec_theta;
        let yaw_row = V3::new(
            T::zero(),
            attitude.s_phi * sec_theta,
            attitude.c_phi * sec_theta,
        );
        let w = plant.body_rate_rad_s;
        let (tm, tm1) = (thrust.thrust_n, thrust.thrust_rate_n_s);
        let pd = &reference.position;
        let psi = &reference.yaw;

        // Closed forms of the products with e3 and β1 (see LinearizedOutputs::from_rotation);
        // R β1 = [−R₁, R₀, 0], so R β1 v = v_y R₀ − v_x R₁.
        let (r0, r1) = (r.column(0).into_owned(), r.column(1).into_owned());
        let scale = tm * inv_m;
        let r_wx_e3 = r0 * w[1] - r1 * w[0];
        let r_wx_wx_e3 = r * V3::new(w[0] * w[2], w[1] * w[2], -(w[0] * w[0] + w[1] * w[1]));

        // Gyroscopic acceleration J⁻¹ ω×Jω.
        let gyro = w.cross(&j.component_mul(&w)).component_mul(&inv_j);
        let torque_to_x4 = M3::from_columns(&[
            r1 * (-scale * inv_j[0]),
            r0 * (scale * inv_j[1]),
            V3::zeros(),
        ]);
        // (T_M/m) R β1 J⁻¹ (J gyro) = (T_M/m) R β1 gyro.
        let drift_u1 = (r0 * gyro[1] - r1 * gyro[0]) * scale
            - r_wx_e3 * (T::splat(2.0) * tm1 * inv_m)
            - r_wx_wx_e3 * scale
            - pd[4];

        // ḣ3 ω with (φ̇, θ̇) = first two rows of H ω (H from Attitude::attitude_matrix).
        let (sf, cf) = (attitude.s_phi, attitude.c_phi);
        let phi_dot = w[0] + (sf * w[1] + cf * w[2]) * tan_theta;
        let theta_dot = cf * w[1] - sf * w[2];
        let dh_q = cf * sec_theta * phi_dot + sf * tan_theta * sec_theta * theta_dot;
        let dh_r = -sf * sec_theta * phi_dot + cf * tan_theta * sec_theta * theta_dot;
        let torque_to_x6 = yaw_row.component_mul(&inv_j);
        let drift_u2 = -yaw_row.dot(&gyro) + dh_q * w[1] + dh_r * w[2] - psi[2];
        Self {
            attitude,
            rotation: r,
            yaw_row,
            outputs,
            drift_u1,
            drift_u2,
            torque_to_x4,
            torque_to_x6,
            thrust_n: tm,
            mass_kg: p.mass_kg,
            inertia_kg_m2: j,
        }
    }

    /// Eq. (6) inverted, over any [`Real`] ([`Linearization::inverse`]): a singular point is
    /// flagged.
    #[inline(always)]
    pub fn inverse_flagged(
        &self,
        u1: &V3<T>,
        u2: T,
        checks: &mut impl Checks<T, ModelError>,
    ) -> ExtendedInput<T> {
        let tm = self.thrust_n;
        checks.flag(tm.is_nan().or(tm.le(T::splat(MIN_THRUST_N))), || {
            ModelError::NonPositiveThrust {
                thrust_n: tm.lane(0),
            }
        });
        let att = &self.attitude;
        checks.flag(att.c_phi.abs().lt(T::splat(SINGULAR_COS)), || {
            ModelError::SingularRoll {
                phi_rad: libm::atan2(att.s_phi.lane(0), att.c_phi.lane(0)),
            }
        });
        let v = tr_mul(&self.rotation, &(u1 - self.drift_u1)) * self.mass_kg;
        let wx = v[1] / tm;
        let wy = -v[0] / tm;
        let wz = (att.c_theta * (u2 - self.drift_u2) - att.s_phi * wy) / att.c_phi;
        let torque = V3::new(wx, wy, wz).component_mul(&self.inertia_kg_m2);
        checks.flag(
            T::any_not_finite(&[v[2], torque[0], torque[1], torque[2]]),
            || ModelError::NotFinite {
                what: "decoupling inverse",
            },
        );
        ExtendedInput {
            thrust_accel_n_s2: -v[2],
            torque_n_m: torque,
        }
    }
}

impl Linearization {
    /// F of Eq. (6), `[F1; F2]`: [u1; u2] when T_M2 = 0 and τ = 0.
    pub fn drift(&self) -> nalgebra::Vector4<f64> {
        nalgebra::Vector4::new(
            self.drift_u1[0],
            self.drift_u1[1],
            self.drift_u1[2],
            self.drift_u2,
        )
    }

    /// G of Eq. (6): [u1; u2] = F + G [T_M2; τ]. Its first column is −R e3 / m (from T_M2),
    /// the others −(T_M/m) R β1 J⁻¹ over h3 J⁻¹ (from τ); [`Self::forward`] applies it.
    pub fn gain(&self) -> nalgebra::Matrix4<f64> {
        let r_e3 = self.rotation.column(2) / self.mass_kg;
        let mut g = nalgebra::Matrix4::zeros();
        for i in 0..3 {
            g[(i, 0)] = -r_e3[i];
            for k in 0..3 {
                g[(i, k + 1)] = -self.torque_to_x4[(i, k)];
            }
            g[(3, i + 1)] = self.torque_to_x6[i];
        }
        g
    }

    /// `[u1; u2] = F + G [T_M2; τ]`, Eq. (6).
    pub fn forward(&self, input: &ExtendedInput) -> (Vec3, f64) {
        let r_e3 = self.rotation.column(2).into_owned();
        let u1 = self.drift_u1
            - r_e3 * (input.thrust_accel_n_s2 / self.mass_kg)
            - self.torque_to_x4 * input.torque_n_m;
        let u2 = self.drift_u2 + self.torque_to_x6.dot(&input.torque_n_m);
        (u1, u2)
    }
}

/// x1..x6 of Eq. (5) alone.
pub fn outputs(
    params: &HelicopterParams,
    plant: &PlantState,
    thrust: &ThrustState,
    reference: &ReferenceSample,
) -> Result<LinearizedOutputs, ModelError> {
    Linearization::new(params, plant, thrust, reference).map(|l| l.outputs)
}
