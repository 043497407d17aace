//! What a sample of a run reads of a kernel evaluation, per lane, and where the kernel puts
//! it ([`TelemetryOut`]).

use crate::control::TrackingErrors;
use crate::linearization::{ExtendedInput, LinearizedOutputs};
use crate::model::RotorInputs;
use crate::num::{LaneCount, Lanes, SupportedLaneCount, V3};

/// What a logged sample reads of an evaluation, per lane (`control::Telemetry` and the
/// rotor inputs the plant receives): no more, since it is copied at every sample.
#[derive(Clone, Copy)]
pub struct LaneTelemetry<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// x1..x6 of Eq. (5).
    pub outputs: LinearizedOutputs<Lanes<N>>,
    /// e1..e6.
    pub errors: TrackingErrors<Lanes<N>>,
    /// γ2, γ3, γ4 and γ6.
    pub gamma: ([V3<Lanes<N>>; 3], Lanes<N>),
    /// d̂1 (m/s²) and d̂2 (N·m).
    pub estimates: (V3<Lanes<N>>, V3<Lanes<N>>),
    /// [T_M, T_T, a, b] the plant receives.
    pub rotor: RotorInputs<Lanes<N>>,
    /// The extended input they amount to.
    pub applied: ExtendedInput<Lanes<N>>,
    /// The true d1 (m/s²) and d2 (N·m) the plant flies through.
    pub disturbance: (V3<Lanes<N>>, V3<Lanes<N>>),
}

/// Where the kernel (`kernel::derivative`) puts its telemetry: a [`LaneTelemetry`], nowhere
/// ([`NoTelemetry`]: that kernel is compiled apart and keeps nothing alive for it), or one
/// chosen at run time (`Option`: one kernel for both).
pub trait TelemetryOut<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Stores the telemetry `make` gives (or drops it unevaluated).
    fn put(&mut self, make: impl FnOnce() -> LaneTelemetry<N>);
}

/// No telemetry wanted.
pub struct NoTelemetry;

impl<const N: usize> TelemetryOut<N> for NoTelemetry
where
    LaneCount<N>: SupportedLaneCount,
{
    #[inline(always)]
    fn put(&mut self, _: impl FnOnce() -> LaneTelemetry<N>) {}
}

impl<const N: usize> TelemetryOut<N> for LaneTelemetry<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    #[inline(always)]
    fn put(&mut self, make: impl FnOnce() -> LaneTelemetry<N>) {
        *self = make();
    }
}

impl<const N: usize> TelemetryOut<N> for Option<&mut LaneTelemetry<N>>
where
    LaneCount<N>: SupportedLaneCount,
{
    #[inline(always)]
    fn put(&mut self, make: impl FnOnce() -> LaneTelemetry<N>) {
        if let Some(out) = self {
            **out = make();
        }
    }
}

impl<const N: usize> Default for LaneTelemetry<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn default() -> Self {
        let zero = V3::zeros();
        Self {
            outputs: LinearizedOutputs::default(),
            errors: Default::default(),
            gamma: ([zero; 3], Lanes::default()),
            estimates: (zero, zero),
            rotor: RotorInputs::default(),
            applied: ExtendedInput::default(),
            disturbance: (V3::zeros(), V3::zeros()),
        }
    }
}
