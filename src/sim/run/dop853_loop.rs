//! The Dop853 loop: continuous-time control, one integration over the horizon landing on
//! every log time (and every grid point of in-loop turbulence).

use super::{log_sample, Points, Rhs, RunResult, SimulationSettings, Sink};
use crate::math::Short;
use crate::sim::closed_loop::LoopState;
use crate::sim::dop853::{Dop853, Dop853Error, Dop853Settings};
use crate::sim::{ClosedLoop, Flow, RunStatus, StopCause};
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim};

/// The constrained error nearest its barrier at (`t_s`, `y`), as "e4[z] at 99.97 % of kb":
/// a barrier approached so closely that the weights C = 1/(kb² − e²) make the right-hand
/// side too stiff to integrate explains a step-size underflow.
fn closest_barrier<D: Dim>(cl: &ClosedLoop, t_s: f64, y: &LoopState<D>) -> Option<String>
where
    DefaultAllocator: Allocator<D>,
{
    let (_, e) = cl.evaluate(t_s, y, None).ok()?;
    let usage = e.evaluation.telemetry.usage.to_array();
    let (i, u) = usage.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    let (name, _) = crate::control::layout::error_label(i);
    Some(format!("{name} at {:.4} % of kb", Short(u * 100.0)))
}

/// Dop853 with tolerances `rtol`, `atol` and at most `max_steps` steps, landing on every
/// output time (and every grid point of in-loop turbulence).
#[allow(clippy::too_many_arguments)]
pub(super) fn run_dop853<D: Dim>(
    cl: &ClosedLoop,
    y0: LoopState<D>,
    settings: &SimulationSettings,
    (rtol, atol, max_steps): (f64, f64, u32),
    lane: Option<&Rhs<'_, D>>,
    points: Points,
    result: &mut RunResult,
    sink: &mut Sink,
) where
    DefaultAllocator: Allocator<D>,
{
    // One integration over the horizon that lands exactly on every output time (no dense
    // output, no restarts: the last derivative and the step size carry over).
    let bias = cl.sensors.map(|s| s.bias);
    let dt = settings.output_interval_s;
    let n_out = (settings.horizon_s / dt).round().max(1.0) as u64;
    let mut solver = Dop853::new(
        0.0,
        y0,
        Dop853Settings {
            rtol,
            atol,
            max_steps: u64::from(max_steps),
        },
        0.0,
    );
    for k in 0..=n_out {
        let t = (k as f64 * dt).min(settings.horizon_s);
        if k > 0 {
            // To `target`; at a grid point (not a row) the landing point is a metrics point.
            let mut leg = |target: f64, grid: bool| -> Result<(), (f64, StopCause)> {
                advance_dop853(
                    cl,
                    &mut solver,
                    target,
                    lane,
                    &bias,
                    (points, &mut *sink),
                    result,
                )?;
                let y = solver.state();
                if grid && points.wants(false) {
                    let sample = log_sample(cl, target, y, None, bias.as_ref(), false)
                        .map_err(|cause| (target, cause))?;
                    if sink(&sample).is_break() {
                        return Err((target, StopCause::Aborted));
                    }
                }
                cl.reached(target, y);
                Ok(())
            };
            // In-loop turbulence: land on every grid point of its noise before `t` (the
            // metrics read each; one within a billionth of the log interval is `t` itself).
            let mut flown = Ok(());
            while let Some(grid) = cl.next_turbulence_grid_s().filter(|g| *g < t - 1e-9 * dt) {
                flown = leg(grid, true);
                if flown.is_err() {
                    break;
                }
            }
            if let Err((t_s, cause)) = flown.and_then(|()| leg(t, false)) {
                result.status = RunStatus::Stopped { t_s, cause };
                return;
            }
        }
        match log_sample(cl, t, solver.state(), None, bias.as_ref(), true) {
            Ok(s) if sink(&s).is_break() => {
                result.status = RunStatus::Stopped {
                    t_s: t,
                    cause: StopCause::Aborted,
                };
                return;
            }
            Ok(_) => {}
            Err(cause) => {
                result.status = RunStatus::Stopped { t_s: t, cause };
                return;
            }
        }
    }
}

/// Advances `solver` to `target`, handing every accepted point before it to `sink` (not
/// rows); the failure, with its time.
#[allow(clippy::too_many_arguments)]
fn advance_dop853<D: Dim>(
    cl: &ClosedLoop,
    solver: &mut Dop853<D>,
    target: f64,
    lane: Option<&Rhs<'_, D>>,
    bias: &Option<crate::model::PlantState>,
    (points, sink): (Points, &mut Sink),
    result: &mut RunResult,
) -> Result<(), (f64, StopCause)>
where
    DefaultAllocator: Allocator<D>,
{
    let mut point = |t: f64, y: &LoopState<D>| -> Result<(), StopCause> {
        if !points.wants(false) {
            return Ok(());
        }
        let sample = log_sample(cl, t, y, None, bias.as_ref(), false)?;
        match sink(&sample) {
            Flow::Continue(()) => Ok(()),
            Flow::Break(()) => Err(StopCause::Aborted),
        }
    };
    let advanced = solver.advance_observing(
        target,
        |t, y| match lane {
            Some(lane) => lane(t, y),
            None => cl.derivative(t, y, None, bias.as_ref()).map(|(d, _)| d),
        },
        // Every accepted step before the target, for the metrics.
        &mut point,
    );
    let stats = solver.stats();
    result.rhs_evaluations = stats.evaluations;
    result.steps = stats.accepted_steps;
    match advanced {
        Ok(()) => Ok(()),
        Err(Dop853Error::Rhs { t_s, error }) => Err((t_s, error)),
        Err(Dop853Error::StepSizeUnderflow { t_s }) => Err((
            t_s,
            StopCause::Integrator(format!(
                "step size underflow at t = {} s (a singularity or extreme stiffness ahead{})",
                Short(t_s),
                closest_barrier(cl, t_s, solver.state())
                    .map(|b| format!("; closest barrier: {b}"))
                    .unwrap_or_default()
            )),
        )),
        Err(Dop853Error::MaxSteps { t_s, max_steps }) => Err((
            t_s,
            StopCause::Integrator(format!(
                "Stopped at t = {}. Need more than {max_steps} steps (simulation.max_steps).",
                Short(t_s)
            )),
        )),
    }
}
