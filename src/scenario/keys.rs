//! Dotted key paths into a scenario's TOML document (`initial.position_m[0]`,
//! `controller.k[2]`, `simulation.integrator`): what `--set KEY=VALUE` overrides, and what a
//! Monte Carlo `[[montecarlo.vary]]` entry draws.
//!
//! A key the file leaves out is first copied from the paper scenario (whose values are the
//! defaults), so `controller.k[0]` can be set in a file that has no `k`.

use super::{ScenarioError, PAPER_SCENARIO_TOML};

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone)]
pub(crate) enum Segment {
    Key(String),
    Index(usize),
}

/// `a.b[1].c` → [a, b, 1, c]; `None` if a name is empty or an index is not a number.
pub(crate) fn parse_path(path: &str) -> Option<Vec<Segment>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if name.is_empty() {
            return None;
        }
        out.push(Segment::Key(name.to_string()));
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            out.push(Segment::Index(idx.strip_suffix(']')?.parse().ok()?));
        }
    }
    Some(out)
}

pub(crate) fn get<'a>(root: &'a toml::Value, path: &[Segment]) -> Option<&'a toml::Value> {
    path.iter().try_fold(root, |v, s| match s {
        Segment::Key(k) => v.get(k.as_str()),
        Segment::Index(i) => v.get(*i),
    })
}

/// Sets the value at `path`, creating missing tables on the way.
pub(crate) fn set(
    root: &mut toml::Value,
    path: &[Segment],
    value: toml::Value,
) -> Result<(), String> {
    let (last, parents) = path.split_last().ok_or("empty key")?;
    let mut v = root;
    for s in parents {
        v = match s {
            Segment::Key(k) => {
                let t = v
                    .as_table_mut()
                    .ok_or(format!("`{k}` is not inside a table"))?;
                t.entry(k.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            Segment::Index(i) => v
                .get_mut(*i)
                .ok_or(format!("index [{i}] is beyond the array"))?,
        };
    }
    match last {
        Segment::Key(k) => {
            v.as_table_mut()
                .ok_or(format!("`{k}` is not inside a table"))?
                .insert(k.clone(), value);
        }
        Segment::Index(i) => {
            *v.get_mut(*i)
                .ok_or(format!("index [{i}] is beyond the array"))? = value;
        }
    }
    Ok(())
}

/// Copies into `doc` the first part of `path` it lacks from `fallback` (the paper scenario).
pub(crate) fn materialize(doc: &mut toml::Value, fallback: &toml::Value, path: &[Segment]) {
    for i in 1..=path.len() {
        let prefix = &path[..i];
        if get(doc, prefix).is_none() {
            if let Some(v) = get(fallback, prefix) {
                let _ = set(doc, prefix, v.clone());
            }
            return;
        }
    }
}

/// The paper scenario as a TOML document: the defaults of every key.
pub(crate) fn paper_document() -> toml::Value {
    PAPER_SCENARIO_TOML
        .parse::<toml::Table>()
        .map(toml::Value::Table)
        .unwrap_or(toml::Value::Table(toml::Table::new()))
}

/// Whether one key path lies inside the other (`plant` and `plant.mass_kg`, `controller.k`
/// and `controller.k[0]`, or equal).
pub(crate) fn related(a: &str, b: &str) -> bool {
    let inside = |outer: &str, inner: &str| {
        inner
            .strip_prefix(outer)
            .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
    };
    !a.is_empty() && !b.is_empty() && (inside(a, b) || inside(b, a))
}

/// `error` of a scenario with `overrides` applied: an error in an overridden key names the
/// override; another one takes its line in the file's own `text` (when known: the lines of
/// the overridden text are not the file's).
pub(crate) fn blame(
    overrides: &[Override],
    mut error: ScenarioError,
    text: Option<&str>,
) -> ScenarioError {
    if overrides.is_empty() {
        return error;
    }
    match overrides
        .iter()
        .rev()
        .find(|o| related(&o.key, &error.path))
    {
        Some(o) => {
            error.line = None;
            // As TOML spells it, with a float in short form.
            let value = match &o.value {
                toml::Value::Float(f) if f.is_finite() => crate::math::Short(*f).to_string(),
                other => other.to_string(),
            };
            error.message = format!("{} (set by --set {}={value})", error.message, o.key);
        }
        None => error.line = text.and_then(|t| super::error::locate(t, &error.path)),
    }
    error
}

/// One `KEY=VALUE` override of a scenario key.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted key path, e.g. `controller.k[0]`.
    pub key: String,
    /// The value: a TOML literal (`0.01`, `[1.0, 2.0, 3.0]`, `"rk4"`, `true`), or any other
    /// text as a string (`rk4`).
    pub value: toml::Value,
}

impl Override {
    /// Parses `KEY=VALUE`.
    pub fn parse(text: &str) -> Result<Self, ScenarioError> {
        let fail = |path: &str, message: String| ScenarioError {
            path: path.to_string(),
            line: None,
            message,
        };
        let (key, value) = text.split_once('=').ok_or_else(|| {
            fail(
                "",
                format!("`{text}`: expected KEY=VALUE, e.g. plant.mass_kg=8.8"),
            )
        })?;
        let key = key.trim();
        if parse_path(key).is_none() {
            return Err(fail(key, format!("`{key}` is not a dotted key path")));
        }
        let value = value.trim();
        let literal = format!("value = {value}")
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("value"));
        Ok(Self {
            key: key.to_string(),
            value: literal.unwrap_or_else(|| toml::Value::String(value.to_string())),
        })
    }
}

