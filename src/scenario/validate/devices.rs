//! `[actuators]` and `[sensors]`: the limits on what the plant receives and the
//! imperfections of what the controller measures.

use super::Checker;
use crate::math::Short;
use crate::math::Vec3;
use crate::model::PlantState;
use crate::scenario::raw::RawSensors;
use crate::scenario::ScenarioError;
use crate::sim::digital::{ActuatorLimits, SensorModel};

/// An optional `[min, max]`: finite and ordered.
fn range(c: &Checker, path: &str, r: Option<[f64; 2]>) -> Result<(), ScenarioError> {
    if let Some([lo, hi]) = r {
        c.finite(&format!("{path}[0]"), lo)?;
        c.finite(&format!("{path}[1]"), hi)?;
        if lo >= hi {
            return Err(c.fail(
                path,
                format!(
                    "[min, max] must be ordered, got [{}, {}]",
                    Short(lo),
                    Short(hi)
                ),
            ));
        }
    }
    Ok(())
}

/// `[actuators]`: ordered ranges, positive rates.
pub(super) fn actuators(c: &Checker, a: &ActuatorLimits) -> Result<ActuatorLimits, ScenarioError> {
    range(c, "actuators.thrust_n", a.thrust_n)?;
    if let Some([lo, _]) = a.thrust_n {
        c.positive("actuators.thrust_n[0]", lo)?;
    }
    if let Some(r) = a.thrust_rate_n_s {
        c.positive("actuators.thrust_rate_n_s", r)?;
    }
    range(c, "actuators.tail_thrust_n", a.tail_thrust_n)?;
    range(c, "actuators.flap_a_rad", a.flap_a_rad)?;
    range(c, "actuators.flap_b_rad", a.flap_b_rad)?;
    if let Some(r) = a.tail_thrust_rate_n_s {
        c.positive("actuators.tail_thrust_rate_n_s", r)?;
    }
    if let Some(r) = a.flap_rate_rad_s {
        c.positive("actuators.flap_rate_rad_s", r)?;
    }
    Ok(*a)
}

/// `[sensors]`: finite biases, non-negative noise; noise only under sampled data.
pub(super) fn sensors(
    c: &Checker,
    r: &RawSensors,
    sampled_data: bool,
) -> Result<SensorModel, ScenarioError> {
    let v = |path: &str, a: &[f64; 3], rule| c.each(path, a, rule).map(Vec3::from);
    let bias = PlantState {
        position_m: v(
            "sensors.position_bias_m",
            &r.position_bias_m,
            Checker::finite,
        )?,
        velocity_m_s: v(
            "sensors.velocity_bias_m_s",
            &r.velocity_bias_m_s,
            Checker::finite,
        )?,
        attitude_rad: v(
            "sensors.attitude_bias_rad",
            &r.attitude_bias_rad,
            Checker::finite,
        )?,
        body_rate_rad_s: v(
            "sensors.body_rate_bias_rad_s",
            &r.body_rate_bias_rad_s,
            Checker::finite,
        )?,
    };
    let noise_sd = PlantState {
        position_m: v(
            "sensors.position_noise_m",
            &r.position_noise_m,
            Checker::non_negative,
        )?,
        velocity_m_s: v(
            "sensors.velocity_noise_m_s",
            &r.velocity_noise_m_s,
            Checker::non_negative,
        )?,
        attitude_rad: v(
            "sensors.attitude_noise_rad",
            &r.attitude_noise_rad,
            Checker::non_negative,
        )?,
        body_rate_rad_s: v(
            "sensors.body_rate_noise_rad_s",
            &r.body_rate_noise_rad_s,
            Checker::non_negative,
        )?,
    };
    let noisy = [
        noise_sd.position_m,
        noise_sd.velocity_m_s,
        noise_sd.attitude_rad,
        noise_sd.body_rate_rad_s,
    ]
    .iter()
    .any(|x| x.amax() > 0.0);
    if noisy && !sampled_data {
        return Err(c.fail(
            "sensors",
            "sensor noise is drawn per controller sample: it needs integrator = \"rk4\" with controller_rate_hz".into(),
        ));
    }
    Ok(SensorModel {
        bias,
        noise_sd,
        seed: r.seed,
    })
}
