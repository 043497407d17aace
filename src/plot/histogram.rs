//! Distribution figures of a Monte Carlo: histograms per controller.

use super::canvas::Canvas;
use super::panels::drawing_error;
use super::{controller_color, render_png_svg, Drawable, LIMIT};
use crate::output::metrics::distribution::*;
use crate::output::metrics::DISTRIBUTIONS;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const SIZE: (u32, u32) = (1200, 700);

/// One controller's values: (name, colour, values).
type Series = (String, RGBColor, Vec<f64>);

struct Hist<'a> {
    title: &'a str,
    x_label: String,
    limit: Option<f64>,
    series: Vec<Series>,
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, h: &Hist) -> Result<()> {
    root.fill(&WHITE).map_err(drawing_error)?;
    let all: Vec<f64> = h
        .series
        .iter()
        .flat_map(|s| s.2.iter().copied())
        .filter(|v| v.is_finite())
        .collect();
    let lo = all
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .min(h.limit.unwrap_or(f64::INFINITY));
    let hi = all
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
        .max(h.limit.unwrap_or(f64::NEG_INFINITY));
    let (lo, hi) = if lo.is_finite() && hi > lo && (hi - lo).is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let bins = 30usize;
    let width = (hi - lo) / bins as f64;
    let counts: Vec<Vec<usize>> = h
        .series
        .iter()
        .map(|(_, _, v)| {
            let mut c = vec![0usize; bins];
            for x in v.iter().filter(|x| x.is_finite()) {
                c[(((x - lo) / width) as usize).min(bins - 1)] += 1;
            }
            c
        })
        .collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    let mut chart = ChartBuilder::on(root)
        .caption(h.title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(lo - width..hi + width, 0.0..top)
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .x_desc(h.x_label.as_str())
        .y_desc("runs")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(drawing_error)?;
    for ((name, color, v), c) in h.series.iter().zip(&counts) {
        let color = *color;
        chart
            .draw_series(c.iter().enumerate().map(|(i, n)| {
                let x0 = lo + i as f64 * width;
                Rectangle::new(
                    [(x0, 0.0), (x0 + width, *n as f64)],
                    color.mix(0.45).filled(),
                )
            }))
            .map_err(drawing_error)?
            .label(format!(
                "{name} ({} runs)",
                v.iter().filter(|x| x.is_finite()).count()
            ))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 18, y + 6)], color.mix(0.6).filled())
            });
    }
    if let Some(l) = h.limit {
        chart
            .draw_series(LineSeries::new(
                vec![(l, 0.0), (l, top)],
                LIMIT.stroke_width(2),
            ))
            .map_err(drawing_error)?
            .label("barrier")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], LIMIT.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(drawing_error)?;
    Ok(())
}

impl Drawable for Hist<'_> {
    fn draw_on(&self, root: &DrawingArea<Canvas, Shift>) -> Result<usize> {
        draw(root, self)?;
        Ok(self.series.len())
    }
}

/// One controller's name and its values of each of the [`DISTRIBUTIONS`], run by run
/// (`montecarlo::SummaryBuilder::values`).
pub type ControllerValues<'a> = (&'a str, &'a [Vec<f64>; DISTRIBUTIONS.len()]);

