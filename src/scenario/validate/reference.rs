//! `[reference]` → [`ReferenceKind`]: each kind's values checked, waypoints solved, a
//! table's spline built. Errors name the key (and a table's CSV line).

use super::Checker;
use crate::math::Short;
use crate::reference::spline::SplineError;
use crate::reference::{FigureEight, Helix, ReferenceKind, Rows, Setpoint, Table, TableError};
use crate::reference::{WaypointError, Waypoints};
use crate::scenario::raw::RawReference;
use crate::scenario::ScenarioError;
use std::sync::Arc;

/// The reference `raw` describes.
pub(super) fn reference(c: &Checker, raw: RawReference) -> Result<ReferenceKind, ScenarioError> {
    Ok(match raw {
        RawReference::Helix {
            center_m,
            radius_m,
            angular_rate_rad_s,
            climb_rate_m_s,
            yaw_offset_rad,
            yaw_amplitude_rad,
            yaw_angular_rate_rad_s,
        } => ReferenceKind::Helix(Helix {
            center_m: c.each("reference.center_m", &center_m, Checker::finite)?,
            radius_m: c.non_negative("reference.radius_m", radius_m)?,
            angular_rate_rad_s: c.finite("reference.angular_rate_rad_s", angular_rate_rad_s)?,
            climb_rate_m_s: c.finite("reference.climb_rate_m_s", climb_rate_m_s)?,
            yaw_offset_rad: c.finite("reference.yaw_offset_rad", yaw_offset_rad)?,
            yaw_amplitude_rad: c.finite("reference.yaw_amplitude_rad", yaw_amplitude_rad)?,
            yaw_angular_rate_rad_s: c
                .finite("reference.yaw_angular_rate_rad_s", yaw_angular_rate_rad_s)?,
        }),
        RawReference::FigureEight {
            center_m,
            amplitude_m,
            angular_rate_rad_s,
            climb_rate_m_s,
            yaw_rad,
        } => ReferenceKind::FigureEight(FigureEight {
            center_m: c.each("reference.center_m", &center_m, Checker::finite)?,
            amplitude_m: c.non_negative("reference.amplitude_m", amplitude_m)?,
            angular_rate_rad_s: c.finite("reference.angular_rate_rad_s", angular_rate_rad_s)?,
            climb_rate_m_s: c.finite("reference.climb_rate_m_s", climb_rate_m_s)?,
            yaw_rad: c.finite("reference.yaw_rad", yaw_rad)?,
        }),
        RawReference::Waypoints {
            times_s,
            positions_m,
            yaw_rad,
        } => ReferenceKind::Waypoints(c.waypoints(&times_s, &positions_m, yaw_rad)?),
        RawReference::Csv { .. } => {
            return Err(c.fail(
                "reference.path",
                "a CSV reference is read when its scenario file is loaded (`helictl run FILE`, \
                 `helictl.Scenario.load`); scenario text given directly holds the rows \
                 as kind = \"table\""
                    .to_string(),
            ))
        }
        RawReference::Table {
            t_s,
            position_m,
            yaw_rad,
            smoothing_s,
            ..
        } => {
            let rows = Rows {
                t_s,
                position_m,
                yaw_rad,
            };
            ReferenceKind::Table(c.table(rows, smoothing_s.unwrap_or(0.0))?)
        }
        RawReference::Setpoint {
            position_m,
            yaw_rad,
        } => ReferenceKind::Setpoint(Setpoint {
            position_m: c.each("reference.position_m", &position_m, Checker::finite)?,
            yaw_rad: c.finite("reference.yaw_rad", yaw_rad)?,
        }),
    })
}

impl Checker<'_> {
    /// `[reference]` of kind `waypoints`: finite values, one yaw per waypoint (none: 0),
    /// strictly increasing times, and the solved trajectory.
    fn waypoints(
        &self,
        times_s: &[f64],
        positions_m: &[[f64; 3]],
        yaw_rad: Vec<f64>,
    ) -> Result<Waypoints, ScenarioError> {
        let yaw = if yaw_rad.is_empty() {
            vec![0.0; times_s.len()]
        } else {
            yaw_rad
        };
        for (i, p) in positions_m.iter().enumerate() {
            self.each(&format!("reference.positions_m[{i}]"), p, Self::finite)?;
        }
        for (i, y) in yaw.iter().enumerate() {
            self.finite(&format!("reference.yaw_rad[{i}]"), *y)?;
        }
        Waypoints::new(times_s, positions_m, &yaw).map_err(|e| {
            let key = match e {
                WaypointError::Times(i) => format!("reference.times_s[{i}]"),
                WaypointError::Lengths if positions_m.len() != times_s.len() => {
                    "reference.positions_m".to_string()
                }
                WaypointError::Lengths => "reference.yaw_rad".to_string(),
                WaypointError::Count(_) | WaypointError::Singular { .. } => {
                    "reference.times_s".to_string()
                }
            };
            self.fail(&key, e.to_string())
        })
    }

    /// `[reference]` of kind `table`: the spline through its rows (errors name the row; a
    /// CSV file's lines were checked when it was read, `parse_csv`).
    fn table(&self, rows: Rows, smoothing_s: f64) -> Result<Arc<Table>, ScenarioError> {
        let span = match (rows.t_s.first(), rows.t_s.last()) {
            (Some(a), Some(b)) if b > a => b - a,
            _ => f64::INFINITY,
        };
        if !(smoothing_s.is_finite() && smoothing_s >= 0.0 && smoothing_s < span) {
            return Err(self.fail(
                "reference.smoothing_s",
                format!(
                    "must be ≥ 0 s and shorter than the rows' span ({} s), got {}",
                    Short(span),
                    Short(smoothing_s)
                ),
            ));
        }
        if rows.position_m.len() != rows.t_s.len() {
            return Err(self.fail(
                "reference.position_m",
                format!(
                    "{} positions for {} times",
                    rows.position_m.len(),
                    rows.t_s.len()
                ),
            ));
        }
        Table::smoothed(&rows, smoothing_s)
            .map(Arc::new)
            .map_err(|e| {
                let key = match &e {
                    TableError::Spline(SplineError::Sites { index }) => {
                        format!("reference.t_s[{index}]")
                    }
                    TableError::Spline(SplineError::Value { index }) => {
                        format!("reference.position_m[{index}]")
                    }
                    TableError::YawCount { .. } => "reference.yaw_rad".to_string(),
                    _ => "reference.t_s".to_string(),
                };
                self.fail(&key, e.to_string())
            })
    }
}
