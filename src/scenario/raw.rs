//! The scenario file as written: serde structs that mirror the TOML, with defaults from the
//! paper scenario and no unknown keys. [`parse`] turns text into these; `validate` checks
//! ranges and builds the typed [`super::Scenario`].

use super::error::ScenarioError;
use crate::control::{BarrierBounds, BarrierKind, Eq28Form};
use crate::disturbance::{DiscreteGust, Drag, Severity, Shear, Sinusoid, StepDisturbance};
use crate::model::HelicopterParams;
use crate::sim::digital::ActuatorLimits;
use serde::{Deserialize, Serialize};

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
    #[serde(deserialize_with = "reference_of_default_kind")]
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

/// `[reference]`, selected by `kind`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RawReference {
    /// The paper's helix.
    Helix {
        /// (c_x, c_y, z0), m.
        #[serde(default = "helix_center")]
        center_m: [f64; 3],
        /// r, m.
        #[serde(default = "helix_radius")]
        radius_m: f64,
        /// ω, rad/s.
        #[serde(default = "helix_rate")]
        angular_rate_rad_s: f64,
        /// v_z, m/s.
        #[serde(default = "helix_climb")]
        climb_rate_m_s: f64,
        /// ψ_0, rad.
        #[serde(default)]
        yaw_offset_rad: f64,
        /// A, rad.
        #[serde(default = "helix_yaw_amplitude")]
        yaw_amplitude_rad: f64,
        /// ω_ψ, rad/s.
        #[serde(default = "helix_yaw_rate")]
        yaw_angular_rate_rad_s: f64,
    },
    /// A figure eight (lemniscate of Gerono) at constant yaw.
    FigureEight {
        /// (c_x, c_y, z0), m.
        #[serde(default = "helix_center")]
        center_m: [f64; 3],
        /// a, m: the eight spans 2a in x, a in y.
        #[serde(default = "helix_radius")]
        amplitude_m: f64,
        /// ω, rad/s: one eight per 2π/ω.
        #[serde(default = "eight_rate")]
        angular_rate_rad_s: f64,
        /// v_z, m/s.
        #[serde(default)]
        climb_rate_m_s: f64,
        /// ψ_0, rad.
        #[serde(default)]
        yaw_rad: f64,
    },
    /// Minimum-snap polynomials through timed waypoints.
    Waypoints {
        /// t of each waypoint, s (increasing).
        times_s: Vec<f64>,
        /// P of each waypoint, m.
        positions_m: Vec<[f64; 3]>,
        /// ψ of each waypoint, rad (empty: 0 at every one).
        #[serde(default)]
        yaw_rad: Vec<f64>,
    },
    /// A CSV file of rows `t_s,x_m,y_m,z_m[,psi_rad]` (`path` relative to the scenario
    /// file): read when the file is loaded ([`super::read_scenario_file`]) and kept in the
    /// scenario as the `table` it holds.
    Csv {
        /// The file, relative to the scenario's directory (or absolute).
        path: String,
    },
    /// Rows of a tabulated reference, joined by a quintic spline.
    Table {
        /// t of each row, s (strictly increasing).
        t_s: Vec<f64>,
        /// P of each row, m.
        position_m: Vec<[f64; 3]>,
        /// ψ of each row, rad (empty: 0 at every row).
        #[serde(default)]
        yaw_rad: Vec<f64>,
        /// The CSV file the rows were read from, as the scenario named it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        source: Option<String>,
        /// SHA-256 of that file's bytes.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        source_sha256: Option<String>,
        /// Time scale of the smoothing, s: waves faster than 1/τ rad/s are filtered out
        /// (`reference::spline`); absent or 0: the curve passes through every row.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        smoothing_s: Option<f64>,
    },
    /// Hold a point.
    Setpoint {
        /// m.
        position_m: [f64; 3],
        /// rad.
        #[serde(default)]
        yaw_rad: f64,
    },
}

