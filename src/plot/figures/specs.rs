//! What each figure shows: its title and panels (`Spec`), one function per figure, from a
//! run directory.

use super::{Content, Spec};
use crate::math::Short;
use crate::plot::panels::Panel;
use crate::plot::{controller_color, RunDirectory, RunTable, DESIRED, ESTIMATE, LIMIT};
use anyhow::Result;
use plotters::style::RGBColor;

/// " — STOPPED at t = …" for run `i` if it stopped (a figure's title says so).
fn stop_note(run: &RunDirectory, i: usize) -> String {
    match run.stop(i) {
        Some((t, _)) => format!(" — STOPPED at t = {:.3} s", Short(t)),
        None => String::new(),
    }
}

/// A marker at each stop of the runs `which`: its time and "<controller> stopped".
fn markers(run: &RunDirectory, which: &[usize]) -> Vec<(f64, String)> {
    which
        .iter()
        .filter_map(|&i| {
            let name = &run.runs[i].controller;
            run.stop(i).map(|(t, _)| (t, format!("{name} stopped")))
        })
        .collect()
}

/// `panel` with column `name` of every run, each in its colour.
fn overlay(mut panel: Panel, run: &RunDirectory, name: &str) -> Result<Panel> {
    for (i, t) in run.runs.iter().enumerate() {
        panel = panel.line(
            t.controller.as_str(),
            t.t()?,
            col(t, name)?,
            controller_color(i),
        );
    }
    Ok(panel)
}

/// The runs' names, "a vs b vs c".
fn versus(run: &RunDirectory) -> String {
    let names: Vec<&str> = run.runs.iter().map(|t| t.controller.as_str()).collect();
    names.join(" vs ")
}

/// Column `name` of `t`, owned (a panel keeps its curves).
fn col(t: &RunTable, name: &str) -> Result<Vec<f64>> {
    Ok(t.col(name)?.to_vec())
}

/// a − b, element by element (over the shorter).
fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// Axis `k` of a controller's colour: x darker, y the colour itself, z lighter.
fn shade(c: RGBColor, k: usize) -> RGBColor {
    let darker = |v: u8| (f64::from(v) * 0.6) as u8;
    let lighter = |v: u8| (f64::from(v) + (255.0 - f64::from(v)) * 0.5) as u8;
    match k {
        0 => RGBColor(darker(c.0), darker(c.1), darker(c.2)),
        1 => c,
        _ => RGBColor(lighter(c.0), lighter(c.1), lighter(c.2)),
    }
}

/// The axes' names, in the order of the columns' suffixes.
const AXES: [&str; 3] = ["x", "y", "z"];

/// What a label of an earth-axis component adds: which way z points.
fn pointing(axis: &str) -> &'static str {
    if axis.starts_with('z') {
        " (z down)"
    } else {
        ""
    }
}

/// What every figure of a run reads: the primary run (its name, times, colour and stop),
/// the metrics' settling time and tolerance, the stop markers, the controllers compared.
struct Context<'a> {
    run: &'a RunDirectory,
    /// The primary run, its controller's name and its times.
    p: &'a RunTable,
    pn: &'a str,
    tp: &'a [f64],
    t_last: f64,
    /// The primary run's own colour, in its single-controller figures too.
    own: RGBColor,
    /// The zoom starts at the settling time, or halfway if the run ended before it.
    settling: f64,
    tolerance: f64,
    /// The primary run's stop marker, and every run's.
    mp: Vec<(f64, String)>,
    mpb: Vec<(f64, String)>,
    /// "a vs b vs c".
    vs: String,
}

impl<'a> Context<'a> {
    fn new(run: &'a RunDirectory) -> Result<Self> {
        let p = run.primary_run();
        let tp = p.t()?;
        let t_last = tp.last().copied().unwrap_or(0.0);
        let settings = &run.metrics["settings"];
        let all: Vec<usize> = (0..run.runs.len()).collect();
        Ok(Self {
            run,
            p,
            pn: p.controller.as_str(),
            tp,
            t_last,
            own: controller_color(run.primary),
            settling: settings["settling_time_s"]
                .as_f64()
                .unwrap_or(20.0)
                .min(0.5 * t_last),
            tolerance: settings["tolerance_m"].as_f64().unwrap_or(0.01),
            mp: markers(run, &[run.primary]),
            mpb: markers(run, &all),
            vs: versus(run),
        })
    }

