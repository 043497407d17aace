//! Grids of time-series panels: the building block of every 2-D figure.

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One curve.
pub struct Line {
    /// Legend entry.
    pub label: String,
    /// Abscissa (usually t, s).
    pub x: Vec<f64>,
    /// Ordinate.
    pub y: Vec<f64>,
    /// Colour.
    pub color: RGBColor,
    /// Dashed (for references and limits).
    pub dashed: bool,
}

/// One panel: a title, a y label and its curves.
pub struct Panel {
    /// Panel caption.
    pub title: String,
    /// y-axis description with unit.
    pub y_label: String,
    /// x-axis description with unit.
    pub x_label: String,
    /// The curves.
    pub lines: Vec<Line>,
    /// Restrict the abscissa to this range.
    pub x_range: Option<(f64, f64)>,
    /// Vertical markers (x, label), e.g. where a run stopped.
    pub markers: Vec<(f64, String)>,
}

impl Panel {
    /// A panel over time.
    pub fn over_time(title: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            y_label: y_label.into(),
            x_label: "t [s]".into(),
            lines: Vec::new(),
            x_range: None,
            markers: Vec::new(),
        }
    }

    fn curve(
        mut self,
        label: String,
        x: &[f64],
        y: Vec<f64>,
        color: RGBColor,
        dashed: bool,
    ) -> Self {
        self.lines.push(Line {
            label,
            x: x.to_vec(),
            y,
            color,
            dashed,
        });
        self
    }

    /// Adds a curve.
    pub fn line(self, label: impl Into<String>, x: &[f64], y: Vec<f64>, color: RGBColor) -> Self {
        self.curve(label.into(), x, y, color, false)
    }

    /// Adds a dashed curve.
    pub fn dashed(self, label: impl Into<String>, x: &[f64], y: Vec<f64>, color: RGBColor) -> Self {
        self.curve(label.into(), x, y, color, true)
    }

    /// Adds a horizontal dashed level over the abscissa of the first curve.
    pub fn level(self, label: impl Into<String>, value: f64, color: RGBColor) -> Self {
        let (x0, x1) = self.x_extent();
        self.dashed(label, &[x0, x1], vec![value, value], color)
    }

    fn x_extent(&self) -> (f64, f64) {
        if let Some(r) = self.x_range {
            return r;
        }
        let xs = self.lines.iter().flat_map(|l| l.x.iter().copied());
        let markers = self.markers.iter().map(|(x, _)| *x);
        extent(xs.chain(markers)).unwrap_or((0.0, 1.0))
    }
}

/// Largest magnitude an axis reaches (a range of any finite values stays finite).
const SPAN: f64 = 1e300;

/// The range of the finite `values`, if there is any.
pub(crate) fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut r: Option<(f64, f64)> = None;
    for v in values.filter(|v| v.is_finite()) {
        r = Some(match r {
            None => (v, v),
            Some((a, b)) => (a.min(v), b.max(v)),
        });
    }
    r
}

/// At most `max_points` points per curve, keeping each bucket's minimum and maximum so
/// that peaks survive.
fn decimate(x: &[f64], y: &[f64], max_points: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    let bucket = n.div_ceil(max_points / 2).max(1);
    if bucket <= 1 {
        return x.iter().zip(y).map(|(a, b)| (*a, *b)).collect();
    }
    let mut out = Vec::with_capacity(2 * n / bucket + 2);
    for start in (0..n).step_by(bucket) {
        let end = (start + bucket).min(n);
        let (mut lo, mut hi) = (start, start);
        for i in start..end {
            if y[i] < y[lo] {
                lo = i;
            }
            if y[i] > y[hi] {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((x[a], y[a]));
        if b != a {
            out.push((x[b], y[b]));
        }
    }
    if let (Some(&lx), Some(&ly)) = (x[..n].last(), y[..n].last()) {
        out.push((lx, ly));
    }
    out
}

/// A plotters error as an `anyhow` error.
pub(crate) fn drawing_error<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// Draws `panel` into `area`.
pub fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> Result<()> {
    let (x0, x1) = panel.x_extent();
    let in_range = |x: f64| x >= x0 && x <= x1;
    let ys = panel.lines.iter().flat_map(|l| {
        l.x.iter()
            .zip(&l.y)
            .filter(move |(x, _)| in_range(**x))
            .map(|(_, y)| *y)
    });
    let finite = extent(ys);
    let (mut y0, mut y1) = finite.map_or((-1.0, 1.0), |(a, b)| (a.max(-SPAN), b.min(SPAN)));
    let pad = if y1 > y0 {
        0.06 * (y1 - y0)
    } else {
        0.5 * y0.abs().max(1e-6)
    };
    y0 -= pad;
    y1 += pad;
    let (x0, x1) = (x0.max(-SPAN), x1.min(SPAN));
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(42)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(drawing_error)?;
    // Small ranges get scientific tick labels (the default rounds them to "0.0").
    let span = (y1 - y0).abs().max(y0.abs().max(y1.abs()) * 1e-12);
    let y_format = |v: &f64| {
        if span < 1e-2 {
            format!("{v:.2e}")
        } else {
            let decimals = (1.0 - span.log10().floor()).clamp(0.0, 6.0) as usize;
            format!("{v:.decimals$}")
        }
    };
    chart
        .configure_mesh()
        .y_label_formatter(&y_format)
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_error)?;
    for line in &panel.lines {
        let points: Vec<(f64, f64)> = decimate(&line.x, &line.y, 1500)
            .into_iter()
            .filter(|(x, y)| in_range(*x) && y.is_finite())
            .collect();
        let color = line.color;
        let style = color.stroke_width(2);
        let anno = if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(points, 8, 5, style))
                .map_err(drawing_error)?
        } else {
            chart
                .draw_series(LineSeries::new(points, style))
                .map_err(drawing_error)?
        };
        anno.label(line.label.clone()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3))
        });
    }
    for (x, label) in &panel.markers {
        if in_range(*x) {
            chart
                .draw_series(LineSeries::new(
                    vec![(*x, y0), (*x, y1)],
                    super::LIMIT.stroke_width(2),
                ))
                .map_err(drawing_error)?
                .label(label.clone())
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], super::LIMIT));
        }
    }
    if finite.is_none() {
        let (cx, cy) = (x0 + 0.5 * (x1 - x0), 0.5 * (y0 + y1));
        chart
            .draw_series([Text::new(
                "no finite values to draw",
                (cx, cy),
                ("sans-serif", 18)
                    .into_font()
                    .color(&RGBColor(120, 120, 120)),
            )])
            .map_err(drawing_error)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(drawing_error)?;
    Ok(())
}

/// Fills `root` with `title` and a grid of `panels` in `cols` columns.
pub fn draw_grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
    cols: usize,
) -> Result<()> {
    root.fill(&WHITE).map_err(drawing_error)?;
    let body = root
        .titled(title, ("sans-serif", 26))
        .map_err(drawing_error)?;
    let rows = panels.len().div_ceil(cols.max(1));
    let areas = body.split_evenly((rows.max(1), cols.max(1)));
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel)?;
    }
    Ok(())
}
