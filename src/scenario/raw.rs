//! The scenario file as written: serde structs that mirror the TOML, with defaults from the
//! paper scenario and no unknown keys. [`parse`] turns text into these; `validate` checks
//! ranges and builds the typed [`super::Scenario`].

use super::error::ScenarioError;
use crate::disturbance::{Sinusoid, StepDisturbance};
use crate::model::HelicopterParams;
use crate::sim::digital::ActuatorLimits;
use serde::{Deserialize, Serialize};

mod controllers;
mod reference;
mod wind;

pub use controllers::{default_controllers, RawController, RawControllerEntry, RawGains, RawPid};
pub use reference::RawReference;
pub use wind::{RawTurbulence, RawWind, TurbulenceModel};

/// The whole file.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawScenario {
    /// Scenario name.
    pub name: Option<String>,
    /// `[plant]`: Table 1 and the force model.
    pub plant: HelicopterParams,
    /// `[initial]`.
    pub initial: RawInitial,
    /// `[reference]` (without `kind`: the default reference's kind, the paper's helix).
    #[serde(deserialize_with = "reference::reference_of_default_kind")]
    pub reference: RawReference,
    /// `[disturbance]`.
    pub disturbance: RawDisturbance,
    /// `[wind]` (absent: still air).
    pub wind: Option<RawWind>,
    /// `[controller_model]`: the controllers' model of the plant, as keys of `[plant]` that
    /// differ from it (model mismatch).
    pub controller_model: Option<toml::Table>,
    /// `[actuators]`: limits on what the plant receives.
    pub actuators: Option<ActuatorLimits>,
    /// `[sensors]`: bias and noise of what the controller reads.
    pub sensors: Option<RawSensors>,
    /// `[montecarlo]`: read by `helictl montecarlo` (`montecarlo::MonteCarloSpec`).
    pub montecarlo: Option<toml::Value>,
    /// `[controller]`.
    pub controller: RawController,
    /// `[[controllers]]`: the controllers a run flies, in order (absent: the paper pair,
    /// [`default_controllers`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controllers: Option<Vec<RawControllerEntry>>,
    /// `[simulation]`.
    pub simulation: RawSimulation,
    /// `[metrics]`.
    pub metrics: RawMetrics,
}

/// `[initial]`: the plant state at t = 0.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawInitial {
    /// P(0), m.
    pub position_m: [f64; 3],
    /// V(0), m/s.
    pub velocity_m_s: [f64; 3],
    /// (φ, θ, ψ)(0), rad.
    pub attitude_rad: [f64; 3],
    /// ω(0), rad/s.
    pub body_rate_rad_s: [f64; 3],
    /// T_M(0), N; `None` = m g.
    pub thrust_n: Option<f64>,
    /// T_M1(0), N/s.
    pub thrust_rate_n_s: f64,
}

impl Default for RawInitial {
    fn default() -> Self {
        Self {
            position_m: [2.0, 2.0, 1.5],
            velocity_m_s: [0.0; 3],
            attitude_rad: [0.0, 0.0, -0.1],
            body_rate_rad_s: [0.0; 3],
            thrust_n: None,
            thrust_rate_n_s: 0.0,
        }
    }
}

/// Sinusoid lists per axis.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawAxes {
    /// x-axis terms.
    pub x: Vec<Sinusoid>,
    /// y-axis terms.
    pub y: Vec<Sinusoid>,
    /// z-axis terms.
    pub z: Vec<Sinusoid>,
}

/// `[disturbance]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawDisturbance {
    /// d1 terms, m/s².
    pub force_m_s2: RawAxes,
    /// d2 terms, N·m.
    pub moment_n_m: RawAxes,
    /// Constants and steps.
    pub steps: Vec<StepDisturbance>,
}

/// `[sensors]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawSensors {
    /// Seed of the noise.
    pub seed: u64,
    /// Bias on P, m.
    pub position_bias_m: [f64; 3],
    /// Bias on V, m/s.
    pub velocity_bias_m_s: [f64; 3],
    /// Bias on (φ, θ, ψ), rad.
    pub attitude_bias_rad: [f64; 3],
    /// Bias on ω, rad/s.
    pub body_rate_bias_rad_s: [f64; 3],
    /// Noise standard deviation on P, m.
    pub position_noise_m: [f64; 3],
    /// Noise standard deviation on V, m/s.
    pub velocity_noise_m_s: [f64; 3],
    /// Noise standard deviation on (φ, θ, ψ), rad.
    pub attitude_noise_rad: [f64; 3],
    /// Noise standard deviation on ω, rad/s.
    pub body_rate_noise_rad_s: [f64; 3],
}

