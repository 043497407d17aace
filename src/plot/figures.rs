//! The figures: the paper's Figs. 2–10 and barrier usage and V(t), from a run directory.

use super::panels::{draw_grid, drawing_error, Panel};
use super::{
    controller_color, render_png_svg, Drawable, RunDirectory, RunTable, DESIRED, ESTIMATE, LIMIT,
};
use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Identifiers (file stems) of the figures, in order.
pub const FIGURES: [&str; 11] = [
    "fig02_trajectory_3d",
    "fig03_position_error",
    "fig04_attitude",
    "fig05_inputs",
    "fig06_force_disturbance",
    "fig07_moment_disturbance",
    "fig08_positions_compared",
    "fig09_velocities_compared",
    "fig10_attitudes_compared",
    "fig11_barrier_usage",
    "fig12_lyapunov",
];

/// The sampled-data vs continuous figure, drawn when the run has a sampled comparison.
pub const SAMPLED_FIGURE: &str = "fig13_sampled_vs_continuous";

/// Size of every figure, pixels.
pub const SIZE: (u32, u32) = (1400, 1000);

/// A drawn figure.
pub struct Figure {
    /// File stem, e.g. `fig03_position_error`.
    pub id: &'static str,
    /// Its title.
    pub title: String,
    /// PNG path.
    pub png: PathBuf,
    /// SVG path.
    pub svg: PathBuf,
    /// SVG text (for the report).
    pub svg_text: String,
    /// Number of curves drawn.
    pub curves: usize,
}

pub(super) enum Content {
    Grid { panels: Vec<Panel>, cols: usize },
    Trajectory3d,
}

pub(super) struct Spec {
    pub(super) title: String,
    pub(super) content: Content,
}

fn stop_note(run: &RunDirectory, i: usize) -> String {
    match run.stop(i) {
        Some((t, _)) => format!(" — STOPPED at t = {t:.3} s"),
        None => String::new(),
    }
}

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

fn col(t: &RunTable, name: &str) -> Result<Vec<f64>> {
    Ok(t.col(name)?.to_vec())
}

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

const AXES: [&str; 3] = ["x", "y", "z"];

/// What a label of an earth-axis component adds: which way z points.
fn pointing(axis: &str) -> &'static str {
    if axis.starts_with('z') {
        " (z down)"
    } else {
        ""
    }
}

