//! The paper's two disturbance observers, Eq. (7) (forces) and Eq. (9) (moments), with their
//! states δ1, δ2 at [`DELTA1`], [`DELTA2`] of a controller's state: what every built-in
//! controller (the backstepping family and the linear one) shares.

use super::{set_vec, vec_at};
use crate::num::{Real, V3};
use crate::observer::{ForceObserver, MomentObserver};

/// Where every built-in controller keeps δ1 of Eq. (7) in its state: 0..3.
pub(crate) const DELTA1: usize = 0;
/// Where it keeps δ2 of Eq. (9): 3..6.
pub(crate) const DELTA2: usize = 3;
/// How many states the two observers take: the first ones of the controller's state.
pub(crate) const OBSERVER_STATES: usize = DELTA2 + 3;

/// Both observers of one controller.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Observers<T: Real> {
    /// Eq. (7).
    pub(crate) force: ForceObserver<T>,
    /// Eq. (9).
    pub(crate) moment: MomentObserver<T>,
}

impl<T: Real> Observers<T> {
    /// δ1(0), δ2(0) into `state`: d̂1(0) = d̂2(0) = 0.
    #[inline(always)]
    pub(crate) fn initialize(&self, x2: &V3<T>, body_rate: &V3<T>, state: &mut [T]) {
        set_vec(state, DELTA1, &self.force.initial_state(x2));
        set_vec(state, DELTA2, &self.moment.initial_state(body_rate));
    }

    /// d̂1 (m/s²) and d̂2 (N·m) from the states in `state`.
    #[inline(always)]
    pub(crate) fn estimates(&self, x2: &V3<T>, body_rate: &V3<T>, state: &[T]) -> (V3<T>, V3<T>) {
        (
            self.force.estimate(&vec_at(state, DELTA1), x2),
            self.moment.estimate(&vec_at(state, DELTA2), body_rate),
        )
    }

    /// δ̇1, δ̇2 into `ds`, with τ the moment in force.
    #[inline(always)]
    pub(crate) fn derivatives_into(
        &self,
        x3: &V3<T>,
        body_rate: &V3<T>,
        torque_n_m: &V3<T>,
        estimates: (&V3<T>, &V3<T>),
        ds: &mut [T],
    ) {
        set_vec(ds, DELTA1, &self.force.derivative(x3, estimates.0));
        set_vec(
            ds,
            DELTA2,
            &self.moment.derivative(body_rate, torque_n_m, estimates.1),
        );
    }
}
