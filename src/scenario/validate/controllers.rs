//! `[[controllers]]` → [`ControllerEntry`]s: names fit for directories and unique, each
//! kind's choices its own, gains in range. Errors name `controllers[i].<key>`.

use super::kinds::{cascade, linear};
use super::Checker;
use crate::control::BarrierKind;
use crate::scenario::controllers::{
    ControllerEntry, ControllerKind, GainOverrides, MAX_CONTROLLERS,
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
pub(super) fn foreign_keys(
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
