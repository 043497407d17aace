//! The metrics table and verdicts printed by `helictl run`.

use super::Comparison;
use crate::output::metrics::RunMetrics;

/// The metrics table and verdicts, as printed by `helictl run`.
pub fn summary_table(c: &Comparison) -> String {
    use std::fmt::Write;
    let (p, b) = (&c.proposed.metrics, &c.baseline.metrics);
    let mut s = String::new();
    for w in &c.warnings {
        let _ = writeln!(s, "WARNING: {w}");
    }
    if !c.warnings.is_empty() {
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "{:<44} {:>14} {:>14}",
        "metric", p.controller, b.controller
    );
    let row3 = |s: &mut String, name: &str, unit: &str, f: &dyn Fn(&RunMetrics) -> [f64; 3]| {
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            let label = format!("{name} {axis} [{unit}]");
            let _ = writeln!(s, "{label:<44} {:>14.4e} {:>14.4e}", f(p)[i], f(b)[i]);
        }
    };
    let row = |s: &mut String, name: &str, f: &dyn Fn(&RunMetrics) -> String| {
        let _ = writeln!(s, "{name:<44} {:>14} {:>14}", f(p), f(b));
    };
    row(&mut s, "status", &|m| m.status.to_string());
    row(&mut s, "time to ‖e1‖∞ < tolerance [s]", &|m| {
        m.time_to_tolerance_s
            .map_or("never".into(), |t| format!("{t:.2}"))
    });
    row3(&mut s, "max |e1| after settling", "m", &|m| {
        m.max_abs_e1_after_settling_m
    });
    row3(&mut s, "RMSE of e1", "m", &|m| m.rmse_e1_m);
    row3(&mut s, "transient position overshoot", "m", &|m| {
        m.overshoot_m
    });
    row3(&mut s, "overshoot after settling (ripple)", "m", &|m| {
        m.overshoot_after_settling_m
    });
    row3(&mut s, "peak velocity error |x2|", "m/s", &|m| {
        m.peak_velocity_error_m_s
    });
    row(&mut s, "max usage |e|/kb (all errors)", &|m| {
        format!("{:.3}", m.max_usage)
    });
    row(&mut s, "peak |φ|, |θ| [deg]", &|m| {
        format!(
            "{:.1}, {:.1}",
            m.peak_attitude_rad[0].to_degrees(),
            m.peak_attitude_rad[1].to_degrees()
        )
    });
    row(&mut s, "T_M range [N]", &|m| {
        format!("{:.1}..{:.1}", m.thrust_range_n[0], m.thrust_range_n[1])
    });
    row(&mut s, "peak |T_T| [N]", &|m| {
        format!("{:.3}", m.peak_tail_thrust_n)
    });
    row(&mut s, "peak |a|, |b| [rad]", &|m| {
        format!(
            "{:.4}, {:.4}",
            m.peak_flapping_rad[0], m.peak_flapping_rad[1]
        )
    });
    row(
        &mut s,
        "observer RMS error d1 [m/s²] after settling",
        &|m| format!("{:.2e}", m.force_observer_rms_error_m_s2),
    );
    row(
        &mut s,
        "observer RMS error d2 [N·m] after settling",
        &|m| format!("{:.2e}", m.moment_observer_rms_error_n_m),
    );
    s.push_str("\nbarrier usage max |e|/kb per constrained error (proposed / baseline):\n");
    for (bp, bb) in p.barriers.iter().zip(&b.barriers) {
        let flag = if bb.max_usage >= 1.0 {
            "  baseline crosses"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "  {:<6} kb = {:<6} {:>7.3} {:>7.3}{flag}",
            bp.error, bp.bound, bp.max_usage, bb.max_usage
        );
    }
    if let Some(sc) = &c.sampled {
        let _ = writeln!(
            s,
            "\nsampled-data {} at {} Hz vs continuous: max position difference {:.3e} m, after settling {} ({})",
            sc.run.metrics.controller,
            sc.controller_rate_hz,
            sc.max_position_difference_m,
            sc.max_position_difference_after_settling_m
                .map_or("not judged (no common sample after the settling time)".into(), |d| format!("{d:.3e} m")),
            sc.run.metrics.status
        );
    }
    let d = &c.position_difference;
    let _ = writeln!(
        s,
        "\nposition difference {} − {}: max |ΔP| x/y/z = {:.3}/{:.3}/{:.3} m at t = {:.2}/{:.2}/{:.2} s",
        p.controller, b.controller, d.max_m[0], d.max_m[1], d.max_m[2], d.at_s[0], d.at_s[1], d.at_s[2]
    );
    s.push_str("\nverdicts on the paper's claims:\n");
    for v in &c.verdicts {
        let _ = writeln!(s, "  [{}] {} — {}", v.verdict.label(), v.claim, v.evidence);
    }
    s
}
