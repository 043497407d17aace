//! The "NDO + feedback linearization" baseline (`kind = "linear"`): the paper's disturbance
//! observers, Eq. (7) and (9), and its linearization, Eq. (5)–(6), closed by linear feedback
//! on each chain of integrators, with no barriers and no filters (`docs/derivation.md` §10).

use super::law::{linearized, with_first_cause, Cascade, LawChecks, LawPoint};
use super::observers::{Observers, OBSERVER_STATES};
use super::{ControlError, Controller, Evaluation, Measurement, Telemetry};
use super::{RealLaw, TrackingErrors};
use crate::control::BarrierBounds;
use crate::linearization::{ExtendedInput, Linearization};
use crate::model::{HelicopterParams, Prepared};
use crate::num::{Real, V3};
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
}

/// One [`LinearFeedback`] per lane, as its law computes with it: written once over [`Real`]
/// (the controller computes it at `f64`, the Monte Carlo lanes at `Lanes<N>`, the same
/// operations in the same order). Its state is the observers' δ1, δ2; the rest stays zero.
#[derive(Debug, Clone, Copy)]
pub struct LinearLaw<T: Real> {
    /// The controller's model of the plant.
    pub model: Prepared<T>,
    observers: Observers<T>,
    position_gains: [T; 4],
    yaw_gains: [T; 2],
}

impl<T: Real> LinearLaw<T> {
    /// Lane i from `controllers(i)`.
    #[inline(always)]
    pub fn gather<'a>(controllers: impl Fn(usize) -> &'a LinearFeedback) -> Self {
        let c = &controllers;
        let g = |f: &dyn Fn(&LinearFeedback) -> f64| T::from_fn(|i| f(c(i)));
        let model = Prepared::gather(|i| &c(i).params);
        Self {
            observers: Observers {
                force: ForceObserver {
                    gain_per_s: g(&|x| x.l1_per_s),
                },
                moment: MomentObserver {
                    gain_per_s: g(&|x| x.l2_per_s),
                    inertia_kg_m2: model.inertia_kg_m2,
                },
            },
            model,
            position_gains: core::array::from_fn(|j| g(&|x| x.position_gains[j])),
            yaw_gains: core::array::from_fn(|j| g(&|x| x.yaw_gains[j])),
        }
    }

    /// x1..x6, the attitude, the estimates and the command in force (`docs/derivation.md`
    /// §10): u1 = −(k0 x1 + k1 x2 + k2 (x3 + d̂1) + k3 x4) + M d̂2, u2 = −(c0 x5 + c1 x6) − n·d̂2
    /// through the inverse of Eq. (6); with `applied` (a held stage) x1..x6 suffice and the
    /// command is `applied`. Its [`Cascade`] holds the errors e_j = x_j (no virtual controls,
    /// no filters) and the estimates.
    #[inline(always)]
    pub fn at(
        &self,
        measurement: &Measurement<T>,
        reference: &ReferenceSample<T>,
        state: &[T],
        applied: Option<&ExtendedInput<T>>,
        checks: &mut impl LawChecks<T>,
    ) -> LawPoint<T> {
        let (attitude, lin, x) = linearized(
            &self.model,
            measurement,
            reference,
            applied.is_none(),
            checks,
        );
        let (d1_hat, d2_hat) =
            self.observers
                .estimates(&x.x2, &measurement.plant.body_rate_rad_s, state);
        let (mut u1, mut u2) = (V3::zeros(), T::zero());
        let command = match &lin {
            Some(lin) => {
                let k = &self.position_gains;
                u1 = -(x.x1 * k[0] + x.x2 * k[1] + (x.x3 + d1_hat) * k[2] + x.x4 * k[3])
                    + lin.torque_to_x4 * d2_hat;
                let c = &self.yaw_gains;
                u2 = -(c[0] * x.x5 + c[1] * x.x6) - lin.torque_to_x6.dot(&d2_hat);
                lin.inverse_flagged(&u1, u2, checks)
            }
            None => applied.copied().unwrap_or_default(),
        };
        let zero = V3::zeros();
        LawPoint {
            outputs: x,
            attitude,
            cascade: Cascade {
                u1,
                u2,
                errors: TrackingErrors {
                    e1: x.x1,
                    e2: x.x2,
                    e3: x.x3,
                    e4: x.x4,
                    e5: x.x5,
                    e6: x.x6,
                },
                gamma: [zero; 3],
                gamma6: T::zero(),
                filter_rates: [zero; 3],
                filter_rate_yaw: T::zero(),
                d1_hat,
                d2_hat,
                alpha: ([zero; 3], T::zero()),
            },
            command,
        }
    }

    /// δ̇1, δ̇2 of Eq. (7), (9) with the `applied` input into `ds`, zero for the rest of it
    /// (a built-in law's layout of [`super::CONTROLLER_STATES`] values, or the controller's
    /// own six).
    #[inline(always)]
    pub fn state_derivative_into(
        &self,
        point: &LawPoint<T>,
        measurement: &Measurement<T>,
        applied: &ExtendedInput<T>,
        ds: &mut [T],
    ) {
        let c = &point.cascade;
        self.observers.derivatives_into(
            &point.outputs.x3,
            &measurement.plant.body_rate_rad_s,
            &applied.torque_n_m,
            (&c.d1_hat, &c.d2_hat),
            ds,
        );
        for d in &mut ds[OBSERVER_STATES..] {
            *d = T::zero();
        }
    }
}

impl Controller for LinearFeedback {
    fn name(&self) -> &str {
        "linear"
    }

    /// The observers' δ1, δ2.
    fn states(&self) -> usize {
        OBSERVER_STATES
    }

    /// δ1(0), δ2(0) with d̂1(0) = d̂2(0) = 0, as the BLF's observers start.
    fn initial_state(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &mut [f64],
    ) -> Result<(), ControlError> {
        let (plant, thrust) = (&measurement.plant, &measurement.thrust);
        let lin = Linearization::new(&self.params, plant, thrust, reference)?;
        LinearLaw::<f64>::gather(|_| self).observers.initialize(
            &lin.outputs.x2,
            &plant.body_rate_rad_s,
            state,
        );
        Ok(())
    }

    /// [`LinearLaw::at`] at `f64`; a held evaluation (`applied` given) keeps the applied
    /// input, and the observers integrate with the input in force.
    fn evaluate(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        applied: Option<&ExtendedInput>,
        derivative: &mut [f64],
    ) -> Result<Evaluation, ControlError> {
        let law = LinearLaw::<f64>::gather(|_| self);
        let point =
            with_first_cause(|checks| law.at(measurement, reference, state, applied, checks))?;
        let command = point.command;
        law.state_derivative_into(&point, measurement, &command, derivative);
        let mut telemetry = Telemetry::of_outputs(point.outputs, &self.bounds);
        telemetry.force_estimate_m_s2 = point.cascade.d1_hat;
        telemetry.moment_estimate_n_m = point.cascade.d2_hat;
        Ok(Evaluation { command, telemetry })
    }

    fn real_law(&self) -> Option<RealLaw<'_>> {
        Some(RealLaw::Linear(self))
    }
}