fn specs(run: &RunDirectory) -> Result<Vec<Spec>> {
    let primary = run.primary;
    let p = run.primary_run();
    let pn = p.controller.as_str();
    let tp = p.t()?;
    let t_last = tp.last().copied().unwrap_or(0.0);
    // The primary run's own colour, in its single-controller figures too.
    let own = controller_color(primary);
    // The zoom starts at the settling time, or halfway if the run ended before it.
    let settling = run.metrics["settings"]["settling_time_s"]
        .as_f64()
        .unwrap_or(20.0)
        .min(0.5 * t_last);
    let tolerance = run.metrics["settings"]["tolerance_m"]
        .as_f64()
        .unwrap_or(0.01);
    let mp = markers(run, &[primary]);
    let all: Vec<usize> = (0..run.runs.len()).collect();
    let mpb = markers(run, &all);
    let vs = versus(run);
    let with = |mut panel: Panel, m: &[(f64, String)]| {
        panel.markers = m.to_vec();
        panel
    };
    let mut out = Vec::new();

    out.push(Spec {
        title: format!(
            "Fig. 2 — 3-D position, desired vs {pn}{}",
            stop_note(run, primary)
        ),
        content: Content::Trajectory3d,
    });

    // Fig. 3: position errors, full run and after the transient with the ±tolerance band.
    let mut panels = Vec::new();
    for a in AXES {
        let e = col(p, &format!("e1{a}_m"))?;
        panels.push(with(
            Panel::over_time(
                format!("position error {a}"),
                format!("e1{a} [m]{}", pointing(a)),
            )
            .line(pn, tp, e.clone(), own),
            &mp,
        ));
        let mut zoom = Panel::over_time(
            format!(
                "{a} after t = {settling} s (±{} cm band)",
                tolerance * 100.0
            ),
            format!("e1{a} [m]"),
        );
        zoom.x_range = Some((settling, t_last.max(settling + 1e-3)));
        let zoom = zoom
            .line(pn, tp, e, own)
            .level(format!("+{tolerance} m"), tolerance, LIMIT)
            .level(format!("−{tolerance} m"), -tolerance, LIMIT);
        panels.push(with(zoom, &mp));
    }
    out.push(Spec {
        title: format!(
            "Fig. 3 — position tracking errors, {pn}{}",
            stop_note(run, primary)
        ),
        content: Content::Grid { panels, cols: 2 },
    });

    // Fig. 4: attitude.
    let mut panels = Vec::new();
    for (name, label) in [("phi_rad", "roll φ [rad]"), ("theta_rad", "pitch θ [rad]")] {
        panels.push(with(
            Panel::over_time(label.split(' ').next().unwrap_or(name), label).line(
                pn,
                tp,
                col(p, name)?,
                own,
            ),
            &mp,
        ));
    }
    panels.push(with(
        Panel::over_time("yaw", "yaw ψ [rad]")
            .dashed("ψ_d", tp, col(p, "psid_rad")?, DESIRED)
            .line(pn, tp, col(p, "psi_rad")?, own),
        &mp,
    ));
    out.push(Spec {
        title: format!("Fig. 4 — attitude angles, {pn}{}", stop_note(run, primary)),
        content: Content::Grid { panels, cols: 1 },
    });

    // Fig. 5: inputs.
    let mut panels = Vec::new();
    for (name, label, title) in [
        ("T_M_N", "T_M [N]", "main-rotor thrust"),
        ("T_T_N", "T_T [N]", "tail-rotor thrust"),
        ("a_rad", "a [rad]", "longitudinal flapping"),
        ("b_rad", "b [rad]", "lateral flapping"),
    ] {
        panels.push(with(
            Panel::over_time(title, label).line(pn, tp, col(p, name)?, own),
            &mp,
        ));
    }
    out.push(Spec {
        title: format!("Fig. 5 — control inputs, {pn}{}", stop_note(run, primary)),
        content: Content::Grid { panels, cols: 2 },
    });

    // Figs. 6, 7: disturbances and their estimates.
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
                &mp,
            ));
        }
        out.push(Spec {
            title: format!(
                "Fig. {fig} — disturbance {what} and their estimates, {pn}{}",
                stop_note(run, primary)
            ),
            content: Content::Grid { panels, cols: 1 },
        });
    }

    // Figs. 8–10: every controller.
    let mut panels = Vec::new();
    for (name, desired) in [("x_m", "xd_m"), ("y_m", "yd_m"), ("z_m", "zd_m")] {
        let panel = Panel::over_time(
            name.trim_end_matches("_m"),
            format!("{} [m]{}", &name[..1], pointing(name)),
        )
        .dashed("desired", tp, col(p, desired)?, DESIRED);
        panels.push(with(overlay(panel, run, name)?, &mpb));
    }
    out.push(Spec {
        title: format!("Fig. 8 — positions, {vs}"),
        content: Content::Grid { panels, cols: 1 },
    });
    let mut panels = Vec::new();
    for a in AXES {
        let v = format!("v{a}_m_s");
        let desired = diff(p.col(&v)?, p.col(&format!("x2{a}_m_s"))?);
        let panel = Panel::over_time(format!("v{a}"), format!("v{a} [m/s]{}", pointing(a)))
            .dashed("desired", tp, desired, DESIRED);
        panels.push(with(overlay(panel, run, &v)?, &mpb));
    }
    out.push(Spec {
        title: format!("Fig. 9 — velocities, {vs}"),
        content: Content::Grid { panels, cols: 1 },
    });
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
        panels.push(with(overlay(panel, run, name)?, &mpb));
    }
    out.push(Spec {
        title: format!("Fig. 10 — attitude angles, {vs}"),
        content: Content::Grid { panels, cols: 1 },
    });

    // Barrier usage (max over the axes of each vector error) with the limit 1, over the
    // part of the run where anything is above half its barrier (at least 5 s).
    let usage_all: Vec<(&RunTable, Vec<f64>)> = run
        .runs
        .iter()
        .map(|t| {
            let mut worst = vec![0.0f64; t.len()];
            for name in t.names().iter().filter(|n| n.starts_with("usage_")) {
                for (w, v) in worst.iter_mut().zip(t.col(name).unwrap_or(&[])) {
                    *w = w.max(*v);
                }
            }
            (t, worst)
        })
        .collect();
    let mut t_busy = 0.0f64;
    for (t, worst) in &usage_all {
        let times = t.t()?;
        if let Some(i) = worst.iter().rposition(|u| *u > 0.5) {
            t_busy = t_busy.max(times[i]);
        }
    }
    let mut t_end = 0.0f64;
    for t in &run.runs {
        t_end = t_end.max(t.t()?.last().copied().unwrap_or(0.0));
    }
    let t_zoom = (t_busy + 1.0).max(5.0).min(t_end.max(1e-3));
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
        panels.push(with(panel.level("barrier", 1.0, LIMIT), &mpb));
    }
    let rest = if t_zoom < t_end {
        format!(" (t ≤ {t_zoom:.1} s; afterwards every usage < 0.5)")
    } else {
        String::new()
    };
    out.push(Spec {
        title: format!("Barrier usage |e|/kb, {vs}{rest}"),
        content: Content::Grid { panels, cols: 2 },
    });

    let log = |v: &[f64]| v.iter().map(|x| x.max(1e-300).log10()).collect::<Vec<_>>();
    let mut lyapunov = Panel::over_time("V(t)", "log10 V [-]");
    for (i, t) in run.runs.iter().enumerate() {
        lyapunov = lyapunov.line(
            t.controller.as_str(),
            t.t()?,
            log(t.col("lyapunov")?),
            controller_color(i),
        );
    }
    out.push(Spec {
        title: format!("Lyapunov function V(t) of Eq. (37), {vs}"),
        content: Content::Grid {
            panels: vec![with(lyapunov, &mpb)],
            cols: 1,
        },
    });
    if let Some(sampled) = &run.sampled {
        let ts = sampled.t()?;
        let n = ts.len().min(tp.len());
        let mut panels = Vec::new();
        for a in AXES {
            let name = format!("{a}_m");
            let d = diff(&sampled.col(&name)?[..n], &p.col(&name)?[..n]);
            panels.push(with(
                Panel::over_time(format!("{a}: sampled − continuous"), format!("Δ{a} [m]")).line(
                    "sampled − continuous",
                    &ts[..n],
                    d,
                    own,
                ),
                &mp,
            ));
        }
        let rate = run.metrics["sampled_comparison"]["controller_rate_hz"]
            .as_f64()
            .unwrap_or(f64::NAN);
        out.push(Spec {
            title: format!("Sampled-data ({rate} Hz, zero-order hold) vs continuous-time {pn}: position difference"),
            content: Content::Grid { panels, cols: 1 },
        });
    }

    Ok(out)
}

