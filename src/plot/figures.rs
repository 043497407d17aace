//! The figures: the paper's Figs. 2–10 and barrier usage and V(t), from a run directory.

use super::canvas::Canvas;
use super::panels::{draw_grid, drawing_error, Panel};
use super::{controller_color, render_png_svg, Drawable, RunDirectory, DESIRED};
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

mod specs;
use specs::specs;

pub(super) struct Spec {
    pub(super) title: String,
    pub(super) content: Content,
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
    fn draw_on(&self, root: &DrawingArea<Canvas, Shift>) -> Result<usize> {
        draw(root, self.0, self.1)
    }
}
