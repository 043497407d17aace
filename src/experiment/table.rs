//! The metrics table and verdicts printed by `helictl run`: a column per controller.

use super::Comparison;
use crate::math::Short;
use crate::output::metrics::descriptors::{Parts, AXES, METRICS};
use crate::output::metrics::RunMetrics;
use std::fmt::Write;

/// The metrics table: a row per metric of [`METRICS`] shown in the terminal (a row per axis
/// of a per-axis one), a column per run as wide as its widest cell (at least 14).
fn metric_rows(s: &mut String, runs: &[&RunMetrics]) {
    let values: Vec<serde_json::Value> = runs
        .iter()
        .map(|m| serde_json::to_value(m).unwrap_or_default())
        .collect();
    let mut rows: Vec<(String, Vec<String>)> = Vec::new();
    let mut row = |label: String, cell: &dyn Fn(&serde_json::Value) -> String| {
        rows.push((label, values.iter().map(cell).collect()));
    };
    row("metric".into(), &|v| {
        v["controller"].as_str().unwrap_or("?").to_string()
    });
    for metric in METRICS.iter().filter(|m| m.terminal) {
        match metric.parts {
            Parts::Axes => {
                for (i, axis) in AXES.iter().enumerate() {
                    row(metric.heading(Some(axis)), &|v| {
                        metric.cell(&v[metric.key], Some(i))
                    });
                }
            }
            _ => row(metric.heading(None), &|v| metric.cell(&v[metric.key], None)),
        }
    }
    let width = rows
        .iter()
        .flat_map(|(_, cells)| cells.iter().map(|c| c.chars().count()))
        .max()
        .unwrap_or(0)
        .max(14);
    for (label, cells) in rows {
        let _ = write!(s, "{label:<44}");
        for c in cells {
            let _ = write!(s, " {c:>width$}");
        }
        s.push('\n');
    }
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
        let _ = write!(s, "  {:<6} kb = {:<6}", b.error, Short(b.bound));
        let mut crossing = Vec::new();
        for m in runs {
            let usage = m.barriers.get(i).map_or(f64::NAN, |r| r.max_usage);
            let _ = write!(s, " {:>7.3}", Short(usage));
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
            Short(sc.controller_rate_hz),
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
            p.of,
            p.minus,
            Short(d.max_m[0]),
            Short(d.max_m[1]),
            Short(d.max_m[2]),
            Short(d.at_s[0]),
            Short(d.at_s[1]),
            Short(d.at_s[2])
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
