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

use super::lock::DirLock;
pub use super::previous::{inspect, Previous, MANIFEST};
use super::previous::{list_files, MAX_ENTRIES};
use anyhow::{bail, Context, Result};
use std::fs;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;

/// Staging directories in flight and their locks; held while a commit swaps, so an
/// interrupt removes either the new result before the swap or the old one after it.
static ACTIVE: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());

/// Removes every staging directory in flight and its lock (for a Ctrl-C / SIGTERM handler
/// that then exits): the directories being written keep their previous result. Writers
/// still running create no new file from here on ([`crate::files::abandoned`]).
pub fn abandon_all() {
    crate::files::refuse_new_files();
    let active = ACTIVE.lock().unwrap_or_else(|p| p.into_inner());
    for (staging, lock) in active.iter() {
        remove_until_gone(staging);
        let _ = fs::remove_file(lock);
    }
}

/// Removes `dir`, again while a writer that was past its last check adds to it (bounded).
fn remove_until_gone(dir: &Path) {
    for _ in 0..100 {
        match fs::remove_dir_all(dir) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
            _ => return,
        }
    }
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
        // Held until the staging directory is registered: an interrupt waits for it, then
        // removes both the lock file and the staging directory.
        let mut active = ACTIVE.lock().unwrap_or_else(|p| p.into_inner());
        let lock = DirLock::acquire(parent.join(format!(".{name}.helictl-lock")), target)?;
        recover_stale(&parent, &name, target)?;
        let previous = inspect(target)?;
        let staging = tempfile::Builder::new()
            .prefix(&format!(".{name}.helictl-staging-"))
            .rand_bytes(12)
            .tempdir_in(&parent)
            .with_context(|| format!("cannot create a staging directory in {}", parent.display()))?
            .keep();
        active.push((staging.clone(), lock.path().to_path_buf()));
        drop(active);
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

    /// `work` on the staging directory, its error [`OutputDir::named`].
    pub fn within<T>(&self, work: impl FnOnce(&Path) -> Result<T>) -> Result<T> {
        work(&self.staging).map_err(|e| self.named(e))
    }

    /// `e` naming the target where it names the staging directory (an error quotes the file
    /// a user will look for, not the copy that is removed). Its causes keep their types
    /// unless one quotes the staging directory.
    pub fn named(&self, e: anyhow::Error) -> anyhow::Error {
        let (Some(staging), Some(target)) = (self.staging.file_name(), self.target.file_name())
        else {
            return e;
        };
        let (staging, target) = (staging.to_string_lossy(), target.to_string_lossy());
        if !e.chain().any(|c| c.to_string().contains(&*staging)) {
            return e;
        }
        let mut causes: Vec<String> = e
            .chain()
            .map(|c| c.to_string().replace(&*staging, &target))
            .collect();
        let mut named = anyhow::anyhow!(causes.pop().unwrap_or_default());
        while let Some(cause) = causes.pop() {
            named = named.context(cause);
        }
        named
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
            crate::files::check_not_abandoned(&to)?;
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
        crate::files::write_new(&self.staging.join(MANIFEST), text.as_bytes())?;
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
        // The lock file goes while an interrupt waits, so that it finds either both the
        // registration and the lock or neither.
        let mut active = ACTIVE.lock().unwrap_or_else(|p| p.into_inner());
        active.retain(|(s, _)| s != &self.staging);
        self.lock.take();
        drop(active);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_replaces_and_drop_keeps_the_previous_result() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        let tx = OutputDir::begin(&target).unwrap();
        crate::files::write_new(&tx.path().join("a.txt"), b"one").unwrap();
        tx.commit().unwrap();
        assert_eq!(fs::read(target.join("a.txt")).unwrap(), b"one");
        assert_eq!(
            fs::read_to_string(target.join(MANIFEST)).unwrap(),
            "a.txt\n"
        );
        // A transaction dropped without commit leaves the previous result.
        let tx = OutputDir::begin(&target).unwrap();
        assert_eq!(tx.previous(), &Previous::Result(vec!["a.txt".into()]));
        crate::files::write_new(&tx.path().join("b.txt"), b"two").unwrap();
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
        crate::files::write_new(&tx.path().join("a.txt"), b"one").unwrap();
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
