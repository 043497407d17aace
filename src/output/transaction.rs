//! An output directory written as a transaction.
//!
//! [`OutputDir::begin`] locks `DIR` (an advisory lock on `.<name>.helictl-lock` beside it),
//! checks that `DIR` is absent, empty or a previous helictl result (only regular files that
//! its manifest lists, no symbolic link, FIFO or device anywhere), and creates a staging
//! directory beside it with an unpredictable name. Everything is written into the staging
//! directory; [`OutputDir::commit`] lists what was written in the manifest and swaps the
//! staging directory into place (`renameat2(RENAME_EXCHANGE)` on Linux, else two renames
//! that a later run completes if it was cut between them), then removes the previous
//! result. At every instant `DIR` holds the complete previous result or the complete new
//! one. A transaction dropped without commit, or abandoned by an interrupt
//! ([`abandon_all`]), removes its staging directory and leaves `DIR` as it was.

use anyhow::{bail, Context, Result};
use std::fs;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;

/// Name of the manifest listing the files of a result, relative to its directory.
pub const MANIFEST: &str = ".helictl-manifest";

/// Most entries a previous result may hold (the check of what it holds is bounded).
const MAX_ENTRIES: usize = 200_000;

/// Staging directories in flight and their locks; held while a commit swaps, so an
/// interrupt removes either the new result before the swap or the old one after it.
static ACTIVE: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());

/// Removes every staging directory in flight and its lock (for a Ctrl-C / SIGTERM handler
/// that then exits): the directories being written keep their previous result.
pub fn abandon_all() {
    let active = ACTIVE.lock().unwrap_or_else(|p| p.into_inner());
    for (staging, lock) in active.iter() {
        let _ = fs::remove_dir_all(staging);
        let _ = fs::remove_file(lock);
    }
}

/// The advisory lock of one output directory: a file beside it, locked, and removed on
/// release.
#[derive(Debug)]
struct DirLock {
    path: PathBuf,
    _file: fs::File,
}

impl DirLock {
    fn acquire(path: PathBuf, target: &Path) -> Result<Self> {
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

/// What a target directory holds before a transaction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Previous {
    /// Nothing there (or an empty directory).
    Nothing,
    /// A previous helictl result with these files (relative, manifest order).
    Result(Vec<PathBuf>),
}

/// A result being written into a staging directory beside its target.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    previous: Previous,
    committed: bool,
    lock: Option<DirLock>,
}

/// The target's parent (created if missing) and its name; refuses `.`, `..` and `/`.
fn split_target(target: &Path) -> Result<(PathBuf, String)> {
    let name = match target.components().next_back() {
        Some(Component::Normal(n)) => n.to_string_lossy().into_owned(),
        _ => bail!(
            "output {} must name a directory (not ., .. or /)",
            target.display()
        ),
    };
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent).with_context(|| format!("cannot create {}", parent.display()))?;
    Ok((parent, name))
}

impl OutputDir {
    /// Locks `target`, checks what it holds, cleans what dead helictl processes left beside
    /// it, and creates the staging directory.
    pub fn begin(target: &Path) -> Result<Self> {
        let (parent, name) = split_target(target)?;
        let lock = DirLock::acquire(parent.join(format!(".{name}.helictl-lock")), target)?;
        recover_stale(&parent, &name, target)?;
        let previous = inspect(target)?;
        let staging = tempfile::Builder::new()
            .prefix(&format!(".{name}.helictl-staging-"))
            .rand_bytes(12)
            .tempdir_in(&parent)
            .with_context(|| format!("cannot create a staging directory in {}", parent.display()))?
            .keep();
        ACTIVE
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push((staging.clone(), lock.path.clone()));
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            previous,
            committed: false,
            lock: Some(lock),
        })
    }

    /// Where to write: the staging directory.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The directory the result goes to.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// What the target held when the transaction began.
    pub fn previous(&self) -> &Previous {
        &self.previous
    }

    /// Hard-links (or copies) the previous result's `files` into the staging directory, to
    /// be kept in the new result. Only files of the manifest, checked to be regular files.
    pub fn carry(&self, files: &[PathBuf]) -> Result<()> {
        let Previous::Result(listed) = &self.previous else {
            return Ok(());
        };
        for f in files.iter().filter(|f| listed.contains(f)) {
            let (from, to) = (self.target.join(f), self.staging.join(f));
            if let Some(dir) = to.parent() {
                fs::create_dir_all(dir)?;
            }
            if fs::hard_link(&from, &to).is_err() {
                fs::copy(&from, &to).with_context(|| format!("cannot copy {}", from.display()))?;
            }
        }
        Ok(())
    }

    /// Writes the manifest and swaps the new result into place; then removes the old one.
    pub fn commit(mut self) -> Result<()> {
        let files = list_files(&self.staging)?;
        let text: String = files.iter().map(|p| format!("{}\n", p.display())).collect();
        super::files::write_new(&self.staging.join(MANIFEST), text.as_bytes())?;
        sync_dir(&self.staging);
        let swapped = {
            let _interrupts_wait = ACTIVE.lock().unwrap_or_else(|p| p.into_inner());
            let swapped = swap_into_place(&self.staging, &self.target);
            self.committed = swapped.is_ok();
            swapped
        }
        .with_context(|| format!("cannot move the result into {}", self.target.display()));
        if self.committed {
            // The staging path now holds the previous result (if any).
            let _ = fs::remove_dir_all(&self.staging);
            if let Some(parent) = self.target.parent() {
                sync_dir(parent);
            }
        }
        swapped
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
        }
        let mut active = ACTIVE.lock().unwrap_or_else(|p| p.into_inner());
        active.retain(|(s, _)| s != &self.staging);
        drop(active);
        self.lock.take();
    }
}

