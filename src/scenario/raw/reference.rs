//! `[reference]` as written: the kinds of reference and their defaults (the paper's helix).

use serde::{Deserialize, Serialize};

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
    /// file): read when the file is loaded ([`crate::scenario::read_scenario_file`]) and kept in the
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
pub(super) fn reference_of_default_kind<'de, D: serde::Deserializer<'de>>(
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
