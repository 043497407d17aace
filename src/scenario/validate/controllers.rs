//! `[[controllers]]` → [`ControllerEntry`]s: names fit for directories and unique, each
//! kind's choices its own, gains in range. Errors name `controllers[i].<key>`.

use super::Checker;
use crate::control::BarrierKind;
use crate::scenario::controllers::{
    ControllerEntry, ControllerKind, GainOverrides, LINEAR_POLES_PER_S, LINEAR_YAW_POLES_PER_S,
    MAX_CONTROLLERS,
};
use crate::scenario::raw::{default_controllers, RawControllerEntry, RawGains};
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
