//! What a comparison warns of: a run's stop and its turbulence leaving the Dryden model,
//! barriers reached or exceeded, Theorem 1's unmet conditions, a sampled-data run's stop.

use super::compare::SampledComparison;
use super::ControllerRun;
use crate::math::Short;
use crate::output::metrics::TheoremConditions;
use crate::scenario::Scenario;

/// That the sampled-data run stopped (when and why), if it did.
pub(super) fn sampled_warning(sc: &SampledComparison) -> Option<String> {
    let (t, reason) = (
        sc.run.metrics.stop_time_s?,
        sc.run.metrics.stop_reason.as_ref()?,
    );
    Some(format!(
        "the sampled-data {} run at {} Hz STOPPED at t = {:.4} s: {reason}; its difference from the continuous run is measured up to the stop only{}",
        sc.run.metrics.controller,
        Short(sc.controller_rate_hz),
        Short(t),
        if sc.max_position_difference_after_settling_m.is_none() {
            ", and not after the settling time"
        } else {
            ""
        }
    ))
}

/// What the warnings say of one run alone, calling it `name`: that its turbulence left the
/// Dryden model's altitudes, and that it stopped (when and why).
pub fn run_warnings(name: &str, run: &ControllerRun) -> Vec<String> {
    let mut w = Vec::new();
    if let Some((t, altitude)) = run.left_turbulence_model {
        w.push(format!(
            "the {name} run flew {:.3} m above ground at t = {:.3} s, outside the Dryden low-altitude model's 10–1000 ft (3.05–305 m): from there its turbulence takes σ and L of the nearer end",
            Short(altitude),
            Short(t)
        ));
    }
    if let (Some(t), Some(reason)) = (run.metrics.stop_time_s, &run.metrics.stop_reason) {
        w.push(format!(
            "the {name} run STOPPED at t = {:.4} s: {reason} (data up to the stop is kept)",
            Short(t)
        ));
    }
    w
}

/// Each run's own warnings, then what its barriers say: a BLF that reached a barrier
/// (and Theorem 1's unmet conditions), any other controller past the bounds.
pub(super) fn warnings_of(scenario: &Scenario, runs: &[ControllerRun]) -> Vec<String> {
    let mut w: Vec<String> = runs
        .iter()
        .flat_map(|run| run_warnings(&run.metrics.controller, run))
        .collect();
    for (entry, run) in scenario.controllers.iter().zip(runs) {
        let m = &run.metrics;
        if entry.is_blf() {
            for b in &m.barriers {
                if let Some(t) = b.first_crossing_s {
                    w.push(format!(
                        "the {} controller's {} reached its barrier kb = {} at t = {:.3} s",
                        m.controller,
                        b.error,
                        Short(b.bound),
                        Short(t)
                    ));
                }
            }
        } else {
            let crossed: Vec<String> = m
                .barriers
                .iter()
                .filter(|b| b.max_usage >= 1.0)
                .map(|b| format!("{} ({:.2}×kb)", b.error, Short(b.max_usage)))
                .collect();
            if !crossed.is_empty() {
                let kind = entry.kind.label();
                let who = if m.controller == kind {
                    format!("the {kind} controller")
                } else {
                    format!("{} ({kind})", m.controller)
                };
                w.push(format!(
                    "{who} exceeds the bounds of {}",
                    crossed.join(", ")
                ));
            }
        }
        if let Some(th) = &m.theorem1 {
            w.extend(theorem1_warnings(&m.controller, th));
        }
    }
    w
}

fn theorem1_warnings(name: &str, th: &TheoremConditions) -> Vec<String> {
    let mut w = Vec::new();
    if !th.constant_conditions_hold {
        w.push(format!(
            "Theorem 1's constant conditions fail for {name}: sup k̄7..k̄12 = {:?}",
            th.kbar_7_to_12_sup
        ));
    }
    let failing: Vec<String> = th
        .state_condition_min_margin
        .iter()
        .enumerate()
        .filter(|(_, m)| **m < 0.0)
        .map(|(j, _)| format!("k{}", j + 1))
        .collect();
    if !failing.is_empty() {
        w.push(format!(
            "Theorem 1's state-dependent conditions k_j ≥ 1/(kb_j² − e_j²) fail for {name}'s {} (the run is not covered by the theorem's proof)",
            failing.join(", ")
        ));
    }
    w
}
