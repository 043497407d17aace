//! The metrics of a batch of runs on SIMD lanes: every point folded once for all lanes
//! ([`Fold`] at `Lanes<N>`), each lane the fold of its run alone, bit for bit.

use super::fold::Fold;
use super::point::{MetricPoint, PointSource};
use super::MetricsAccumulator;
use crate::num::{LaneCount, SupportedLaneCount};
use crate::num::{Lanes, Real};
use crate::sim::lanes::{LanePoint, LaneSink};

/// `N` runs' [`MetricsAccumulator`]s on the lanes.
pub struct LaneAccumulator<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Each lane's accumulator as it started (its bounds and Theorem 1 gains).
    lanes: [MetricsAccumulator; N],
    fold: Fold<Lanes<N>>,
    /// A stopped lane's fold as of its last point.
    stopped: [Option<Fold<f64>>; N],
}

impl<const N: usize> LaneAccumulator<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The `N` runs' empty accumulators on the lanes, if they share their settings (the
    /// settling time and tolerance: times every lane folds at once) and all check Theorem 1
    /// or none does; else `lanes` back.
    pub fn gather(lanes: [MetricsAccumulator; N]) -> Result<Self, [MetricsAccumulator; N]> {
        let folds = lanes.each_ref().map(MetricsAccumulator::fold);
        let settings = folds[0].settings;
        let theorem1 = folds.map(|f| f.theorem1_k);
        let all_or_none = theorem1
            .iter()
            .all(|k| k.is_some() == theorem1[0].is_some());
        if folds.iter().any(|f| f.settings != settings) || !all_or_none {
            return Err(lanes);
        }
        let gather = |v: &dyn Fn(usize) -> f64| Lanes::from_fn(v);
        let bounds = core::array::from_fn(|k| gather(&|i| folds[i].bounds[k]));
        let k = theorem1[0]
            .map(|_| core::array::from_fn(|j| gather(&|i| theorem1[i].map_or(0.0, |k| k[j]))));
        Ok(Self {
            fold: Fold::new(bounds, k, &settings),
            stopped: [const { None }; N],
            lanes,
        })
    }

    /// Each lane's accumulator with its points.
    pub fn finish(self) -> [MetricsAccumulator; N] {
        core::array::from_fn(|i| {
            let fold = self.stopped[i].unwrap_or_else(|| self.fold.lane(i));
            self.lanes[i].with_fold(fold)
        })
    }
}

impl<const N: usize> LaneSink<N> for LaneAccumulator<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn push(&mut self, p: &LanePoint<N>) {
        for i in 0..N {
            if !p.alive[i] && self.stopped[i].is_none() {
                self.stopped[i] = Some(self.fold.lane(i));
            }
        }
        let mut point = point_of(p);
        for (i, sample) in p.scalar.iter().enumerate() {
            if let Some(s) = sample {
                point = point.with_lane(i, &MetricPoint::of(s));
            }
        }
        self.fold.push(p.t_s, &point);
    }
}

/// The metric point of every lane, as [`MetricPoint::of`] reads each lane's sample.
fn point_of<const N: usize>(p: &LanePoint<N>) -> MetricPoint<Lanes<N>>
where
    LaneCount<N>: SupportedLaneCount,
{
    let tel = p.telemetry;
    let (truth, estimate) = (&tel.disturbance, &tel.estimates);
    MetricPoint::new(&PointSource {
        errors: &tel.errors,
        outputs: &tel.outputs,
        state: p.y,
        observer_errors: (truth.0 - estimate.0, truth.1 - estimate.1),
        lyapunov: p.lyapunov,
        rotor: &tel.rotor,
        applied: &tel.applied,
    })
}
