//! The tables of the kinds with choices of their own: `kind = "linear"` (its poles) and
//! `kind = "cascade-pid"` (`[controllers.pid]`). Errors name `controllers[i].<key>`.

use super::controllers::foreign_keys;
use super::Checker;
use crate::control::{CascadeGains, CascadeLimits};
use crate::math::Short;
use crate::scenario::controllers::{ControllerKind, LINEAR_POLES_PER_S, LINEAR_YAW_POLES_PER_S};
use crate::scenario::raw::{RawControllerEntry, RawPid};
use crate::scenario::ScenarioError;

/// `kind = "linear"`: its poles, and of `[controllers.gains]` the observers' only.
pub(super) fn linear(
    c: &Checker,
    path: &str,
    r: &RawControllerEntry,
) -> Result<ControllerKind, ScenarioError> {
    foreign_keys(c, path, r, &["poles_per_s", "yaw_poles_per_s"])?;
    if let Some(g) = &r.gains {
        let backstepping_gain = [
            ("k", g.k.is_some()),
            ("epsilon", g.epsilon.is_some()),
            ("lambda_s", g.lambda_s.is_some()),
        ]
        .into_iter()
        .find(|(_, given)| *given);
        if let Some((gain, _)) = backstepping_gain {
            return Err(c.fail(
                &format!("{path}.gains.{gain}"),
                "a gain of the backstepping steps; a linear controller takes l1_per_s and l2_per_s (its observers) here and its feedback from poles_per_s".into(),
            ));
        }
    }
    let poles =
        |key: &str, v: &Option<Vec<f64>>, default: &[f64]| -> Result<Vec<f64>, ScenarioError> {
            let v = v.clone().unwrap_or_else(|| default.to_vec());
            if v.len() != default.len() {
                return Err(c.fail(
                    &format!("{path}.{key}"),
                    format!(
                        "needs exactly {} pole rates, got {}",
                        default.len(),
                        v.len()
                    ),
                ));
            }
            for (i, p) in v.iter().enumerate() {
                c.within(
                    &format!("{path}.{key}[{i}]"),
                    *p,
                    1e-3,
                    1e3,
                    "1/s (the poles −p_i lie in the left half-plane)",
                )?;
            }
            Ok(v)
        };
    let p = poles("poles_per_s", &r.poles_per_s, &LINEAR_POLES_PER_S)?;
    let q = poles(
        "yaw_poles_per_s",
        &r.yaw_poles_per_s,
        &LINEAR_YAW_POLES_PER_S,
    )?;
    Ok(ControllerKind::Linear {
        poles_per_s: [p[0], p[1], p[2], p[3]],
        yaw_poles_per_s: [q[0], q[1]],
    })
}

/// `kind = "cascade-pid"`: `[controllers.pid]`, each key absent its default.
pub(super) fn cascade(
    c: &Checker,
    path: &str,
    r: &RawControllerEntry,
) -> Result<ControllerKind, ScenarioError> {
    foreign_keys(c, path, r, &["pid"])?;
    if r.gains.is_some() {
        return Err(c.fail(
            &format!("{path}.gains"),
            "applies to the backstepping and linear kinds; a cascade-pid takes its gains from [controllers.pid]".into(),
        ));
    }
    let pid = r.pid.clone().unwrap_or_default();
    let (g, l) = (CascadeGains::default(), CascadeLimits::default());
    let key = |k: &str| format!("{path}.pid.{k}");
    let gain = |k: &str, v: Option<f64>, default: f64, unit: &str| {
        c.within(&key(k), v.unwrap_or(default), 0.0, 1e4, unit)
    };
    let gains = CascadeGains {
        position_per_s: gain(
            "position_per_s",
            pid.position_per_s,
            g.position_per_s,
            "1/s",
        )?,
        velocity_per_s: gain(
            "velocity_per_s",
            pid.velocity_per_s,
            g.velocity_per_s,
            "1/s",
        )?,
        velocity_integral_per_s2: gain(
            "velocity_integral_per_s2",
            pid.velocity_integral_per_s2,
            g.velocity_integral_per_s2,
            "1/s²",
        )?,
        attitude_per_s: gain(
            "attitude_per_s",
            pid.attitude_per_s,
            g.attitude_per_s,
            "1/s",
        )?,
        yaw_per_s: gain("yaw_per_s", pid.yaw_per_s, g.yaw_per_s, "1/s")?,
        rate_per_s: gain("rate_per_s", pid.rate_per_s, g.rate_per_s, "1/s")?,
        rate_integral_per_s2: gain(
            "rate_integral_per_s2",
            pid.rate_integral_per_s2,
            g.rate_integral_per_s2,
            "1/s²",
        )?,
    };
    Ok(ControllerKind::CascadePid {
        gains,
        limits: cascade_limits(c, path, &pid, &l)?,
    })
}

fn cascade_limits(
    c: &Checker,
    path: &str,
    pid: &RawPid,
    l: &CascadeLimits,
) -> Result<CascadeLimits, ScenarioError> {
    let key = |k: &str| format!("{path}.pid.{k}");
    let thrust = pid.thrust_per_hover.unwrap_or(l.thrust_per_hover);
    for (i, v) in thrust.iter().enumerate() {
        c.within(
            &format!("{}[{i}]", key("thrust_per_hover")),
            *v,
            0.01,
            10.0,
            "× m g",
        )?;
    }
    if thrust[0] >= thrust[1] {
        return Err(c.fail(
            &key("thrust_per_hover"),
            format!(
                "[{}, {}] is not a range (min < max)",
                Short(thrust[0]),
                Short(thrust[1])
            ),
        ));
    }
    Ok(CascadeLimits {
        speed_m_s: c.within(
            &key("speed_limit_m_s"),
            pid.speed_limit_m_s.unwrap_or(l.speed_m_s),
            1e-3,
            1e3,
            "m/s",
        )?,
        accel_m_s2: c.within(
            &key("accel_limit_m_s2"),
            pid.accel_limit_m_s2.unwrap_or(l.accel_m_s2),
            1e-3,
            1e3,
            "m/s²",
        )?,
        jerk_m_s3: c.within(
            &key("jerk_limit_m_s3"),
            pid.jerk_limit_m_s3.unwrap_or(l.jerk_m_s3),
            1e-3,
            1e4,
            "m/s³",
        )?,
        tilt_rad: c.within(
            &key("tilt_limit_rad"),
            pid.tilt_limit_rad.unwrap_or(l.tilt_rad),
            1e-3,
            1.4,
            "rad (below 80°)",
        )?,
        rate_rad_s: c.within(
            &key("rate_limit_rad_s"),
            pid.rate_limit_rad_s.unwrap_or(l.rate_rad_s),
            1e-3,
            1e3,
            "rad/s",
        )?,
        thrust_per_hover: thrust,
    })
}
