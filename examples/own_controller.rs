//! Your own controller on the paper's plant, scenario and metrics.
//!
//! `PolePlacement` is textbook feedback linearization: the chain of integrators of
//! Eq. (6) (ẋ1 = x2, ẋ2 = x3 + d1, ẋ3 = x4, ẋ4 = u1 − …, ẋ5 = x6, ẋ6 = u2 + …) closed by
//! linear state feedback with every pole at −p, and nothing else — no disturbance
//! observers, no barriers, no filters. It flies the paper scenario next to the paper's BLF
//! controller, and both get the same metrics (`experiment::run_metrics_of`).
//!
//! `cargo run --release --example own_controller [-- P]` (P: the position poles' rate,
//! 1/s; default 1.5). Faster poles shrink the error the unobserved disturbance leaves,
//! and demand larger inputs.

use helictl::control::BarrierBounds;
use helictl::control::{
    ControlError, Controller, ControllerState, Evaluation, Measurement, Telemetry,
};
use helictl::experiment::{proposed_controller, run_metrics, run_metrics_of};
use helictl::linearization::{ExtendedInput, Linearization};
use helictl::model::HelicopterParams;
use helictl::output::metrics::RunMetrics;
use helictl::reference::ReferenceSample;
use helictl::scenario::Scenario;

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
    fn initial_state(
        &self,
        _t_s: f64,
        _measurement: &Measurement,
        _reference: &ReferenceSample,
    ) -> Result<ControllerState, ControlError> {
        Ok(ControllerState::zeros())
    }

    fn evaluate(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        _state: &ControllerState,
        _applied: Option<&ExtendedInput>,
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
            state_derivative: ControllerState::zeros(),
            telemetry: Telemetry::of_outputs(*x, &self.bounds),
        })
    }
}

fn row(name: &str, value: impl Fn(&RunMetrics) -> String, runs: &[&RunMetrics]) {
    let cells: Vec<String> = runs.iter().map(|m| format!("{:>16}", value(m))).collect();
    println!("{name:<44}{}", cells.join(""));
}

fn main() {
    let scenario = Scenario::paper();
    let p_per_s = match std::env::args().nth(1) {
        None => 1.5,
        Some(a) => match a.parse::<f64>() {
            Ok(p) if p > 0.0 => p,
            _ => {
                eprintln!("P must be a positive number (1/s), not {a:?}");
                std::process::exit(1);
            }
        },
    };
    let mine = PolePlacement::new(
        scenario.controller.model,
        scenario.controller.gains.bounds,
        p_per_s,
        2.0 * p_per_s,
    );
    let blf = proposed_controller(&scenario);
    let (m_mine, m_blf) = (
        run_metrics_of(&scenario, &mine),
        run_metrics(&scenario, &blf),
    );
    let runs = [&m_blf, &m_mine];
    // NaN (a run that stopped before the settling time) stays NaN.
    let worst = |a: [f64; 3]| {
        if a.iter().any(|v| v.is_nan()) {
            f64::NAN
        } else {
            a.iter().copied().fold(0.0, f64::max)
        }
    };
    row("", |m| m.controller.clone(), &runs);
    row("status", |m| m.status.to_string(), &runs);
    for m in runs {
        if let (Some(t), Some(reason)) = (m.stop_time_s, &m.stop_reason) {
            println!("  {} stopped at t = {t:.3} s: {reason}", m.controller);
        }
    }
    row(
        "max |e1| after settling (worst axis) [m]",
        |m| format!("{:.4}", worst(m.max_abs_e1_after_settling_m)),
        &runs,
    );
    row(
        "RMSE of e1 after settling (worst axis) [m]",
        |m| format!("{:.4}", worst(m.rmse_e1_after_settling_m)),
        &runs,
    );
    row(
        "peak velocity error (worst axis) [m/s]",
        |m| format!("{:.3}", worst(m.peak_velocity_error_m_s)),
        &runs,
    );
    row(
        "peak |φ|, |θ| [deg]",
        |m| {
            format!(
                "{:.1}, {:.1}",
                m.peak_attitude_rad[0].to_degrees(),
                m.peak_attitude_rad[1].to_degrees()
            )
        },
        &runs,
    );
    // The BLF's constrained errors are e1..e6 of its own design; this controller's are the
    // outputs x1..x6 (Telemetry::of_outputs), against the same bounds kb.
    row(
        "max usage |e|/kb (all constrained errors)",
        |m| format!("{:.3}", m.max_usage),
        &runs,
    );
}
