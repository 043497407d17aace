//! What made an output: helictl's version, the git commit it was built from, and the
//! command line of the process that wrote it.

use serde::Serialize;

/// helictl's version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// The git commit helictl was built from (`unknown` outside a checkout).
pub const GIT_COMMIT: &str = env!("HELICTL_GIT_COMMIT");

/// The provenance block of `metrics.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Provenance {
    /// helictl's version.
    pub helictl_version: &'static str,
    /// The git commit it was built from.
    pub git_commit: &'static str,
    /// The command line of the process that wrote the output.
    pub command_line: Vec<String>,
}

impl Provenance {
    /// Of this process.
    pub fn of_this_process() -> Self {
        Self {
            helictl_version: VERSION,
            git_commit: GIT_COMMIT,
            command_line: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect(),
        }
    }
}
