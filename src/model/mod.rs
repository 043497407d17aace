//! The helicopter plant of the paper: Eq. (1)–(4) and Table 1.
//!
//! * [`HelicopterParams`] — physical parameters, defaults from Table 1;
//! * [`PlantState`], [`ThrustState`] — the 12 rigid-body states and the dynamic extension of
//!   Eq. (4) (`T_M`, `T_M1`);
//! * [`Attitude`] — trigonometry of (φ, θ, ψ), the rotation `R` and attitude matrix `H`;
//! * [`rotor`] — forces, Eq. (2), and moments, Eq. (3), of the rotors and their inverse;
//! * [`dynamics`] — the right-hand side of Eq. (1)/(4).
//!
//! Frame convention (as in the paper): `e3 = [0, 0, 1]` points down, so gravity is `+g e3`
//! and main-rotor thrust `-T_M R e3`. Angles are ZYX Euler angles, `R = Rz(ψ) Ry(θ) Rx(φ)`,
//! ω are body rates, and `Ṙ = R ω×`.

pub mod dynamics;
mod kinematics;
mod params;
mod prepared;
pub mod rotor;
mod state;

use crate::math::Short;
pub use dynamics::ThrustServo;
pub use kinematics::{Attitude, SINGULAR_COS};
pub use params::{ForceModel, HelicopterParams};
pub use prepared::Prepared;
pub use state::{PlantState, RotorInputs, ThrustState};

/// Why a model quantity could not be computed: the point is singular for the map asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModelError {
    /// |cos θ| is (nearly) zero: Euler-angle kinematics `H` and `sec θ` are singular.
    SingularPitch {
        /// Pitch angle, rad.
        theta_rad: f64,
    },
    /// |cos φ| is (nearly) zero: yaw cannot be commanded through the decoupling matrix.
    SingularRoll {
        /// Roll angle, rad.
        phi_rad: f64,
    },
    /// Main-rotor thrust is not positive: the decoupling matrix of Eq. (6) is singular.
    NonPositiveThrust {
        /// Main-rotor thrust, N.
        thrust_n: f64,
    },
    /// A denominator of the flapping-angle inverse of Eq. (3) vanishes.
    FlappingDenominator {
        /// Which one: `"z_m T_M + c_ma"`, `"z_m T_M + c_mb"` or `"x_t"`.
        term: &'static str,
        /// Its value.
        value: f64,
    },
    /// A state or input is NaN or infinite.
    NotFinite {
        /// What was not finite.
        what: &'static str,
    },
}

impl core::fmt::Display for ModelError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ModelError::SingularPitch { theta_rad } => write!(
                f,
                "singular attitude: pitch θ = {:.6} rad ({:.3}°) is at ±90° (cos θ ≈ 0) or has stepped past it",
                Short(*theta_rad),
                Short(theta_rad.to_degrees())
            ),
            ModelError::SingularRoll { phi_rad } => write!(
                f,
                "singular attitude: |cos φ| ≈ 0 at φ = {:.6} rad ({:.3}°)",
                Short(*phi_rad),
                Short(phi_rad.to_degrees())
            ),
            ModelError::NonPositiveThrust { thrust_n } => {
                write!(f, "main-rotor thrust T_M = {} N is not positive", Short(*thrust_n))
            }
            ModelError::FlappingDenominator { term, value } => {
                write!(
                    f,
                    "flapping inverse of Eq. (3) is singular: {term} = {}",
                    Short(*value)
                )
            }
            ModelError::NotFinite { what } => write!(f, "{what} is NaN or infinite"),
        }
    }
}
