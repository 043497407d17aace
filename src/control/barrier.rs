//! The weight C = 1/(kb² − e²) of a Barrier Lyapunov function and its quadratic stand-ins.

use super::ControlError;
use crate::num::{Checks, FirstCause, Mask, Real};

/// Which Lyapunov term each constrained error gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(rename_all = "kebab-case"))]
pub enum BarrierKind {
    /// V = ½ ln(kb²/(kb² − e²)), C = 1/(kb² − e²): the paper's BLF, Eq. (11) etc.
    #[default]
    Logarithmic,
    /// V = ½ e²/kb², C = 1/kb²: plain backstepping that equals the BLF law for small errors.
    Quadratic,
    /// V = ½ e², C = A = I: textbook backstepping.
    Unit,
}

impl BarrierKind {
    /// The weight C(e) of the Lyapunov derivative (e.g. C1 of Eq. (12)); for the BLF an error
    /// at or beyond its bound is [`ControlError::BarrierReached`].
    #[inline]
    pub fn weight(
        self,
        error: f64,
        bound: f64,
        name: &'static str,
        axis: usize,
    ) -> Result<f64, ControlError> {
        self.weight_and_inverse(error, bound, name, axis)
            .map(|(weight, _)| weight)
    }

    /// The weight C(e) and its inverse A(e) = 1/C(e) (kb² − e² for the BLF), each computed
    /// directly rather than one as the reciprocal of the other.
    #[inline]
    pub fn weight_and_inverse(
        self,
        error: f64,
        bound: f64,
        name: &'static str,
        axis: usize,
    ) -> Result<(f64, f64), ControlError> {
        let mut checks = FirstCause::new();
        let weights = self.flagged(error, bound, bound * bound, name, axis, &mut checks);
        checks.result(weights)
    }

    /// C(e) and A(e) (e.g. C1 of Eq. (12)) over any [`Real`]
    /// ([`BarrierKind::weight_and_inverse`]), with kb² given (`bound_sq`): an error at or
    /// beyond its bound is flagged ([`BarrierKind::check`]).
    #[inline(always)]
    pub fn flagged<T: Real>(
        self,
        error: T,
        bound: T,
        bound_sq: T,
        name: &'static str,
        axis: usize,
        checks: &mut impl Checks<T, ControlError>,
    ) -> (T, T) {
        let gap = self.check(error, bound, bound_sq, name, axis, checks);
        match self {
            BarrierKind::Logarithmic => (T::one() / gap, gap),
            BarrierKind::Quadratic => (T::one() / bound_sq, bound_sq),
            BarrierKind::Unit => (T::one(), T::one()),
        }
    }

    /// The check of [`BarrierKind::flagged`] alone (what a stage that needs no weights
    /// still checks): the BLF flags an error at or beyond its bound. Gives kb² − e².
    #[inline(always)]
    pub fn check<T: Real>(
        self,
        error: T,
        bound: T,
        bound_sq: T,
        name: &'static str,
        axis: usize,
        checks: &mut impl Checks<T, ControlError>,
    ) -> T {
        let gap = bound_sq - error * error;
        if self == BarrierKind::Logarithmic {
            checks.flag(gap.not_gt(T::zero()), || ControlError::BarrierReached {
                error: name,
                axis,
                value: error.lane(0),
                bound: bound.lane(0),
            });
        }
        gap
    }

    /// Σ V(e_i) over `errors` and their `bounds`: for the BLF one logarithm of the product
    /// Π kb²/(kb² − e²) (each factor ≥ 1 and below kb²/ulp, so 14 of them stay finite)
    /// instead of one per term; infinite where an error is at or past its bound.
    #[inline]
    pub fn lyapunov_sum<T: Real>(self, errors: &[T], bounds: &[T]) -> T {
        match self {
            BarrierKind::Logarithmic => {
                let (mut product, mut outside) = (T::one(), T::Mask::splat(false));
                for (e, kb) in errors.iter().zip(bounds) {
                    let (e2, kb2) = (*e * *e, *kb * *kb);
                    outside = outside.or(e2.ge(kb2));
                    product *= kb2 / (kb2 - e2);
                }
                T::select(
                    outside,
                    T::splat(f64::INFINITY),
                    T::splat(0.5) * product.ln(),
                )
            }
            _ => errors
                .iter()
                .zip(bounds)
                .fold(T::zero(), |sum, (e, kb)| sum + self.lyapunov(*e, *kb)),
        }
    }

    /// The Lyapunov term V(e) whose derivative is e C(e) ė.
    #[inline]
    pub fn lyapunov<T: Real>(self, error: T, bound: T) -> T {
        let (e2, kb2) = (error * error, bound * bound);
        let half = T::splat(0.5);
        match self {
            BarrierKind::Logarithmic => T::select(
                e2.lt(kb2),
                half * (kb2 / (kb2 - e2)).ln(),
                T::splat(f64::INFINITY),
            ),
            BarrierKind::Quadratic => half * e2 / kb2,
            BarrierKind::Unit => half * e2,
        }
    }
}
