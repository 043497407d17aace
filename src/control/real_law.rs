//! The controllers whose law is written once over [`Real`]: the backstepping family
//! ([`BacksteppingLaw`]) and the linear baseline ([`LinearLaw`]). A simulation may compute
//! them on SIMD lanes, several runs at once, with the same bits as each run alone.

use super::law::{BacksteppingLaw, LawChecks, LawPoint};
use super::linear::{LinearFeedback, LinearLaw};
use super::{
    lyapunov_of, Backstepping, BarrierBounds, BarrierKind, Eq28Form, Measurement, TrackingErrors,
};
use crate::linearization::ExtendedInput;
use crate::num::{Real, V3};
use crate::reference::ReferenceSample;

/// A controller whose law is written over [`Real`] ([`super::Controller::real_law`]).
#[derive(Debug, Clone, Copy)]
pub enum RealLaw<'a> {
    /// The paper's BLF controller or its quadratic baseline.
    Backstepping(&'a Backstepping),
    /// NDO + feedback linearization with linear feedback.
    Linear(&'a LinearFeedback),
}

/// What a batch of lanes holds once for all its runs: which law, and its configuration
/// branches (the barrier kind, the form of Eq. (28)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LawConfiguration {
    /// [`RealLaw::Backstepping`] with these terms.
    Backstepping(BarrierKind, Eq28Form),
    /// [`RealLaw::Linear`].
    Linear,
}

impl<'a> RealLaw<'a> {
    /// The bounds its barrier usage is measured against.
    pub fn bounds(&self) -> &'a BarrierBounds {
        match self {
            RealLaw::Backstepping(b) => &b.gains.bounds,
            RealLaw::Linear(l) => &l.bounds,
        }
    }

    /// Its configuration branches.
    pub fn configuration(&self) -> LawConfiguration {
        match self {
            RealLaw::Backstepping(b) => LawConfiguration::Backstepping(b.barrier, b.eq28),
            RealLaw::Linear(_) => LawConfiguration::Linear,
        }
    }

    /// The backstepping controller, if it is one.
    pub fn backstepping(&self) -> Option<&'a Backstepping> {
        match self {
            RealLaw::Backstepping(b) => Some(b),
            RealLaw::Linear(_) => None,
        }
    }
}

/// One law per lane (every lane of one [`LawConfiguration`]).
#[derive(Debug, Clone, Copy)]
pub enum Law<T: Real> {
    /// Steps 1–6.
    Backstepping(BacksteppingLaw<T>),
    /// The linear baseline.
    Linear(LinearLaw<T>),
}

impl<T: Real> Law<T> {
    /// Lane i from `laws(i)`. The batch is homogeneous (`sim::lanes::batchable`): a lane of
    /// another law than the first lane's takes the first lane's controller.
    #[inline(always)]
    pub fn gather<'a>(laws: impl Fn(usize) -> RealLaw<'a>) -> Self {
        debug_assert!((0..T::LANES).all(|i| laws(i).configuration() == laws(0).configuration()));
        match laws(0) {
            RealLaw::Backstepping(first) => Law::Backstepping(BacksteppingLaw::gather(|i| {
                laws(i).backstepping().unwrap_or(first)
            })),
            RealLaw::Linear(first) => Law::Linear(LinearLaw::gather(|i| match laws(i) {
                RealLaw::Linear(l) => l,
                RealLaw::Backstepping(_) => first,
            })),
        }
    }

    /// The law's point: x1..x6, the attitude, its errors and estimates, the command in force.
    #[inline(always)]
    pub fn at(
        &self,
        measurement: &Measurement<T>,
        reference: &ReferenceSample<T>,
        state: &[T],
        applied: Option<&ExtendedInput<T>>,
        checks: &mut impl LawChecks<T>,
    ) -> LawPoint<T> {
        match self {
            Law::Backstepping(law) => law.at(measurement, reference, state, applied, checks),
            Law::Linear(law) => law.at(measurement, reference, state, applied, checks),
        }
    }

    /// V1 + … + V6 + ½(|γ2|² + |γ3|² + |γ4|² + γ6²) of Eq. (37) (the backstepping family's
    /// `Controller::lyapunov`) at the `errors` against `bounds` and the filter errors
    /// `gamma` (γ2, γ3, γ4; γ6); the linear baseline has none.
    #[inline(always)]
    pub fn lyapunov(
        &self,
        errors: &TrackingErrors<T>,
        bounds: &[T; 14],
        gamma: &([V3<T>; 3], T),
    ) -> Option<T> {
        match self {
            Law::Backstepping(law) => {
                Some(lyapunov_of(law.barrier, errors, bounds, &gamma.0, gamma.1))
            }
            Law::Linear(_) => None,
        }
    }

    /// The controller's state derivative at `point` with the `applied` input, into `ds`.
    #[inline(always)]
    pub fn state_derivative_into(
        &self,
        point: &LawPoint<T>,
        measurement: &Measurement<T>,
        applied: &ExtendedInput<T>,
        ds: &mut [T],
    ) {
        match self {
            Law::Backstepping(law) => {
                law.state_derivative_into(&point.outputs, &point.cascade, measurement, applied, ds)
            }
            Law::Linear(law) => law.state_derivative_into(point, measurement, applied, ds),
        }
    }
}