fn sync_dir(dir: &Path) {
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Moves `staging` to `target`: an atomic exchange when `target` exists, else a rename that
/// does not replace.
#[cfg(target_os = "linux")]
fn swap_into_place(staging: &Path, target: &Path) -> std::io::Result<()> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    let exists = fs::symlink_metadata(target).is_ok();
    let flags = if exists {
        RenameFlags::EXCHANGE
    } else {
        RenameFlags::NOREPLACE
    };
    match renameat_with(CWD, staging, CWD, target, flags) {
        Ok(()) => Ok(()),
        Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {
            swap_by_renames(staging, target)
        }
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(target_os = "linux"))]
fn swap_into_place(staging: &Path, target: &Path) -> std::io::Result<()> {
    swap_by_renames(staging, target)
}

/// The previous result renamed aside, the new one in, the previous one to `staging`'s name.
/// A run cut between the two renames is completed by the next [`OutputDir::begin`].
fn swap_by_renames(staging: &Path, target: &Path) -> std::io::Result<()> {
    if fs::symlink_metadata(target).is_err() {
        return fs::rename(staging, target);
    }
    let aside = aside_name(staging);
    fs::rename(target, &aside)?;
    if let Err(e) = fs::rename(staging, target) {
        let _ = fs::rename(&aside, target);
        return Err(e);
    }
    fs::rename(&aside, staging)
}

fn aside_name(staging: &Path) -> PathBuf {
    let name = staging
        .file_name()
        .map(|n| {
            n.to_string_lossy()
                .replace(".helictl-staging-", ".helictl-previous-")
        })
        .unwrap_or_default();
    staging.with_file_name(name)
}

/// With the lock held, what dead processes left beside `target` is theirs alone: staging
/// directories are removed; a previous result set aside by a swap cut short is put back.
fn recover_stale(parent: &Path, name: &str, target: &Path) -> Result<()> {
    let (staging, previous) = (
        format!(".{name}.helictl-staging-"),
        format!(".{name}.helictl-previous-"),
    );
    let entries =
        fs::read_dir(parent).with_context(|| format!("cannot read {}", parent.display()))?;
    for entry in entries.take(MAX_ENTRIES).flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if !is_dir {
            continue;
        }
        if file_name.starts_with(&previous) && fs::symlink_metadata(target).is_err() {
            fs::rename(&path, target).with_context(|| {
                format!(
                    "cannot restore {} from {}",
                    target.display(),
                    path.display()
                )
            })?;
        } else if file_name.starts_with(&staging) || file_name.starts_with(&previous) {
            let _ = fs::remove_dir_all(&path);
        }
    }
    Ok(())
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
        Ok(m) if m.is_file() => super::files::read_bounded(&manifest, 64 << 20)?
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
fn list_files(dir: &Path) -> Result<Vec<PathBuf>> {
    Ok(list_entries(dir)?
        .into_iter()
        .filter(|(p, k)| *k == EntryKind::File && p != Path::new(MANIFEST))
        .map(|(p, _)| p)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_replaces_and_drop_keeps_the_previous_result() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        let tx = OutputDir::begin(&target).unwrap();
        super::super::files::write_new(&tx.path().join("a.txt"), b"one").unwrap();
        tx.commit().unwrap();
        assert_eq!(fs::read(target.join("a.txt")).unwrap(), b"one");
        assert_eq!(
            fs::read_to_string(target.join(MANIFEST)).unwrap(),
            "a.txt\n"
        );
        // A transaction dropped without commit leaves the previous result.
        let tx = OutputDir::begin(&target).unwrap();
        assert_eq!(tx.previous(), &Previous::Result(vec!["a.txt".into()]));
        super::super::files::write_new(&tx.path().join("b.txt"), b"two").unwrap();
        drop(tx);
        assert_eq!(fs::read(target.join("a.txt")).unwrap(), b"one");
        assert!(!target.join("b.txt").exists());
        // Nothing but the result is left beside it.
        let names: Vec<_> = fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out")]);
    }

    #[test]
    fn a_second_transaction_on_one_directory_is_refused() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        let _first = OutputDir::begin(&target).unwrap();
        let e = OutputDir::begin(&target).unwrap_err().to_string();
        assert!(e.contains("another helictl is writing"), "{e}");
    }

    #[test]
    fn a_swap_cut_between_its_renames_is_completed() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        let tx = OutputDir::begin(&target).unwrap();
        super::super::files::write_new(&tx.path().join("a.txt"), b"one").unwrap();
        tx.commit().unwrap();
        // As a process killed after renaming the previous result aside leaves it.
        let aside = root.path().join(".out.helictl-previous-abc");
        fs::rename(&target, &aside).unwrap();
        fs::create_dir(root.path().join(".out.helictl-staging-def")).unwrap();
        let tx = OutputDir::begin(&target).unwrap();
        assert_eq!(tx.previous(), &Previous::Result(vec!["a.txt".into()]));
        drop(tx);
        assert_eq!(fs::read(target.join("a.txt")).unwrap(), b"one");
        assert!(!aside.exists() && !root.path().join(".out.helictl-staging-def").exists());
    }
}
