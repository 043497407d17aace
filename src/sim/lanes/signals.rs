//! The time signals of a batch: the reference and the time-only (d1, d2) of every lane at
//! one time, with what the lanes share computed once (or read from a [`TimeTable`]).

use super::kernel::{self, LaneTimeSignals};
use super::{sinusoids, TimeTable};
use crate::disturbance::{SharedFrequencies, STACK_FREQUENCIES};
use crate::math::Vec3;
use crate::num::{LaneCount, SupportedLaneCount};
use crate::num::{Lanes, Real, V3};
use crate::reference::{Reference, ReferenceKind};
use crate::sim::ClosedLoop;

/// What the runs of a batch share, for [`simulate_lanes`](super::simulate_lanes): what it computes once per time
/// for all lanes instead of once per lane, or reads instead of computing.
#[derive(Clone, Copy, Default)]
pub struct Shared<'a> {
    /// The reference every run follows, when they follow one; `None`: each run's own.
    pub reference: Option<&'a ReferenceKind>,
    /// The trigonometry of the runs' time grid, computed once for many batches; used where
    /// it has the batch's frequencies and reference.
    pub table: Option<&'a TimeTable>,
}

/// What the lanes' time signals are computed from: the reference every lane follows, when
/// they share one (sampled once per time for all lanes), and, for more than one lane, the
/// union of the lanes' disturbance frequencies (their sines and cosines computed once per
/// time for all lanes; one lane evaluates its own, the same computation), or read from a
/// [`TimeTable`].
pub(super) struct TimeSources<'r, const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    shared_reference: Option<&'r ReferenceKind>,
    frequencies: Option<SharedFrequencies>,
    /// The lanes' sinusoids summed on the lanes, when their banks have one shape.
    sinusoids: Option<sinusoids::LaneSinusoids<N>>,
    table: Option<TableUse<'r>>,
}

/// How a batch reads a [`TimeTable`].
struct TableUse<'r> {
    table: &'r TimeTable,
    /// The table's column of each shared frequency, when it has them all.
    waves: Option<[usize; STACK_FREQUENCIES]>,
    /// The columns of ω, ω_ψ, when the shared reference is the table's helix.
    helix: Option<[usize; 2]>,
}

impl<'r, const N: usize> TimeSources<'r, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// `shared.table` must be on the runs' grid ([`TimeTable::fits`]).
    pub(super) fn new(loops: &[&ClosedLoop; N], shared: Shared<'r>) -> Self {
        let banks = loops.map(|cl| cl.time_disturbance().sinusoids());
        let frequencies = (N > 1).then(|| SharedFrequencies::new(&banks));
        let stacked = frequencies
            .as_ref()
            .filter(|f| f.len() <= STACK_FREQUENCIES);
        let sinusoids = stacked.and_then(|f| sinusoids::LaneSinusoids::new(&banks, f));
        let table = shared.table.map(|table| {
            let waves = stacked.and_then(|f| {
                let mut columns = [0; STACK_FREQUENCIES];
                for (c, &w) in columns.iter_mut().zip(f.frequencies()) {
                    *c = table.column(w)?;
                }
                Some(columns)
            });
            let helix = match (shared.reference, table.helix()) {
                (Some(ReferenceKind::Helix(h)), Some(t)) if h == t => {
                    let [w, wy] = h.angular_rates();
                    table.column(w).zip(table.column(wy)).map(|(a, b)| [a, b])
                }
                _ => None,
            };
            TableUse {
                table,
                waves,
                helix,
            }
        });
        Self {
            shared_reference: shared.reference,
            frequencies,
            sinusoids,
            table,
        }
    }
}

/// Time signals of every lane at `t_s`, each from its own scenario, with what the lanes share
/// computed once: bit for bit each run's own reference sample and `TimeDisturbance::evaluate`.
/// `row`: the row of `t_s` in the sources' table, if it has one (the RK4 loop's times).
pub(super) fn time_signals<const N: usize>(
    loops: &[&ClosedLoop; N],
    sources: &TimeSources<N>,
    t_s: f64,
    row: Option<usize>,
) -> LaneTimeSignals<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    let mut out = zero_signals();
    time_signals_into(loops, sources, t_s, row, &mut out);
    out
}

pub(super) fn zero_signals<const N: usize>() -> LaneTimeSignals<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    LaneTimeSignals::default()
}

/// [`time_signals`] into `out` (every field of every lane written), in place.
pub(super) fn time_signals_into<const N: usize>(
    loops: &[&ClosedLoop; N],
    sources: &TimeSources<N>,
    t_s: f64,
    row: Option<usize>,
    out: &mut LaneTimeSignals<N>,
) where
    LaneCount<N>: SupportedLaneCount,
{
    let table = sources.table.as_ref().zip(row);
    out.t_s = t_s;
    references_into(loops, sources, t_s, table, out);
    disturbances_into(loops, sources, t_s, table, out);
}

