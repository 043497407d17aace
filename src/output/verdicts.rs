//! Verdicts on the claims of the paper's Section 5: each one holds, fails, or is not
//! judged (the data it needs do not exist), and names the data it used.

use super::metrics::RunMetrics;
use crate::math::Short;
use crate::output::metrics::{quoted_cm, MetricsSettings};
use serde::Serialize;

/// The outcome of a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Judgement {
    /// The data show the claim.
    Holds,
    /// The data contradict the claim.
    Fails,
    /// The data the claim needs do not exist (the horizon is shorter than the settling
    /// time, a run stopped before them); `evidence` says why.
    NotJudged,
}

impl Judgement {
    /// As the table prints it.
    pub fn label(self) -> &'static str {
        match self {
            Judgement::Holds => "holds",
            Judgement::Fails => "FAILS",
            Judgement::NotJudged => "not judged",
        }
    }

    fn of(holds: bool) -> Self {
        if holds {
            Judgement::Holds
        } else {
            Judgement::Fails
        }
    }
}

/// A verdict on one of the paper's claims.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// The claim, in the paper's words.
    pub claim: String,
    /// Holds, fails, or not judged.
    pub verdict: Judgement,
    /// The numbers behind it, or why it is not judged.
    pub evidence: String,
    /// The data it was judged on.
    pub data: String,
    /// The controller a comparative claim compares the BLF with (`None`: a claim of the
    /// BLF alone).
    pub against: Option<String>,
}

impl Verdict {
    /// True when the claim holds.
    pub fn holds(&self) -> bool {
        self.verdict == Judgement::Holds
    }
}

/// Where the run ended, as the reason a claim that needs later data is not judged.
fn ended(m: &RunMetrics) -> String {
    match (&m.stop_time_s, &m.stop_reason) {
        (Some(t), Some(reason)) => {
            format!(
                "the {} run stopped at t = {:.4} s: {reason}",
                m.controller,
                Short(*t)
            )
        }
        _ => format!(
            "the {} run ends at t = {} s (simulation.horizon_s)",
            m.controller,
            Short(m.simulated_until_s)
        ),
    }
}

/// The run has a sample at or after `t_s` (false for a NaN time).
fn reaches(m: &RunMetrics, t_s: f64) -> bool {
    m.simulated_until_s >= t_s
}

fn worst3(a: [f64; 3]) -> f64 {
    a.iter().copied().fold(f64::NAN, f64::max)
}

/// The accuracy claim: ‖e1‖∞ below the tolerance after the settling time.
fn accuracy(p: &RunMetrics, settings: &MetricsSettings) -> Verdict {
    let claim = format!(
        "position error below {} cm after the transient (t ≥ {} s)",
        Short(quoted_cm(settings.tolerance_m)),
        Short(settings.settling_time_s)
    );
    let data = format!(
        "every integrator point of the {} run at t ≥ {} s",
        p.controller,
        Short(settings.settling_time_s)
    );
    let e = p.max_abs_e1_after_settling_m;
    let (verdict, evidence) = if !reaches(p, settings.settling_time_s) {
        (
            Judgement::NotJudged,
            format!(
                "no sample at t ≥ {} s: {}",
                Short(settings.settling_time_s),
                ended(p)
            ),
        )
    } else {
        let numbers = format!(
            "max |e1| after {} s = {:.3e} m (x {:.3e}, y {:.3e}, z {:.3e})",
            Short(settings.settling_time_s),
            worst3(e),
            e[0],
            e[1],
            e[2]
        );
        match p.stop_time_s {
            Some(_) => (Judgement::Fails, format!("{}; {numbers}", ended(p))),
            None => (Judgement::of(worst3(e) < settings.tolerance_m), numbers),
        }
    };
    Verdict {
        claim,
        verdict,
        evidence,
        data,
        against: None,
    }
}

/// The constraint claim: every constrained error inside its barrier.
fn constraints(p: &RunMetrics, others: &[&RunMetrics]) -> Verdict {
    let top = p
        .barriers
        .iter()
        .max_by(|x, y| x.max_usage.total_cmp(&y.max_usage));
    let beside: String = others
        .iter()
        .map(|b| format!("; {} reaches {:.3}", b.controller, Short(b.max_usage)))
        .collect();
    let usage = match top {
        Some(t) => format!(
            "largest usage |e|/kb = {:.3} ({}, kb = {}){beside}",
            Short(t.max_usage),
            t.error,
            Short(t.bound)
        ),
        None => "no samples".into(),
    };
    let (verdict, evidence) = if p.max_usage >= 1.0 || p.stop_kind.as_deref() == Some("barrier") {
        let stop = p
            .stop_time_s
            .map(|_| format!("{}; ", ended(p)))
            .unwrap_or_default();
        (Judgement::Fails, format!("{stop}{usage}"))
    } else if p.stop_time_s.is_some() {
        (
            Judgement::NotJudged,
            format!(
                "{} before the horizon, for another cause than a barrier; up to then {usage}",
                ended(p)
            ),
        )
    } else {
        (Judgement::Holds, usage)
    };
    Verdict {
        claim: "every constrained error stays inside its barrier".into(),
        verdict,
        evidence,
        data: format!(
            "|e|/kb of the 14 constrained errors of the {} run at every integrator point and at its stop",
            p.controller
        ),
        against: None,
    }
}

