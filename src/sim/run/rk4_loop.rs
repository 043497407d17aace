//! The sampled-data RK4 loop (continuous-time control too, with no controller period): a
//! controller sample every `period` steps, its command held (zero-order hold) after the
//! computation delay and the rate limits, the log at the output rate.

use super::grid::{DelayLine, Grid};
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
/// in samples.
pub(super) fn run_rk4<D: Dim>(
    cl: &ClosedLoop,
    mut y: LoopState<D>,
    settings: &SimulationSettings,
    (h, period, delay): (f64, Option<u32>, u32),
    points: Points,
    result: &mut RunResult,
    sink: &mut Sink,
) where
    DefaultAllocator: Allocator<D>,
{
    let grid = Grid::new(settings, h, period);
    let mut hold: Option<Command> = None;
    let mut pending = DelayLine::new(delay, Command::Extended(ExtendedInput::default()));
    let mut noise = cl.sensors.as_ref().map(SensorNoise::new);
    let mut previous_rotor: Option<crate::model::RotorInputs> = None;
    let mut offset = cl.sensors.map(|s| s.bias);
    let mut evaluations = 0u64;
    for k in 0..=grid.steps {
        let t = grid.t_s(k);
        // The closed loop at (t, y) as the plant flies it: the sample for the sink and the
        // first RK4 stage of the step from here.
        let mut here: Option<(LoopState<D>, Evaluated)> = None;
        if let Some(period_s) = grid.period_s().filter(|_| grid.is_sample(k)) {
            if let Some(n) = noise.as_mut() {
                offset = Some(n.next_offset());
            }
            evaluations += 1;
            match sample_command(cl, t, &mut y, offset.as_ref(), period_s) {
                Ok((command, evaluated)) => {
                    let due = pending.push(command);
                    let (next, slewed) = slew(cl, y.as_slice(), &mut previous_rotor, due, period_s);
                    hold = Some(next);
                    if pending.delay() == 0 && !slewed {
                        here = evaluated;
                    }
                }
                Err(cause) => {
                    result.status = RunStatus::Stopped { t_s: t, cause };
                    break;
                }
            }
        }
        let row = grid.is_row(k);
        let wanted = points.wants(row);
        // The first stage of the step from here, and the sample when the sink wants it.
        let first = match here {
            Some((derivative, evaluated)) => Ok((derivative, Some(evaluated))),
            None if wanted => {
                evaluations += 1;
                cl.evaluate_with(t, &y, hold.as_ref(), offset.as_ref())
                    .map(|(derivative, e)| (derivative, Some(e)))
            }
            None => {
                evaluations += 1;
                cl.derivative(t, &y, hold.as_ref(), offset.as_ref())
                    .map(|(derivative, _)| (derivative, None))
            }
        };
        let (k1, here) = match first {
            Ok(first) => first,
            Err(cause) => {
                result.status = RunStatus::Stopped { t_s: t, cause };
                break;
            }
        };
        let handed = here.filter(|_| wanted);
        if handed.is_some_and(|e| sink(&logged(cl, t, &y, e, row)).is_break()) {
            result.status = RunStatus::Stopped {
                t_s: t,
                cause: StopCause::Aborted,
            };
            break;
        }
        if k == grid.steps {
            break;
        }
        let t_next = grid.t_s(k + 1);
        let step = rk4_step_between(t, t_next, &y, Some(&k1), |t, y| {
            evaluations += 1;
            cl.derivative(t, y, hold.as_ref(), offset.as_ref())
                .map(|(derivative, _)| derivative)
        });
        match step {
            Ok(next) => {
                y = next;
                cl.reached(t_next, &y);
            }
            Err(cause) => {
                result.status = RunStatus::Stopped { t_s: t, cause };
                break;
            }
        }
        result.steps += 1;
    }
    result.rhs_evaluations = evaluations;
}
