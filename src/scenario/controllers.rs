//! The controllers a scenario flies (`[[controllers]]`): each a name and a kind, with what
//! it sets apart from `[controller]`. Everything it does not set is `[controller]`'s, read
//! when the controller is built, so `[controller]` stays the one home of the shared gains,
//! the barrier bounds (the scenario's constraints) and the controller's model of the plant.

use super::Scenario;
use crate::control::{Backstepping, BacksteppingGains, BarrierKind, Eq28Form};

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

/// A built-in controller kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
}

impl ControllerKind {
    /// As `kind` names it in a scenario file.
    pub fn label(&self) -> &'static str {
        match self {
            ControllerKind::Blf { .. } => "blf",
            ControllerKind::Backstepping { .. } => "backstepping",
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
    pub fn build(&self, scenario: &Scenario) -> Backstepping {
        let spec = &scenario.controller;
        let gains = self.gains.over(&spec.gains);
        match self.kind {
            ControllerKind::Blf { eq28 } => Backstepping {
                eq28: eq28.unwrap_or(spec.eq28),
                ..Backstepping::proposed(spec.model, gains)
            },
            ControllerKind::Backstepping { barrier } => Backstepping {
                barrier: barrier.unwrap_or(spec.baseline),
                ..Backstepping::baseline(spec.model, gains)
            },
        }
    }
}

impl Scenario {
    /// The index of the first BLF controller (the one the others are judged against and
    /// the sampled-data comparison flies), if any.
    pub fn first_blf(&self) -> Option<usize> {
        self.controllers.iter().position(ControllerEntry::is_blf)
    }

    /// The controller named `name`.
    pub fn controller_named(&self, name: &str) -> Option<&ControllerEntry> {
        self.controllers.iter().find(|c| c.name == name)
    }
}
