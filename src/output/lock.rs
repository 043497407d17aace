//! The advisory lock of an output directory: `.<name>.helictl-lock` beside it, opened
//! without following a link, locked for the whole write and removed on release.

use anyhow::{bail, Context, Result};
use std::fs;
use std::path::{Path, PathBuf};

/// The advisory lock of one output directory: a file beside it, locked, and removed on
/// release.
#[derive(Debug)]
pub(super) struct DirLock {
    path: PathBuf,
    _file: fs::File,
}

impl DirLock {
    /// Locks `path` (created if missing, never through a link) for writing `target`.
    pub(super) fn acquire(path: PathBuf, target: &Path) -> Result<Self> {
        // A lock file removed by its holder between our open and our lock is a new round.
        for _ in 0..16 {
            let file = open_no_follow(&path)
                .with_context(|| format!("cannot open the lock file {}", path.display()))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => bail!(
                    "another helictl is writing {} (it holds {}); wait for it to finish or choose another output",
                    target.display(),
                    path.display()
                ),
                Err(fs::TryLockError::Error(e)) => {
                    return Err(e).with_context(|| format!("cannot lock {}", path.display()))
                }
            }
            if same_file(&file, &path) {
                return Ok(Self { path, _file: file });
            }
        }
        bail!("cannot lock {}: it keeps being replaced", path.display())
    }
}

impl DirLock {
    /// The lock file.
    pub(super) fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while still locked: a waiter that opened it sees it is gone and retries.
        let _ = fs::remove_file(&self.path);
    }
}

#[cfg(unix)]
fn open_no_follow(path: &Path) -> std::io::Result<fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .mode(0o600)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)
}

#[cfg(not(unix))]
fn open_no_follow(path: &Path) -> std::io::Result<fs::File> {
    if fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(std::io::Error::other("is a symbolic link"));
    }
    fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
}

#[cfg(unix)]
fn same_file(file: &fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &fs::File, path: &Path) -> bool {
    path.exists()
}
