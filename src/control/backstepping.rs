//! The paper's controller, Steps 1–6 (Eq. (11)–(36)), with the observers of Eq. (7), (9).
//!
//! State layout (16): δ1 [0..3], δ2 [3..6], x2c [6..9], x3c [9..12], x4c [12..15], x6c [15].

use super::{
    BacksteppingGains, BarrierKind, ControlError, Controller, ControllerState, Evaluation,
    Measurement, Stage, Telemetry, TrackingErrors,
};
use crate::linearization::{ExtendedInput, Linearization, LinearizedOutputs};
use crate::math::{Mat3, Vec3};
use crate::model::{Attitude, HelicopterParams};
use crate::observer::{ForceObserver, MomentObserver};
use crate::reference::ReferenceSample;

/// Which form of the control law u1, Eq. (28), is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(rename_all = "kebab-case"))]
pub enum Eq28Form {
    /// With the β1 of Eq. (6) restored in the damping and d̂2 terms (derived; default).
    #[default]
    Corrected,
    /// Exactly as printed: R J⁻¹ in place of R β1 J⁻¹ (a typo, kept to show its effect).
    AsPrinted,
}

/// The backstepping + dynamic-surface controller with disturbance observers.
///
/// With [`BarrierKind::Logarithmic`] it is the paper's proposed controller; with
/// [`BarrierKind::Quadratic`] the comparison baseline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backstepping {
    /// The controller's model of the plant.
    pub params: HelicopterParams,
    /// Gains and bounds.
    pub gains: BacksteppingGains,
    /// BLF or quadratic Lyapunov terms.
    pub barrier: BarrierKind,
    /// Eq. (28) corrected or as printed.
    pub eq28: Eq28Form,
}

const DELTA1: usize = 0;
const DELTA2: usize = 3;
const X2C: usize = 6;
const X3C: usize = 9;
const X4C: usize = 12;
const X6C: usize = 15;

fn vec_at(s: &ControllerState, i: usize) -> Vec3 {
    Vec3::new(s[i], s[i + 1], s[i + 2])
}

fn set_vec(s: &mut ControllerState, i: usize, v: &Vec3) {
    s[i] = v[0];
    s[i + 1] = v[1];
    s[i + 2] = v[2];
}

/// Everything one pass of Steps 1–6 produces.
struct Cascade {
    u1: Vec3,
    u2: f64,
    errors: TrackingErrors,
    gamma: [Vec3; 3],
    gamma6: f64,
    /// ẋ2c, ẋ3c, ẋ4c = −γ/λ and ẋ6c, Eq. (14), (19), (24), (32): each divided once.
    filter_rates: [Vec3; 3],
    filter_rate_yaw: f64,
    d1_hat: Vec3,
    d2_hat: Vec3,
}

impl Backstepping {
    /// The paper's proposed controller (BLF, Eq. (28) corrected).
    pub fn proposed(params: HelicopterParams, gains: BacksteppingGains) -> Self {
        Self {
            params,
            gains,
            barrier: BarrierKind::Logarithmic,
            eq28: Eq28Form::Corrected,
        }
    }

    /// The baseline: the same law with quadratic terms V_j = ½ Σ e²/kb².
    pub fn baseline(params: HelicopterParams, gains: BacksteppingGains) -> Self {
        Self {
            barrier: BarrierKind::Quadratic,
            ..Self::proposed(params, gains)
        }
    }

    fn force_observer(&self) -> ForceObserver {
        ForceObserver {
            gain_per_s: self.gains.l1_per_s,
        }
    }

    fn moment_observer(&self) -> MomentObserver {
        MomentObserver {
            gain_per_s: self.gains.l2_per_s,
            inertia_kg_m2: Vec3::from(self.params.inertia_kg_m2),
        }
    }

    /// Eq. (5)–(6) at the measured state with the controller's model.
    #[inline(always)]
    fn linearize(
        &self,
        measurement: &Measurement,
        reference: &ReferenceSample,
    ) -> Result<Linearization, ControlError> {
        Ok(Linearization::new(
            &self.params,
            &measurement.plant,
            &measurement.thrust,
            reference,
        )?)
    }

    /// Diagonal weights C_j (and A_j = C_j⁻¹) of one vector error.
    fn weights(
        &self,
        e: &Vec3,
        kb: &[f64; 3],
        name: &'static str,
    ) -> Result<(Vec3, Vec3), ControlError> {
        let mut c = Vec3::zeros();
        let mut a = Vec3::zeros();
        for i in 0..3 {
            (c[i], a[i]) = self.barrier.weight_and_inverse(e[i], kb[i], name, i)?;
        }
        Ok((c, a))
    }

