//! A controller sample: the sensors' draw, and the sample's own evaluation when a
//! computation delay or per-sample rate limits make the held command another one.

use super::{Fixed, Flight};
use crate::control::Command;
use crate::linearization::ExtendedInput;
use crate::model::PlantState;
use crate::num::{LaneCount, SupportedLaneCount};
use crate::num::{LaneFlags, Lanes, Real};
use crate::sim::closed_loop::Evaluated;
use crate::sim::lanes::kernel::LaneTimeSignals;
use crate::sim::lanes::{command_of, evaluate, lane_of};
use crate::sim::run::slew;
use crate::sim::ClosedLoopState;

/// A sample's own evaluation, when a delay or a slew makes the held command another one.
pub(super) struct SampleLook<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Lanes whose sample's own command flies at once (neither delayed nor slewed): the
    /// point's evaluation is the sample's.
    pub(super) first_look: [bool; N],
    /// The scalar path's evaluation of a lane the kernel flagged.
    pub(super) scalar_first: [Option<(ClosedLoopState, Evaluated)>; N],
    /// The kernel's commands at the sample.
    pub(super) computed: ExtendedInput<Lanes<N>>,
}

impl<const N: usize> SampleLook<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    pub(super) fn none() -> Self {
        Self {
            first_look: [false; N],
            scalar_first: [None; N],
            computed: ExtendedInput::default(),
        }
    }
}

impl<const N: usize> Flight<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Each lane's sensor noise of a new sample.
    pub(super) fn draw_offsets(&mut self) {
        if self.noise.iter().all(Option::is_none) {
            return;
        }
        for (offset, n) in self.offsets.iter_mut().zip(&mut self.noise) {
            if let Some(n) = n {
                *offset = Some(n.next_offset());
            }
        }
        self.offset_lanes = offset_lanes_of(&self.offsets);
    }

    /// Whether a sample needs its own evaluation before the point's: with a computation
    /// delay or per-sample rate limits, the sample's own command is not what the plant flies
    /// at once (`run_rk4`).
    pub(super) fn second_look(&self, fixed: &Fixed<N>) -> bool {
        self.pending[0].delay() > 0 || fixed.rate_limited
    }

    /// The sample's own evaluation at `t_s`: its commands go through the delay and the
    /// slew into `hold`; a lane whose held command is the sample's own keeps its evaluation
    /// for the point (`first_look`).
    pub(super) fn sample_commands(
        &mut self,
        fixed: &Fixed<N>,
        t_s: f64,
        signals: &LaneTimeSignals<N>,
    ) -> SampleLook<N> {
        let mut look = SampleLook::none();
        let mut failed = LaneFlags::<N>::default();
        look.computed = evaluate(
            &fixed.model,
            signals,
            &self.y,
            None,
            &mut failed,
            &mut self.k[1],
            Some(&mut self.telemetry_first),
            fixed.imperfect(self.offset_lanes.as_ref(), self.turbulence.as_ref()),
        );
        let period_s = fixed.grid.period_s().unwrap_or_default();
        for i in 0..N {
            if !self.alive[i] {
                continue;
            }
            self.results[i].rhs_evaluations += 1;
            let command = if failed.failed(i) {
                self.redone[i] += 1;
                let cl = fixed.runs[i].closed_loop;
                match cl.evaluate_with(t_s, &lane_of(&self.y, i), None, self.offsets[i].as_ref()) {
                    Ok(e) => {
                        let command = e.1.evaluation.command;
                        look.scalar_first[i] = Some(e);
                        command
                    }
                    Err(cause) => {
                        self.stop(i, t_s, cause);
                        continue;
                    }
                }
            } else {
                command_of(&look.computed, i)
            };
            let due = self.pending[i].push(command);
            let (next, slewed) = slew(
                fixed.runs[i].closed_loop,
                lane_of(&self.y, i).as_slice(),
                &mut self.previous_rotor[i],
                Command::Extended(due),
                period_s,
            );
            if let Command::Extended(e) = next {
                self.hold[i] = e;
            }
            look.first_look[i] = self.pending[i].delay() == 0 && !slewed;
        }
        look
    }
}

/// The sensors' offsets on the lanes (`None` for ideal sensors: a batch has sensors in
/// every lane or in none).
pub(super) fn offset_lanes_of<const N: usize>(
    offsets: &[Option<PlantState>; N],
) -> Option<PlantState<Lanes<N>>>
where
    LaneCount<N>: SupportedLaneCount,
{
    offsets[0]?;
    let mut values = [[0.0; 12]; N];
    for (v, o) in values.iter_mut().zip(offsets) {
        o.unwrap_or_default().write_to(v);
    }
    let lanes: [Lanes<N>; 12] = core::array::from_fn(|j| Lanes::from_fn(|i| values[i][j]));
    Some(PlantState::from_slice(&lanes))
}
