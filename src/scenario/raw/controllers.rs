//! `[controller]` and `[[controllers]]` as written: the BLF's gains and bounds, and the
//! controllers a scenario flies.

use crate::control::{BarrierBounds, BarrierKind, Eq28Form};
use serde::{Deserialize, Serialize};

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
    /// ([`crate::scenario::registry`]).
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