impl Default for RawDisturbance {
    fn default() -> Self {
        let p = crate::disturbance::SinusoidalDisturbance::paper();
        let axes = |a: [Vec<Sinusoid>; 3]| {
            let [x, y, z] = a;
            RawAxes { x, y, z }
        };
        Self {
            force_m_s2: axes(p.force_m_s2),
            moment_n_m: axes(p.moment_n_m),
            steps: Vec::new(),
        }
    }
}

/// Integrator names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RawIntegrator {
    /// Adaptive Dop853, continuous-time control.
    Dop853,
    /// Fixed-step RK4.
    Rk4,
}

/// `[simulation]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawSimulation {
    /// Final time, s.
    pub horizon_s: f64,
    /// Log rate, Hz.
    pub output_rate_hz: f64,
    /// Integrator.
    pub integrator: RawIntegrator,
    /// Dop853 relative tolerance.
    pub rtol: f64,
    /// Dop853 absolute tolerance.
    pub atol: f64,
    /// Dop853 step budget.
    pub max_steps: u32,
    /// RK4 step, s.
    pub step_s: f64,
    /// RK4 sampled-data controller rate, Hz (absent: continuous).
    pub controller_rate_hz: Option<f64>,
    /// Also run the proposed controller as sampled data at this rate (RK4, `step_s`) and
    /// report its difference from the continuous run (Dop853 only).
    pub compare_sampled_hz: Option<f64>,
    /// Computation delay in whole controller samples (RK4 sampled data only).
    pub delay_samples: u32,
}

impl Default for RawSimulation {
    fn default() -> Self {
        Self {
            horizon_s: 60.0,
            output_rate_hz: 100.0,
            integrator: RawIntegrator::Dop853,
            rtol: 1e-9,
            atol: 1e-9,
            max_steps: 10_000_000,
            step_s: 1e-3,
            controller_rate_hz: None,
            compare_sampled_hz: None,
            delay_samples: 0,
        }
    }
}

/// `[metrics]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawMetrics {
    /// s.
    pub settling_time_s: f64,
    /// m.
    pub tolerance_m: f64,
}

impl Default for RawMetrics {
    fn default() -> Self {
        Self {
            settling_time_s: 20.0,
            tolerance_m: 0.01,
        }
    }
}

fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Parses TOML text into [`RawScenario`]; errors name the dotted path and line.
pub fn parse(text: &str) -> Result<RawScenario, ScenarioError> {
    let de = toml::Deserializer::parse(text).map_err(|e| {
        // The text the error points at (a duplicate key names itself), kept short.
        let near = e
            .span()
            .and_then(|s| text.get(s))
            .map(|t| t.trim())
            .filter(|t| !t.is_empty() && t.len() <= 60 && !t.contains('\n'))
            .map(|t| format!(" `{t}`"))
            .unwrap_or_default();
        ScenarioError {
            path: String::new(),
            line: e.span().map(|s| line_of_offset(text, s.start)),
            message: format!("invalid TOML: {}{near}", e.message()),
        }
    })?;
    let raw: RawScenario = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        ScenarioError {
            line: inner
                .span()
                .map(|s| line_of_offset(text, s.start))
                .or_else(|| super::error::locate(text, &path)),
            path: if path == "." { String::new() } else { path },
            message: inner.message().to_string(),
        }
    })?;
    exact_lengths(text, &raw)?;
    Ok(raw)
}

/// Refuses an array longer than its key takes (serde fills `[f64; 3]` from the first three
/// elements and drops the rest): every array of the file is compared, path by path, with
/// the same array of the scenario as read back.
fn exact_lengths(text: &str, raw: &RawScenario) -> Result<(), ScenarioError> {
    let (Ok(user), Ok(back)) = (text.parse::<toml::Table>(), toml::Table::try_from(raw)) else {
        return Ok(());
    };
    fn walk(user: &toml::Value, back: &toml::Value, path: &str) -> Option<(String, usize, usize)> {
        match (user, back) {
            (toml::Value::Table(u), toml::Value::Table(b)) => u.iter().find_map(|(k, v)| {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                b.get(k).and_then(|bv| walk(v, bv, &p))
            }),
            (toml::Value::Array(u), toml::Value::Array(b)) => {
                if u.len() != b.len() {
                    return Some((path.to_string(), u.len(), b.len()));
                }
                u.iter()
                    .zip(b)
                    .enumerate()
                    .find_map(|(i, (x, y))| walk(x, y, &format!("{path}[{i}]")))
            }
            _ => None,
        }
    }
    match walk(&toml::Value::Table(user), &toml::Value::Table(back), "") {
        Some((path, got, takes)) => Err(ScenarioError {
            line: super::error::locate(text, &path),
            path,
            message: format!("has {got} elements; it takes {takes}"),
        }),
        None => Ok(()),
    }
}