/// The Fig. 8 claim, on the transient: overshoot over [0, settling time].
fn overshoot(p: &RunMetrics, b: &RunMetrics, settings: &MetricsSettings) -> Verdict {
    let data = format!(
        "transient overshoot (largest excursion past the reference opposite to e1(0), t ≤ {} s) of both runs",
        Short(settings.settling_time_s)
    );
    let claim = format!(
        "smaller transient position overshoot than {} (Fig. 8)",
        b.controller
    );
    let short = [p, b]
        .into_iter()
        .find(|m| !reaches(m, settings.settling_time_s));
    if let Some(m) = short {
        return Verdict {
            claim,
            verdict: Judgement::NotJudged,
            evidence: format!(
                "the transient needs t up to {} s: {}",
                Short(settings.settling_time_s),
                ended(m)
            ),
            data,
            against: Some(b.controller.clone()),
        };
    }
    // Equal within a tenth of the position tolerance (1 mm for 1 cm), or 1 %, counts as no
    // difference: a claim about visible overshoot is not shown by a sub-millimetre one.
    let resolution = 0.1 * settings.tolerance_m;
    let tie = |x: f64, y: f64| (x - y).abs() <= resolution.max(0.01 * x.abs().max(y.abs()));
    let (po, bo) = (p.overshoot_m, b.overshoot_m);
    let smaller = (0..3).all(|i| po[i] < bo[i] || tie(po[i], bo[i]));
    let all_tied = (0..3).all(|i| tie(po[i], bo[i]));
    Verdict {
        claim,
        verdict: Judgement::of(smaller && !all_tied),
        evidence: format!(
            "overshoot x/y/z: {} {:.4}/{:.4}/{:.4} m, {} {:.4}/{:.4}/{:.4} m{}",
            p.controller,
            Short(po[0]),
            Short(po[1]),
            Short(po[2]),
            b.controller,
            Short(bo[0]),
            Short(bo[1]),
            Short(bo[2]),
            if all_tied {
                format!(
                    " — no measurable difference (all within {} m)",
                    Short(resolution)
                )
            } else {
                String::new()
            }
        ),
        data,
        against: Some(b.controller.clone()),
    }
}

/// The Figs. 9–10 claim: smaller velocity and attitude peaks, over the same span.
fn excursions(p: &RunMetrics, b: &RunMetrics) -> Verdict {
    let claim = format!(
        "smaller velocity and attitude excursions than {} (Figs. 9, 10)",
        b.controller
    );
    let data = format!(
        "peak |x2| and peak |φ|, |θ| of both runs over [0, {} s]",
        Short(p.simulated_until_s.min(b.simulated_until_s))
    );
    // Peaks compare only over the same span.
    if p.stop_time_s.is_some() && p.simulated_until_s < b.simulated_until_s {
        return Verdict {
            claim,
            verdict: Judgement::NotJudged,
            evidence: format!(
                "not the same span: {}, {} flew to {} s",
                ended(p),
                b.controller,
                Short(b.simulated_until_s)
            ),
            data,
            against: Some(b.controller.clone()),
        };
    }
    let (pv, bv) = (
        worst3(p.peak_velocity_error_m_s),
        worst3(b.peak_velocity_error_m_s),
    );
    let (pa, ba) = (
        p.peak_attitude_rad[0].max(p.peak_attitude_rad[1]),
        b.peak_attitude_rad[0].max(b.peak_attitude_rad[1]),
    );
    // Smaller by more than 1 % of the larger peak: a claim about visibly smaller excursions
    // is not shown by a difference in the fourth digit.
    let measurably_smaller = |x: f64, y: f64| x < y && y - x > 0.01 * y.abs();
    let (v_smaller, a_smaller) = (measurably_smaller(pv, bv), measurably_smaller(pa, ba));
    let tied: Vec<&str> = [
        (pv < bv && !v_smaller, "velocity"),
        (pa < ba && !a_smaller, "attitude"),
    ]
    .into_iter()
    .filter_map(|(t, what)| t.then_some(what))
    .collect();
    Verdict {
        claim,
        verdict: Judgement::of(v_smaller && a_smaller),
        evidence: format!(
            "peak velocity error {:.3} vs {:.3} m/s; peak |φ|,|θ| {:.1}° vs {:.1}°{}",
            Short(pv),
            Short(bv),
            Short(pa.to_degrees()),
            Short(ba.to_degrees()),
            if tied.is_empty() {
                String::new()
            } else {
                format!(
                    " — {} smaller by less than 1 %: no measurable difference",
                    tied.join(" and ")
                )
            }
        ),
        data,
        against: Some(b.controller.clone()),
    }
}

/// Verdicts on the claims of Section 5: the proposed (BLF) run's own (accuracy,
/// constraints), then the comparative claims against each run of `others`.
pub fn verdicts(
    proposed: &RunMetrics,
    others: &[&RunMetrics],
    settings: &MetricsSettings,
) -> Vec<Verdict> {
    let mut v = vec![accuracy(proposed, settings), constraints(proposed, others)];
    for other in others {
        v.push(overshoot(proposed, other, settings));
        v.push(excursions(proposed, other));
    }
    v
}
