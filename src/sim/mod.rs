//! Closed-loop simulation: plant + controller as one state, integrated continuously
//! (adaptive Dop853) or as sampled-data control (fixed-step RK4 with a zero-order hold).
//!
//! * [`closed_loop`] — the one closed-loop state and its right-hand side;
//! * [`rk4`] — the owned fixed-step integrator;
//! * [`run`] — the simulation loop, stop conditions and the log;
//! * [`replay`] — the open-loop plant driven by logged inputs.

pub mod closed_loop;
pub mod digital;
pub mod replay;
pub mod rk4;
pub mod run;
mod stop;

/// A Dop853 solver with helictl's settings: the classic step-size controller (safety 0.9,
/// factors 1/3..6), the step up to the whole span, and no stiffness test (stiffness costs
/// steps here; it is not a failure). `initial_step` 0 lets the solver choose.
#[allow(clippy::too_many_arguments)]
pub(crate) fn dop853<const N: usize, F>(
    system: F,
    t_end: f64,
    output_interval: f64,
    y0: nalgebra::SVector<f64, N>,
    rtol: f64,
    atol: f64,
    max_steps: u32,
    output: ode_solvers::OutputType,
    initial_step: f64,
) -> ode_solvers::Dop853<f64, nalgebra::SVector<f64, N>, F>
where
    F: ode_solvers::System<f64, nalgebra::SVector<f64, N>>,
{
    ode_solvers::Dop853::from_param(
        system,
        0.0,
        t_end,
        output_interval,
        y0,
        rtol,
        atol,
        0.9,
        0.0,
        0.333,
        6.0,
        t_end,
        initial_step,
        max_steps,
        u32::MAX,
        output,
    )
}

pub use closed_loop::{ClosedLoop, ClosedLoopState, CLOSED_LOOP_STATES};
pub use run::{simulate, simulate_with, Integrator, LogSample, RunResult, SimulationSettings};
pub use stop::{RunStatus, StopCause};