fn draw_3d<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    run: &RunDirectory,
    title: &str,
) -> Result<usize> {
    let p = run.primary_run();
    let (x, y, z) = (p.col("x_m")?, p.col("y_m")?, p.col("z_m")?);
    let (xd, yd, zd) = (p.col("xd_m")?, p.col("yd_m")?, p.col("zd_m")?);
    // Ranges from finite values only; no finite value at all: a unit box (an empty panel).
    let range = |a: &[f64], b: &[f64]| {
        let (lo, hi) = super::panels::extent(a.iter().chain(b).copied()).unwrap_or((0.0, 1.0));
        let pad = 0.05 * (hi - lo).max(1e-3);
        (lo - pad)..(hi + pad)
    };
    root.fill(&WHITE).map_err(drawing_error)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 26))
        .margin(30)
        .build_cartesian_3d(range(x, xd), range(z, zd), range(y, yd))
        .map_err(drawing_error)?;
    chart.with_projection(|mut pb| {
        pb.yaw = 0.7;
        pb.pitch = 0.35;
        pb.scale = 0.85;
        pb.into_matrix()
    });
    chart
        .configure_axes()
        .label_style(("sans-serif", 15))
        .light_grid_style(RGBColor(225, 225, 225))
        .draw()
        .map_err(drawing_error)?;
    // Axis names along the edge that carries each axis's tick labels (the x ticks run along
    // y = max, the y ticks along x = max; chart coordinates are (x, z, y)), so that a name
    // never sits at a corner shared by two axes; 62 % along, clear of the middle tick.
    let (rx, rz, ry) = (range(x, xd), range(z, zd), range(y, yd));
    let mid = |r: &std::ops::Range<f64>| r.start + 0.62 * (r.end - r.start);
    let font = ("sans-serif", 18).into_font();
    for (text, at) in [
        ("x [m]", (mid(&rx), rz.start, ry.end)),
        ("y [m]", (rx.end, rz.start, mid(&ry))),
        ("z [m] (down)", (rx.start, rz.end, ry.start)),
    ] {
        chart
            .draw_series(std::iter::once(Text::new(text, at, font.clone())))
            .map_err(drawing_error)?;
    }
    let stride = (x.len() / 1500).max(1);
    let pts = |a: &[f64], b: &[f64], c: &[f64]| -> Vec<(f64, f64, f64)> {
        (0..a.len())
            .step_by(stride)
            .map(|i| (a[i], c[i], b[i]))
            .collect()
    };
    chart
        .draw_series(LineSeries::new(pts(xd, yd, zd), DESIRED.stroke_width(2)))
        .map_err(drawing_error)?
        .label("desired P_d (x, y horizontal; z vertical, pointing down; all in m)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], DESIRED.stroke_width(3)));
    let color = controller_color(run.primary);
    chart
        .draw_series(LineSeries::new(pts(x, y, z), color.stroke_width(2)))
        .map_err(drawing_error)?
        .label(format!("{} P", p.controller))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(drawing_error)?;
    Ok(2)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &Spec,
    run: &RunDirectory,
) -> Result<usize> {
    match &spec.content {
        Content::Trajectory3d => draw_3d(root, run, &spec.title),
        Content::Grid { panels, cols } => {
            draw_grid(root, &spec.title, panels, *cols)?;
            Ok(panels.iter().map(|p| p.lines.len()).sum())
        }
    }
}

/// Draws every figure as PNG and SVG into `dir`.
pub fn render_figures(run: &RunDirectory, dir: &Path) -> Result<Vec<Figure>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut figures = Vec::new();
    let with_wind = super::wind::has_wind(run);
    let ids = FIGURES
        .iter()
        .copied()
        .chain(run.sampled.is_some().then_some(SAMPLED_FIGURE))
        .chain(with_wind.then_some(super::wind::WIND_FIGURE));
    let mut specs = specs(run)?;
    if with_wind {
        specs.push(super::wind::wind_spec(run)?);
    }
    for (id, spec) in ids.zip(specs) {
        let png = dir.join(format!("{id}.png"));
        let svg = dir.join(format!("{id}.svg"));
        let (svg_text, curves) = render_png_svg(&(&spec, run), SIZE, &png, &svg)?;
        figures.push(Figure {
            id,
            title: spec.title,
            png,
            svg,
            svg_text,
            curves,
        });
    }
    Ok(figures)
}

impl Drawable for (&Spec, &RunDirectory) {
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<usize> {
        draw(root, self.0, self.1)
    }
}