    /// " — STOPPED at t = …" for a primary run that stopped.
    fn stopped(&self) -> String {
        stop_note(self.run, self.run.primary)
    }
}

/// `panel` with the stop markers `m`.
fn with(mut panel: Panel, m: &[(f64, String)]) -> Panel {
    panel.markers = m.to_vec();
    panel
}

/// Every figure's spec, in the order of `FIGURES` (then the sampled comparison, if the run
/// has one).
pub(super) fn specs(run: &RunDirectory) -> Result<Vec<Spec>> {
    let c = Context::new(run)?;
    let mut out = vec![
        trajectory(&c),
        position_errors(&c)?,
        attitude(&c)?,
        inputs(&c)?,
    ];
    out.extend(disturbances(&c)?);
    out.extend(compared(&c)?);
    out.push(barrier_usage(&c)?);
    out.push(lyapunov(&c)?);
    out.extend(sampled(&c)?);
    Ok(out)
}

/// Fig. 2: the 3-D position against the desired one.
fn trajectory(c: &Context) -> Spec {
    Spec {
        title: format!("Fig. 2 — 3-D position, desired vs {}{}", c.pn, c.stopped()),
        content: Content::Trajectory3d,
    }
}

/// Fig. 3: position errors, full run and after the transient with the ±tolerance band.
fn position_errors(c: &Context) -> Result<Spec> {
    let (p, pn, tp, own) = (c.p, c.pn, c.tp, c.own);
    let (settling, tolerance) = (c.settling, c.tolerance);
    let mut panels = Vec::new();
    for a in AXES {
        let e = col(p, &format!("e1{a}_m"))?;
        panels.push(with(
            Panel::over_time(
                format!("position error {a}"),
                format!("e1{a} [m]{}", pointing(a)),
            )
            .line(pn, tp, e.clone(), own),
            &c.mp,
        ));
        let mut zoom = Panel::over_time(
            format!(
                "{a} after t = {} s (±{} cm band)",
                Short(settling),
                Short(crate::output::metrics::quoted_cm(tolerance))
            ),
            format!("e1{a} [m]"),
        );
        zoom.x_range = Some((settling, c.t_last.max(settling + 1e-3)));
        let zoom = zoom
            .line(pn, tp, e, own)
            .level(format!("+{} m", Short(tolerance)), tolerance, LIMIT)
            .level(format!("−{} m", Short(tolerance)), -tolerance, LIMIT);
        panels.push(with(zoom, &c.mp));
    }
    Ok(Spec {
        title: format!("Fig. 3 — position tracking errors, {pn}{}", c.stopped()),
        content: Content::Grid { panels, cols: 2 },
    })
}

/// Fig. 4: attitude.
fn attitude(c: &Context) -> Result<Spec> {
    let (p, pn, tp, own) = (c.p, c.pn, c.tp, c.own);
    let mut panels = Vec::new();
    for (name, label) in [("phi_rad", "roll φ [rad]"), ("theta_rad", "pitch θ [rad]")] {
        panels.push(with(
            Panel::over_time(label.split(' ').next().unwrap_or(name), label).line(
                pn,
                tp,
                col(p, name)?,
                own,
            ),
            &c.mp,
        ));
    }
    panels.push(with(
        Panel::over_time("yaw", "yaw ψ [rad]")
            .dashed("ψ_d", tp, col(p, "psid_rad")?, DESIRED)
            .line(pn, tp, col(p, "psi_rad")?, own),
        &c.mp,
    ));
    Ok(Spec {
        title: format!("Fig. 4 — attitude angles, {pn}{}", c.stopped()),
        content: Content::Grid { panels, cols: 1 },
    })
}

/// Fig. 5: inputs.
fn inputs(c: &Context) -> Result<Spec> {
    let mut panels = Vec::new();
    for (name, label, title) in [
        ("T_M_N", "T_M [N]", "main-rotor thrust"),
        ("T_T_N", "T_T [N]", "tail-rotor thrust"),
        ("a_rad", "a [rad]", "longitudinal flapping"),
        ("b_rad", "b [rad]", "lateral flapping"),
    ] {
        panels.push(with(
            Panel::over_time(title, label).line(c.pn, c.tp, col(c.p, name)?, c.own),
            &c.mp,
        ));
    }
    Ok(Spec {
        title: format!("Fig. 5 — control inputs, {}{}", c.pn, c.stopped()),
        content: Content::Grid { panels, cols: 2 },
    })
}

