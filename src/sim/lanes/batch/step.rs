//! A step: RK4 ([`rk4_stages`] then [`rk4_finish`], the scalar runs' `rk4_in_place`) with
//! its three held stages on the lanes, a flagged lane's step redone by the scalar path, and
//! the turbulence grid points the step passed.

use super::{Fixed, Flight};
use crate::control::Command;
use crate::model::PlantState;
use crate::num::LaneFlags;
use crate::num::{LaneCount, SupportedLaneCount};
use crate::sim::lanes::kernel::{self, LaneState, LaneTimeSignals};
use crate::sim::lanes::wind;
use crate::sim::lanes::{evaluate, lane_of, set_lane};
use crate::sim::rk4::{rk4_finish, rk4_stages, rk4_step_between};
use crate::sim::ClosedLoopState;

impl<const N: usize> Flight<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The RK4 step from step `k`'s time to the next with every lane's held command, its
    /// three held stages on the lanes; a lane flagged in them is redone by the scalar path.
    pub(super) fn step(
        &mut self,
        fixed: &Fixed<N>,
        k: u64,
        signals_mid: &mut LaneTimeSignals<N>,
        signals_next: &mut LaneTimeSignals<N>,
    ) {
        let (t, t_next) = (fixed.grid.t_s(k), fixed.grid.t_s(k + 1));
        // Step 0 is a sample: from here on every lane holds a command.
        let hold_lanes = kernel::input_of(&self.hold);
        let imperfect = fixed.imperfect(self.offset_lanes.as_ref(), self.turbulence.as_ref());
        let mut failed = LaneFlags::<N>::default();
        let mut stages = 0;
        let held_stage = |t_s: f64, at: &LaneState<N>, out: &mut LaneState<N>| {
            // k2 and k3 at the step's middle, k4 at its end: each time's signals once.
            match stages {
                0 => fixed.signals(t_s, 2 * k as usize + 1, signals_mid),
                2 => fixed.signals(t_s, 2 * k as usize + 2, signals_next),
                _ => {}
            }
            let signals = if stages < 2 {
                &*signals_mid
            } else {
                &*signals_next
            };
            stages += 1;
            let model = &fixed.model;
            let held = Some(&hold_lanes);
            evaluate(model, signals, at, held, &mut failed, out, None, imperfect);
            Ok::<_, core::convert::Infallible>(())
        };
        let (y, k1) = (&self.y, &self.k[0]);
        let Ok(()) = rk4_stages(t, t_next, y, k1, &mut self.work, held_stage);
        // Only a stopped or flagged lane needs its start state: the state is copied only
        // then (a copy each step cost a batch 1 % of its time).
        let start = if (0..N).any(|i| !self.alive[i] || failed.failed(i)) {
            Some(self.y)
        } else {
            None
        };
        rk4_finish(t, t_next, &mut self.y, &self.k[0], &self.work);
        for i in 0..N {
            match &start {
                Some(start) if !self.alive[i] => set_lane(&mut self.y, i, &lane_of(start, i)),
                Some(start) if failed.failed(i) => {
                    self.redo_step(fixed, i, &lane_of(start, i), t, t_next)
                }
                _ => {
                    self.results[i].rhs_evaluations += 3;
                    self.results[i].steps += 1;
                }
            }
        }
    }

    /// Lane `i`'s step from `y_i` at `t_s` to `t_next_s` by the scalar path, with the scalar
    /// counts.
    pub(super) fn redo_step(
        &mut self,
        fixed: &Fixed<N>,
        i: usize,
        y_i: &ClosedLoopState,
        t_s: f64,
        t_next_s: f64,
    ) {
        self.redone[i] += 1;
        let cl = fixed.runs[i].closed_loop;
        let k1_i = Some(lane_of(&self.k[0], i));
        let hold_i = Some(Command::Extended(self.hold[i]));
        let offset_i = self.offsets[i];
        let mut evaluations = 0u64;
        let step = rk4_step_between(t_s, t_next_s, y_i, k1_i.as_ref(), |t, y| {
            evaluations += 1;
            cl.derivative(t, y, hold_i.as_ref(), offset_i.as_ref())
                .map(|(d, _)| d)
        });
        self.results[i].rhs_evaluations += evaluations;
        match step {
            Ok(next) => {
                set_lane(&mut self.y, i, &next);
                self.results[i].steps += 1;
            }
            Err(cause) => {
                set_lane(&mut self.y, i, y_i);
                self.stop(i, t_s, cause);
            }
        }
    }

    /// The in-loop turbulence of each run draws the grid points the step to `t_s` passed
    /// (and the lanes read the intervals again).
    pub(super) fn advance_turbulence(&mut self, fixed: &Fixed<N>, t_s: f64) {
        if !fixed.any_wind {
            return;
        }
        let mut drew = false;
        for i in (0..N).filter(|i| self.alive[*i]) {
            let plant =
                || PlantState::from_slice(&core::array::from_fn::<f64, 12, _>(|j| self.y[j].0[i]));
            drew |= fixed.runs[i].closed_loop.reached_with(t_s, plant);
        }
        if drew && self.turbulence.is_some() {
            self.turbulence = wind::turbulence_lanes(&fixed.loops);
        }
    }
}
