//! `[simulation]` → the integrator and the run's settings: RK4 steps that land on the log
//! and the controller samples, Dop853's tolerances, the computation delay, and the
//! sampled-data run a continuous one is compared with.

use super::Checker;
use crate::math::Short;
use crate::scenario::raw::{RawIntegrator, RawSimulation};
use crate::scenario::ScenarioError;
use crate::sim::{Integrator, SimulationSettings};

/// What `[simulation]` settles.
pub(super) struct Simulation {
    /// The horizon, the log interval and the integrator.
    pub(super) settings: SimulationSettings,
    /// Whether the controller is sampled (RK4 with `controller_rate_hz`).
    pub(super) sampled_data: bool,
    /// The sampled-data run to compare a Dop853 run with (`compare_sampled_hz`), if asked.
    pub(super) sampled_comparison: Option<SimulationSettings>,
    /// The RK4 step the in-loop turbulence grid must be a whole number of, when RK4 flies.
    pub(super) grid_step_s: Option<f64>,
}

/// `[simulation]`, checked.
pub(super) fn simulation(c: &Checker, s: &RawSimulation) -> Result<Simulation, ScenarioError> {
    let horizon_s = c.positive("simulation.horizon_s", s.horizon_s)?;
    let output_rate_hz = c.positive("simulation.output_rate_hz", s.output_rate_hz)?;
    let integrator = match s.integrator {
        RawIntegrator::Dop853 => {
            if s.controller_rate_hz.is_some() {
                return Err(c.fail(
                    "simulation.controller_rate_hz",
                    "has no effect with integrator = \"dop853\" (continuous-time control): set integrator = \"rk4\" for sampled-data control, or remove it".into(),
                ));
            }
            let rtol = c.positive("simulation.rtol", s.rtol)?;
            if rtol < 1e-14 {
                return Err(c.fail(
                    "simulation.rtol",
                    format!(
                        "{} is below what double precision can deliver (≥ 1e-14)",
                        Short(rtol)
                    ),
                ));
            }
            Integrator::Dop853 {
                rtol,
                atol: c.positive("simulation.atol", s.atol)?,
                max_steps: s.max_steps,
            }
        }
        RawIntegrator::Rk4 => rk4(
            c,
            s.step_s,
            output_rate_hz,
            s.controller_rate_hz,
            "simulation.controller_rate_hz",
        )?,
    };
    let sampled_data = integrator.is_sampled();
    let integrator = match integrator {
        Integrator::Rk4 {
            step_s,
            controller_period_steps,
            ..
        } => Integrator::Rk4 {
            step_s,
            controller_period_steps,
            delay_samples: s.delay_samples,
        },
        _ if s.delay_samples > 0 => {
            return Err(c.fail(
                "simulation.delay_samples",
                crate::sim::run::DELAY_NEEDS_SAMPLES.into(),
            ))
        }
        other => other,
    };
    if let Some((field, why)) = integrator.refusal() {
        return Err(c.fail(&format!("simulation.{field}"), why));
    }
    let sampled_comparison = match s.compare_sampled_hz {
        None => None,
        Some(rate) => {
            if s.integrator != RawIntegrator::Dop853 {
                return Err(c.fail(
                    "simulation.compare_sampled_hz",
                    "compares a sampled-data run with the continuous one: it needs integrator = \"dop853\"".into(),
                ));
            }
            Some(SimulationSettings {
                horizon_s,
                output_interval_s: 1.0 / output_rate_hz,
                integrator: rk4(
                    c,
                    s.step_s,
                    output_rate_hz,
                    Some(rate),
                    "simulation.compare_sampled_hz",
                )?,
            })
        }
    };

    Ok(Simulation {
        settings: SimulationSettings {
            horizon_s,
            output_interval_s: 1.0 / output_rate_hz,
            integrator,
        },
        sampled_data,
        sampled_comparison,
        grid_step_s: (matches!(s.integrator, RawIntegrator::Rk4) || s.compare_sampled_hz.is_some())
            .then_some(s.step_s),
    })
}

/// RK4 settings: the log interval and the controller period must be whole numbers of steps.
fn rk4(
    c: &Checker,
    step_s: f64,
    output_rate_hz: f64,
    controller_rate_hz: Option<f64>,
    rate_path: &str,
) -> Result<Integrator, ScenarioError> {
    let step_s = c.positive("simulation.step_s", step_s)?;
    let whole = |n: f64| (n - n.round()).abs() <= 1e-9 && n.round() >= 1.0;
    if !whole(1.0 / (output_rate_hz * step_s)) {
        return Err(c.fail(
            "simulation.output_rate_hz",
            format!(
                "{} Hz must divide the RK4 rate 1/step_s = {} Hz",
                Short(output_rate_hz),
                Short(1.0 / step_s)
            ),
        ));
    }
    let controller_period_steps = match controller_rate_hz {
        None => None,
        Some(rate) => {
            let rate = c.positive(rate_path, rate)?;
            let n = 1.0 / (rate * step_s);
            if !whole(n) {
                return Err(c.fail(
                    rate_path,
                    format!(
                        "{} Hz must divide the RK4 rate 1/step_s = {} Hz (a whole number of steps per sample)",
                        Short(rate),
                        Short(1.0 / step_s)
                    ),
                ));
            }
            Some(n.round() as u32)
        }
    };
    Ok(Integrator::Rk4 {
        step_s,
        controller_period_steps,
        delay_samples: 0,
    })
}