/// Figs. 6, 7: disturbances and their estimates.
fn disturbances(c: &Context) -> Result<Vec<Spec>> {
    let (p, tp) = (c.p, c.tp);
    let mut out = Vec::new();
    for (fig, d, unit, what) in [
        (6, "d1", "m/s²", "forces (per unit mass)"),
        (7, "d2", "N·m", "moments"),
    ] {
        let suffix = if d == "d1" { "m_s2" } else { "N_m" };
        let mut panels = Vec::new();
        for a in AXES {
            panels.push(with(
                Panel::over_time(format!("{d}{a}"), format!("{d}{a} [{unit}]{}", pointing(a)))
                    .dashed(
                        format!("{d} (true)"),
                        tp,
                        col(p, &format!("{d}{a}_{suffix}"))?,
                        DESIRED,
                    )
                    .line(
                        format!("{d} estimate"),
                        tp,
                        col(p, &format!("{d}hat{a}_{suffix}"))?,
                        ESTIMATE,
                    ),
                &c.mp,
            ));
        }
        out.push(Spec {
            title: format!(
                "Fig. {fig} — disturbance {what} and their estimates, {}{}",
                c.pn,
                c.stopped()
            ),
            content: Content::Grid { panels, cols: 1 },
        });
    }
    Ok(out)
}

/// Figs. 8–10: positions, velocities and attitudes of every controller.
fn compared(c: &Context) -> Result<[Spec; 3]> {
    let (run, p, tp, vs) = (c.run, c.p, c.tp, &c.vs);
    let mut panels = Vec::new();
    for (name, desired) in [("x_m", "xd_m"), ("y_m", "yd_m"), ("z_m", "zd_m")] {
        let panel = Panel::over_time(
            name.trim_end_matches("_m"),
            format!("{} [m]{}", &name[..1], pointing(name)),
        )
        .dashed("desired", tp, col(p, desired)?, DESIRED);
        panels.push(with(overlay(panel, run, name)?, &c.mpb));
    }
    let positions = Spec {
        title: format!("Fig. 8 — positions, {vs}"),
        content: Content::Grid { panels, cols: 1 },
    };
    let mut panels = Vec::new();
    for a in AXES {
        let v = format!("v{a}_m_s");
        let desired = diff(p.col(&v)?, p.col(&format!("x2{a}_m_s"))?);
        let panel = Panel::over_time(format!("v{a}"), format!("v{a} [m/s]{}", pointing(a)))
            .dashed("desired", tp, desired, DESIRED);
        panels.push(with(overlay(panel, run, &v)?, &c.mpb));
    }
    let velocities = Spec {
        title: format!("Fig. 9 — velocities, {vs}"),
        content: Content::Grid { panels, cols: 1 },
    };
    let mut panels = Vec::new();
    for (name, label) in [
        ("phi_rad", "φ [rad]"),
        ("theta_rad", "θ [rad]"),
        ("psi_rad", "ψ [rad]"),
    ] {
        let mut panel = Panel::over_time(label, label);
        if name == "psi_rad" {
            panel = panel.dashed("ψ_d", tp, col(p, "psid_rad")?, DESIRED);
        }
        panels.push(with(overlay(panel, run, name)?, &c.mpb));
    }
    let attitudes = Spec {
        title: format!("Fig. 10 — attitude angles, {vs}"),
        content: Content::Grid { panels, cols: 1 },
    };
    Ok([positions, velocities, attitudes])
}

/// The end of the part of the runs where any usage is above half its barrier (at least
/// 5 s, at most the longest run), and the longest run's end.
fn busy_until(run: &RunDirectory) -> Result<(f64, f64)> {
    let mut t_busy = 0.0f64;
    for t in &run.runs {
        let mut worst = vec![0.0f64; t.len()];
        for name in t.names().iter().filter(|n| n.starts_with("usage_")) {
            for (w, v) in worst.iter_mut().zip(t.col(name).unwrap_or(&[])) {
                *w = w.max(*v);
            }
        }
        let times = t.t()?;
        if let Some(i) = worst.iter().rposition(|u| *u > 0.5) {
            t_busy = t_busy.max(times[i]);
        }
    }
    let mut t_end = 0.0f64;
    for t in &run.runs {
        t_end = t_end.max(t.t()?.last().copied().unwrap_or(0.0));
    }
    Ok(((t_busy + 1.0).max(5.0).min(t_end.max(1e-3)), t_end))
}