/// Draws the distribution figures of a Monte Carlo study into `dir` (new files): the
/// worst-axis error after settling and the barrier usage as histograms, the key metrics as
/// box plots, one series per controller. Returns the PNG paths.
pub fn montecarlo_figures(controllers: &[ControllerValues], dir: &Path) -> Result<Vec<PathBuf>> {
    let series = |k: usize| -> Vec<Series> {
        controllers
            .iter()
            .enumerate()
            .map(|(i, (c, values))| (c.to_string(), controller_color(i), values[k].clone()))
            .collect()
    };
    let figures = [
        (
            "mc_error_after_settling",
            Hist {
                title: "Monte Carlo — worst-axis max |e1| after the settling time",
                x_label: DISTRIBUTIONS[WORST_ERROR_AFTER_SETTLING].heading(),
                limit: None,
                series: series(WORST_ERROR_AFTER_SETTLING),
            },
        ),
        (
            "mc_max_usage",
            Hist {
                title: "Monte Carlo — largest barrier usage |e|/kb of each run",
                x_label: DISTRIBUTIONS[MAX_USAGE].heading(),
                limit: Some(1.0),
                series: series(MAX_USAGE),
            },
        ),
    ];
    let mut out = Vec::new();
    for (id, h) in figures {
        let png = dir.join(format!("{id}.png"));
        render_png_svg(&h, SIZE, &png, &dir.join(format!("{id}.svg")))?;
        out.push(png);
    }
    let boxes = Boxes {
        panels: BOX_METRICS
            .iter()
            .map(|k| {
                let mut per_controller = series(*k);
                for s in &mut per_controller {
                    s.2.retain(|v| v.is_finite());
                }
                (DISTRIBUTIONS[*k].heading(), per_controller)
            })
            .collect(),
    };
    let png = dir.join("mc_key_metrics.png");
    render_png_svg(&boxes, (1400, 900), &png, &dir.join("mc_key_metrics.svg"))?;
    out.push(png);
    Ok(out)
}

/// Key metrics for the box plots: indices into [`DISTRIBUTIONS`].
const BOX_METRICS: [usize; 6] = [
    WORST_ERROR_AFTER_SETTLING,
    MAX_USAGE,
    PEAK_THRUST_ACCEL,
    PEAK_TAIL_THRUST,
    PEAK_FLAP_A,
    PEAK_FLAP_B,
];

/// Box plots (5–95 % box, median, min and max whiskers) per controller and metric.
struct Boxes {
    /// Per metric: its label and one series per controller.
    panels: Vec<(String, Vec<Series>)>,
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((q * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)]
}

impl Drawable for Boxes {
    fn draw_on(&self, root: &DrawingArea<Canvas, Shift>) -> Result<usize> {
        root.fill(&WHITE).map_err(drawing_error)?;
        let body = root
            .titled(
                "Monte Carlo — key metrics per controller (box 5–95 %, median, min–max)",
                ("sans-serif", 24),
            )
            .map_err(drawing_error)?;
        let mut drawn = 0;
        for (area, (label, series)) in body.split_evenly((2, 3)).iter().zip(&self.panels) {
            let all: Vec<f64> = series.iter().flat_map(|s| s.2.iter()).copied().collect();
            let lo = all.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let (lo, hi) = if lo.is_finite() && hi > lo && (hi - lo).is_finite() {
                (lo, hi)
            } else {
                (0.0, 1.0)
            };
            let pad = 0.08 * (hi - lo);
            let mut chart = ChartBuilder::on(area)
                .caption(label.as_str(), ("sans-serif", 17))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(70)
                .build_cartesian_2d(-0.5f64..(series.len() as f64 - 0.5), (lo - pad)..(hi + pad))
                .map_err(drawing_error)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(series.len())
                .x_label_formatter(&|x| {
                    let k = x.round().max(0.0) as usize;
                    series.get(k).map(|s| s.0.clone()).unwrap_or_default()
                })
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(drawing_error)?;
            for (k, (_, color, values)) in series.iter().enumerate() {
                if values.is_empty() {
                    continue;
                }
                let mut v = values.clone();
                v.sort_by(f64::total_cmp);
                let x = k as f64;
                let (p5, p50, p95) = (quantile(&v, 0.05), quantile(&v, 0.5), quantile(&v, 0.95));
                let (min, max) = (v[0], v[v.len() - 1]);
                chart
                    .draw_series([
                        Rectangle::new([(x - 0.25, p5), (x + 0.25, p95)], color.mix(0.4).filled()),
                        Rectangle::new([(x - 0.25, p5), (x + 0.25, p95)], color.stroke_width(2)),
                    ])
                    .map_err(drawing_error)?;
                chart
                    .draw_series([
                        PathElement::new(
                            vec![(x - 0.25, p50), (x + 0.25, p50)],
                            BLACK.stroke_width(2),
                        ),
                        PathElement::new(vec![(x, min), (x, p5)], color.stroke_width(1)),
                        PathElement::new(vec![(x, p95), (x, max)], color.stroke_width(1)),
                    ])
                    .map_err(drawing_error)?;
                drawn += 1;
            }
        }
        Ok(drawn)
    }
}
