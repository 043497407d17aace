//! Feasibility of the barriers at t = 0: |e_ji(0)| < kb_ji for every constrained error.

use super::{Scenario, ScenarioError};
use crate::control::{Backstepping, ControlError, Controller};
use crate::reference::Reference;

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

const NAMES: [&str; 6] = ["e1", "e2", "e3", "e4", "e5", "e6"];
const BOUND_KEYS: [&str; 6] = [
    "kb1_m",
    "kb2_m_s",
    "kb3_m_s2",
    "kb4_m_s3",
    "kb5_rad",
    "kb6_rad_s",
];

/// Name and scenario path of error component `index` (0..14).
pub fn error_label(index: usize) -> (String, String) {
    if index < 12 {
        let (j, axis) = (index / 3, index % 3);
        (
            format!("{}[{}]", NAMES[j], ["x", "y", "z"][axis]),
            format!("controller.bounds.{}[{axis}]", BOUND_KEYS[j]),
        )
    } else {
        let j = index - 8; // 12 → e5, 13 → e6
        (
            NAMES[j].to_string(),
            format!("controller.bounds.{}", BOUND_KEYS[j]),
        )
    }
}

/// The index (0..14, as [`error_label`]) of constrained error `error` ("e1" … "e6") on
/// `axis` (0 for e5, e6).
pub fn barrier_index(error: &str, axis: usize) -> Option<usize> {
    let j = NAMES.iter().position(|n| *n == error)?;
    match j {
        0..=3 if axis < 3 => Some(3 * j + axis),
        4 | 5 if axis == 0 => Some(8 + j),
        _ => None,
    }
}

/// Computes e1(0)..e6(0) of the proposed controller and refuses an infeasible start.
///
/// e_j(0) for j ≥ 2 depends on the bounds of the earlier steps (through α_{j−1}), so the
/// first error at or beyond its bound is the one reported.
pub fn check_feasibility(scenario: &Scenario) -> Result<Feasibility, ScenarioError> {
    let controller = Backstepping::proposed(scenario.controller.model, scenario.controller.gains);
    let reference = scenario.reference.sample(0.0);
    let m = &scenario.initial;
    let model_error = |e: ControlError| ScenarioError {
        path: "initial".to_string(),
        line: None,
        message: format!("the controller cannot start from this state: {e}"),
    };
    let state = match controller.initial_state(0.0, m, &reference) {
        Ok(s) => s,
        Err(ControlError::BarrierReached {
            error,
            axis,
            value,
            bound,
        }) => {
            let (name, path) = error_label(barrier_index(error, axis).unwrap_or(0));
            if !value.is_finite() {
                return Err(ScenarioError {
                    path: String::new(),
                    line: None,
                    message: format!(
                        "{name}(0) = {value}: the scenario's numbers overflow the model at t = 0; check the magnitudes in [plant], [controller_model], [initial] and [reference]"
                    ),
                });
            }
            let error = ScenarioError {
                line: super::error::locate(&scenario.source, &path),
                path,
                message: format!(
                    "infeasible barrier at t = 0: |{name}(0)| = {:.6} ≥ kb = {bound}; the bound must exceed {:.6}",
                    value.abs(),
                    value.abs()
                ),
            };
            return Err(super::keys::blame(&scenario.overrides, error, None));
        }
        Err(e) => return Err(model_error(e)),
    };
    let eval = controller
        .evaluate(0.0, m, &reference, &state, None)
        .map_err(model_error)?;
    let values = eval.telemetry.errors.to_array();
    let bounds = scenario.controller.gains.bounds.to_array();
    let entries = (0..14)
        .map(|i| {
            let (name, bound_path) = error_label(i);
            FeasibilityEntry {
                name,
                bound_path,
                value: values[i],
                bound: bounds[i],
            }
        })
        .collect();
    Ok(Feasibility { entries })
}

#[cfg(test)]
mod tests {
    #[test]
    fn barrier_indices_follow_the_error_labels() {
        for i in 0..14 {
            let label = crate::scenario::error_label(i).0;
            let (error, axis) = match label.split_once('[') {
                Some((e, a)) => (
                    e.to_string(),
                    ["x]", "y]", "z]"].iter().position(|x| *x == a).unwrap(),
                ),
                None => (label.clone(), 0),
            };
            assert_eq!(super::barrier_index(&error, axis), Some(i), "{label}");
        }
        assert_eq!(super::barrier_index("e7", 0), None);
        assert_eq!(super::barrier_index("e1", 3), None);
    }
}
