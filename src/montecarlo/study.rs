//! What a Monte Carlo output is of: the study's identity, recorded in `summary.json`, so
//! that `merge` joins only shards of one study and `--resume` finishes the study it began.

use super::{Controllers, Shard, Summary};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest summary.json read back, bytes.
const MAX_SUMMARY_BYTES: u64 = 64 << 20;

/// The identity of one Monte Carlo output and what it holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// helictl's version that flew it.
    pub helictl_version: String,
    /// The git commit that helictl was built from (`unknown` outside a checkout).
    pub git_commit: String,
    /// SHA-256 of the scenario as flown (`scenario.toml` beside it, overrides applied).
    pub scenario_sha256: String,
    /// The study's seed.
    pub seed: u64,
    /// Runs in the whole study (all shards).
    pub runs: u64,
    /// This output's share, `K/M`.
    pub shard: String,
    /// Which controllers fly: `all` (the scenario's), or names separated by commas.
    pub controllers: String,
    /// How many of the worst runs are kept with full outputs (`worst/`).
    pub keep: usize,
    /// Every run of the share is in runs.csv (false: an interrupted or partial study).
    pub complete: bool,
    /// Runs whose rows runs.csv holds (the first ones of the share, in order).
    pub completed_runs: u64,
    /// Rows in runs.csv.
    pub rows: u64,
    /// SHA-256 of runs.csv.
    pub runs_csv_sha256: String,
}

impl Study {
    /// The shard, parsed.
    pub fn shard(&self) -> Result<Shard> {
        Shard::parse(&self.shard)
    }

    /// The controllers, parsed.
    pub fn controllers(&self) -> Result<Controllers> {
        Controllers::parse(&self.controllers)
    }

    /// Same study (everything but the share and what it holds).
    pub fn same_study(&self, other: &Study) -> bool {
        (
            &self.helictl_version,
            &self.git_commit,
            &self.scenario_sha256,
            self.seed,
            self.runs,
            &self.controllers,
            self.keep,
        ) == (
            &other.helictl_version,
            &other.git_commit,
            &other.scenario_sha256,
            other.seed,
            other.runs,
            &other.controllers,
            other.keep,
        )
    }
}

/// `summary.json`: the study, then its summary.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryFile<'a> {
    /// What the output is of.
    pub study: &'a Study,
    /// The statistics.
    #[serde(flatten)]
    pub summary: &'a Summary,
}

#[derive(Deserialize)]
struct StudyOnly {
    study: Study,
}

/// Reads the study of the Monte Carlo output `dir` (its `summary.json`).
pub fn read_study(dir: &Path) -> Result<Study> {
    let path = dir.join("summary.json");
    let text = crate::files::read_bounded(&path, MAX_SUMMARY_BYTES)?;
    let s: StudyOnly = serde_json::from_str(&text).with_context(|| {
        format!(
            "{}: not the summary of a Monte Carlo output of this helictl (no valid `study`)",
            path.display()
        )
    })?;
    Ok(s.study)
}

impl Shard {
    /// Parses `K/M` (1 ≤ K ≤ M).
    pub fn parse(text: &str) -> Result<Shard> {
        let (k, m) = text
            .split_once('/')
            .with_context(|| format!("shard {text:?}: expected K/M, e.g. 2/8"))?;
        let index: u64 = k
            .trim()
            .parse()
            .with_context(|| format!("shard {text:?}: K is not a number"))?;
        let count: u64 = m
            .trim()
            .parse()
            .with_context(|| format!("shard {text:?}: M is not a number"))?;
        if count == 0 || index == 0 || index > count {
            bail!("shard {text:?}: need 1 ≤ K ≤ M");
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Controllers {
    /// The name recorded in a study: `all`, or the names joined by commas.
    pub fn name(&self) -> String {
        match self {
            Controllers::All => "all".into(),
            Controllers::Named(names) => names.join(","),
        }
    }

    /// Parses [`Controllers::name`] (and `both`, an earlier study's name of the pair).
    pub fn parse(text: &str) -> Result<Controllers> {
        Ok(match text.trim() {
            "all" | "both" => Controllers::All,
            names => {
                let names: Vec<String> = names.split(',').map(|n| n.trim().to_string()).collect();
                if names.iter().any(String::is_empty) {
                    bail!("controllers `{text}`: expected all, or names separated by commas");
                }
                Controllers::Named(names)
            }
        })
    }
}