fn helix_center() -> [f64; 3] {
    [0.0, 0.0, 5.0]
}
fn helix_radius() -> f64 {
    10.0
}
fn helix_rate() -> f64 {
    0.2
}
fn eight_rate() -> f64 {
    0.1
}
fn helix_climb() -> f64 {
    0.1
}
fn helix_yaw_amplitude() -> f64 {
    0.1
}
fn helix_yaw_rate() -> f64 {
    0.1
}

impl Default for RawReference {
    fn default() -> Self {
        RawReference::Helix {
            center_m: helix_center(),
            radius_m: helix_radius(),
            angular_rate_rad_s: helix_rate(),
            climb_rate_m_s: helix_climb(),
            yaw_offset_rad: 0.0,
            yaw_amplitude_rad: helix_yaw_amplitude(),
            yaw_angular_rate_rad_s: helix_yaw_rate(),
        }
    }
}

/// `[reference]`, its `kind` taken from the default reference when the table leaves it out
/// (a partial table changes only what it names, as every other table does).
fn reference_of_default_kind<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<RawReference, D::Error> {
    use serde::de::Error;
    let mut table = toml::Table::deserialize(d)?;
    if !table.contains_key("kind") {
        let default = toml::Table::try_from(RawReference::default()).map_err(D::Error::custom)?;
        if let Some(kind) = default.get("kind") {
            table.insert("kind".into(), kind.clone());
        }
    }
    // An internally tagged enum keeps no path inside itself: the error names the table.
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| D::Error::custom(e.message()))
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

/// `[wind]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawWind {
    /// Mean wind speed at 20 ft, m/s.
    pub speed_20ft_m_s: f64,
    /// Direction the wind blows toward, rad from +x toward +y.
    pub direction_rad: f64,
    /// z of the ground (z down), m.
    pub ground_z_m: f64,
    /// Shear profile.
    pub shear: Shear,
    /// `[wind.gust]`.
    pub gust: Option<DiscreteGust>,
    /// `[wind.turbulence]`.
    pub turbulence: Option<RawTurbulence>,
    /// `[wind.drag]`.
    pub drag: Drag,
}

impl Default for RawWind {
    fn default() -> Self {
        Self {
            speed_20ft_m_s: 0.0,
            direction_rad: 0.0,
            ground_z_m: 20.0,
            shear: Shear::None {},
            gust: None,
            turbulence: None,
            drag: Drag::default(),
        }
    }
}

/// `[wind.turbulence]`: Dryden, MIL-F-8785C.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawTurbulence {
    /// light, moderate, severe or from-mean-wind.
    pub severity: Severity,
    /// in-loop (following the flight) or series (drawn once before it).
    #[serde(default)]
    pub model: TurbulenceModel,
    /// Seed of the white noise.
    #[serde(default)]
    pub seed: u64,
    /// series: altitude the scales are taken at, m (default: above ground at the start).
    pub altitude_m: Option<f64>,
    /// series: speed the field is swept past at, m/s (default: the mean wind there, at
    /// least 1).
    pub transport_speed_m_s: Option<f64>,
    /// Interval of the noise grid (in-loop) or of the drawn series, s.
    #[serde(default = "turbulence_interval")]
    pub sample_interval_s: f64,
    /// in-loop: floor of the airspeed in the filters' time constants L/V, m/s.
    #[serde(default = "turbulence_min_airspeed")]
    pub min_airspeed_m_s: f64,
}

/// How turbulence meets the flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurbulenceModel {
    /// Shaping filters advanced with the run at its altitude and airspeed.
    #[default]
    InLoop,
    /// A series drawn once at one altitude and transport speed, read by time.
    Series,
}

fn turbulence_interval() -> f64 {
    0.01
}

fn turbulence_min_airspeed() -> f64 {
    1.0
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

/// `[controller]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawController {
    /// k1..k6.
    pub k: Vec<f64>,
    /// ε1..ε7.
    pub epsilon: Vec<f64>,
    /// λ1..λ4, s.
    pub lambda_s: Vec<f64>,
    /// l1, 1/s.
    pub l1_per_s: f64,
    /// l2, 1/s.
    pub l2_per_s: f64,
    /// Eq. (28) form.
    pub eq28: Eq28Form,
    /// Baseline Lyapunov terms.
    pub baseline: BarrierKind,
    /// `[controller.bounds]`.
    pub bounds: BarrierBounds,
}