/// Barrier usage (max over the axes of each vector error) with the limit 1, over the part
/// of the run where anything is above half its barrier (at least 5 s).
fn barrier_usage(c: &Context) -> Result<Spec> {
    let run = c.run;
    let (t_zoom, t_end) = busy_until(run)?;
    let mut panels = Vec::new();
    for j in 1..=6 {
        let mut panel = Panel::over_time(format!("e{j}"), format!("|e{j}|/kb{j}"));
        // Each axis in a shade of its controller's colour for two controllers; for more,
        // the largest over the axes, one line per controller.
        let per_axis = run.runs.len() <= 2;
        for (i, table) in run.runs.iter().enumerate() {
            let (name, color, times) = (table.controller.as_str(), controller_color(i), table.t()?);
            if j > 4 {
                panel = panel.line(name, times, col(table, &format!("usage_e{j}"))?, color);
            } else if per_axis {
                for (k, a) in AXES.iter().enumerate() {
                    let y = col(table, &format!("usage_e{j}{a}"))?;
                    panel = panel.line(format!("{name} {a}"), times, y, shade(color, k));
                }
            } else {
                let mut worst = col(table, &format!("usage_e{j}x"))?;
                for a in ["y", "z"] {
                    for (w, v) in worst.iter_mut().zip(table.col(&format!("usage_e{j}{a}"))?) {
                        *w = w.max(*v);
                    }
                }
                panel = panel.line(format!("{name} (max of x, y, z)"), times, worst, color);
            }
        }
        panel.x_range = Some((0.0, t_zoom));
        panels.push(with(panel.level("barrier", 1.0, LIMIT), &c.mpb));
    }
    let rest = if t_zoom < t_end {
        format!(
            " (t ≤ {:.1} s; afterwards every usage < 0.5)",
            Short(t_zoom)
        )
    } else {
        String::new()
    };
    Ok(Spec {
        title: format!("Barrier usage |e|/kb, {}{rest}", c.vs),
        content: Content::Grid { panels, cols: 2 },
    })
}

/// V(t) of Eq. (37) of every controller, on a log scale.
fn lyapunov(c: &Context) -> Result<Spec> {
    let log = |v: &[f64]| v.iter().map(|x| x.max(1e-300).log10()).collect::<Vec<_>>();
    let mut lyapunov = Panel::over_time("V(t)", "log10 V [-]");
    for (i, t) in c.run.runs.iter().enumerate() {
        lyapunov = lyapunov.line(
            t.controller.as_str(),
            t.t()?,
            log(t.col("lyapunov")?),
            controller_color(i),
        );
    }
    Ok(Spec {
        title: format!("Lyapunov function V(t) of Eq. (37), {}", c.vs),
        content: Content::Grid {
            panels: vec![with(lyapunov, &c.mpb)],
            cols: 1,
        },
    })
}

/// The sampled-data run's position against the continuous-time one's, if the run has one.
fn sampled(c: &Context) -> Result<Option<Spec>> {
    let Some(sampled) = &c.run.sampled else {
        return Ok(None);
    };
    let ts = sampled.t()?;
    let n = ts.len().min(c.tp.len());
    let mut panels = Vec::new();
    for a in AXES {
        let name = format!("{a}_m");
        let d = diff(&sampled.col(&name)?[..n], &c.p.col(&name)?[..n]);
        panels.push(with(
            Panel::over_time(format!("{a}: sampled − continuous"), format!("Δ{a} [m]")).line(
                "sampled − continuous",
                &ts[..n],
                d,
                c.own,
            ),
            &c.mp,
        ));
    }
    let rate = c.run.metrics["sampled_comparison"]["controller_rate_hz"]
        .as_f64()
        .unwrap_or(f64::NAN);
    Ok(Some(Spec {
        title: format!(
            "Sampled-data ({} Hz, zero-order hold) vs continuous-time {}: position difference",
            Short(rate),
            c.pn
        ),
        content: Content::Grid { panels, cols: 1 },
    }))
}
