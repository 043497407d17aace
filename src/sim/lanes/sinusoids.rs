//! The disturbance sinusoids of a batch summed on the lanes: bit for bit each lane's
//! [`SinusoidBank::sum_with`], when every lane's bank has the same terms — axis and
//! frequency, in the same order. The runs of a Monte Carlo batch draw amplitudes and phases,
//! not frequencies or term counts, so their banks have.

use crate::disturbance::{SharedFrequencies, SinusoidBank, Wave};
use crate::num::{LaneCount, SupportedLaneCount};
use crate::num::{Lanes, Real};

/// One term, across the lanes.
struct LaneTerm<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// 0..6: d1 x, y, z, d2 x, y, z.
    axis: usize,
    /// Index into the shared frequencies.
    frequency: usize,
    amplitude: Lanes<N>,
    /// sin φ, cos φ where a lane has a phase; −0 and 1 in a lane without (`sum`).
    sin_phase: Lanes<N>,
    cos_phase: Lanes<N>,
}

/// The terms of `N` banks of the same shape, lane by lane.
pub(super) struct LaneSinusoids<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// In summation order: axis by axis, each axis's terms in order.
    terms: Vec<LaneTerm<N>>,
}

impl<const N: usize> LaneSinusoids<N>
where
    LaneCount<N>: SupportedLaneCount,
{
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
                sin_phase: Lanes::splat(-0.0),
                cos_phase: Lanes::splat(1.0),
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
                }
            }
            terms.push(term);
        }
        Some(Self { terms })
    }

    /// (d1 x, y, z, d2 x, y, z) of every lane from the shared `waves` at one time: each
    /// axis summed as `Iterator::sum` does, in the terms' order. Every lane takes
    /// a·(sin ωt cos φ + cos ωt sin φ); in a lane without a phase (cos φ, sin φ = 1, −0) that
    /// is a·sin ωt bit for bit: sin ωt · 1 is exact and adding cos ωt · (−0) changes no
    /// finite value, ±0 included (sin ωt is ±0 only at ωt = ±0, where cos ωt is 1 — or 0
    /// when no bank needs its cosine — and either way the product is −0).
    #[inline(always)]
    pub(super) fn sum(&self, waves: &[Wave]) -> [Lanes<N>; 6] {
        let start = Lanes::splat(core::iter::empty::<f64>().sum::<f64>());
        let mut axes = [start; 6];
        for term in &self.terms {
            let (sin_wt, cos_wt) = waves[term.frequency];
            axes[term.axis] += term.amplitude
                * (Lanes::splat(sin_wt) * term.cos_phase + Lanes::splat(cos_wt) * term.sin_phase);
        }
        axes
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disturbance::{Sinusoid, SinusoidalDisturbance};

    fn bank(amplitude: f64, phases: [f64; 3]) -> SinusoidBank {
        let s = |a: f64, w: f64, phase_rad: f64| Sinusoid {
            amplitude: a,
            angular_rate_rad_s: w,
            phase_rad,
        };
        SinusoidBank::new(&SinusoidalDisturbance {
            force_m_s2: [
                vec![s(amplitude, 0.5, phases[0]), s(-0.7, -0.3, phases[1])],
                vec![],
                vec![s(1.3, 0.4, phases[2])],
            ],
            moment_n_m: [
                vec![s(0.5, 0.45, 0.0)],
                vec![],
                vec![s(-0.2, -0.3, phases[2])],
            ],
        })
    }

    /// Every lane's sums are its own bank's, bit for bit, with and without phases in one
    /// batch, at t = ±0 (sin ωt = ±0, negative ω included) and elsewhere, from waves with
    /// and without their cosines (the table's and `SharedFrequencies::waves`).
    #[test]
    fn each_lane_is_its_banks_sum_with_and_without_phases() {
        let banks = [
            bank(1.5, [0.0; 3]),
            bank(-0.8, [0.3, -2.0, 1.0]),
            bank(0.0, [0.0, 0.4, 0.0]),
            bank(2e-310, [-0.0, 0.0, 3.0]),
        ];
        let refs = banks.each_ref();
        let shared = SharedFrequencies::new(&refs);
        let lanes = LaneSinusoids::<4>::new(&refs, &shared).unwrap();
        for t_s in [0.0, -0.0, 1e-300, 0.25, -7.5, 123.456, 1e6] {
            let mut computed = vec![(0.0, 0.0); shared.len()];
            shared.waves(t_s, &mut computed);
            let full: Vec<Wave> = shared
                .frequencies()
                .iter()
                .map(|w| crate::math::sin_cos(w * t_s))
                .collect();
            for waves in [&computed, &full] {
                let sums = lanes.sum(waves);
                for (i, bank) in banks.iter().enumerate() {
                    let map = shared.map(i);
                    let (d1, d2) = bank.sum_with(|f| waves[map[f]]);
                    let alone = [d1[0], d1[1], d1[2], d2[0], d2[1], d2[2]];
                    for (axis, v) in alone.iter().enumerate() {
                        assert_eq!(
                            sums[axis].0[i].to_bits(),
                            v.to_bits(),
                            "lane {i}, axis {axis}, t = {t_s}: {} against {v}",
                            sums[axis].0[i]
                        );
                    }
                }
            }
        }
    }
}
