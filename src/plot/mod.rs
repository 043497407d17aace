//! Figures of a run directory (the paper's Figs. 2–10 and more) and the HTML report.
//!
//! Everything is drawn from the files `helictl run` writes (`DIR/<controller>/timeseries.csv`,
//! `DIR/metrics.json`, `DIR/scenario.toml`), so `helictl plot DIR` reproduces the same
//! figures from a saved run. Text uses the bundled DejaVu Sans (`assets/fonts`), so no
//! system font library is needed.

mod figures;
mod histogram;
mod panels;
mod report;
mod table;

pub use figures::{render_figures, Figure, FIGURES, SAMPLED_FIGURE};
pub use histogram::montecarlo_figures;
pub use report::write_report;
pub use table::RunTable;

use std::sync::Once;

/// Colour of the reference (desired) signal.
pub const DESIRED: plotters::style::RGBColor = plotters::style::RGBColor(40, 40, 40);
/// Colour of the proposed (BLF) controller.
pub const PROPOSED: plotters::style::RGBColor = plotters::style::RGBColor(31, 119, 180);
/// Colour of the baseline controller.
pub const BASELINE: plotters::style::RGBColor = plotters::style::RGBColor(230, 120, 20);
/// Colour of a controller in figures that compare several: the BLF and the baseline keep
/// theirs; any other (a controller of one's own) takes one of a few more by position.
pub fn controller_color(name: &str, index: usize) -> plotters::style::RGBColor {
    use plotters::style::RGBColor;
    const OTHERS: [RGBColor; 4] = [
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(23, 190, 207),
        RGBColor(127, 127, 127),
    ];
    match name {
        "blf" => PROPOSED,
        "backstepping" => BASELINE,
        _ => OTHERS[index % OTHERS.len()],
    }
}

/// Colour of estimates (observer outputs) and limits.
pub const ESTIMATE: plotters::style::RGBColor = plotters::style::RGBColor(44, 160, 44);
/// Colour of barrier limits and stop markers.
pub const LIMIT: plotters::style::RGBColor = plotters::style::RGBColor(214, 39, 40);

static FONT: Once = Once::new();

/// Something drawable on any plotters backend.
pub(crate) trait Drawable {
    /// Draws into `root`; returns the number of curves drawn.
    fn draw_on<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> anyhow::Result<usize>;
}

/// Draws `figure` as `png` (through a temporary file and a rename) and as SVG text, which
/// is written to `svg` atomically and returned with the curve count.
pub(crate) fn render_png_svg(
    figure: &impl Drawable,
    size: (u32, u32),
    png: &std::path::Path,
    svg: &std::path::Path,
) -> anyhow::Result<(String, usize)> {
    use crate::output::files::{temporary_sibling, write_atomic, InFlight};
    use anyhow::Context;
    use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};
    register_font();
    let tmp = temporary_sibling(png);
    let _in_flight = InFlight::new(tmp.clone());
    let curves = {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        let n = figure.draw_on(&root)?;
        root.present().map_err(panels::drawing_error)?;
        n
    };
    std::fs::rename(&tmp, png).with_context(|| format!("cannot write {}", png.display()))?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        figure.draw_on(&root)?;
        root.present().map_err(panels::drawing_error)?;
    }
    write_atomic(svg, text.as_bytes())
        .with_context(|| format!("cannot write {}", svg.display()))?;
    Ok((text, curves))
}

/// Registers the bundled DejaVu Sans as "sans-serif" (once per process).
pub(crate) fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        // The bundled file is a valid TrueType font; a failure would only lose the text.
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes);
    });
}

/// Everything about a run directory the figures and report need.
pub struct RunDirectory {
    /// The proposed controller's series.
    pub proposed: RunTable,
    /// The baseline's series.
    pub baseline: RunTable,
    /// `metrics.json`, parsed.
    pub metrics: serde_json::Value,
    /// `scenario.toml`, verbatim.
    pub scenario_toml: String,
    /// The sampled-data run of the proposed controller, when the scenario asked for one.
    pub sampled: Option<RunTable>,
}

impl RunDirectory {
    /// Reads `dir` as written by `helictl run`.
    pub fn load(dir: &std::path::Path) -> anyhow::Result<Self> {
        use anyhow::Context;
        let metrics: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("metrics.json"))
                .with_context(|| format!("cannot read {}", dir.join("metrics.json").display()))?,
        )
        .context("metrics.json is not valid JSON")?;
        let name = |i: usize| {
            metrics["controllers"][i]["controller"]
                .as_str()
                .map(str::to_string)
                .with_context(|| format!("metrics.json has no controllers[{i}].controller"))
        };
        let (p, b) = (name(0)?, name(1)?);
        let sampled = match metrics["sampled_comparison"]["directory"].as_str() {
            Some(d) => Some(RunTable::load(&dir.join(d).join("timeseries.csv"), d)?),
            None => None,
        };
        Ok(Self {
            sampled,
            proposed: RunTable::load(&dir.join(&p).join("timeseries.csv"), &p)?,
            baseline: RunTable::load(&dir.join(&b).join("timeseries.csv"), &b)?,
            scenario_toml: std::fs::read_to_string(dir.join("scenario.toml"))
                .with_context(|| format!("cannot read {}", dir.join("scenario.toml").display()))?,
            metrics,
        })
    }

    /// Stop time and reason of controller `i` (0 proposed, 1 baseline), if it stopped.
    pub fn stop(&self, i: usize) -> Option<(f64, String)> {
        let c = &self.metrics["controllers"][i];
        Some((
            c["stop_time_s"].as_f64()?,
            c["stop_reason"].as_str().unwrap_or("stopped").to_string(),
        ))
    }
}

/// Draws every figure into `DIR/figures/` and writes `DIR/report.html`.
pub fn plot_directory(dir: &std::path::Path) -> anyhow::Result<Vec<std::path::PathBuf>> {
    let run = RunDirectory::load(dir)?;
    let figures = render_figures(&run, &dir.join("figures"))?;
    write_report(&run, &figures, &dir.join("report.html"))?;
    let mut written: Vec<std::path::PathBuf> = vec!["report.html".into()];
    for f in &figures {
        for p in [&f.png, &f.svg] {
            if let Ok(relative) = p.strip_prefix(dir) {
                written.push(relative.to_path_buf());
            }
        }
    }
    crate::output::files::record_outputs(dir, &written)?;
    Ok(figures.iter().map(|f| f.png.clone()).collect())
}
