//! `runs.csv`: one row per run and controller, with a fixed header (known before the first
//! run, so rows stream to the file as runs finish).

use crate::output::metrics::{MetricsAccumulator, RunMetrics, Status};
use crate::sim::RunStatus;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Write;

/// One row of `runs.csv`: a run of one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Run index.
    pub run: u64,
    /// The run's seed.
    pub seed: u64,
    /// Controller name.
    pub controller: String,
    /// Sampled values, by path, in the spec's order.
    pub sampled: Vec<(String, String)>,
    /// Completed, stopped or infeasible.
    pub status: Status,
    /// Completed with every barrier held (|e|/kb < 1 throughout).
    pub success: bool,
    /// Flattened metrics (name → value), empty when infeasible.
    pub metrics: BTreeMap<String, String>,
}

/// Flattens a metrics record to `name → value` columns (arrays get `_0`, `_1`, … suffixes;
/// barrier records become `usage_<error>` and `margin_<error>`).
pub fn flatten(m: &RunMetrics) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let value = serde_json::to_value(m).unwrap_or(serde_json::Value::Null);
    let Some(obj) = value.as_object() else {
        return out;
    };
    for (k, v) in obj {
        match (k.as_str(), v) {
            ("controller" | "status", _) => {}
            ("barriers", serde_json::Value::Array(bs)) => {
                for b in bs {
                    let [usage, margin] = barrier_columns(b["error"].as_str().unwrap_or("?"));
                    out.insert(usage, b["max_usage"].to_string());
                    out.insert(margin, b["min_margin"].to_string());
                }
            }
            ("theorem1", _) => {}
            (_, serde_json::Value::Array(a)) => {
                for (i, x) in a.iter().enumerate() {
                    out.insert(format!("{k}_{i}"), x.to_string());
                }
            }
            (_, serde_json::Value::String(s)) => {
                out.insert(k.clone(), s.clone());
            }
            (_, x) => {
                out.insert(k.clone(), x.to_string());
            }
        }
    }
    out
}

/// The columns of one barrier record: `usage_<error>`, `margin_<error>` (`e1[x]` → `e1x`).
fn barrier_columns(error: &str) -> [String; 2] {
    let e = error.replace(['[', ']'], "");
    [format!("usage_{e}"), format!("margin_{e}")]
}

/// The metric columns of `runs.csv`: every key [`flatten`] gives, sorted (the barrier
/// columns of all 14 constrained errors, which a run with no sample lacks, included).
pub fn metric_columns() -> Vec<String> {
    let template = MetricsAccumulator::for_any_controller(
        &crate::control::BarrierBounds::default(),
        &crate::output::metrics::MetricsSettings {
            settling_time_s: 0.0,
            tolerance_m: 0.0,
        },
    )
    .finish("template", &RunStatus::Completed, 0);
    let mut names: Vec<String> = flatten(&template).into_keys().collect();
    names.extend((0..14).flat_map(|i| barrier_columns(&crate::control::layout::error_label(i).0)));
    names.sort();
    names.dedup();
    names
}

/// The fixed leading columns of `runs.csv`.
const LEADING: [&str; 3] = ["run", "seed", "controller"];
/// The columns between the sampled values and the metrics.
const STATUS: [&str; 2] = ["status", "success"];

/// The header of `runs.csv` for a study that varies `sampled` (keys, in order).
pub fn header(sampled: &[String]) -> Vec<String> {
    let mut h: Vec<String> = LEADING.iter().map(|s| s.to_string()).collect();
    h.extend(sampled.iter().map(|n| format!("sampled:{n}")));
    h.extend(STATUS.iter().map(|s| s.to_string()));
    h.extend(metric_columns());
    h
}

/// A writer that hashes (SHA-256) everything written through it.
pub struct Hashing<W> {
    inner: W,
    hasher: Sha256,
    bytes: u64,
}