    /// Steps 1–6 on the outputs x1..x6. With `init`, each filter state is first set to its
    /// virtual control (x_c(0) = α(0), Eq. (14), (19), (24), (32)). The control law u1, u2
    /// needs the whole linearization `law`; without it they are left at zero (a held stage
    /// needs only the filters and observers; every barrier is still checked).
    #[inline(always)]
    fn cascade(
        &self,
        measurement: &Measurement,
        x: &LinearizedOutputs,
        law: Option<&Linearization>,
        state: &mut ControllerState,
        init: bool,
    ) -> Result<Cascade, ControlError> {
        let g = &self.gains;
        let kb = &g.bounds;
        let (k, eps, lam) = (&g.k, &g.epsilon, &g.lambda_s);
        let plant = &measurement.plant;

        let d1_hat = self
            .force_observer()
            .estimate(&vec_at(state, DELTA1), &x.x2);
        let d2_hat = self
            .moment_observer()
            .estimate(&vec_at(state, DELTA2), &plant.body_rate_rad_s);

        // Step 1, Eq. (13).
        let e1 = x.x1;
        let (c1, a1) = self.weights(&e1, &kb.kb1_m, "e1")?;
        let alpha1 = -a1.component_mul(&e1) * k[0] - c1.component_mul(&e1) * (eps[0] / 2.0);
        if init {
            set_vec(state, X2C, &alpha1);
        }
        let x2c = vec_at(state, X2C);
        let gamma2 = x2c - alpha1;
        let x2c_rate = -gamma2 / lam[0];

        // Step 2, Eq. (18).
        let e2 = x.x2 - x2c;
        let (c2, a2) = self.weights(&e2, &kb.kb2_m_s, "e2")?;
        let alpha2 = -a2.component_mul(&e2) * k[1]
            - a2.component_mul(&c1.component_mul(&e1))
            - c2.component_mul(&e2) * ((eps[1] + eps[2]) / 2.0)
            - d1_hat
            + x2c_rate;
        if init {
            set_vec(state, X3C, &alpha2);
        }
        let x3c = vec_at(state, X3C);
        let gamma3 = x3c - alpha2;
        let x3c_rate = -gamma3 / lam[1];

        // Step 3, Eq. (23).
        let e3 = x.x3 - x3c;
        let (c3, a3) = self.weights(&e3, &kb.kb3_m_s2, "e3")?;
        let alpha3 = -a3.component_mul(&e3) * k[2]
            - a3.component_mul(&c2.component_mul(&e2))
            - c3.component_mul(&e3) * (eps[3] / 2.0)
            + x3c_rate;
        if init {
            set_vec(state, X4C, &alpha3);
        }
        let x4c = vec_at(state, X4C);
        let gamma4 = x4c - alpha3;
        let x4c_rate = -gamma4 / lam[2];

        // Step 4, Eq. (28): M = (T_M/m) R β1 J⁻¹ (corrected) or (T_M/m) R J⁻¹ (as printed).
        let e4 = x.x4 - x4c;
        let (c4, a4) = self.weights(&e4, &kb.kb4_m_s3, "e4")?;
        let u1 = if let Some(lin) = law {
            let gain_d2 = match self.eq28 {
                Eq28Form::Corrected => lin.torque_to_x4,
                Eq28Form::AsPrinted => {
                    lin.rotation
                        * Mat3::from_diagonal(
                            &Vec3::from(self.params.inertia_kg_m2).map(|v| 1.0 / v),
                        )
                        * (measurement.thrust.thrust_n / self.params.mass_kg)
                }
            };
            -a4.component_mul(&e4) * k[3]
                - a4.component_mul(&c3.component_mul(&e3))
                - gain_d2 * (gain_d2.transpose() * c4.component_mul(&e4)) * (eps[4] / 2.0)
                + gain_d2 * d2_hat
                + x4c_rate
        } else {
            Vec3::zeros()
        };

        // Step 5, Eq. (31).
        let e5 = x.x5;
        let (c5, a5) = self.barrier.weight_and_inverse(e5, kb.kb5_rad, "e5", 0)?;
        let alpha5 = -k[4] * e5 * a5 - eps[5] * c5 * e5;
        if init {
            state[X6C] = alpha5;
        }
        let gamma6 = state[X6C] - alpha5;
        let x6c_rate = -gamma6 / lam[3];

        // Step 6, Eq. (36), with n = h3 J⁻¹.
        let e6 = x.x6 - state[X6C];
        let (c6, a6) = self.barrier.weight_and_inverse(e6, kb.kb6_rad_s, "e6", 0)?;
        let u2 = if let Some(lin) = law {
            let n = lin.torque_to_x6;
            -k[5] * e6 * a6 - c5 * a6 * e5 - eps[6] / 2.0 * c6 * n.dot(&n) * e6 - n.dot(&d2_hat)
                + x6c_rate
        } else {
            0.0
        };

        Ok(Cascade {
            u1,
            u2,
            errors: TrackingErrors {
                e1,
                e2,
                e3,
                e4,
                e5,
                e6,
            },
            gamma: [gamma2, gamma3, gamma4],
            gamma6,
            filter_rates: [x2c_rate, x3c_rate, x4c_rate],
            filter_rate_yaw: x6c_rate,
            d1_hat,
            d2_hat,
        })
    }

