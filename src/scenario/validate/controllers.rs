//! `[[controllers]]` → [`ControllerEntry`]s: names fit for directories and unique, each
//! kind's choices its own, gains in range. Errors name `controllers[i].<key>`.

use super::Checker;
use crate::control::{BarrierKind, CascadeGains, CascadeLimits};
use crate::scenario::controllers::{
    ControllerEntry, ControllerKind, GainOverrides, LINEAR_POLES_PER_S, LINEAR_YAW_POLES_PER_S,
    MAX_CONTROLLERS,
};
use crate::scenario::raw::{default_controllers, RawControllerEntry, RawGains, RawPid};
use crate::scenario::{registry, Scenario, ScenarioError};

/// Longest controller name, characters.
const MAX_NAME: usize = 32;

/// The controllers `raw` lists (absent: the paper pair).
pub(super) fn controllers(
    c: &Checker,
    raw: Option<&[RawControllerEntry]>,
) -> Result<Vec<ControllerEntry>, ScenarioError> {
    let defaults;
    let raw = match raw {
        Some(r) => r,
        None => {
            defaults = default_controllers();
            &defaults
        }
    };
    if raw.is_empty() || raw.len() > MAX_CONTROLLERS {
        return Err(c.fail(
            "controllers",
            format!(
                "lists {} controllers: a scenario flies 1 to {MAX_CONTROLLERS} (leave [[controllers]] out for the paper pair)",
                raw.len()
            ),
        ));
    }
    let mut entries: Vec<ControllerEntry> = Vec::with_capacity(raw.len());
    for (i, r) in raw.iter().enumerate() {
        let path = format!("controllers[{i}]");
        let name = name(c, &format!("{path}.name"), &r.name)?;
        if let Some(j) = entries
            .iter()
            .position(|e| e.name.eq_ignore_ascii_case(&name))
        {
            return Err(c.fail(
                &format!("{path}.name"),
                format!("`{name}` is already the name of controllers[{j}] (names are directories: they differ in more than case)"),
            ));
        }
        entries.push(ControllerEntry {
            name,
            kind: kind(c, &path, r)?,
            gains: match &r.gains {
                Some(g) => gains(c, &format!("{path}.gains"), g)?,
                None => GainOverrides::default(),
            },
        });
    }
    Ok(entries)
}

/// A name that is a plain directory name: letters, digits, `-` and `_`, starting with a
/// letter or digit, not `figures` and not ending in `-sampled` (the outputs' own).
fn name(c: &Checker, path: &str, name: &str) -> Result<String, ScenarioError> {
    let plain = name
        .chars()
        .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_');
    let starts = name
        .chars()
        .next()
        .is_some_and(|ch| ch.is_ascii_alphanumeric());
    if !plain || !starts || name.len() > MAX_NAME {
        return Err(c.fail(
            path,
            format!("`{name}` cannot name a controller: 1 to {MAX_NAME} letters, digits, - or _, starting with a letter or digit (it names a directory)"),
        ));
    }
    if name.eq_ignore_ascii_case("figures") || name.to_ascii_lowercase().ends_with("-sampled") {
        return Err(c.fail(
            path,
            format!("`{name}` is a name of the outputs' own (figures/, <name>-sampled/)"),
        ));
    }
    Ok(name.to_string())
}

/// Refuses `key` of `path` when `given`: it belongs to another kind (`owner`).
fn only_for(
    c: &Checker,
    path: &str,
    key: &str,
    given: bool,
    owner: &str,
) -> Result<(), ScenarioError> {
    if given {
        return Err(c.fail(&format!("{path}.{key}"), format!("applies to {owner}")));
    }
    Ok(())
}

/// Refuses the keys of the kinds `r` is not: `mine` lists those it takes.
fn foreign_keys(
    c: &Checker,
    path: &str,
    r: &RawControllerEntry,
    mine: &[&str],
) -> Result<(), ScenarioError> {
    let owners = [
        (
            "eq28",
            r.eq28.is_some(),
            "kind = \"blf\" (the baseline's Eq. (28) is the corrected one)",
        ),
        (
            "barrier",
            r.barrier.is_some(),
            "kind = \"backstepping\" (a blf's Lyapunov terms are its barriers)",
        ),
        ("poles_per_s", r.poles_per_s.is_some(), "kind = \"linear\""),
        (
            "yaw_poles_per_s",
            r.yaw_poles_per_s.is_some(),
            "kind = \"linear\"",
        ),
        (
            "params",
            r.params.is_some(),
            "a registered kind (the built-in kinds take their own keys)",
        ),
        ("pid", r.pid.is_some(), "kind = \"cascade-pid\""),
    ];
    for (key, given, owner) in owners {
        if !mine.contains(&key) {
            only_for(c, path, key, given, owner)?;
        }
    }
    Ok(())
}

