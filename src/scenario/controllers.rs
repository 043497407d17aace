//! The controllers a scenario flies (`[[controllers]]`): each a name and a kind, with what
//! it sets apart from `[controller]`. Everything it does not set is `[controller]`'s, read
//! when the controller is built, so `[controller]` stays the one home of the shared gains,
//! the barrier bounds (the scenario's constraints) and the controller's model of the plant.

use super::registry::OwnController;
use super::Scenario;
use crate::control::{
    Backstepping, BacksteppingGains, BarrierKind, CascadeGains, CascadeLimits, CascadePid,
    Controller, Eq28Form, LinearFeedback,
};

/// Most controllers one scenario flies.
pub const MAX_CONTROLLERS: usize = 8;

/// One controller of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerEntry {
    /// Directory name, legend and column in every output.
    pub name: String,
    /// Its kind and the choices of that kind.
    pub kind: ControllerKind,
    /// Gains it sets apart from `[controller]`'s.
    pub gains: GainOverrides,
}

/// A controller kind: built in, or registered ([`super::registry`]).
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerKind {
    /// The proposed controller, barrier Lyapunov functions; `eq28` `None`: `[controller]`'s.
    Blf {
        /// Form of Eq. (28).
        eq28: Option<Eq28Form>,
    },
    /// The baseline backstepping; `barrier` (quadratic or unit) `None`: `[controller]`'s.
    Backstepping {
        /// Its Lyapunov terms.
        barrier: Option<BarrierKind>,
    },
    /// NDO + feedback linearization with linear feedback ([`LinearFeedback`]).
    Linear {
        /// Rates p_i of the position chain's poles −p_i (each axis), 1/s.
        poles_per_s: [f64; 4],
        /// Rates of the yaw chain's poles, 1/s.
        yaw_poles_per_s: [f64; 2],
    },
    /// The actuator-level, discrete-time cascade ([`CascadePid`]), at the scenario's
    /// controller rate.
    CascadePid {
        /// Its loops' gains.
        gains: CascadeGains,
        /// Its saturations.
        limits: CascadeLimits,
    },
    /// A kind a crate registered, with its `[controllers.params]`.
    Registered {
        /// The kind's name.
        kind: String,
        /// Its settings, read by its factory.
        params: toml::Table,
    },
}

/// The `linear` kind's poles without `poles_per_s`: four at −1 /s on each position chain,
/// which keep every constrained error of the paper's flight inside its barrier (largest
/// usage 0.94; at −1.15 /s it is 1.01): `docs/derivation.md` §10.
pub const LINEAR_POLES_PER_S: [f64; 4] = [1.0; 4];
/// The `linear` kind's yaw poles without `yaw_poles_per_s`, 1/s (e6 usage 0.31 on the
/// paper's flight; 1.23 at −8 /s).
pub const LINEAR_YAW_POLES_PER_S: [f64; 2] = [2.0; 2];

/// A controller built from its entry.
pub enum BuiltController {
    /// `blf` or `backstepping`.
    Backstepping(Backstepping),
    /// `linear`.
    Linear(LinearFeedback),
    /// `cascade-pid`.
    CascadePid(CascadePid),
    /// A registered kind's.
    Own(OwnController),
}

impl std::fmt::Debug for BuiltController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BuiltController::Backstepping(c) => c.fmt(f),
            BuiltController::Linear(c) => c.fmt(f),
            BuiltController::CascadePid(c) => c.fmt(f),
            BuiltController::Own(c) => write!(f, "Own({})", c.name()),
        }
    }
}

impl BuiltController {
    /// As a [`Controller`].
    pub fn controller(&self) -> &(dyn Controller + Send + Sync) {
        match self {
            BuiltController::Backstepping(c) => c,
            BuiltController::Linear(c) => c,
            BuiltController::CascadePid(c) => c,
            BuiltController::Own(c) => c.as_ref(),
        }
    }

    /// The backstepping controller, if it is one (Theorem 1's conditions are its).
    pub fn backstepping(&self) -> Option<&Backstepping> {
        match self {
            BuiltController::Backstepping(c) => Some(c),
            _ => None,
        }
    }
}