impl<W: Write> Hashing<W> {
    /// Wraps `inner`.
    pub fn new(inner: W) -> Self {
        Self {
            inner,
            hasher: Sha256::new(),
            bytes: 0,
        }
    }

    /// The inner writer and the hex digest of what went through.
    pub fn finish(self) -> (W, String) {
        (self.inner, hex(&self.hasher.finalize()))
    }
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hasher.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

pub use crate::files::{hex, sha256_hex};

/// Writes rows under a fixed header, hashing the bytes: the one writer of `runs.csv`.
pub struct RowWriter<W: Write> {
    csv: csv::Writer<Hashing<W>>,
    header: Vec<String>,
    sampled: Vec<String>,
    rows: u64,
}

impl<W: Write> RowWriter<W> {
    /// Starts a file with the header of [`header`]`(sampled)`.
    pub fn new(inner: W, sampled: &[String]) -> csv::Result<Self> {
        let header = header(sampled);
        let mut csv = csv::Writer::from_writer(Hashing::new(inner));
        csv.write_record(&header)?;
        Ok(Self {
            csv,
            header,
            sampled: sampled.to_vec(),
            rows: 0,
        })
    }

    /// Appends a row; a metric the header does not have is an error.
    pub fn push(&mut self, r: &RunRow) -> anyhow::Result<()> {
        let metrics = &self.header[LEADING.len() + self.sampled.len() + STATUS.len()..];
        if let Some(k) = r.metrics.keys().find(|k| metrics.binary_search(k).is_err()) {
            anyhow::bail!("run {}: metric `{k}` has no column in runs.csv", r.run);
        }
        let mut rec = vec![r.run.to_string(), r.seed.to_string(), r.controller.clone()];
        rec.extend(self.sampled.iter().map(|name| {
            r.sampled
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.clone())
                .unwrap_or_default()
        }));
        rec.extend([r.status.as_str().to_string(), r.success.to_string()]);
        rec.extend(
            metrics
                .iter()
                .map(|n| r.metrics.get(n).cloned().unwrap_or_default()),
        );
        self.csv.write_record(&rec)?;
        self.rows += 1;
        Ok(())
    }

    /// SHA-256 of what has been written so far (flushed through).
    pub fn digest_so_far(&mut self) -> anyhow::Result<String> {
        self.csv.flush()?;
        Ok(hex(&self.csv.get_ref().hasher.clone().finalize()))
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flushes; the inner writer, the row count and the SHA-256 of the whole file.
    pub fn finish(self) -> anyhow::Result<(W, u64, String)> {
        let rows = self.rows;
        let hashing = self
            .csv
            .into_inner()
            .map_err(|e| anyhow::anyhow!("{}", e.error()))?;
        let (inner, digest) = hashing.finish();
        Ok((inner, rows, digest))
    }
}

impl RowWriter<std::io::BufWriter<std::fs::File>> {
    /// [`RowWriter::finish`] of a file at `path`, synced: the row count and the SHA-256.
    pub fn finish_file(self, path: &std::path::Path) -> anyhow::Result<(u64, String)> {
        use anyhow::Context;
        let (file, rows, digest) = self.finish()?;
        file.into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| f.sync_all())
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok((rows, digest))
    }
}

/// Reads the rows of a `runs.csv` (`input`, read from `path`) one at a time into `take`,
/// refusing a row whose run is outside `runs` (`what` names that range in the error).
/// Returns the header's sampled keys and the row count; errors name the file and the line.
pub fn for_each_row(
    input: impl std::io::Read,
    path: &std::path::Path,
    runs: std::ops::Range<u64>,
    what: &str,
    take: &mut dyn FnMut(&RunRow) -> anyhow::Result<()>,
) -> anyhow::Result<(Vec<String>, u64)> {
    use anyhow::Context;
    let mut reader = csv::Reader::from_reader(input);
    let header: Vec<String> = reader.headers()?.iter().map(str::to_string).collect();
    let sampled = header
        .iter()
        .filter_map(|h| h.strip_prefix("sampled:").map(str::to_string))
        .collect();
    let mut rows = 0u64;
    for rec in reader.records() {
        let rec = rec.with_context(|| format!("{}", path.display()))?;
        let line = rec.position().map_or(0, |p| p.line());
        let row = row_of_record(&header, &rec)
            .with_context(|| format!("{} line {line}", path.display()))?;
        if !runs.contains(&row.run) {
            anyhow::bail!(
                "{} line {line}: run {} is outside {what}",
                path.display(),
                row.run
            );
        }
        take(&row)?;
        rows += 1;
    }
    Ok((sampled, rows))
}

