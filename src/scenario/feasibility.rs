//! Feasibility of the barriers at t = 0: |e_ji(0)| < kb_ji for every constrained error.

use super::{Scenario, ScenarioError};
use crate::control::layout::{barrier_index, error_label};
use crate::control::{BarrierBounds, ControlError};
use crate::math::Short;
use crate::sim::digital::SensorNoise;
use crate::sim::StopCause;

/// One constrained error at t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct FeasibilityEntry {
    /// Display name, e.g. `e2[y]`.
    pub name: String,
    /// Scenario key of its bound, e.g. `controller.bounds.kb2_m_s[1]`.
    pub bound_path: String,
    /// e_ji(0).
    pub value: f64,
    /// kb_ji.
    pub bound: f64,
}

impl FeasibilityEntry {
    /// |e|/kb (below 1 is feasible).
    pub fn usage(&self) -> f64 {
        self.value.abs() / self.bound
    }
}

/// All constrained errors at t = 0 (each below its bound).
#[derive(Debug, Clone, PartialEq)]
pub struct Feasibility {
    /// In the order e1x … e4z, e5, e6.
    pub entries: Vec<FeasibilityEntry>,
}

/// The BLF controller whose barriers the start is checked against: the scenario's first
/// (its own gains and Eq. (28) form), else the paper's with `[controller]`'s.
fn judged_blf(scenario: &Scenario) -> crate::control::Backstepping {
    scenario
        .first_blf()
        .and_then(|i| scenario.controllers[i].build(scenario).ok())
        .and_then(|c| c.backstepping().copied())
        .unwrap_or_else(|| scenario.proposed_controller())
}

/// What the proposed controller sees at t = 0 with `bounds`: the run's own first controller
/// evaluation (its initial filter states, the sensors' bias and, for sampled data, the first
/// noise draw). `Err` is the cause the run would stop with there.
fn errors_at_start(scenario: &Scenario, bounds: &BarrierBounds) -> Result<[f64; 14], StopCause> {
    let mut controller = judged_blf(scenario);
    controller.gains.bounds = *bounds;
    let cl = scenario.closed_loop(&controller);
    let y0 = cl.initial_state(0.0, &scenario.initial)?;
    let sampled = scenario.simulation.integrator.is_sampled();
    let offset = scenario.sensors.map(|s| {
        if sampled {
            SensorNoise::new(&s).next_offset()
        } else {
            s.bias
        }
    });
    let e = cl.evaluate_with(0.0, &y0, None, offset.as_ref())?;
    Ok(e.1.evaluation.telemetry.errors.to_array())
}

/// The start of a scenario: e(0) of every constrained error, every barrier that is
/// infeasible there, and bounds that make it feasible.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// e(0) against the bounds below, in the order e1x … e4z, e5, e6.
    pub entries: Vec<FeasibilityEntry>,
    /// The infeasible barriers, in the order the controller meets them: e(0) with the
    /// bounds before it raised, against the scenario's bound.
    pub infeasible: Vec<FeasibilityEntry>,
    /// The scenario's bounds with each infeasible one raised to `margin` × |e(0)|.
    pub bounds: BarrierBounds,
}

