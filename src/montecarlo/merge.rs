//! `helictl merge`: the shards of one study joined into the output one job writes, byte
//! for byte (`worst/` included), after checking that they are of one study, complete,
//! undamaged and not overlapping.

use super::rows::{for_each_row, RowWriter};
use super::study::{read_study, Study};
use super::summary::SummaryBuilder;
use super::worst::{worst_directory, WorstRuns};
use super::{fly::write_study_files, Shard};
use crate::files::{open_bounded, read_bounded, MAX_SCENARIO_BYTES, MAX_TABLE_BYTES};
use crate::output::transaction::{inspect, OutputDir, Previous};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// What a merge gave.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The merged study (shard 1/1).
    pub study: Study,
    /// Its statistics.
    pub summary: super::Summary,
    /// Shards that were missing (allowed by `partial`).
    pub missing_shards: Vec<u64>,
}

/// One shard directory and its study.
struct ShardDir {
    dir: PathBuf,
    study: Study,
    shard: Shard,
}

/// Checks the shards against each other; returns them ordered by K and the missing K.
fn check_shards(dirs: &[PathBuf], partial: bool) -> Result<(Vec<ShardDir>, Vec<u64>)> {
    let mut shards = Vec::new();
    for d in dirs {
        let study = read_study(d)?;
        let shard = study.shard()?;
        shards.push(ShardDir {
            dir: d.clone(),
            study,
            shard,
        });
    }
    let Some(first) = shards.first() else {
        bail!("nothing to merge");
    };
    let (reference, count) = (first.study.clone(), first.shard.count);
    for s in &shards {
        if !s.study.same_study(&reference) {
            bail!(
                "{} is of another study than {} (scenario, seed, runs, controllers, keep, helictl version or commit differ)",
                s.dir.display(),
                first.dir.display()
            );
        }
        if s.shard.count != count {
            bail!(
                "{} is shard {} where {} is one of {count}",
                s.dir.display(),
                s.study.shard,
                first.dir.display()
            );
        }
        if !s.study.complete && !partial {
            bail!(
                "{} is a partial shard ({} of its runs); finish it with `helictl montecarlo --resume`, or merge with --partial",
                s.dir.display(),
                s.study.completed_runs
            );
        }
    }
    shards.sort_by_key(|s| s.shard.index);
    for w in shards.windows(2) {
        if w[0].shard.index == w[1].shard.index {
            bail!(
                "{} and {} are the same shard {}",
                w[0].dir.display(),
                w[1].dir.display(),
                w[0].study.shard
            );
        }
    }
    let missing: Vec<u64> = (1..=count)
        .filter(|k| !shards.iter().any(|s| s.shard.index == *k))
        .collect();
    if !missing.is_empty() && !partial {
        bail!("shards {missing:?} of {count} are missing (merge with --partial to accept that)");
    }
    Ok((shards, missing))
}

/// Refuses an output that is one of the inputs, inside one, or holds one.
fn check_output(out: &Path, dirs: &[PathBuf]) -> Result<()> {
    let abs = |p: &Path| -> Result<PathBuf> {
        let parent = match p.parent() {
            Some(x) if !x.as_os_str().is_empty() => x,
            _ => Path::new("."),
        };
        let name = p.file_name().unwrap_or_default();
        Ok(std::fs::canonicalize(parent)
            .with_context(|| format!("cannot resolve {}", parent.display()))?
            .join(name))
    };
    let out_abs = abs(out)?;
    for d in dirs {
        let d_abs =
            std::fs::canonicalize(d).with_context(|| format!("cannot read {}", d.display()))?;
        if out_abs.starts_with(&d_abs) || d_abs.starts_with(&out_abs) {
            bail!(
                "the output {} is, holds or lies inside the input {}: merge into a new directory",
                out.display(),
                d.display()
            );
        }
    }
    Ok(())
}