impl ControllerKind {
    /// As `kind` names it in a scenario file.
    pub fn label(&self) -> &str {
        match self {
            ControllerKind::Blf { .. } => "blf",
            ControllerKind::Backstepping { .. } => "backstepping",
            ControllerKind::Linear { .. } => "linear",
            ControllerKind::CascadePid { .. } => "cascade-pid",
            ControllerKind::Registered { kind, .. } => kind,
        }
    }
}

/// Gains of `[controllers.gains]`: each `None` is `[controller]`'s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GainOverrides {
    /// k1..k6.
    pub k: Option<[f64; 6]>,
    /// ε1..ε7.
    pub epsilon: Option<[f64; 7]>,
    /// λ1..λ4, s.
    pub lambda_s: Option<[f64; 4]>,
    /// l1, 1/s.
    pub l1_per_s: Option<f64>,
    /// l2, 1/s.
    pub l2_per_s: Option<f64>,
}

impl GainOverrides {
    /// `shared` with these gains in place of its own.
    pub fn over(&self, shared: &BacksteppingGains) -> BacksteppingGains {
        BacksteppingGains {
            k: self.k.unwrap_or(shared.k),
            epsilon: self.epsilon.unwrap_or(shared.epsilon),
            lambda_s: self.lambda_s.unwrap_or(shared.lambda_s),
            l1_per_s: self.l1_per_s.unwrap_or(shared.l1_per_s),
            l2_per_s: self.l2_per_s.unwrap_or(shared.l2_per_s),
            bounds: shared.bounds,
        }
    }
}

impl ControllerEntry {
    /// True for the proposed (BLF) kind.
    pub fn is_blf(&self) -> bool {
        matches!(self.kind, ControllerKind::Blf { .. })
    }

    /// The controller, with `scenario`'s `[controller]` filling in what this entry leaves.
    /// Only a registered kind's factory can refuse (with what it says): one whose scenario
    /// validated builds unless the factory answers differently for the same input.
    pub fn build(&self, scenario: &Scenario) -> Result<BuiltController, String> {
        let spec = &scenario.controller;
        let gains = self.gains.over(&spec.gains);
        Ok(match &self.kind {
            &ControllerKind::Blf { eq28 } => BuiltController::Backstepping(Backstepping {
                eq28: eq28.unwrap_or(spec.eq28),
                ..Backstepping::proposed(spec.model, gains)
            }),
            &ControllerKind::Backstepping { barrier } => {
                BuiltController::Backstepping(Backstepping {
                    barrier: barrier.unwrap_or(spec.baseline),
                    ..Backstepping::baseline(spec.model, gains)
                })
            }
            &ControllerKind::Linear {
                poles_per_s,
                yaw_poles_per_s,
            } => BuiltController::Linear(LinearFeedback::with_poles(
                spec.model,
                gains.bounds,
                [gains.l1_per_s, gains.l2_per_s],
                poles_per_s,
                yaw_poles_per_s,
            )),
            &ControllerKind::CascadePid { gains: g, limits } => {
                BuiltController::CascadePid(CascadePid {
                    params: spec.model,
                    bounds: gains.bounds,
                    gains: g,
                    limits,
                })
            }
            ControllerKind::Registered { kind, params } => {
                let factory = super::registry::factory(kind)
                    .ok_or_else(|| format!("no registered controller kind `{kind}`"))?;
                BuiltController::Own(factory(scenario, params)?)
            }
        })
    }
}

impl Scenario {
    /// The index of the first BLF controller (the one the others are judged against and
    /// the sampled-data comparison flies), if any.
    pub fn first_blf(&self) -> Option<usize> {
        self.controllers.iter().position(ControllerEntry::is_blf)
    }

    /// The runs `helictl run` flies: one per controller, and the sampled-data comparison
    /// (`simulation.compare_sampled_hz`) when asked.
    pub fn run_count(&self) -> usize {
        self.controllers.len() + usize::from(self.sampled_comparison.is_some())
    }

    /// The controller named `name`.
    pub fn controller_named(&self, name: &str) -> Option<&ControllerEntry> {
        self.controllers.iter().find(|c| c.name == name)
    }
}