/// Evaluates the start of `scenario` as its run does, raising each infeasible bound to
/// `margin` × |e(0)| (margin > 1) to reach the next: e_j(0) for j ≥ 2 depends on the
/// bounds of the earlier steps (through α_{j−1}).
pub fn start(scenario: &Scenario, margin: f64) -> Result<Start, ScenarioError> {
    let fail = |message: String| ScenarioError {
        path: "initial".to_string(),
        line: None,
        message,
    };
    if !(margin > 1.0 && margin.is_finite()) {
        return Err(fail(format!(
            "the margin must be > 1, got {}",
            Short(margin)
        )));
    }
    let original = scenario.controller.gains.bounds.to_array();
    let mut bounds = original;
    let mut infeasible = Vec::new();
    for _ in 0..=14 {
        match errors_at_start(scenario, &from_array(&bounds)) {
            Ok(values) => {
                let entries = (0..14).map(|i| entry(i, values[i], bounds[i])).collect();
                return Ok(Start {
                    entries,
                    infeasible,
                    bounds: from_array(&bounds),
                });
            }
            Err(StopCause::Controller(ControlError::BarrierReached {
                error, axis, value, ..
            })) => {
                let i = barrier_index(error, axis).unwrap_or(0);
                if !value.is_finite() {
                    return Err(ScenarioError {
                        path: String::new(),
                        line: None,
                        message: format!(
                            "{}(0) = {value}: the scenario's numbers overflow the model at t = 0; check the magnitudes in [plant], [controller_model], [initial] and [reference]",
                            error_label(i).0
                        ),
                    });
                }
                if bounds[i] != original[i] {
                    return Err(fail(format!(
                        "{}(0) = {} is past its barrier at t = 0 even with its bound raised to {}: check the magnitudes in [initial], [sensors] and [reference]",
                        error_label(i).0,
                        Short(value),
                        Short(bounds[i])
                    )));
                }
                infeasible.push(entry(i, value, original[i]));
                bounds[i] = value.abs() * margin;
            }
            Err(cause) => {
                return Err(fail(format!(
                    "the controller cannot start from this state: {cause}"
                )))
            }
        }
    }
    Err(fail("the barriers stay infeasible at t = 0".into()))
}

fn entry(i: usize, value: f64, bound: f64) -> FeasibilityEntry {
    let (name, bound_path) = error_label(i);
    FeasibilityEntry {
        name,
        bound_path,
        value,
        bound,
    }
}

fn from_array(a: &[f64; 14]) -> BarrierBounds {
    let v = |j: usize| [a[3 * j], a[3 * j + 1], a[3 * j + 2]];
    BarrierBounds {
        kb1_m: v(0),
        kb2_m_s: v(1),
        kb3_m_s2: v(2),
        kb4_m_s3: v(3),
        kb5_rad: a[12],
        kb6_rad_s: a[13],
    }
}

/// e1(0)..e6(0) of the scenario's first BLF controller (else the paper's) as its run's
/// first evaluation computes them, or the refusal of an infeasible start naming every
/// infeasible barrier (the first one's bound as the key) and the smallest bound each needs.
/// A scenario that flies no BLF is not refused: it has no barrier to start inside.
pub fn check_feasibility(scenario: &Scenario) -> Result<Feasibility, ScenarioError> {
    let s = start(scenario, SUGGESTED_MARGIN)?;
    let Some(first) = s.infeasible.first() else {
        return Ok(Feasibility { entries: s.entries });
    };
    if scenario.first_blf().is_none() {
        // No controller of the scenario has barriers to start inside: the start is
        // reported against the scenario's bounds (usage ≥ 1 where a BLF could not start),
        // not refused.
        let original = scenario.controller.gains.bounds.to_array();
        let entries = s
            .entries
            .into_iter()
            .enumerate()
            .map(|(i, e)| FeasibilityEntry {
                bound: original[i],
                ..e
            })
            .collect();
        return Ok(Feasibility { entries });
    }
    let all: Vec<String> = s
        .infeasible
        .iter()
        .map(|e| {
            format!(
                "|{}(0)| = {} ≥ kb = {} (needs {} > {})",
                e.name,
                short6(e.value.abs()),
                Short(e.bound),
                e.bound_path,
                short6(e.value.abs())
            )
        })
        .collect();
    let error = ScenarioError {
        line: super::error::locate(&scenario.source, &first.bound_path),
        path: first.bound_path.clone(),
        message: format!(
            "infeasible barrier{} at t = 0: {}{}",
            if all.len() > 1 { "s" } else { "" },
            all.join("; "),
            if all.len() > 1 {
                format!(" (each later one with the bounds before it raised to {SUGGESTED_MARGIN} × |e(0)|; `helictl check --suggest-bounds` prints them)")
            } else {
                String::new()
            }
        ),
    };
    Err(super::keys::blame(&scenario.overrides, error, None))
}

/// The margin by which `--suggest-bounds` raises a bound above |e(0)| by default, and with
/// which a refusal evaluates the barriers after an infeasible one.
pub const SUGGESTED_MARGIN: f64 = 1.3;

/// Six decimals, as the feasibility messages have always printed e(0) (scientific form
/// from 1e6 on: `math::Short`).
fn short6(v: f64) -> String {
    format!("{:.6}", crate::math::Short(v))
}
