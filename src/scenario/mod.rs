//! Scenario files: TOML → raw serde structs ([`raw`]) → a validated [`Scenario`].
//!
//! Parsing refuses unknown keys and wrong types with the dotted path and line; validation
//! refuses out-of-range values naming the path, the value and the rule. The paper's
//! scenario is embedded ([`PAPER_SCENARIO_TOML`], `scenarios/paper.toml`); every key a file
//! leaves out takes its value from it.

mod controllers;
mod error;
mod feasibility;
mod files;
pub mod keys;
pub mod limits;
pub mod raw;
pub mod registry;
mod validate;
pub use validate::table_covers;

pub use crate::control::layout::{barrier_index, error_label};
pub use controllers::{
    BuiltController, ControllerEntry, ControllerKind, GainOverrides, LINEAR_POLES_PER_S,
    LINEAR_YAW_POLES_PER_S, MAX_CONTROLLERS,
};
pub use error::ScenarioError;
pub use feasibility::{
    check_feasibility, start, Feasibility, FeasibilityEntry, Start, SUGGESTED_MARGIN,
};
pub use files::{inline_csv, read_scenario_file, MAX_CSV_BYTES};
pub use keys::Override;
pub use registry::{Factory, OwnController, Registry, RegistryError};

use crate::control::{BacksteppingGains, BarrierKind, Eq28Form, Measurement};
use crate::disturbance::Environment;
use crate::model::HelicopterParams;
use crate::output::metrics::MetricsSettings;
use crate::reference::ReferenceKind;
use crate::sim::digital::{ActuatorLimits, SensorModel};
use crate::sim::SimulationSettings;

/// The paper's Section 5 scenario, as shipped in `scenarios/paper.toml`.
pub const PAPER_SCENARIO_TOML: &str = include_str!("../../scenarios/paper.toml");

/// The controllers a scenario configures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerSpec {
    /// Gains and barrier bounds (shared by the proposed controller and the baseline).
    pub gains: BacksteppingGains,
    /// Form of Eq. (28) for the proposed controller.
    pub eq28: Eq28Form,
    /// Lyapunov terms of the baseline.
    pub baseline: BarrierKind,
    /// The controllers' model of the plant (equal to the plant unless `[controller_model]`
    /// says otherwise).
    pub model: HelicopterParams,
}

/// A validated scenario: everything a run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name (used in reports).
    pub name: String,
    /// The plant.
    pub plant: HelicopterParams,
    /// Initial plant and thrust state.
    pub initial: Measurement,
    /// Reference trajectory.
    pub reference: ReferenceKind,
    /// Disturbances and wind.
    pub disturbance: Environment,
    /// What the controllers share (`[controller]`).
    pub controller: ControllerSpec,
    /// The controllers every run flies, in order (`[[controllers]]`; the paper pair
    /// `blf`, `backstepping` when the file lists none).
    pub controllers: Vec<ControllerEntry>,
    /// Horizon, output rate, integrator.
    pub simulation: SimulationSettings,
    /// Metric settings.
    pub metrics: MetricsSettings,
    /// A sampled-data run of the proposed controller to compare with the continuous one.
    pub sampled_comparison: Option<SimulationSettings>,
    /// Actuator limits.
    pub actuators: Option<ActuatorLimits>,
    /// Sensor bias and noise.
    pub sensors: Option<SensorModel>,
    /// The TOML text the scenario came from (with the overrides applied).
    pub source: String,
    /// The `--set` overrides applied to the file ([`Scenario::from_toml_with`]).
    pub overrides: Vec<Override>,
    /// What is valid but questionable in the scenario, in words, naming the key (a
    /// turbulence intensity far from the mean wind's, say); printed as warnings.
    pub notes: Vec<String>,
}

impl Scenario {
    /// Parses and validates a scenario file's text.
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let raw = raw::parse(text)?;
        validate::validate(raw, text)
    }

    /// [`Self::from_toml`] of `text` with `overrides` applied in order (`--set KEY=VALUE`;
    /// see [`keys`]). The scenario's `source` is then the overridden text. An error in an
    /// overridden key names the override; other errors give the line in `text`.
    pub fn from_toml_with(text: &str, overrides: &[Override]) -> Result<Self, ScenarioError> {
        if overrides.is_empty() {
            return Self::from_toml(text);
        }
        let merged = keys::with_overrides(text, overrides)?;
        match Self::from_toml(&merged) {
            Ok(s) => Ok(Self {
                overrides: overrides.to_vec(),
                ..s
            }),
            Err(e) => Err(keys::blame(overrides, e, Some(text))),
        }
    }

    /// The proposed (BLF) controller of the scenario: its gains, model and Eq. (28) form.
    pub fn proposed_controller(&self) -> crate::control::Backstepping {
        crate::control::Backstepping {
            eq28: self.controller.eq28,
            ..crate::control::Backstepping::proposed(self.controller.model, self.controller.gains)
        }
    }

    /// `controller` wired to the scenario's plant, reference, disturbances, actuators and
    /// sensors: the closed loop every run of the scenario flies.
    pub fn closed_loop<'a>(
        &'a self,
        controller: &'a dyn crate::control::Controller,
    ) -> crate::sim::ClosedLoop<'a> {
        let mut cl =
            crate::sim::ClosedLoop::new(self.plant, controller, &self.reference, &self.disturbance);
        cl.actuator_model = self.controller.model;
        cl.actuators = self.actuators;
        cl.sensors = self.sensors;
        cl
    }

    /// The scenario with every key written out (the defaults filled in): what it flies,
    /// as TOML that reads back to the same scenario.
    pub fn resolved_toml(&self) -> Result<String, ScenarioError> {
        let mut raw = raw::parse(&self.source)?;
        raw.controllers.get_or_insert_with(raw::default_controllers);
        toml::to_string(&raw).map_err(|e| ScenarioError {
            path: String::new(),
            line: None,
            message: format!("cannot write the resolved scenario: {e}"),
        })
    }

    /// The paper's scenario.
    pub fn paper() -> Self {
        match Self::from_toml(PAPER_SCENARIO_TOML) {
            Ok(s) => s,
            // The embedded file is checked by the tests; this cannot fail at run time.
            Err(e) => panic!("embedded paper scenario is invalid: {e}"),
        }
    }
}
