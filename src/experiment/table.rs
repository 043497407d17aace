//! The metrics table and verdicts printed by `helictl run`: a column per controller.

use super::Comparison;
use crate::output::metrics::RunMetrics;
use std::fmt::Write;

/// Rows of the metrics table: a label, then a cell per run in columns as wide as the
/// longest controller name (at least 14).
struct Rows<'a> {
    s: &'a mut String,
    runs: &'a [&'a RunMetrics],
    width: usize,
}

impl Rows<'_> {
    fn row(&mut self, label: &str, cell: &dyn Fn(&RunMetrics) -> String) {
        let _ = write!(self.s, "{label:<44}");
        for m in self.runs {
            let _ = write!(self.s, " {:>w$}", cell(m), w = self.width);
        }
        self.s.push('\n');
    }

    /// Three rows, one per axis, of a per-axis metric in `unit`.
    fn row3(&mut self, name: &str, unit: &str, f: &dyn Fn(&RunMetrics) -> [f64; 3]) {
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            self.row(&format!("{name} {axis} [{unit}]"), &|m| {
                format!("{:.4e}", f(m)[i])
            });
        }
    }
}

fn metric_rows(s: &mut String, runs: &[&RunMetrics]) {
    let width = runs
        .iter()
        .map(|m| m.controller.chars().count())
        .max()
        .unwrap_or(0)
        .max(14);
    let mut t = Rows { s, runs, width };
    t.row("metric", &|m| m.controller.clone());
    t.row("status", &|m| m.status.to_string());
    t.row("time to ‖e1‖∞ < tolerance [s]", &|m| {
        m.time_to_tolerance_s
            .map_or("never".into(), |t| format!("{t:.2}"))
    });
    t.row3("max |e1| after settling", "m", &|m| {
        m.max_abs_e1_after_settling_m
    });
    t.row3("RMSE of e1", "m", &|m| m.rmse_e1_m);
    t.row3("transient position overshoot", "m", &|m| m.overshoot_m);
    t.row3("overshoot after settling (ripple)", "m", &|m| {
        m.overshoot_after_settling_m
    });
    t.row3("peak velocity error |x2|", "m/s", &|m| {
        m.peak_velocity_error_m_s
    });
    t.row("max usage |e|/kb (all errors)", &|m| {
        format!("{:.3}", m.max_usage)
    });
    t.row("peak |φ|, |θ| [deg]", &|m| {
        format!(
            "{:.1}, {:.1}",
            m.peak_attitude_rad[0].to_degrees(),
            m.peak_attitude_rad[1].to_degrees()
        )
    });
    t.row("T_M range [N]", &|m| {
        format!("{:.1}..{:.1}", m.thrust_range_n[0], m.thrust_range_n[1])
    });
    t.row("peak |T_T| [N]", &|m| {
        format!("{:.3}", m.peak_tail_thrust_n)
    });
    t.row("peak |a|, |b| [rad]", &|m| {
        format!(
            "{:.4}, {:.4}",
            m.peak_flapping_rad[0], m.peak_flapping_rad[1]
        )
    });
    t.row("observer RMS error d1 [m/s²] after settling", &|m| {
        format!("{:.2e}", m.force_observer_rms_error_m_s2)
    });
    t.row("observer RMS error d2 [N·m] after settling", &|m| {
        format!("{:.2e}", m.moment_observer_rms_error_n_m)
    });
}

/// max |e|/kb of each constrained error, a column per controller, naming the controllers
/// that cross a bound.
fn barrier_rows(s: &mut String, runs: &[&RunMetrics]) {
    let names: Vec<&str> = runs.iter().map(|m| m.controller.as_str()).collect();
    let _ = writeln!(
        s,
        "\nbarrier usage max |e|/kb per constrained error ({}):",
        names.join(" / ")
    );
    let Some(first) = runs.first() else {
        return;
    };
    for (i, b) in first.barriers.iter().enumerate() {
        let _ = write!(s, "  {:<6} kb = {:<6}", b.error, b.bound);
        let mut crossing = Vec::new();
        for m in runs {
            let usage = m.barriers.get(i).map_or(f64::NAN, |r| r.max_usage);
            let _ = write!(s, " {usage:>7.3}");
            if usage >= 1.0 {
                crossing.push(m.controller.as_str());
            }
        }
        if !crossing.is_empty() {
            let _ = write!(s, "  crossed by {}", crossing.join(", "));
        }
        s.push('\n');
    }
}

/// The metrics table and verdicts, as printed by `helictl run`.
pub fn summary_table(c: &Comparison) -> String {
    let runs: Vec<&RunMetrics> = c.runs.iter().map(|r| &r.metrics).collect();
    let mut s = String::new();
    for w in &c.warnings {
        let _ = writeln!(s, "WARNING: {w}");
    }
    if !c.warnings.is_empty() {
        s.push('\n');
    }
    metric_rows(&mut s, &runs);
    barrier_rows(&mut s, &runs);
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
    for p in &c.position_differences {
        let d = &p.difference;
        let _ = writeln!(
            s,
            "\nposition difference {} − {}: max |ΔP| x/y/z = {:.3}/{:.3}/{:.3} m at t = {:.2}/{:.2}/{:.2} s",
            p.of, p.minus, d.max_m[0], d.max_m[1], d.max_m[2], d.at_s[0], d.at_s[1], d.at_s[2]
        );
    }
    s.push_str("\nverdicts on the paper's claims:\n");
    if c.verdicts.is_empty() {
        s.push_str("  none: the scenario flies no blf controller, whose claims they are\n");
    }
    for v in &c.verdicts {
        let _ = writeln!(s, "  [{}] {} — {}", v.verdict.label(), v.claim, v.evidence);
    }
    s
}