impl Default for RawController {
    fn default() -> Self {
        let g = crate::control::BacksteppingGains::paper_scenario();
        Self {
            k: g.k.to_vec(),
            epsilon: g.epsilon.to_vec(),
            lambda_s: g.lambda_s.to_vec(),
            l1_per_s: g.l1_per_s,
            l2_per_s: g.l2_per_s,
            eq28: Eq28Form::Corrected,
            baseline: BarrierKind::Quadratic,
            bounds: g.bounds,
        }
    }
}

/// One `[[controllers]]` entry.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawControllerEntry {
    /// Directory name, legend and column of this controller in every output.
    pub name: String,
    /// What it is: `blf`, `backstepping`, `linear`, `cascade-pid` or a registered kind
    /// ([`super::registry`]).
    pub kind: String,
    /// Eq. (28) form (`blf` only; absent: `[controller].eq28`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eq28: Option<Eq28Form>,
    /// Lyapunov terms (`backstepping` only: `quadratic` or `unit`; absent:
    /// `[controller].baseline`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub barrier: Option<BarrierKind>,
    /// `linear` only: the rates p_i of the position chain's four poles −p_i, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poles_per_s: Option<Vec<f64>>,
    /// `linear` only: the rates of the yaw chain's two poles, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_poles_per_s: Option<Vec<f64>>,
    /// `[controllers.gains]`: gains of `[controller]` this controller sets otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<RawGains>,
    /// `[controllers.params]`: a registered kind's settings, read by its factory.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub params: Option<toml::Table>,
    /// `[controllers.pid]`: a `cascade-pid`'s gains and limits (each absent one its default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pid: Option<RawPid>,
}

/// `[controllers.pid]` of a `cascade-pid` (`control::CascadeGains`, `CascadeLimits`).
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawPid {
    /// K_p, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_per_s: Option<f64>,
    /// K_v, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_per_s: Option<f64>,
    /// K_vi, 1/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_integral_per_s2: Option<f64>,
    /// K_a, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude_per_s: Option<f64>,
    /// K_ψ, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_per_s: Option<f64>,
    /// K_ω, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_per_s: Option<f64>,
    /// K_ωi, 1/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_integral_per_s2: Option<f64>,
    /// Largest velocity correction, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_limit_m_s: Option<f64>,
    /// Largest acceleration correction, m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_limit_m_s2: Option<f64>,
    /// Largest slew rate of the acceleration command, m/s³.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jerk_limit_m_s3: Option<f64>,
    /// Largest roll and pitch command, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilt_limit_rad: Option<f64>,
    /// Largest body-rate command, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_limit_rad_s: Option<f64>,
    /// Thrust command range in multiples of m g.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_per_hover: Option<[f64; 2]>,
}

/// `[controllers.gains]`: any of `[controller]`'s gains (the barrier bounds are the
/// scenario's constraints, shared by every controller).
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawGains {
    /// k1..k6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<Vec<f64>>,
    /// ε1..ε7.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<Vec<f64>>,
    /// λ1..λ4, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda_s: Option<Vec<f64>>,
    /// l1, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l1_per_s: Option<f64>,
    /// l2, 1/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l2_per_s: Option<f64>,
}

/// The controllers of a scenario without `[[controllers]]`: the paper's pair, `blf` and
/// `backstepping`, configured by `[controller]`.
pub fn default_controllers() -> Vec<RawControllerEntry> {
    ["blf", "backstepping"]
        .into_iter()
        .map(|name| RawControllerEntry {
            name: name.into(),
            kind: name.into(),
            eq28: None,
            barrier: None,
            poles_per_s: None,
            yaw_poles_per_s: None,
            gains: None,
            params: None,
            pid: None,
        })
        .collect()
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
