//! Single files: inputs read with a size limit, new files inside a staging directory, and
//! single-file outputs (`replay --out`) replaced atomically without following a link.
//! Directories of results are transactions ([`crate::output::transaction`]).

use anyhow::{bail, Context, Result};
use std::io::{Read, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Largest scenario file read, bytes.
pub const MAX_SCENARIO_BYTES: u64 = 4 << 20;
/// Largest CSV input read (replay inputs, a time series, a Monte Carlo runs.csv), bytes.
pub const MAX_TABLE_BYTES: u64 = 4 << 30;

/// Lower-case hex of `bytes`.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of `bytes`, hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    hex(&sha2::Sha256::digest(bytes))
}

/// Opens `path` for reading, which must be a regular file (a link to one is fine) of at
/// most `limit` bytes; reads past the limit end there. Errors name the path.
pub fn open_bounded(path: &Path, limit: u64) -> Result<std::io::Take<std::fs::File>> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    // Opening a FIFO for reading blocks until a writer comes: non-blocking, the open
    // returns and the check below refuses it (a regular file reads as ever).
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NONBLOCK);
    let file = options
        .open(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let meta = file
        .metadata()
        .with_context(|| format!("cannot read {}", path.display()))?;
    if !meta.is_file() {
        bail!(
            "cannot read {}: not a regular file (a directory, FIFO or device)",
            path.display()
        );
    }
    if meta.len() > limit {
        bail!(
            "cannot read {}: {} bytes is more than the {limit} bytes allowed",
            path.display(),
            meta.len()
        );
    }
    Ok(file.take(limit))
}

/// Reads `path`, which must be a regular file (a link to one is fine) of at most `limit`
/// bytes, as UTF-8 text. Errors name the path.
pub fn read_bounded(path: &Path, limit: u64) -> Result<String> {
    let mut file = open_bounded(path, limit)?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {}", path.display()))?;
    String::from_utf8(bytes)
        .with_context(|| format!("cannot read {}: not UTF-8 text", path.display()))
}

/// Creates `path` (which must not exist; its directories are created) with `bytes`, synced
/// to disk: for files inside a staging directory. Errors name the path.
pub fn write_new(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut file = create_new(path)?;
    file.write_all(bytes)
        .and_then(|()| file.sync_all())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Set once the outputs being written are abandoned (an interrupt): no new file may be
/// created.
static ABANDONED: AtomicBool = AtomicBool::new(false);

/// From now on no new file is created ([`check_not_abandoned`] refuses): the first thing an
/// interrupt does (`output::transaction::abandon_all`).
pub fn refuse_new_files() {
    ABANDONED.store(true, Ordering::SeqCst);
}

/// True once [`refuse_new_files`] was called.
pub fn abandoned() -> bool {
    ABANDONED.load(Ordering::SeqCst)
}

/// Refuses to start a file once an interrupt abandons the outputs being written.
pub fn check_not_abandoned(path: &Path) -> Result<()> {
    if abandoned() {
        bail!("not writing {}: interrupted", path.display());
    }
    Ok(())
}

/// Creates `path` (which must not exist; its directories are created) for writing.
pub fn create_new(path: &Path) -> Result<std::fs::File> {
    check_not_abandoned(path)?;
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    std::fs::File::create_new(path).with_context(|| format!("cannot write {}", path.display()))
}

/// Replaces the single file `path` with `bytes`: written to a temporary file with an
/// unpredictable name beside it, synced, then renamed over it. Refuses a `path` that exists
/// and is not a regular file (a link, FIFO, device or directory).
pub fn replace_file(path: &Path, bytes: &[u8]) -> Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if !m.file_type().is_file() => bail!(
            "cannot write {}: it exists and is not a regular file (a link, FIFO, device or directory); name another file, or - for standard output",
            path.display()
        ),
        _ => {}
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".helictl-")
        .tempfile_in(dir)
        .with_context(|| format!("cannot write in {}", dir.display()))?;
    tmp.write_all(bytes)
        .and_then(|()| tmp.as_file().sync_all())
        .with_context(|| format!("cannot write {}", path.display()))?;
    tmp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
