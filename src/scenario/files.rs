//! Scenario files, and the files they name: a `[reference]` of kind `csv` is read when its
//! scenario file is, and the scenario keeps its rows as a `table` (with the file's name and
//! SHA-256). Every later reading of the scenario — a Monte Carlo draw, `--resume`, the
//! `scenario.toml` of a result — then needs no file but itself, and says what made it.

use super::raw::RawReference;
use crate::files::{open_bounded, read_bounded, sha256_hex, MAX_SCENARIO_BYTES};
use crate::reference::parse_csv;
use anyhow::{anyhow, bail, Context, Result};
use std::io::Read;
use std::path::Path;

/// Largest CSV reference file read, bytes (a full table of short rows fits well within).
pub const MAX_CSV_BYTES: u64 = 8 << 20;

/// The text of the scenario file at `path` (a regular file of at most
/// [`MAX_SCENARIO_BYTES`]), with a CSV reference read in ([`inline_csv`], its file named
/// relative to the scenario's directory).
pub fn read_scenario_file(path: &Path) -> Result<String> {
    let text = read_bounded(path, MAX_SCENARIO_BYTES)?;
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    inline_csv(&text, dir).with_context(|| format!("invalid scenario {}", path.display()))
}

/// `text` with a `[reference]` of kind `csv` replaced by the `table` of the rows its file
/// holds (`path` relative to `dir`, or absolute); any other text is returned unchanged
/// (its errors are the scenario parser's to report).
pub fn inline_csv(text: &str, dir: &Path) -> Result<String> {
    let Ok(mut doc) = text.parse::<toml::Table>() else {
        return Ok(text.to_string());
    };
    let Some(toml::Value::Table(reference)) = doc.get("reference") else {
        return Ok(text.to_string());
    };
    if reference.get("kind").and_then(toml::Value::as_str) != Some("csv") {
        return Ok(text.to_string());
    }
    if let Some(key) = reference
        .keys()
        .find(|k| !["kind", "path", "smoothing_s"].contains(&k.as_str()))
    {
        bail!("reference.{key}: a csv reference has only `kind`, `path` and `smoothing_s`");
    }
    // Its type and range are the table's to check (`reference.smoothing_s`, with its line).
    let smoothing_s = reference.get("smoothing_s").cloned();
    let Some(name) = reference.get("path").and_then(toml::Value::as_str) else {
        bail!("reference.path: a csv reference names its file (path = \"flight.csv\")");
    };
    let file = dir.join(name);
    let mut bytes = Vec::new();
    open_bounded(&file, MAX_CSV_BYTES)?
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", file.display()))?;
    let csv = std::str::from_utf8(&bytes)
        .map_err(|_| anyhow!("reference.path: {} is not UTF-8 text", file.display()))?;
    let rows = parse_csv(csv).map_err(|e| anyhow!("reference.path: {}: {e}", file.display()))?;
    let table = RawReference::Table {
        t_s: rows.t_s,
        position_m: rows.position_m,
        yaw_rad: rows.yaw_rad,
        source: Some(name.to_string()),
        source_sha256: Some(sha256_hex(&bytes)),
        smoothing_s: None,
    };
    let mut table = toml::Value::try_from(table)?;
    if let (Some(s), Some(t)) = (smoothing_s, table.as_table_mut()) {
        t.insert("smoothing_s".into(), s);
    }
    doc.insert("reference".into(), table);
    Ok(toml::to_string(&doc)?)
}
