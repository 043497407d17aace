//! Records the git commit helictl is built from (when built from a checkout), for the
//! provenance every output carries: the 40 hex digits of HEAD, followed by
//! `-modified-` and 16 hex digits (a hash of the changes) when what the build reads
//! differs from HEAD, so that an output of a modified build never claims a commit's code.

/// What the build reads: a change to any of these is a change to helictl.
const BUILT_FROM: [&str; 10] = [
    "src",
    "build.rs",
    "Cargo.toml",
    "Cargo.lock",
    ".cargo",
    "assets",
    "scenarios",
    "python/src",
    "python/helictl",
    "python/Cargo.toml",
];

fn git(args: &[&str]) -> Option<Vec<u8>> {
    std::process::Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| o.stdout)
}

/// FNV-1a, 64 bits: enough to tell two modified trees apart (not a security hash).
fn fnv1a(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A hash of the tracked changes to `BUILT_FROM` against HEAD and of its untracked files,
/// or `None` when there are none.
fn modification() -> Option<u64> {
    let mut diff_args = vec!["diff", "HEAD", "--binary", "--"];
    diff_args.extend(BUILT_FROM);
    let diff = git(&diff_args)?;
    let mut untracked_args = vec!["ls-files", "--others", "--exclude-standard", "-z", "--"];
    untracked_args.extend(BUILT_FROM);
    let untracked = git(&untracked_args)?;
    if diff.is_empty() && untracked.is_empty() {
        return None;
    }
    let mut hash = fnv1a(0xcbf2_9ce4_8422_2325, &diff);
    for path in untracked.split(|b| *b == 0).filter(|p| !p.is_empty()) {
        hash = fnv1a(hash, path);
        let content = std::str::from_utf8(path)
            .ok()
            .and_then(|p| std::fs::read(p).ok());
        hash = fnv1a(hash, &[0]);
        hash = fnv1a(hash, &content.unwrap_or_default());
    }
    Some(hash)
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"])
        .and_then(|o| String::from_utf8(o).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| s.len() == 40 && s.chars().all(|c| c.is_ascii_hexdigit()));
    let commit = match commit {
        Some(head) => match modification() {
            Some(hash) => format!("{head}-modified-{hash:016x}"),
            None => head,
        },
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=HELICTL_GIT_COMMIT={commit}");
    for path in [
        ".git/HEAD",
        ".git/refs/heads",
        ".git/packed-refs",
        ".git/index",
    ]
    .into_iter()
    .chain(BUILT_FROM)
    {
        if std::path::Path::new(path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}
