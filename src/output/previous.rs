//! What an output directory holds before a transaction: nothing, or a previous helictl
//! result with only the regular files its manifest lists (checked without following any
//! link, and bounded).

use anyhow::{bail, Context, Result};
use std::fs;
use std::path::{Component, Path, PathBuf};

/// Name of the manifest listing the files of a result, relative to its directory.
pub const MANIFEST: &str = ".helictl-manifest";

/// Most entries a previous result may hold (the check of what it holds is bounded).
pub(super) const MAX_ENTRIES: usize = 200_000;

/// What a target directory holds before a transaction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Previous {
    /// Nothing there (or an empty directory).
    Nothing,
    /// A previous helictl result with these files (relative, manifest order).
    Result(Vec<PathBuf>),
}

/// Checks that `target` is absent, an empty directory, or a previous helictl result that
/// holds nothing but the regular files of its manifest (and their directories).
pub fn inspect(target: &Path) -> Result<Previous> {
    let meta = match fs::symlink_metadata(target) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Previous::Nothing),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", target.display())),
    };
    if meta.file_type().is_symlink() {
        bail!(
            "{} is a symbolic link; name the directory itself as the output",
            target.display()
        );
    }
    if !meta.is_dir() {
        bail!("{} exists and is not a directory", target.display());
    }
    let found = list_entries(target)?;
    if found.is_empty() {
        return Ok(Previous::Nothing);
    }
    let manifest = target.join(MANIFEST);
    let listed = match fs::symlink_metadata(&manifest) {
        Ok(m) if m.is_file() => crate::files::read_bounded(&manifest, 64 << 20)?
            .lines()
            .map(PathBuf::from)
            .filter(|p| is_safe_relative(p))
            .collect::<Vec<_>>(),
        _ => bail!(
            "{} already holds files that helictl did not write; choose a new output directory or empty it",
            target.display()
        ),
    };
    for (path, kind) in &found {
        let ok = match kind {
            EntryKind::Directory => listed.iter().any(|l| l.starts_with(path)),
            EntryKind::File => path == Path::new(MANIFEST) || listed.contains(path),
            EntryKind::Other(_) => false,
        };
        if !ok {
            let what = match kind {
                EntryKind::Other(what) => *what,
                _ => "a file",
            };
            bail!(
                "{} holds {what} that helictl did not write: {}; remove it or choose a new output directory",
                target.display(),
                target.join(path).display()
            );
        }
    }
    Ok(Previous::Result(listed))
}

fn is_safe_relative(p: &Path) -> bool {
    !p.as_os_str().is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)))
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EntryKind {
    Directory,
    File,
    Other(&'static str),
}

/// Every entry below `dir` (relative), without following any link; bounded.
fn list_entries(dir: &Path) -> Result<Vec<(PathBuf, EntryKind)>> {
    let mut out = Vec::new();
    let mut pending = vec![PathBuf::new()];
    while let Some(rel) = pending.pop() {
        let entries = fs::read_dir(dir.join(&rel))
            .with_context(|| format!("cannot read {}", dir.join(&rel).display()))?;
        for entry in entries {
            let entry = entry?;
            let path = rel.join(entry.file_name());
            let t = entry.file_type()?;
            let kind = if t.is_symlink() {
                EntryKind::Other("a symbolic link")
            } else if t.is_dir() {
                pending.push(path.clone());
                EntryKind::Directory
            } else if t.is_file() {
                EntryKind::File
            } else {
                EntryKind::Other("a special file (FIFO, socket or device)")
            };
            out.push((path, kind));
            if out.len() > MAX_ENTRIES {
                bail!("{} holds more than {MAX_ENTRIES} entries", dir.display());
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}

/// The regular files below `dir`, relative and sorted (the manifest).
pub(super) fn list_files(dir: &Path) -> Result<Vec<PathBuf>> {
    Ok(list_entries(dir)?
        .into_iter()
        .filter(|(p, k)| *k == EntryKind::File && p != Path::new(MANIFEST))
        .map(|(p, _)| p)
        .collect())
}