/// `runs.csv` text of `rows`, which vary `sampled` (the study's keys, in order).
pub fn to_csv_with(rows: &[RunRow], sampled: &[String]) -> anyhow::Result<Vec<u8>> {
    let mut w = RowWriter::new(Vec::new(), sampled)?;
    for r in rows {
        w.push(r)?;
    }
    Ok(w.finish()?.0)
}

/// `runs.csv` text of `rows` (the sampled keys those of the first row).
pub fn to_csv(rows: &[RunRow]) -> anyhow::Result<Vec<u8>> {
    let sampled: Vec<String> = rows
        .first()
        .map(|r| r.sampled.iter().map(|(k, _)| k.clone()).collect())
        .unwrap_or_default();
    to_csv_with(rows, &sampled)
}

/// One record of `runs.csv` under `header` as a row.
pub fn row_of_record(header: &[String], rec: &csv::StringRecord) -> anyhow::Result<RunRow> {
    if rec.len() != header.len() {
        anyhow::bail!(
            "a row has {} fields where the header has {}",
            rec.len(),
            header.len()
        );
    }
    let get = |name: &str| -> anyhow::Result<String> {
        let i = header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow::anyhow!("runs.csv has no column `{name}`"))?;
        Ok(rec.get(i).unwrap_or("").to_string())
    };
    let mut row = RunRow {
        run: get("run")?.parse()?,
        seed: get("seed")?.parse()?,
        controller: get("controller")?,
        sampled: Vec::new(),
        status: {
            let word = get("status")?;
            Status::parse(&word).ok_or_else(|| {
                anyhow::anyhow!("status is `{word}`, not completed, stopped or infeasible")
            })?
        },
        success: match get("success")?.as_str() {
            "true" => true,
            "false" => false,
            other => anyhow::bail!("success is `{other}`, not true or false"),
        },
        metrics: BTreeMap::new(),
    };
    for (h, v) in header.iter().zip(rec.iter()) {
        if let Some(name) = h.strip_prefix("sampled:") {
            row.sampled.push((name.to_string(), v.to_string()));
        } else if !LEADING.contains(&h.as_str()) && !STATUS.contains(&h.as_str()) && !v.is_empty() {
            row.metrics.insert(h.clone(), v.to_string());
        }
    }
    Ok(row)
}

/// Reads `runs.csv` text back; errors name the line.
pub fn from_csv(text: &str) -> anyhow::Result<Vec<RunRow>> {
    let mut rows = Vec::new();
    for_each_row(
        text.as_bytes(),
        std::path::Path::new("runs.csv"),
        0..u64::MAX,
        "the runs a study can have",
        &mut |row| {
            rows.push(row.clone());
            Ok(())
        },
    )?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row read back keeps its status; a word that is no status is refused, naming it.
    #[test]
    fn a_read_back_status_is_one_of_the_three() {
        let header: Vec<String> = ["run", "seed", "controller", "status", "success"]
            .map(String::from)
            .to_vec();
        let read = |status: &str| {
            row_of_record(
                &header,
                &csv::StringRecord::from(vec!["3", "9", "blf", status, "false"]),
            )
        };
        assert_eq!(read("stopped").unwrap().status, Status::Stopped);
        assert_eq!(read("infeasible").unwrap().status, Status::Infeasible);
        let e = read("finished").unwrap_err().to_string();
        assert!(e.contains("`finished`"), "{e}");
    }
}
