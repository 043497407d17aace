//! Your own controller on the paper's plant, scenario and metrics, through the whole
//! command line.
//!
//! `PolePlacement` is textbook feedback linearization: the chain of integrators of
//! Eq. (6) (ẋ1 = x2, ẋ2 = x3 + d1, ẋ3 = x4, ẋ4 = u1 − …, ẋ5 = x6, ẋ6 = u2 + …) closed by
//! linear state feedback with every pole at −p, and nothing else — no disturbance
//! observers, no barriers, no filters (the built-in `kind = "linear"` adds the paper's
//! observers). This binary registers it as the kind `pole-placement` and is then `helictl`
//! itself: a scenario lists it in `[[controllers]]` beside the BLF, and `run`, `montecarlo`,
//! `plot` and `check` fly it with every metric, verdict and figure.
//!
//! `cargo run --release --example own_controller -- run examples/own_controller.toml --out own`
//! (the scenario sets `p_per_s`: faster poles shrink the error the unobserved disturbance
//! leaves, and demand larger inputs).

use helictl::control::BarrierBounds;
use helictl::control::{ControlError, Controller, Evaluation, Measurement, Telemetry};
use helictl::linearization::{ExtendedInput, Linearization};
use helictl::model::HelicopterParams;
use helictl::reference::ReferenceSample;
use helictl::scenario::registry::toml;
use helictl::scenario::{OwnController, Registry, Scenario};
use std::process::ExitCode;

/// Linear state feedback on the linearized outputs, poles at −p (position) and −q (yaw).
pub struct PolePlacement {
    /// The controller's model of the helicopter.
    params: HelicopterParams,
    /// Bounds the metrics measure usage against (the scenario's kb).
    bounds: BarrierBounds,
    /// u1 = −(k[0] x1 + k[1] x2 + k[2] x3 + k[3] x4): (s + p)⁴ = s⁴ + 4p s³ + 6p² s² + 4p³ s + p⁴.
    k: [f64; 4],
    /// u2 = −(c[0] x5 + c[1] x6): (s + q)².
    c: [f64; 2],
}

impl PolePlacement {
    pub fn new(
        params: HelicopterParams,
        bounds: BarrierBounds,
        p_per_s: f64,
        q_per_s: f64,
    ) -> Self {
        let p = p_per_s;
        Self {
            params,
            bounds,
            k: [p.powi(4), 4.0 * p.powi(3), 6.0 * p * p, 4.0 * p],
            c: [q_per_s * q_per_s, 2.0 * q_per_s],
        }
    }
}

impl Controller for PolePlacement {
    fn name(&self) -> &str {
        "pole-placement"
    }

    /// No states of its own.
    fn states(&self) -> usize {
        0
    }

    fn initial_state(
        &self,
        _t_s: f64,
        _measurement: &Measurement,
        _reference: &ReferenceSample,
        _state: &mut [f64],
    ) -> Result<(), ControlError> {
        Ok(())
    }

    fn evaluate(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        _state: &[f64],
        _applied: Option<&ExtendedInput>,
        _derivative: &mut [f64],
    ) -> Result<Evaluation, ControlError> {
        // Eq. (5)–(6) at the measured state: x1..x6 and the affine map [u1; u2] = F + G [T_M2; τ].
        let lin = Linearization::new(
            &self.params,
            &measurement.plant,
            &measurement.thrust,
            reference,
        )?;
        let x = &lin.outputs;
        let k = &self.k;
        let u1 = -(x.x1 * k[0] + x.x2 * k[1] + x.x3 * k[2] + x.x4 * k[3]);
        let u2 = -(self.c[0] * x.x5 + self.c[1] * x.x6);
        Ok(Evaluation {
            command: lin.inverse(&u1, u2)?,
            telemetry: Telemetry::of_outputs(*x, &self.bounds),
        })
    }
}

/// The `pole-placement` kind: `[controllers.params]` may set `p_per_s` (the position
/// poles' rate, default 1.5) and `q_per_s` (yaw, default 2 p); anything else is refused.
pub fn pole_placement(scenario: &Scenario, params: &toml::Table) -> Result<OwnController, String> {
    let rate = |key: &str, default: f64| -> Result<f64, String> {
        match params.get(key) {
            None => Ok(default),
            Some(v) => match v.as_float().or_else(|| v.as_integer().map(|i| i as f64)) {
                Some(x) if x.is_finite() && x > 0.0 && x <= 100.0 => Ok(x),
                _ => Err(format!("{key} must be a number in (0, 100] 1/s, got {v}")),
            },
        }
    };
    if let Some(key) = params.keys().find(|k| *k != "p_per_s" && *k != "q_per_s") {
        return Err(format!(
            "unknown key `{key}` (pole-placement takes p_per_s, q_per_s)"
        ));
    }
    let p = rate("p_per_s", 1.5)?;
    let q = rate("q_per_s", 2.0 * p)?;
    Ok(Box::new(PolePlacement::new(
        scenario.controller.model,
        scenario.controller.gains.bounds,
        p,
        q,
    )))
}

/// The whole `helictl` command line, with the `pole-placement` kind besides the built-in
/// ones: `cargo run --release --example own_controller -- run examples/own_controller.toml`.
fn main() -> ExitCode {
    match Registry::new().with("pole-placement", pole_placement) {
        Ok(registry) => helictl::cli::main_with(registry),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
