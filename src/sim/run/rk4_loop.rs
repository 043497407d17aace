//! The sampled-data RK4 loop (continuous-time control too, with no controller period): a
//! controller sample every `period` steps, its command held (zero-order hold) after the
//! computation delay and the rate limits, the log at the output rate.

use super::grid::{fly_grid, DelayLine, Grid, Lockstep};
use super::{logged, Points, RunResult, SimulationSettings, Sink};
use crate::control::Command;
use crate::linearization::ExtendedInput;
use crate::model::rotor::{body_torque_n_m, rotor_inputs_for_torque};
use crate::sim::closed_loop::{Evaluated, LoopState};
use crate::sim::digital::SensorNoise;
use crate::sim::rk4::rk4_step_between;
use crate::sim::{ClosedLoop, RunStatus, StopCause};
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim};

/// The command computed at a controller sample and, for a continuous-time controller, the
/// evaluation that computed it (the point's own when that command is applied at once). A
/// discrete-time controller's update changes its states in `y`.
#[allow(clippy::type_complexity)]
fn sample_command<D: Dim>(
    cl: &ClosedLoop,
    t_s: f64,
    y: &mut LoopState<D>,
    offset: Option<&crate::model::PlantState>,
    period_s: f64,
) -> Result<(Command, Option<(LoopState<D>, Evaluated)>), StopCause>
where
    DefaultAllocator: Allocator<D>,
{
    if cl.is_discrete() {
        return Ok((cl.sample_discrete(t_s, y, offset, period_s)?, None));
    }
    let evaluated = cl.evaluate_with(t_s, y, None, offset)?;
    Ok((
        Command::Extended(evaluated.1.evaluation.command),
        Some(evaluated),
    ))
}

/// `next` after the rate limits on (T_T, a, b), per sample: each moves from the previous
/// sample's by at most rate × period. An extended input's moment is turned into (T_T, a, b)
/// at this sample's T_M and back. Also whether the limits changed it.
pub(crate) fn slew(
    cl: &ClosedLoop,
    y: &[f64],
    previous_rotor: &mut Option<crate::model::RotorInputs>,
    next: Command,
    period_s: f64,
) -> (Command, bool) {
    let Some(limits) = cl.actuators.filter(|a| a.has_rotor_rate_limits()) else {
        return (next, false);
    };
    match next {
        Command::Rotor(cmd) => {
            let moved = limits.slew(&previous_rotor.unwrap_or(cmd), &cmd, period_s);
            *previous_rotor = Some(moved);
            (Command::Rotor(moved), moved != cmd)
        }
        Command::Extended(mut input) => {
            let thrust = y[crate::model::PlantState::DIM];
            let Ok(cmd) = rotor_inputs_for_torque(&cl.actuator_model, thrust, &input.torque_n_m)
            else {
                return (next, false);
            };
            let moved = limits.slew(&previous_rotor.unwrap_or(cmd), &cmd, period_s);
            *previous_rotor = Some(moved);
            input.torque_n_m = body_torque_n_m(&cl.actuator_model, &moved);
            (Command::Extended(input), moved != cmd)
        }
    }
}

/// Sampled-data (or plain) RK4 with step `h`, a controller `period` in steps and a `delay`
/// in samples: [`fly_grid`] over one [`ScalarRun`].
pub(super) fn run_rk4<D: Dim>(
    cl: &ClosedLoop,
    y: LoopState<D>,
    settings: &SimulationSettings,
    (h, period, delay): (f64, Option<u32>, u32),
    points: Points,
    result: &mut RunResult,
    sink: &mut Sink,
) where
    DefaultAllocator: Allocator<D>,
{
    let grid = Grid::new(settings, h, period);
    let mut run = ScalarRun::new(cl, y, grid, delay, (points, sink), result);
    fly_grid(&grid, &mut run);
    run.finish();
}

/// One run on the scalar path, any controller, any state dimension: the [`Lockstep`] parts
/// of `run_rk4` (and of each run of a batch whose held steps fly on lanes,
/// `sim::lanes::held`).
pub(crate) struct ScalarRun<'c, 's, 'k, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    cl: &'c ClosedLoop<'c>,
    grid: Grid,
    y: LoopState<D>,
    /// The first stage of the step from the current point.
    k1: LoopState<D>,
    /// The command held since the last sample.
    hold: Option<Command>,
    pending: DelayLine<Command>,
    noise: Option<SensorNoise>,
    previous_rotor: Option<crate::model::RotorInputs>,
    /// What the sensors add at this sample.
    offset: Option<crate::model::PlantState>,
    /// The closed loop at the current point as the plant flies it, when the sample computed
    /// it (its command applied at once).
    here: Option<(LoopState<D>, Evaluated)>,
    points: Points,
    sink: &'s mut Sink<'k>,
    result: &'s mut RunResult,
    evaluations: u64,
}

