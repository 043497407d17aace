//! The disturbance sinusoids of a batch summed on the lanes: bit for bit each lane's
//! [`SinusoidBank::sum_with`], when every lane's bank has the same terms — axis and
//! frequency, in the same order. The runs of a Monte Carlo batch draw amplitudes and phases,
//! not frequencies or term counts, so their banks have.

use crate::disturbance::{SharedFrequencies, SinusoidBank, Wave};
use crate::num::{Lanes, Real};

/// One term, across the lanes.
struct LaneTerm<const N: usize> {
    /// 0..6: d1 x, y, z, d2 x, y, z.
    axis: usize,
    /// Index into the shared frequencies.
    frequency: usize,
    amplitude: Lanes<N>,
    /// sin φ, cos φ where a lane has a phase (0 elsewhere).
    sin_phase: Lanes<N>,
    cos_phase: Lanes<N>,
    /// Lanes with a phase: a·(sin ωt cos φ + cos ωt sin φ); the others a·sin ωt.
    has_phase: [bool; N],
}

/// The terms of `N` banks of the same shape, lane by lane.
pub(super) struct LaneSinusoids<const N: usize> {
    /// In summation order: axis by axis, each axis's terms in order.
    terms: Vec<LaneTerm<N>>,
}

impl<const N: usize> LaneSinusoids<N> {
    /// The lanes' banks, with frequencies indexed into `shared` (built from these banks in
    /// this order); `None` when the banks differ in shape.
    pub(super) fn new(banks: &[&SinusoidBank; N], shared: &SharedFrequencies) -> Option<Self> {
        let views: Vec<Vec<_>> = banks.iter().map(|b| b.terms().collect()).collect();
        let first = views.first()?;
        if views.iter().any(|v| v.len() != first.len()) {
            return None;
        }
        let mut terms = Vec::with_capacity(first.len());
        for (k, t0) in first.iter().enumerate() {
            let mut term = LaneTerm {
                axis: t0.axis,
                frequency: shared.map(0)[t0.frequency],
                amplitude: Lanes::splat(0.0),
                sin_phase: Lanes::splat(0.0),
                cos_phase: Lanes::splat(0.0),
                has_phase: [false; N],
            };
            for (i, view) in views.iter().enumerate() {
                let t = view.get(k)?;
                if t.axis != term.axis || shared.map(i)[t.frequency] != term.frequency {
                    return None;
                }
                term.amplitude.0[i] = t.amplitude;
                if let Some((sin_phase, cos_phase)) = t.phase {
                    term.sin_phase.0[i] = sin_phase;
                    term.cos_phase.0[i] = cos_phase;
                    term.has_phase[i] = true;
                }
            }
            terms.push(term);
        }
        Some(Self { terms })
    }

    /// (d1 x, y, z, d2 x, y, z) of every lane from the shared `waves` at one time: each
    /// axis summed as `Iterator::sum` does, in the terms' order.
    #[inline(always)]
    pub(super) fn sum(&self, waves: &[Wave]) -> [Lanes<N>; 6] {
        let start = Lanes::splat(core::iter::empty::<f64>().sum::<f64>());
        let mut axes = [start; 6];
        for term in &self.terms {
            let (sin_wt, cos_wt) = waves[term.frequency];
            let plain = term.amplitude * Lanes::splat(sin_wt);
            let value = if term.has_phase.iter().any(|p| *p) {
                let shifted = term.amplitude
                    * (Lanes::splat(sin_wt) * term.cos_phase
                        + Lanes::splat(cos_wt) * term.sin_phase);
                Lanes::from_fn(|i| {
                    if term.has_phase[i] {
                        shifted.0[i]
                    } else {
                        plain.0[i]
                    }
                })
            } else {
                plain
            };
            axes[term.axis] += value;
        }
        axes
    }
}
