//! Closed-loop simulation: plant + controller as one state, integrated continuously
//! (adaptive Dop853) or as sampled-data control (fixed-step RK4 with a zero-order hold).
//!
//! * [`closed_loop`] — the one closed-loop state and its right-hand side;
//! * [`rk4`] — the owned fixed-step integrator;
//! * [`dop853`] — the owned adaptive integrator (Dormand–Prince 8(5,3));
//! * [`run`] — the simulation loop, stop conditions and the log;
//! * [`lanes`] — several sampled-data runs advanced together in SIMD lanes (Monte Carlo);
//! * [`replay`] — the open-loop plant driven by logged inputs.

pub mod closed_loop;
pub mod digital;
pub mod dop853;
pub mod lanes;
pub mod replay;
pub mod rk4;
pub mod run;
mod stop;

pub use closed_loop::{ClosedLoop, ClosedLoopState, CLOSED_LOOP_STATES};
pub use run::{
    simulate, simulate_reference, simulate_reference_with, simulate_with, Flow, Integrator,
    LogSample, RunResult, SimulationSettings, Sink,
};
pub use stop::{RunStatus, StopCause};
