//! A grid point: the closed loop as the plant flies it there, each lane's sample for its
//! sink, and the first RK4 stage of the step from there.

use super::sample::SampleLook;
use super::{Fixed, Flight};
use crate::control::Command;
use crate::num::LaneFlags;
use crate::num::{LaneCount, SupportedLaneCount};
use crate::sim::closed_loop::Evaluated;
use crate::sim::lanes::kernel::{self, LaneTimeSignals};
use crate::sim::lanes::out::{LanePoint, Out};
use crate::sim::lanes::{command_of, evaluate, evaluated_of_lane, lane_of, set_lane};
use crate::sim::run::logged as logged_sample;
use crate::sim::{ClosedLoopState, StopCause};

impl<const N: usize> Flight<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The closed loop at (`t_s`, y) as the plant flies it: the command at a sample
    /// (`sampled`), each lane's sample for its sink (a log row if `row`), and the first RK4
    /// stage (`k[0]`) of the step from here. A sink that asks to stop stops its lane.
    pub(super) fn log_point(
        &mut self,
        fixed: &Fixed<N>,
        t_s: f64,
        sampled: bool,
        row: bool,
        signals: &LaneTimeSignals<N>,
        out: &mut Out<N>,
    ) {
        let second = sampled && self.second_look(fixed);
        let look = if second {
            self.sample_commands(fixed, t_s, signals)
        } else {
            SampleLook::none()
        };
        let mut failed = LaneFlags::<N>::default();
        let held_lanes = (!sampled || second).then(|| kernel::input_of(&self.hold));
        // Between the rows of a sink that takes rows alone, no sample is built.
        let wanted = out.wants(row);
        let command = evaluate(
            &fixed.model,
            signals,
            &self.y,
            held_lanes.as_ref(),
            &mut failed,
            &mut self.k[0],
            wanted.then_some(&mut self.telemetry),
            fixed.imperfect(self.offset_lanes.as_ref(), self.turbulence.as_ref()),
        );
        // On the lanes, only a lane the scalar path computes has a sample of its own.
        let per_lane = matches!(out, Out::Sinks(..));
        if !per_lane {
            for sample in self.samples.iter_mut() {
                *sample = None;
            }
        }
        // Sinks that ask to stop stop their lanes after the loop (a stop inside it slows the
        // whole loop's code by several per cent).
        let mut broke = [false; N];
        for i in 0..N {
            if !self.alive[i] {
                continue;
            }
            if (!wanted || !per_lane) && !look.first_look[i] && !failed.failed(i) {
                self.results[i].rhs_evaluations += 1;
                if sampled && !second {
                    self.hold[i] = command_of(&command, i);
                }
                continue;
            }
            let y_i = lane_of(&self.y, i);
            let evaluated = if look.first_look[i] {
                self.sample_point(fixed, &look, signals, i)
            } else if failed.failed(i) {
                self.results[i].rhs_evaluations += 1;
                let hold_i = (!sampled || second).then_some(Command::Extended(self.hold[i]));
                match self.scalar_point(fixed, i, t_s, &y_i, hold_i) {
                    Ok(evaluated) => evaluated,
                    Err(cause) => {
                        self.stop(i, t_s, cause);
                        continue;
                    }
                }
            } else {
                self.results[i].rhs_evaluations += 1;
                let commanded = if sampled && !second {
                    command_of(&command, i)
                } else {
                    self.hold[i]
                };
                let run = &fixed.runs[i];
                evaluated_of_lane(run, &self.telemetry, &commanded, signals, i)
            };
            if sampled && !second {
                self.hold[i] = evaluated.evaluation.command;
            }
            if wanted {
                let cl = fixed.runs[i].closed_loop;
                let sample = logged_sample(cl, t_s, &y_i, evaluated, row);
                match out {
                    Out::Sinks(sinks, _) => broke[i] = sinks[i](&sample).is_break(),
                    Out::Lanes(_) => self.samples[i] = Some(sample),
                }
            }
        }
        for (i, _) in broke.iter().enumerate().filter(|(_, b)| **b) {
            self.stop(i, t_s, StopCause::Aborted);
        }
        if let Out::Lanes(sink) = out {
            sink.push(&LanePoint {
                t_s,
                y: &self.y,
                telemetry: &self.telemetry,
                lyapunov: fixed.lyapunov(&self.telemetry),
                alive: self.alive,
                scalar: &self.samples,
            });
        }
    }

    /// Lane `i`'s point when the sample's own evaluation is the point's (its command flies
    /// at once): that evaluation, its derivative the first RK4 stage.
    pub(super) fn sample_point(
        &mut self,
        fixed: &Fixed<N>,
        look: &SampleLook<N>,
        signals: &LaneTimeSignals<N>,
        i: usize,
    ) -> Evaluated {
        match look.scalar_first[i] {
            Some((derivative, evaluated)) => {
                set_lane(&mut self.k[0], i, &derivative);
                evaluated
            }
            None => {
                let first = lane_of(&self.k[1], i);
                set_lane(&mut self.k[0], i, &first);
                let own = command_of(&look.computed, i);
                let run = &fixed.runs[i];
                evaluated_of_lane(run, &self.telemetry_first, &own, signals, i)
            }
        }
    }

    /// Lane `i`'s point through the scalar path, which names the cause (or finds none).
    pub(super) fn scalar_point(
        &mut self,
        fixed: &Fixed<N>,
        i: usize,
        t_s: f64,
        y_i: &ClosedLoopState,
        hold: Option<Command>,
    ) -> Result<Evaluated, StopCause> {
        self.redone[i] += 1;
        let cl = fixed.runs[i].closed_loop;
        let (derivative, evaluated) =
            cl.evaluate_with(t_s, y_i, hold.as_ref(), self.offsets[i].as_ref())?;
        set_lane(&mut self.k[0], i, &derivative);
        Ok(evaluated)
    }
}