/// `text` with `overrides` applied in order, as TOML text (unchanged when there are none).
/// Errors name the key.
pub fn with_overrides(text: &str, overrides: &[Override]) -> Result<String, ScenarioError> {
    if overrides.is_empty() {
        return Ok(text.to_string());
    }
    let fail = |path: &str, message: String| ScenarioError {
        path: path.to_string(),
        line: None,
        message,
    };
    let mut doc = text
        .parse::<toml::Table>()
        .map(toml::Value::Table)
        .map_err(|e| fail("", format!("invalid TOML: {}", e.message())))?;
    let fallback = paper_document();
    // A tagged table's `kind` first: a new kind replaces the table (the old variant's keys,
    // from the file or the defaults, do not belong to it); the other keys set it after.
    let is_kind = |o: &&Override| o.key == "kind" || o.key.ends_with(".kind");
    let ordered = overrides
        .iter()
        .filter(is_kind)
        .chain(overrides.iter().filter(|o| !is_kind(o)));
    for o in ordered {
        let path = parse_path(&o.key)
            .ok_or_else(|| fail(&o.key, format!("`{}` is not a dotted key path", o.key)))?;
        materialize(&mut doc, &fallback, &path);
        if is_kind(&o) && path.len() > 1 && get(&doc, &path) != Some(&o.value) {
            set(
                &mut doc,
                &path[..path.len() - 1],
                toml::Value::Table(toml::Table::new()),
            )
            .map_err(|e| fail(&o.key, format!("cannot set it: {e}")))?;
        }
        set(&mut doc, &path, o.value.clone())
            .map_err(|e| fail(&o.key, format!("cannot set it: {e}")))?;
    }
    match doc {
        toml::Value::Table(t) => toml::to_string(&t)
            .map_err(|e| fail("", format!("cannot write the overridden scenario: {e}"))),
        _ => Err(fail("", "not a TOML table".into())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_toml_literals_or_else_strings() {
        let o = Override::parse("controller.k[0] = 0.01").unwrap();
        assert_eq!(o.key, "controller.k[0]");
        assert_eq!(o.value, toml::Value::Float(0.01));
        let o = Override::parse("simulation.integrator=rk4").unwrap();
        assert_eq!(o.value, toml::Value::String("rk4".into()));
        let o = Override::parse("simulation.integrator=\"rk4\"").unwrap();
        assert_eq!(o.value, toml::Value::String("rk4".into()));
        let o = Override::parse("initial.position_m=[1.0, 2.0, 3.0]").unwrap();
        assert_eq!(o.value.as_array().map(|a| a.len()), Some(3));
        assert!(Override::parse("plant.mass_kg").is_err());
        assert!(Override::parse("plant..mass_kg=1").is_err());
        assert!(Override::parse("controller.k[x]=1").is_err());
    }

    #[test]
    fn a_missing_key_is_taken_from_the_paper_then_set() {
        let text = "name = \"mine\"\n";
        let o = [
            Override::parse("controller.k[1]=0.5").unwrap(),
            Override::parse("simulation.controller_rate_hz=1000.0").unwrap(),
        ];
        let doc: toml::Table = with_overrides(text, &o).unwrap().parse().unwrap();
        let k = doc["controller"]["k"].as_array().unwrap();
        assert_eq!(k.len(), 6);
        assert_eq!(k[0].as_float(), Some(0.0056));
        assert_eq!(k[1].as_float(), Some(0.5));
        assert_eq!(
            doc["simulation"]["controller_rate_hz"].as_float(),
            Some(1000.0)
        );
        assert_eq!(doc["name"].as_str(), Some("mine"));
    }

    #[test]
    fn an_index_beyond_the_array_names_the_key() {
        let e = with_overrides("", &[Override::parse("controller.k[9]=1.0").unwrap()]).unwrap_err();
        assert_eq!(e.path, "controller.k[9]");
        assert!(e.message.contains("beyond"), "{e}");
    }

    #[test]
    fn related_keys_share_a_boundary() {
        assert!(related("plant", "plant.mass_kg"));
        assert!(related("controller.k[0]", "controller.k"));
        assert!(related("plant.mass_kg", "plant.mass_kg"));
        assert!(!related("plant.mass", "plant.mass_kg"));
        assert!(!related("", "plant"));
    }

    #[test]
    fn no_overrides_keep_the_text() {
        let text = "# a comment\nname = \"x\"\n";
        assert_eq!(with_overrides(text, &[]).unwrap(), text);
    }
}
