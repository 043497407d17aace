//! `[wind]` → [`Wind`]: the mean wind, its shear, gust and drag, and the Dryden turbulence
//! (in the loop, or a series drawn over the horizon), with notes on what the flight will
//! leave outside the model.

use super::Checker;
use crate::disturbance::{
    Drag, DrydenFieldSpec, DrydenTurbulence, MeanWind, Severity, Shear, Turbulence, Wind,
};
use crate::math::Short;
use crate::scenario::error::ScenarioError;
use crate::scenario::raw::{RawTurbulence, RawWind, TurbulenceModel};

/// `[wind]` → [`Wind`], drawing the turbulence over the horizon.
pub(super) fn wind(
    c: &Checker,
    w: &RawWind,
    mass_kg: f64,
    z0_m: f64,
    horizon_s: f64,
    grid_step_s: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<Wind, ScenarioError> {
    c.non_negative("wind.speed_20ft_m_s", w.speed_20ft_m_s)?;
    c.finite("wind.direction_rad", w.direction_rad)?;
    c.finite("wind.ground_z_m", w.ground_z_m)?;
    match w.shear {
        Shear::None {} => {}
        Shear::Linear { gradient_per_s } => {
            c.finite("wind.shear.gradient_per_s", gradient_per_s)?;
        }
        Shear::Logarithmic { roughness_m } => {
            c.positive("wind.shear.roughness_m", roughness_m)?;
        }
    }
    if let Some(g) = &w.gust {
        c.non_negative("wind.gust.start_s", g.start_s)?;
        c.positive("wind.gust.rise_time_s", g.rise_time_s)?;
        c.each("wind.gust.amplitude_m_s", &g.amplitude_m_s, Checker::finite)?;
    }
    let d = &w.drag;
    c.positive("wind.drag.density_kg_m3", d.density_kg_m3)?;
    c.non_negative("wind.drag.drag_coefficient", d.drag_coefficient)?;
    c.each("wind.drag.area_m2", &d.area_m2, Checker::non_negative)?;
    c.each(
        "wind.drag.center_of_pressure_m",
        &d.center_of_pressure_m,
        Checker::finite,
    )?;
    let mean = MeanWind {
        speed_20ft_m_s: w.speed_20ft_m_s,
        direction_rad: w.direction_rad,
        shear: w.shear,
        ground_z_m: w.ground_z_m,
    };
    let turbulence = match &w.turbulence {
        None => None,
        Some(t) => Some(turbulence(
            c,
            w,
            t,
            &mean,
            z0_m,
            horizon_s,
            grid_step_s,
            notes,
        )?),
    };
    Ok(Wind::new(mean, w.gust, turbulence, Drag { mass_kg, ..*d }))
}

/// `[wind.turbulence]` → [`Turbulence`]: in the loop (the default), or a series drawn over
/// the horizon. `grid_step_s`: the RK4 step the in-loop grid must be a whole number of.
#[allow(clippy::too_many_arguments)]
fn turbulence(
    c: &Checker,
    w: &RawWind,
    t: &RawTurbulence,
    mean: &MeanWind,
    z0_m: f64,
    horizon_s: f64,
    grid_step_s: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<Turbulence, ScenarioError> {
    use crate::disturbance::dryden::limits as dl;
    let interval = c.within(
        "wind.turbulence.sample_interval_s",
        t.sample_interval_s,
        dl::SAMPLE_INTERVAL_S[0],
        dl::SAMPLE_INTERVAL_S[1],
        "s",
    )?;
    let w20_m_s = t.severity.w20_m_s(w.speed_20ft_m_s);
    intensity_note(t.severity, w20_m_s, w.speed_20ft_m_s, notes);
    let start_altitude_m = w.ground_z_m - z0_m;
    if !crate::disturbance::dryden::within_model(start_altitude_m) && t.altitude_m.is_none() {
        notes.push(format!(
            "wind.turbulence: the flight starts {} m above ground (wind.ground_z_m − initial z), outside the low-altitude model's 10–1000 ft (3.05–305 m); σ and L are taken at the nearest end of that range",
            Short(start_altitude_m)
        ));
    }
    if t.model == TurbulenceModel::InLoop {
        for (key, value) in [
            ("wind.turbulence.altitude_m", t.altitude_m),
            ("wind.turbulence.transport_speed_m_s", t.transport_speed_m_s),
        ] {
            if value.is_some() {
                return Err(c.fail(
                    key,
                    "has no effect with model = \"in-loop\" (the turbulence takes the altitude and airspeed of the flight): remove it, or set model = \"series\"".into(),
                ));
            }
        }
        if let Some(step_s) = grid_step_s {
            let n = interval / step_s;
            if (n - n.round()).abs() > 1e-9 || n.round() < 1.0 {
                return Err(c.fail(
                    "wind.turbulence.sample_interval_s",
                    format!(
                        "{} s must be a whole number of RK4 steps (simulation.step_s = {} s): the steps land on the noise grid",
                        Short(interval),
                        Short(step_s)
                    ),
                ));
            }
        }
        return Ok(Turbulence::InLoop(DrydenFieldSpec {
            w20_m_s,
            seed: t.seed,
            interval_s: interval,
            min_airspeed_m_s: c.within(
                "wind.turbulence.min_airspeed_m_s",
                t.min_airspeed_m_s,
                dl::TRANSPORT_SPEED_M_S[0],
                dl::TRANSPORT_SPEED_M_S[1],
                "m/s",
            )?,
        }));
    }
    let altitude_m = match t.altitude_m {
        Some(h) => c.within(
            "wind.turbulence.altitude_m",
            h,
            dl::ALTITUDE_M[0],
            dl::ALTITUDE_M[1],
            "m",
        )?,
        None => (w.ground_z_m - z0_m).clamp(3.048, dl::ALTITUDE_M[1]),
    };
    let transport_speed_m_s = match t.transport_speed_m_s {
        Some(v) => c.within(
            "wind.turbulence.transport_speed_m_s",
            v,
            dl::TRANSPORT_SPEED_M_S[0],
            dl::TRANSPORT_SPEED_M_S[1],
            "m/s",
        )?,
        None => mean
            .speed_at(altitude_m)
            .clamp(1.0, dl::TRANSPORT_SPEED_M_S[1]),
    };
    let dryden = DrydenTurbulence {
        w20_m_s,
        altitude_m,
        transport_speed_m_s,
        seed: t.seed,
        sample_interval_s: interval,
    };
    let samples = dryden.samples_for(horizon_s);
    if samples > dl::MAX_SAMPLES {
        return Err(c.fail(
            "wind.turbulence.sample_interval_s",
            format!(
                "the turbulence series over simulation.horizon_s = {} s at {} s needs {samples:.3e} samples, more than the {:e} allowed: sample less often or fly a shorter horizon",
                Short(horizon_s),
                Short(interval),
                dl::MAX_SAMPLES
            ),
        ));
    }
    Ok(Turbulence::Series(dryden.generate(horizon_s)))
}

/// A named severity whose W20 is more than 2× from the mean wind's: a note naming the key.
fn intensity_note(severity: Severity, w20_m_s: f64, mean_w20_m_s: f64, notes: &mut Vec<String>) {
    let ratio = w20_m_s / mean_w20_m_s;
    if severity == Severity::FromMeanWind || (0.5..=2.0).contains(&ratio) {
        return;
    }
    let name = toml::Value::try_from(severity)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default();
    let against = if ratio.is_finite() {
        format!(
            "{:.2}× the mean wind at 20 ft (wind.speed_20ft_m_s = {} m/s)",
            Short(ratio),
            Short(mean_w20_m_s)
        )
    } else {
        "while the mean wind at 20 ft (wind.speed_20ft_m_s) is 0".into()
    };
    notes.push(format!(
        "wind.turbulence.severity = \"{name}\" sets the intensity of W20 = {w20_m_s:.2} m/s, {against}; severity = \"from-mean-wind\" takes the mean wind's"
    ));
}
