//! Controller kinds beyond the built-in ones: a Rust crate registers its own, by name, and
//! scenarios list them in `[[controllers]]` like any other (`kind = "mine"`, its settings
//! in `[controllers.params]`). `helictl::cli::main_with(registry)` is the whole command
//! line with them; `examples/own_controller.rs` is such a binary.

use super::Scenario;
use crate::control::Controller;
use std::collections::BTreeMap;
use std::sync::OnceLock;
/// The TOML crate whose tables a [`Factory`] reads (`[controllers.params]`).
pub use toml;

/// A controller of one's own, as the simulation takes it.
pub type OwnController = Box<dyn Controller + Send + Sync>;

/// Builds a registered kind's controller for a (validated) scenario from its entry's
/// `[controllers.params]`; an `Err` says what is wrong with them (a scenario naming the
/// kind is then refused, the message under `controllers[i].params`). Called once when a
/// scenario is validated and once per run.
pub type Factory = fn(&Scenario, &toml::Table) -> Result<OwnController, String>;

/// The kinds built in, which no registered kind may take.
pub const BUILT_IN_KINDS: [&str; 4] = ["blf", "backstepping", "linear", "cascade-pid"];

/// Registered controller kinds, by name.
#[derive(Debug, Clone, Default)]
pub struct Registry {
    kinds: BTreeMap<String, Factory>,
}

/// Why a registry cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RegistryError {
    /// The name is a built-in kind's, or not a plain lower-case name.
    #[error("`{0}` cannot name a registered controller kind: it must be lower-case letters, digits and -, starting with a letter, and not a built-in kind ({kinds})", kinds = BUILT_IN_KINDS.join(", "))]
    Name(String),
    /// The name is registered twice.
    #[error("the controller kind `{0}` is registered twice")]
    Twice(String),
    /// Another registry was installed in this process.
    #[error("a different controller registry is already installed in this process")]
    Installed,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// With `kind` built by `factory`.
    pub fn with(mut self, kind: &str, factory: Factory) -> Result<Self, RegistryError> {
        let plain = kind
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
        let starts = kind.chars().next().is_some_and(|c| c.is_ascii_lowercase());
        if !plain || !starts || kind.len() > 32 || BUILT_IN_KINDS.contains(&kind) {
            return Err(RegistryError::Name(kind.into()));
        }
        if self.kinds.insert(kind.into(), factory).is_some() {
            return Err(RegistryError::Twice(kind.into()));
        }
        Ok(self)
    }

    /// The registered kinds' names, in order.
    pub fn kinds(&self) -> impl Iterator<Item = &str> {
        self.kinds.keys().map(String::as_str)
    }

    /// Makes these kinds known to every scenario this process validates, once: a second
    /// installation of the same kinds is allowed, of other kinds refused.
    pub fn install(self) -> Result<(), RegistryError> {
        let names = |r: &Registry| r.kinds().map(str::to_string).collect::<Vec<_>>();
        let installed = INSTALLED.get_or_init(|| self.clone());
        if names(installed) == names(&self) {
            Ok(())
        } else {
            Err(RegistryError::Installed)
        }
    }
}

static INSTALLED: OnceLock<Registry> = OnceLock::new();

/// The factory of a registered kind, if the installed registry has it.
pub(crate) fn factory(kind: &str) -> Option<Factory> {
    INSTALLED.get()?.kinds.get(kind).copied()
}

/// The installed registry's kinds (none without one).
pub(crate) fn registered_kinds() -> Vec<String> {
    INSTALLED
        .get()
        .map(|r| r.kinds().map(str::to_string).collect())
        .unwrap_or_default()
}
