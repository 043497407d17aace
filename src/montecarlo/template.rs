//! What the draws of a study share when its reference is a table that no variation touches:
//! the rows are parsed and their spline fitted once per study, not once per draw (a table
//! of 6,000 rows made each draw about 100 ms slower than the helix's).

use crate::reference::ReferenceKind;
use crate::scenario::{Scenario, ScenarioError};
use std::sync::{Arc, OnceLock};

/// The stand-in reference a draw is validated with before it gets the table.
const STAND_IN: &str = "[reference]\nkind = \"setpoint\"\nposition_m = [0.0, 0.0, 0.0]\n";

/// A base scenario's document without its table, and the table, validated once.
#[derive(Debug)]
pub struct DrawTemplate {
    /// The base scenario's source it was made from (a draw of another base does not use it).
    source: String,
    /// That source's document without `[reference]` and `[montecarlo]`.
    pub doc: toml::Table,
    /// `[reference]` as TOML text, appended to each draw's source.
    reference_text: String,
    /// The validated table.
    reference: ReferenceKind,
}

/// The template of the first base a study draws from (a spec is made for one base).
#[derive(Debug, Clone, Default)]
pub struct TemplateCache(Arc<OnceLock<Option<DrawTemplate>>>);

impl TemplateCache {
    /// The template for `base` when its reference is a table and no key of `varied` is in
    /// `[reference]`.
    pub fn for_base<'a>(
        &'a self,
        base: &Scenario,
        mut varied: impl Iterator<Item = &'a str>,
    ) -> Option<&'a DrawTemplate> {
        if varied.any(|k| k == "reference" || k.starts_with("reference.")) {
            return None;
        }
        let template = self.0.get_or_init(|| DrawTemplate::of(base)).as_ref()?;
        (template.source == base.source).then_some(template)
    }
}

impl DrawTemplate {
    fn of(base: &Scenario) -> Option<Self> {
        let ReferenceKind::Table(_) = &base.reference else {
            return None;
        };
        let mut doc: toml::Table = base.source.parse().ok()?;
        let mut reference = toml::Table::new();
        reference.insert("reference".into(), doc.remove("reference")?);
        doc.remove("montecarlo");
        Some(Self {
            source: base.source.clone(),
            doc,
            reference_text: toml::to_string(&reference).ok()?,
            reference: base.reference.clone(),
        })
    }

    /// The scenario of a draw's document (this template's with the draw's values): validated
    /// with a stand-in reference, then given the table (which must still cover the flight);
    /// its source is the draw's document with the table.
    pub fn scenario(&self, doc: &toml::Table) -> Result<Scenario, ScenarioError> {
        let light = toml::to_string(doc).unwrap_or_default();
        let mut scenario = Scenario::from_toml(&format!("{light}\n{STAND_IN}"))?;
        crate::scenario::table_covers(&self.reference, scenario.simulation.horizon_s).map_err(
            |message| ScenarioError {
                path: "reference.t_s".into(),
                line: None,
                message,
            },
        )?;
        scenario.reference = self.reference.clone();
        scenario.source = format!("{light}\n{}", self.reference_text);
        Ok(scenario)
    }
}
