//! The "NDO + feedback linearization" baseline (`kind = "linear"`): the paper's disturbance
//! observers, Eq. (7) and (9), and its linearization, Eq. (5)–(6), closed by linear feedback
//! on each chain of integrators, with no barriers and no filters (`docs/derivation.md` §10).

use super::observers::Observers;
use super::{ControlError, Controller, ControllerState, Evaluation, Measurement, Telemetry};
use crate::control::BarrierBounds;
use crate::linearization::{ExtendedInput, Linearization};
use crate::math::Vec3;
use crate::model::HelicopterParams;
use crate::observer::{ForceObserver, MomentObserver};
use crate::reference::ReferenceSample;

/// Linear feedback on the linearized outputs with the observers' estimates compensated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearFeedback {
    /// The controller's model of the helicopter.
    pub params: HelicopterParams,
    /// The bounds barrier usage is measured against (the scenario's constraints; this
    /// controller does not act on them).
    pub bounds: BarrierBounds,
    /// Force observer gain l1, 1/s (Eq. (7)).
    pub l1_per_s: f64,
    /// Moment observer gain l2, 1/s (Eq. (9)).
    pub l2_per_s: f64,
    /// k0..k3 of u1 = −(k0 x1 + k1 x2 + k2 (x3 + d̂1) + k3 x4) + M d̂2, per axis.
    pub position_gains: [f64; 4],
    /// c0, c1 of u2 = −(c0 x5 + c1 x6) − n·d̂2.
    pub yaw_gains: [f64; 2],
}

/// The coefficients c0..c(N−1) of Π(s + p_i) = s^N + c(N−1) s^(N−1) + … + c0: the gains that
/// place the poles of a chain of N integrators at −p_i.
pub fn gains_of_poles<const N: usize>(poles_per_s: &[f64; N]) -> [f64; N] {
    // The monic product so far, lowest degree first, its leading 1 implicit: each pole
    // multiplies it by (s + p), new c_j = c_(j−1) + p c_j.
    let mut c = [0.0; N];
    for (degree, &p) in poles_per_s.iter().enumerate() {
        for j in (0..=degree).rev() {
            let here = if j == degree { 1.0 } else { c[j] };
            let below = if j == 0 { 0.0 } else { c[j - 1] };
            c[j] = below + p * here;
        }
    }
    c
}

impl LinearFeedback {
    /// With the position chain's four poles at −p_i and the yaw chain's two at −q_i, 1/s.
    pub fn with_poles(
        params: HelicopterParams,
        bounds: BarrierBounds,
        observer_gains_per_s: [f64; 2],
        position_poles_per_s: [f64; 4],
        yaw_poles_per_s: [f64; 2],
    ) -> Self {
        Self {
            params,
            bounds,
            l1_per_s: observer_gains_per_s[0],
            l2_per_s: observer_gains_per_s[1],
            position_gains: gains_of_poles(&position_poles_per_s),
            yaw_gains: gains_of_poles(&yaw_poles_per_s),
        }
    }

    fn observers(&self) -> Observers<f64> {
        Observers {
            force: ForceObserver {
                gain_per_s: self.l1_per_s,
            },
            moment: MomentObserver {
                gain_per_s: self.l2_per_s,
                inertia_kg_m2: Vec3::from(self.params.inertia_kg_m2),
            },
        }
    }
}

impl Controller for LinearFeedback {
    fn name(&self) -> &str {
        "linear"
    }

    /// δ1(0), δ2(0) with d̂1(0) = d̂2(0) = 0, as the BLF's observers start.
    fn initial_state(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
    ) -> Result<ControllerState, ControlError> {
        let (plant, thrust) = (&measurement.plant, &measurement.thrust);
        let lin = Linearization::new(&self.params, plant, thrust, reference)?;
        let mut state = ControllerState::zeros();
        self.observers().initialize(
            &lin.outputs.x2,
            &plant.body_rate_rad_s,
            state.as_mut_slice(),
        );
        Ok(state)
    }

    /// u1, u2 of `docs/derivation.md` §10 through the decoupling inverse; a held
    /// evaluation (`applied` given) keeps the applied input, and the observers integrate
    /// with the input in force.
    fn evaluate(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &ControllerState,
        applied: Option<&ExtendedInput>,
    ) -> Result<Evaluation, ControlError> {
        let (plant, thrust) = (&measurement.plant, &measurement.thrust);
        let lin = Linearization::new(&self.params, plant, thrust, reference)?;
        let x = &lin.outputs;
        let observers = self.observers();
        let (d1_hat, d2_hat) = observers.estimates(&x.x2, &plant.body_rate_rad_s, state.as_slice());
        let command = match applied {
            Some(a) => *a,
            None => {
                let k = &self.position_gains;
                let u1 = -(x.x1 * k[0] + x.x2 * k[1] + (x.x3 + d1_hat) * k[2] + x.x4 * k[3])
                    + lin.torque_to_x4 * d2_hat;
                let c = &self.yaw_gains;
                let u2 = -(c[0] * x.x5 + c[1] * x.x6) - lin.torque_to_x6.dot(&d2_hat);
                lin.inverse(&u1, u2)?
            }
        };
        let mut state_derivative = ControllerState::zeros();
        observers.derivatives_into(
            &x.x3,
            &plant.body_rate_rad_s,
            &command.torque_n_m,
            (&d1_hat, &d2_hat),
            state_derivative.as_mut_slice(),
        );
        let mut telemetry = Telemetry::of_outputs(*x, &self.bounds);
        telemetry.force_estimate_m_s2 = d1_hat;
        telemetry.moment_estimate_n_m = d2_hat;
        Ok(Evaluation {
            command,
            state_derivative,
            telemetry,
        })
    }
}