/// P_d and ψ_d with their derivatives, per lane: the shared reference sampled once (or read
/// from the table), else each run's own.
fn references_into<const N: usize>(
    loops: &[&ClosedLoop; N],
    sources: &TimeSources<N>,
    t_s: f64,
    table: Option<(&TableUse, usize)>,
    out: &mut LaneTimeSignals<N>,
) where
    LaneCount<N>: SupportedLaneCount,
{
    let mut put = |lanes: core::ops::Range<usize>, r: &crate::reference::ReferenceSample| {
        if lanes.len() == N {
            out.reference = crate::reference::ReferenceSample {
                position: r.position.map(|v| v.map(Lanes::splat)),
                yaw: r.yaw.map(Lanes::splat),
            };
            return;
        }
        for l in lanes {
            for (lanes, p) in out.reference.position.iter_mut().zip(&r.position) {
                for (lane, v) in lanes.iter_mut().zip(p.iter()) {
                    lane.0[l] = *v;
                }
            }
            for (lane, v) in out.reference.yaw.iter_mut().zip(&r.yaw) {
                lane.0[l] = *v;
            }
        }
    };
    let from_table = table.and_then(|(u, row)| {
        u.helix
            .and_then(|columns| u.table.helix_sample(columns, row, t_s))
    });
    match (sources.shared_reference, from_table) {
        (Some(_), Some(sample)) => put(0..N, &sample),
        (Some(r), None) => put(0..N, &r.sample(t_s)),
        (None, _) => {
            for (i, cl) in loops.iter().enumerate() {
                put(i..i + 1, &cl.reference.sample(t_s));
            }
        }
    }
}

/// d1, d2 per lane: the waves of the shared frequencies computed once (or read from the
/// table), the terms summed on the lanes when the banks have one shape (steps per lane
/// after), else per lane.
fn disturbances_into<const N: usize>(
    loops: &[&ClosedLoop; N],
    sources: &TimeSources<N>,
    t_s: f64,
    table: Option<(&TableUse, usize)>,
    out: &mut LaneTimeSignals<N>,
) where
    LaneCount<N>: SupportedLaneCount,
{
    let shared = sources
        .frequencies
        .as_ref()
        .filter(|f| f.len() <= STACK_FREQUENCIES);
    let mut waves = [(0.0, 0.0); STACK_FREQUENCIES];
    if let Some(shared) = shared {
        match table.and_then(|(u, row)| u.waves.map(|c| (c, u.table.row(row)))) {
            Some((columns, trig)) => {
                for (w, &c) in waves.iter_mut().zip(&columns).take(shared.len()) {
                    *w = trig[c];
                }
            }
            None => shared.waves(t_s, &mut waves),
        }
    }
    let put = |out: &mut LaneTimeSignals<N>, i: usize, (d1, d2): (Vec3, Vec3)| {
        for k in 0..3 {
            out.d1_m_s2[k].0[i] = d1[k];
            out.d2_n_m[k].0[i] = d2[k];
        }
    };
    if let (Some(_), Some(lane_sums)) = (shared, &sources.sinusoids) {
        let d = lane_sums.sum(&waves);
        out.d1_m_s2 = V3::new(d[0], d[1], d[2]);
        out.d2_n_m = V3::new(d[3], d[4], d[5]);
        for (i, cl) in loops.iter().enumerate() {
            let steps = cl.time_disturbance().steps();
            if !steps.is_empty() {
                let lane = |k: usize| Vec3::new(d[k].0[i], d[k + 1].0[i], d[k + 2].0[i]);
                let sums = (lane(0), lane(3));
                put(out, i, crate::disturbance::with_steps(steps, t_s, sums));
            }
        }
        return;
    }
    for (i, cl) in loops.iter().enumerate() {
        let disturbance = cl.time_disturbance();
        let d = match shared {
            Some(shared) => {
                let map = shared.map(i);
                disturbance.evaluate_with(t_s, |f| waves[map[f]])
            }
            None => disturbance.evaluate(t_s),
        };
        put(out, i, d);
    }
}

/// Lane `i` of `signals`' reference sample.
pub(super) fn reference_of_lane<const N: usize>(
    signals: &LaneTimeSignals<N>,
    i: usize,
) -> crate::reference::ReferenceSample
where
    LaneCount<N>: SupportedLaneCount,
{
    let r = &signals.reference;
    crate::reference::ReferenceSample {
        position: r.position.each_ref().map(|x| kernel::lane3(x, i)),
        yaw: r.yaw.map(|y| y.0[i]),
    }
}