impl<'c, 's, 'k, D: Dim> ScalarRun<'c, 's, 'k, D>
where
    DefaultAllocator: Allocator<D>,
{
    /// `cl` from `y` on `grid`, its commands `delay` samples late, handing `sink` the
    /// `points` asked for.
    pub(crate) fn new(
        cl: &'c ClosedLoop<'c>,
        y: LoopState<D>,
        grid: Grid,
        delay: u32,
        (points, sink): (Points, &'s mut Sink<'k>),
        result: &'s mut RunResult,
    ) -> Self {
        Self {
            cl,
            grid,
            k1: y.clone(),
            y,
            hold: None,
            pending: DelayLine::new(delay, Command::Extended(ExtendedInput::default())),
            noise: cl.sensors.as_ref().map(SensorNoise::new),
            previous_rotor: None,
            offset: cl.sensors.map(|s| s.bias),
            here: None,
            points,
            sink,
            result,
            evaluations: 0,
        }
    }

    /// The result counts the right-hand sides evaluated.
    pub(crate) fn finish(self) {
        self.result.rhs_evaluations = self.evaluations;
    }

    /// The state at the point, the step's first stage from it and the command held: what
    /// the step's three held stages start from.
    pub(crate) fn held(&self) -> Option<(&LoopState<D>, &LoopState<D>, &Command)> {
        self.hold.as_ref().map(|h| (&self.y, &self.k1, h))
    }

    /// [`Lockstep::step`] whose stages were computed elsewhere, bit for bit its own: the
    /// state at `t_next_s`. True when the run's in-loop turbulence drew a grid point there.
    pub(crate) fn stepped(&mut self, next: LoopState<D>, t_next_s: f64) -> bool {
        self.evaluations += 3;
        self.y = next;
        self.result.steps += 1;
        self.cl.reached(t_next_s, &self.y)
    }

    fn stop(&mut self, t_s: f64, cause: StopCause) {
        self.result.status = RunStatus::Stopped { t_s, cause };
    }
}

impl<D: Dim> Lockstep for ScalarRun<'_, '_, '_, D>
where
    DefaultAllocator: Allocator<D>,
{
    fn flying(&self) -> bool {
        matches!(self.result.status, RunStatus::Completed)
    }

    fn sample(&mut self, k: u64) {
        let (cl, t) = (self.cl, self.grid.t_s(k));
        let period_s = self.grid.period_s().unwrap_or_default();
        if let Some(n) = self.noise.as_mut() {
            self.offset = Some(n.next_offset());
        }
        self.evaluations += 1;
        match sample_command(cl, t, &mut self.y, self.offset.as_ref(), period_s) {
            Ok((command, evaluated)) => {
                let due = self.pending.push(command);
                let (next, slewed) = slew(
                    cl,
                    self.y.as_slice(),
                    &mut self.previous_rotor,
                    due,
                    period_s,
                );
                self.hold = Some(next);
                if self.pending.delay() == 0 && !slewed {
                    self.here = evaluated;
                }
            }
            Err(cause) => self.stop(t, cause),
        }
    }

    fn point(&mut self, k: u64, _sampled: bool, row: bool) {
        let (cl, t) = (self.cl, self.grid.t_s(k));
        let wanted = self.points.wants(row);
        let (hold, offset) = (self.hold.as_ref(), self.offset.as_ref());
        // The first stage of the step from here, and the sample when the sink wants it.
        let evaluated = match self.here.take() {
            Some((k1, evaluated)) => {
                self.k1 = k1;
                evaluated
            }
            None if wanted => {
                self.evaluations += 1;
                match cl.evaluate_with(t, &self.y, hold, offset) {
                    Ok((k1, evaluated)) => {
                        self.k1 = k1;
                        evaluated
                    }
                    Err(cause) => return self.stop(t, cause),
                }
            }
            None => {
                self.evaluations += 1;
                match cl.derivative(t, &self.y, hold, offset) {
                    Ok((k1, _)) => self.k1 = k1,
                    Err(cause) => self.stop(t, cause),
                }
                return;
            }
        };
        if wanted && (self.sink)(&logged(cl, t, &self.y, evaluated, row)).is_break() {
            self.stop(t, StopCause::Aborted);
        }
    }

    fn step(&mut self, k: u64) {
        let (cl, t, t_next) = (self.cl, self.grid.t_s(k), self.grid.t_s(k + 1));
        let (hold, offset) = (self.hold.as_ref(), self.offset.as_ref());
        let mut evaluations = 0;
        let step = rk4_step_between(t, t_next, &self.y, Some(&self.k1), |t, y| {
            evaluations += 1;
            cl.derivative(t, y, hold, offset)
                .map(|(derivative, _)| derivative)
        });
        self.evaluations += evaluations;
        match step {
            Ok(next) => {
                self.y = next;
                cl.reached(t_next, &self.y);
                self.result.steps += 1;
            }
            Err(cause) => self.stop(t, cause),
        }
    }
}
