//! Where a batch's points go: one sink per lane, each handed its run's samples as a scalar
//! run hands them ([`LogSample`]), or one [`LaneSink`] for the batch, handed every point on
//! the lanes ([`LanePoint`]) so that what it computes of them is computed on the lanes too.

use super::kernel::LaneState;
use super::telemetry::LaneTelemetry;
use crate::num::Lanes;
use crate::num::{LaneCount, SupportedLaneCount};
use crate::sim::run::Points;
use crate::sim::{LogSample, Sink};

/// One point of a batch, every lane at once: what each lane's sample holds, on the lanes.
pub struct LanePoint<'a, const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Time, s.
    pub t_s: f64,
    /// Each lane's closed-loop state (`LogSample::state`).
    pub y: &'a LaneState<N>,
    /// The evaluation there, as the plant flies it.
    pub telemetry: &'a LaneTelemetry<N>,
    /// V of Eq. (37) (`LogSample::lyapunov`).
    pub lyapunov: Lanes<N>,
    /// The lanes still flying; a stopped lane's values mean nothing.
    pub alive: [bool; N],
    /// Lanes whose point the scalar path computed (a check it failed, or a sample's own
    /// evaluation): their whole sample, which replaces the lane's values above.
    pub scalar: &'a [Option<LogSample>; N],
}

/// Takes a batch's points on the lanes, in time order.
pub trait LaneSink<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The batch at one point.
    fn push(&mut self, point: &LanePoint<N>);
}

/// Where a batch's points go.
pub(super) enum Out<'s, 'r, 'k, const N: usize> {
    /// Lane i's samples to `sinks[i]`, the points `Points` names.
    Sinks(&'s mut [&'r mut Sink<'k>; N], Points),
    /// Every point to one sink on the lanes.
    Lanes(&'s mut dyn LaneSink<N>),
}

impl<const N: usize> Out<'_, '_, '_, N> {
    /// Whether a point is wanted (its telemetry computed): every point on the lanes, else
    /// what the sinks take.
    pub(super) fn wants(&self, row: bool) -> bool {
        match self {
            Out::Sinks(_, points) => points.wants(row),
            Out::Lanes(_) => true,
        }
    }
}
