//! The wind figure: the air a run flew through (total wind, turbulence, airspeed, altitude),
//! drawn when the scenario has a `[wind]`.

use super::figures::{Content, Spec};
use super::panels::Panel;
use super::{controller_color, RunDirectory, DESIRED, ESTIMATE, PROPOSED};
use anyhow::Result;

/// The wind figure's file stem.
pub const WIND_FIGURE: &str = "fig14_wind";

/// Whether `run` flew through a `[wind]` and logged it (directories written before the wind
/// columns have none to draw).
pub fn has_wind(run: &RunDirectory) -> bool {
    let declared =
        toml::from_str::<toml::Table>(&run.scenario_toml).is_ok_and(|t| t.contains_key("wind"));
    declared && run.primary_run().col("windx_m_s").is_ok()
}

/// Wind and turbulence the primary controller met (they depend on where it flew), and
/// every controller's airspeed and altitude.
pub(super) fn wind_spec(run: &RunDirectory) -> Result<Spec> {
    let p = run.primary_run();
    let tp = p.t()?;
    let three = |title: &str, label: &str, names: [(&str, &str); 3]| -> Result<Panel> {
        let mut panel = Panel::over_time(title, label);
        for ((name, legend), color) in names.iter().zip([PROPOSED, ESTIMATE, DESIRED]) {
            panel = panel.line(*legend, tp, p.col(name)?.to_vec(), color);
        }
        Ok(panel)
    };
    let both = |title: &str, label: &str, name: &str| -> Result<Panel> {
        let mut panel = Panel::over_time(title, label);
        for (i, t) in run.runs.iter().enumerate() {
            panel = panel.line(
                t.controller.as_str(),
                t.t()?,
                t.col(name)?.to_vec(),
                controller_color(i),
            );
        }
        Ok(panel)
    };
    let panels = vec![
        three(
            "total wind, earth axes (z points down)",
            "wind [m/s]",
            [
                ("windx_m_s", "x"),
                ("windy_m_s", "y"),
                ("windz_m_s", "z (down)"),
            ],
        )?,
        three(
            "turbulence: u along the mean wind, v across it, w up",
            "turbulence [m/s]",
            [
                ("turbu_m_s", "u"),
                ("turbv_m_s", "v"),
                ("turbw_m_s", "w (up)"),
            ],
        )?,
        both("airspeed |V − wind|", "airspeed [m/s]", "airspeed_m_s")?,
        both("altitude above ground", "altitude [m]", "altitude_m")?,
    ];
    Ok(Spec {
        title: format!("Wind along the flight of {}", p.controller),
        content: Content::Grid { panels, cols: 2 },
    })
}
