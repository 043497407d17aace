//! Output files that are never half-written and never mixed with someone else's.
//!
//! * [`write_atomic`]: a temporary file in the same directory, then a rename; the temporary
//!   is registered while in flight so an interrupt handler can remove it
//!   ([`remove_in_flight`]).
//! * [`prepare_run_directory`] / [`record_outputs`]: a run writes into a fresh directory, or
//!   into one that only holds a previous helictl run, whose files (listed in its manifest)
//!   it removes first.

use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;

/// Name of the manifest listing the files a run wrote, relative to the run directory.
pub const MANIFEST: &str = ".helictl-manifest";

static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Registers a temporary file for the lifetime of the guard.
pub struct InFlight(PathBuf);

impl InFlight {
    /// Registers `path`.
    pub fn new(path: PathBuf) -> Self {
        if let Ok(mut v) = IN_FLIGHT.lock() {
            v.push(path.clone());
        }
        Self(path)
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        if let Ok(mut v) = IN_FLIGHT.lock() {
            v.retain(|p| p != &self.0);
        }
    }
}

/// Removes every temporary file still being written (for a Ctrl-C / SIGTERM handler).
pub fn remove_in_flight() {
    if let Ok(v) = IN_FLIGHT.lock() {
        for p in v.iter() {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// A temporary sibling of `path` (keeps the extension, which some encoders need).
pub fn temporary_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_string());
    path.with_file_name(format!(".{}.tmp.{name}", std::process::id()))
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = temporary_sibling(path);
    let _guard = InFlight::new(tmp.clone());
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn is_safe_relative(p: &Path) -> bool {
    p.components().all(|c| matches!(c, Component::Normal(_)))
}

fn read_manifest(dir: &Path) -> Option<Vec<PathBuf>> {
    let text = std::fs::read_to_string(dir.join(MANIFEST)).ok()?;
    Some(
        text.lines()
            .map(PathBuf::from)
            .filter(|p| is_safe_relative(p))
            .collect(),
    )
}

/// Checks, without changing anything, that a run may write into `dir`: it is absent,
/// empty, or holds a previous helictl run. Returns that run's files.
pub fn check_run_directory(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if !dir.exists() {
        return Ok(Vec::new());
    }
    if !dir.is_dir() {
        anyhow::bail!("{} exists and is not a directory", dir.display());
    }
    if std::fs::read_dir(dir)?.next().is_none() {
        return Ok(Vec::new());
    }
    read_manifest(dir).ok_or_else(|| {
        anyhow::anyhow!(
            "{} already holds files that helictl did not write; choose a new --out directory or empty it",
            dir.display()
        )
    })
}

/// Makes `dir` ready for a new run: creates it, or removes the files of the previous
/// helictl run it holds (see [`check_run_directory`]).
pub fn prepare_run_directory(dir: &Path) -> anyhow::Result<()> {
    let files = check_run_directory(dir)?;
    std::fs::create_dir_all(dir)?;
    for f in &files {
        let _ = std::fs::remove_file(dir.join(f));
    }
    // Remove the sub-directories the previous run created, when they are now empty.
    let mut parents: Vec<PathBuf> = files
        .iter()
        .filter_map(|f| f.parent().map(Path::to_path_buf))
        .filter(|p| !p.as_os_str().is_empty())
        .collect();
    parents.sort_by_key(|p| std::cmp::Reverse(p.components().count()));
    parents.dedup();
    for p in parents {
        let _ = std::fs::remove_dir(dir.join(p));
    }
    let _ = std::fs::remove_file(dir.join(MANIFEST));
    Ok(())
}

/// Adds `files` (relative to `dir`) to the run's manifest.
pub fn record_outputs(dir: &Path, files: &[PathBuf]) -> std::io::Result<()> {
    let mut all = read_manifest(dir).unwrap_or_default();
    for f in files {
        if is_safe_relative(f) && !all.contains(f) {
            all.push(f.clone());
        }
    }
    let text: String = all.iter().map(|p| format!("{}\n", p.display())).collect();
    write_atomic(&dir.join(MANIFEST), text.as_bytes())
}
