//! `[[controllers]]` → [`ControllerEntry`]s: names fit for directories and unique, each
//! kind's choices its own, gains in range. Errors name `controllers[i].<key>`.

use super::Checker;
use crate::control::BarrierKind;
use crate::scenario::controllers::{
    ControllerEntry, ControllerKind, GainOverrides, MAX_CONTROLLERS,
};
use crate::scenario::raw::{default_controllers, RawControllerEntry, RawControllerKind, RawGains};
use crate::scenario::ScenarioError;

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

fn kind(c: &Checker, path: &str, r: &RawControllerEntry) -> Result<ControllerKind, ScenarioError> {
    match r.kind {
        RawControllerKind::Blf => {
            if r.barrier.is_some() {
                return Err(c.fail(
                    &format!("{path}.barrier"),
                    "applies to kind = \"backstepping\": a blf's Lyapunov terms are its barriers"
                        .into(),
                ));
            }
            Ok(ControllerKind::Blf { eq28: r.eq28 })
        }
        RawControllerKind::Backstepping => {
            if r.eq28.is_some() {
                return Err(c.fail(
                    &format!("{path}.eq28"),
                    "applies to kind = \"blf\" (the baseline's Eq. (28) is the corrected one)"
                        .into(),
                ));
            }
            if r.barrier == Some(BarrierKind::Logarithmic) {
                return Err(c.fail(
                    &format!("{path}.barrier"),
                    "a backstepping controller's terms are \"quadratic\" or \"unit\"; logarithmic barriers are kind = \"blf\"".into(),
                ));
            }
            Ok(ControllerKind::Backstepping { barrier: r.barrier })
        }
    }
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
