//! The paper's controller as a [`Controller`]: Steps 1–6 (Eq. (11)–(36)) with the observers
//! of Eq. (7), (9), computed by [`BacksteppingLaw`] at `f64`.

use super::law::{with_first_cause, LawPoint};
use super::{
    BacksteppingGains, BacksteppingLaw, BarrierKind, ControlError, Controller, Evaluation,
    Measurement, Stage, Telemetry, TrackingErrors, CONTROLLER_STATES,
};
use crate::linearization::{ExtendedInput, Linearization};
use crate::model::HelicopterParams;
use crate::num::{norm_squared, FirstCause, Real, V3};
use crate::reference::ReferenceSample;

/// V1 + … + V6 + ½(|γ2|² + |γ3|² + |γ4|² + γ6²) of Eq. (37): the `barrier` terms of the
/// errors e1..e6 against `bounds` (in the order of [`TrackingErrors::to_array`]) and the
/// filter errors γ2, γ3, γ4, γ6; over [`Real`], so lanes of runs get each run's bits.
#[inline]
pub fn lyapunov_of<T: Real>(
    barrier: BarrierKind,
    errors: &TrackingErrors<T>,
    bounds: &[T; 14],
    filter_errors: &[V3<T>; 3],
    filter_error_yaw: T,
) -> T {
    let sum = barrier.lyapunov_sum(&errors.to_array(), bounds);
    let g = filter_errors;
    let filters = T::splat(0.5)
        * (norm_squared(&g[0])
            + norm_squared(&g[1])
            + norm_squared(&g[2])
            + filter_error_yaw * filter_error_yaw);
    sum + filters
}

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

    /// Steps 1–6 at one point ([`BacksteppingLaw::at`] at `f64`), the first failed check
    /// as the error.
    #[inline(always)]
    fn point(
        &self,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        applied: Option<&ExtendedInput>,
    ) -> Result<(BacksteppingLaw<f64>, LawPoint<f64>), ControlError> {
        let law = BacksteppingLaw::of(self);
        let point =
            with_first_cause(|checks| law.at(measurement, reference, state, applied, checks))?;
        Ok((law, point))
    }

    fn telemetry(&self, p: &LawPoint<f64>) -> Telemetry {
        let c = &p.cascade;
        Telemetry {
            outputs: p.outputs,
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
        Some(lyapunov_of(
            self.barrier,
            &telemetry.errors,
            &self.gains.bounds.to_array(),
            &telemetry.filter_errors,
            telemetry.filter_error_yaw,
        ))
    }

    fn real_law(&self) -> Option<super::RealLaw<'_>> {
        Some(super::RealLaw::Backstepping(self))
    }

    fn name(&self) -> &str {
        match self.barrier {
            BarrierKind::Logarithmic => "blf",
            BarrierKind::Quadratic | BarrierKind::Unit => "backstepping",
        }
    }

    /// The observers, x2c, x3c, x4c and x6c: the whole layout of the built-in laws.
    fn states(&self) -> usize {
        CONTROLLER_STATES
    }

    fn initial_state(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &mut [f64],
    ) -> Result<(), ControlError> {
        let law = BacksteppingLaw::of(self);
        let mut checks = FirstCause::<ControlError>::new();
        let (plant, thrust) = (&measurement.plant, &measurement.thrust);
        let lin = Linearization::flagged(&law.model, plant, thrust, reference, &mut checks);
        law.initial_observers(&lin.outputs, measurement, state);
        let x = &lin.outputs;
        let c = law.cascade(measurement, x, None, state, true, &mut checks);
        BacksteppingLaw::initial_filters(&c, state);
        checks.result(())
    }

    /// A held evaluation (`applied` given) computes no new command: its `command` is the
    /// applied input, as in [`Controller::stage`] (the real controller runs the law at its
    /// samples only).
    fn evaluate(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        applied: Option<&ExtendedInput>,
        derivative: &mut [f64],
    ) -> Result<Evaluation, ControlError> {
        let (law, p) = self.point(measurement, reference, state, applied)?;
        law.state_derivative_into(&p.outputs, &p.cascade, measurement, &p.command, derivative);
        Ok(Evaluation {
            command: p.command,
            telemetry: self.telemetry(&p),
        })
    }

    /// Without telemetry.
    fn stage(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        state: &[f64],
        applied: Option<&ExtendedInput>,
        derivative: &mut [f64],
    ) -> Result<Stage, ControlError> {
        let (law, p) = self.point(measurement, reference, state, applied)?;
        law.state_derivative_into(&p.outputs, &p.cascade, measurement, &p.command, derivative);
        Ok(Stage {
            command: p.command,
            attitude: Some(p.attitude),
        })
    }
}