    /// Observer dynamics Eq. (7), (9) with the `applied` input, and the filters
    /// λ ẋc + xc = α  ⇒  ẋc = −γ/λ, Eq. (14), (19), (24), (32).
    fn state_derivative(
        &self,
        x: &LinearizedOutputs,
        c: &Cascade,
        measurement: &Measurement,
        applied: &ExtendedInput,
    ) -> ControllerState {
        let mut ds = ControllerState::zeros();
        set_vec(
            &mut ds,
            DELTA1,
            &self.force_observer().derivative(&x.x3, &c.d1_hat),
        );
        set_vec(
            &mut ds,
            DELTA2,
            &self.moment_observer().derivative(
                &measurement.plant.body_rate_rad_s,
                &applied.torque_n_m,
                &c.d2_hat,
            ),
        );
        set_vec(&mut ds, X2C, &c.filter_rates[0]);
        set_vec(&mut ds, X3C, &c.filter_rates[1]);
        set_vec(&mut ds, X4C, &c.filter_rates[2]);
        ds[X6C] = c.filter_rate_yaw;
        ds
    }

    /// x1..x6, the attitude, Steps 1–6 and the command in force: with `applied` (a held
    /// stage) x1..x6 suffice (no F, G, no law, no inverse) and the command is `applied`.
    fn cascade_at(
        &self,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &ControllerState,
        applied: Option<&ExtendedInput>,
    ) -> Result<(LinearizedOutputs, Attitude, Cascade, ExtendedInput), ControlError> {
        let mut s = *state;
        match applied {
            Some(a) => {
                let attitude = Attitude::checked(&measurement.plant.attitude_rad)?;
                let x = LinearizedOutputs::with_attitude(
                    &self.params,
                    &measurement.plant,
                    &measurement.thrust,
                    reference,
                    &attitude,
                );
                let c = self.cascade(measurement, &x, None, &mut s, false)?;
                Ok((x, attitude, c, *a))
            }
            None => {
                let lin = self.linearize(measurement, reference)?;
                let c = self.cascade(measurement, &lin.outputs, Some(&lin), &mut s, false)?;
                let command = lin.inverse(&c.u1, c.u2)?;
                Ok((lin.outputs, lin.attitude, c, command))
            }
        }
    }

    fn telemetry(&self, x: &LinearizedOutputs, c: &Cascade) -> Telemetry {
        Telemetry {
            outputs: *x,
            errors: c.errors,
            usage: c.errors.usage(&self.gains.bounds),
            filter_errors: c.gamma,
            filter_error_yaw: c.gamma6,
            force_estimate_m_s2: c.d1_hat,
            moment_estimate_n_m: c.d2_hat,
        }
    }
}

impl Controller for Backstepping {
    /// V1 + … + V6 + ½(|γ2|² + |γ3|² + |γ4|² + γ6²) of Eq. (37).
    fn lyapunov(&self, telemetry: &Telemetry) -> Option<f64> {
        let bounds = self.gains.bounds.to_array();
        let errors = telemetry.errors.to_array();
        let barrier = self.barrier.lyapunov_sum(&errors, &bounds);
        let g = &telemetry.filter_errors;
        let filters = 0.5
            * (g[0].norm_squared()
                + g[1].norm_squared()
                + g[2].norm_squared()
                + telemetry.filter_error_yaw * telemetry.filter_error_yaw);
        Some(barrier + filters)
    }

    fn as_backstepping(&self) -> Option<&Backstepping> {
        Some(self)
    }

    fn name(&self) -> &str {
        match self.barrier {
            BarrierKind::Logarithmic => "blf",
            BarrierKind::Quadratic | BarrierKind::Unit => "backstepping",
        }
    }

    fn initial_state(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
    ) -> Result<ControllerState, ControlError> {
        let mut state = ControllerState::zeros();
        let lin = self.linearize(measurement, reference)?;
        let delta1 = self.force_observer().initial_state(&lin.outputs.x2);
        let delta2 = self
            .moment_observer()
            .initial_state(&measurement.plant.body_rate_rad_s);
        set_vec(&mut state, DELTA1, &delta1);
        set_vec(&mut state, DELTA2, &delta2);
        self.cascade(measurement, &lin.outputs, None, &mut state, true)?;
        Ok(state)
    }

    /// A held evaluation (`applied` given) computes no new command: its `command` is the
    /// applied input, as in [`Controller::stage`] (the real controller runs the law at its
    /// samples only).
    fn evaluate(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &ControllerState,
        applied: Option<&ExtendedInput>,
    ) -> Result<Evaluation, ControlError> {
        let (outputs, _, c, command) = self.cascade_at(measurement, reference, state, applied)?;
        Ok(Evaluation {
            command,
            state_derivative: self.state_derivative(&outputs, &c, measurement, &command),
            telemetry: self.telemetry(&outputs, &c),
        })
    }

    /// Without telemetry.
    fn stage(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &ControllerState,
        applied: Option<&ExtendedInput>,
    ) -> Result<Stage, ControlError> {
        let (outputs, attitude, c, command) =
            self.cascade_at(measurement, reference, state, applied)?;
        Ok(Stage {
            command,
            state_derivative: self.state_derivative(&outputs, &c, measurement, &command),
            attitude: Some(attitude),
        })
    }
}