/// Merges the shard directories `dirs` into `out` as one transaction.
pub fn merge_to(dirs: &[PathBuf], out: &Path, partial: bool) -> Result<Merged> {
    check_output(out, dirs)?;
    let (shards, missing_shards) = check_shards(dirs, partial)?;
    let first = &shards[0];
    let scenario_toml = read_bounded(&first.dir.join("scenario.toml"), MAX_SCENARIO_BYTES)?;
    if super::rows::sha256_hex(scenario_toml.as_bytes()) != first.study.scenario_sha256 {
        bail!(
            "{}: scenario.toml is not the scenario its summary records",
            first.dir.display()
        );
    }
    let tx = OutputDir::begin(out)?;
    let mut writer: Option<RowWriter<std::io::BufWriter<std::fs::File>>> = None;
    let mut summary = SummaryBuilder::default();
    let scenario = crate::scenario::Scenario::from_toml(&scenario_toml)
        .with_context(|| format!("{}: scenario.toml", first.dir.display()))?;
    let primary = first.study.controllers()?.primary(&scenario)?;
    let mut worst = WorstRuns::new(first.study.keep, primary);
    let mut completed_runs = 0;
    let mut sampled_header: Option<Vec<String>> = None;
    for s in &shards {
        let header = copy_rows(s, &mut writer, tx.path(), &mut summary, &mut worst)
            .map_err(|e| tx.named(e))?;
        match &sampled_header {
            Some(h) if *h != header => bail!(
                "{}: runs.csv has other columns than {}",
                s.dir.display(),
                first.dir.display()
            ),
            _ => sampled_header = Some(header),
        }
        completed_runs += s.study.completed_runs;
    }
    let Some(writer) = writer else {
        bail!("nothing to merge");
    };
    let (rows, digest) = writer
        .finish_file(&tx.path().join("runs.csv"))
        .map_err(|e| tx.named(e))?;
    let complete = missing_shards.is_empty() && shards.iter().all(|s| s.study.complete);
    let study = Study {
        shard: Shard::WHOLE.to_string(),
        complete,
        completed_runs,
        rows,
        runs_csv_sha256: digest,
        ..first.study.clone()
    };
    if complete {
        carry_worst(&shards, &worst.runs(), tx.path()).map_err(|e| tx.named(e))?;
    }
    let summary =
        write_study_files(tx.path(), &study, &summary, &scenario_toml).map_err(|e| tx.named(e))?;
    tx.commit()?;
    Ok(Merged {
        study,
        summary,
        missing_shards,
    })
}

/// Copies one shard's rows into the merged file (created on the first shard), checking
/// its row count, checksum and run range; returns its sampled columns.
fn copy_rows(
    s: &ShardDir,
    writer: &mut Option<RowWriter<std::io::BufWriter<std::fs::File>>>,
    out: &Path,
    summary: &mut SummaryBuilder,
    worst: &mut WorstRuns,
) -> Result<Vec<String>> {
    let path = s.dir.join("runs.csv");
    let mut hashing = super::rows::Hashing::new(std::io::sink());
    let input = TeeRead {
        inner: open_bounded(&path, MAX_TABLE_BYTES)?,
        copy: &mut hashing,
    };
    let create = |sampled: &[String]| -> Result<RowWriter<_>> {
        let file = std::io::BufWriter::new(crate::files::create_new(&out.join("runs.csv"))?);
        Ok(RowWriter::new(file, sampled)?)
    };
    let shard = format!("shard {}", s.study.shard);
    let (sampled, rows) = for_each_row(
        input,
        &path,
        s.shard.range(s.study.runs),
        &shard,
        &mut |row| {
            // Every row carries every sampled column of its header.
            if writer.is_none() {
                let keys: Vec<String> = row.sampled.iter().map(|(k, _)| k.clone()).collect();
                *writer = Some(create(&keys)?);
            }
            if let Some(w) = writer.as_mut() {
                w.push(row)?;
            }
            summary.push(row);
            worst.push(row);
            Ok(())
        },
    )?;
    if writer.is_none() {
        *writer = Some(create(&sampled)?);
    }
    let (_, digest) = hashing.finish();
    if rows != s.study.rows || digest != s.study.runs_csv_sha256 {
        bail!(
            "{}: truncated or altered ({rows} rows, checksum {}…; its summary records {} rows, {}…)",
            path.display(),
            &digest[..12],
            s.study.rows,
            &s.study.runs_csv_sha256[..12.min(s.study.runs_csv_sha256.len())]
        );
    }
    Ok(sampled)
}

/// A reader that copies what it reads into a writer (to hash a file as it is parsed).
struct TeeRead<'a, R, W> {
    inner: R,
    copy: &'a mut W,
}

impl<R: std::io::Read, W: std::io::Write> std::io::Read for TeeRead<'_, R, W> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.copy.write_all(&buf[..n])?;
        Ok(n)
    }
}

/// Copies the kept runs from the shards that hold them into `out/worst/`.
fn carry_worst(shards: &[ShardDir], runs: &[u64], out: &Path) -> Result<()> {
    for &run in runs {
        let sub = worst_directory(run);
        let Some(s) = shards
            .iter()
            .find(|s| s.shard.range(s.study.runs).contains(&run))
        else {
            continue;
        };
        let Previous::Result(listed) = inspect(&s.dir)? else {
            bail!("{} holds no Monte Carlo output", s.dir.display());
        };
        let files: Vec<&PathBuf> = listed.iter().filter(|f| f.starts_with(&sub)).collect();
        if files.is_empty() {
            bail!(
                "{} is missing: the shard did not keep run {run}",
                s.dir.join(&sub).display()
            );
        }
        for f in files {
            let (src, dst) = (s.dir.join(f), out.join(f));
            crate::files::check_not_abandoned(&dst)?;
            if let Some(d) = dst.parent() {
                std::fs::create_dir_all(d)?;
            }
            std::fs::copy(&src, &dst).with_context(|| format!("cannot copy {}", src.display()))?;
        }
    }
    Ok(())
}