fn kind(c: &Checker, path: &str, r: &RawControllerEntry) -> Result<ControllerKind, ScenarioError> {
    match r.kind.as_str() {
        "blf" => {
            foreign_keys(c, path, r, &["eq28"])?;
            Ok(ControllerKind::Blf { eq28: r.eq28 })
        }
        "backstepping" => {
            foreign_keys(c, path, r, &["barrier"])?;
            if r.barrier == Some(BarrierKind::Logarithmic) {
                return Err(c.fail(
                    &format!("{path}.barrier"),
                    "a backstepping controller's terms are \"quadratic\" or \"unit\"; logarithmic barriers are kind = \"blf\"".into(),
                ));
            }
            Ok(ControllerKind::Backstepping { barrier: r.barrier })
        }
        "linear" => linear(c, path, r),
        "cascade-pid" => cascade(c, path, r),
        other if registry::factory(other).is_some() => {
            foreign_keys(c, path, r, &["params"])?;
            if r.gains.is_some() {
                return Err(c.fail(
                    &format!("{path}.gains"),
                    "applies to the built-in kinds; a registered kind takes its settings from [controllers.params]".into(),
                ));
            }
            Ok(ControllerKind::Registered {
                kind: other.to_string(),
                params: r.params.clone().unwrap_or_default(),
            })
        }
        other => {
            let mut kinds: Vec<String> = registry::BUILT_IN_KINDS.map(String::from).to_vec();
            kinds.extend(registry::registered_kinds());
            Err(c.fail(
                &format!("{path}.kind"),
                format!(
                    "unknown controller kind `{other}`: the kinds are {}",
                    kinds.join(", ")
                ),
            ))
        }
    }
}

/// `kind = "linear"`: its poles, and of `[controllers.gains]` the observers' only.
fn linear(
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
fn cascade(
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
            format!("[{}, {}] is not a range (min < max)", thrust[0], thrust[1]),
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

/// A discrete-time kind needs controller samples: sampled-data RK4.
pub(super) fn check_discrete(c: &Checker, scenario: &Scenario) -> Result<(), ScenarioError> {
    let sampled = scenario.simulation.integrator.is_sampled();
    for (i, entry) in scenario.controllers.iter().enumerate() {
        if matches!(entry.kind, ControllerKind::CascadePid { .. }) && !sampled {
            return Err(c.fail(
                &format!("controllers[{i}].kind"),
                "cascade-pid is a discrete-time controller: it runs at the controller rate, so the scenario needs simulation.integrator = \"rk4\" with controller_rate_hz".into(),
            ));
        }
    }
    Ok(())
}

/// Each registered kind's factory on the validated `scenario`: what it refuses names the
/// entry's `params`.
pub(super) fn check_registered(c: &Checker, scenario: &Scenario) -> Result<(), ScenarioError> {
    for (i, entry) in scenario.controllers.iter().enumerate() {
        if matches!(entry.kind, ControllerKind::Registered { .. }) {
            if let Err(e) = entry.build(scenario) {
                return Err(c.fail(&format!("controllers[{i}].params"), e));
            }
        }
    }
    Ok(())
}

fn gains(c: &Checker, path: &str, g: &RawGains) -> Result<GainOverrides, ScenarioError> {
    let key = |k: &str| format!("{path}.{k}");
    Ok(GainOverrides {
        k: g.k
            .as_deref()
            .map(|v| c.list(&key("k"), v, "k1..k6"))
            .transpose()?,
        epsilon: g
            .epsilon
            .as_deref()
            .map(|v| c.list(&key("epsilon"), v, "ε1..ε7"))
            .transpose()?,
        lambda_s: g
            .lambda_s
            .as_deref()
            .map(|v| c.list(&key("lambda_s"), v, "λ1..λ4"))
            .transpose()?,
        l1_per_s: g
            .l1_per_s
            .map(|v| c.positive(&key("l1_per_s"), v))
            .transpose()?,
        l2_per_s: g
            .l2_per_s
            .map(|v| c.positive(&key("l2_per_s"), v))
            .transpose()?,
    })
}
