//! Figures of a run directory (the paper's Figs. 2–10 and more) and the HTML report.
//!
//! Everything is drawn from the files `helictl run` writes (`DIR/<controller>/timeseries.csv`,
//! `DIR/metrics.json`, `DIR/scenario.toml`), so `helictl plot DIR` reproduces the same
//! figures from a saved run. Text uses the bundled DejaVu Sans (`assets/fonts`), so no
//! system font library is needed.

mod canvas;
mod figures;
mod histogram;
mod panels;
mod report;
mod table;
mod wind;

pub use figures::{render_figures, Figure, FIGURES, SAMPLED_FIGURE};
pub use histogram::{montecarlo_figures, ControllerValues};
pub use report::write_report;
pub use table::RunTable;
pub use wind::WIND_FIGURE;

use std::sync::Once;

/// Colour of the reference (desired) signal.
pub const DESIRED: plotters::style::RGBColor = plotters::style::RGBColor(40, 40, 40);
/// Colour of the proposed (BLF) controller: the first of [`controller_color`]'s.
pub const PROPOSED: plotters::style::RGBColor = plotters::style::RGBColor(31, 119, 180);
/// Colour of the baseline controller: the second of [`controller_color`]'s.
pub const BASELINE: plotters::style::RGBColor = plotters::style::RGBColor(230, 120, 20);
/// Colour of the `index`-th controller of a run (or of a Monte Carlo), the same in every
/// figure: the paper pair's first (the BLF blue, the baseline orange), then six more, so
/// that up to [`crate::scenario::MAX_CONTROLLERS`] controllers each have their own.
pub fn controller_color(index: usize) -> plotters::style::RGBColor {
    use plotters::style::RGBColor;
    const ALL: [RGBColor; 8] = [
        PROPOSED,
        BASELINE,
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    ALL[index % ALL.len()]
}

/// Colour of estimates (observer outputs) and limits.
pub const ESTIMATE: plotters::style::RGBColor = plotters::style::RGBColor(44, 160, 44);
/// Colour of barrier limits and stop markers.
pub const LIMIT: plotters::style::RGBColor = plotters::style::RGBColor(214, 39, 40);

static FONT: Once = Once::new();

/// Largest metrics.json read back, bytes.
const MAX_JSON_BYTES: u64 = 64 << 20;

/// Something drawable on a figure's [`Canvas`](canvas::Canvas).
pub(crate) trait Drawable {
    /// Draws into `root`; returns the number of curves drawn.
    fn draw_on(
        &self,
        root: &plotters::prelude::DrawingArea<canvas::Canvas, plotters::coord::Shift>,
    ) -> anyhow::Result<usize>;
}

/// Draws `figure` as `png` and as SVG text, which is written to `svg` and returned with the
/// curve count. Both files are new (inside a staging directory).
pub(crate) fn render_png_svg(
    figure: &impl Drawable,
    size: (u32, u32),
    png: &std::path::Path,
    svg: &std::path::Path,
) -> anyhow::Result<(String, usize)> {
    use anyhow::Context;
    use canvas::Canvas;
    use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};
    register_font();
    crate::files::check_not_abandoned(png)?;
    if let Some(dir) = png.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    let curves = {
        let root =
            Canvas::Bitmap(BitMapBackend::with_buffer(&mut pixels, size)).into_drawing_area();
        let n = figure.draw_on(&root)?;
        root.present().map_err(panels::drawing_error)?;
        n
    };
    let encoded =
        png_of(&pixels, size).with_context(|| format!("cannot encode {}", png.display()))?;
    crate::files::write_new(png, &encoded)?;
    let mut text = String::new();
    {
        let root = Canvas::Svg(SVGBackend::with_string(&mut text, size)).into_drawing_area();
        figure.draw_on(&root)?;
        root.present().map_err(panels::drawing_error)?;
    }
    crate::files::write_new(svg, text.as_bytes())?;
    Ok((text, curves))
}

/// The PNG file of an RGB image of `size`: 8 bits per channel, fast compression, each row's
/// filter chosen adaptively.
fn png_of(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    encoder.write_header()?.write_image_data(rgb)?;
    Ok(bytes)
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
    /// Each controller's series, in the order of metrics.json's `controllers`.
    pub runs: Vec<RunTable>,
    /// The run the others are compared with and the one-controller figures (Figs. 2–7)
    /// show: metrics.json's `reference_controller` (the first BLF), else the first.
    pub primary: usize,
    /// `metrics.json`, parsed.
    pub metrics: serde_json::Value,
    /// `scenario.toml`, verbatim.
    pub scenario_toml: String,
    /// The sampled-data run of the primary controller, when the scenario asked for one.
    pub sampled: Option<RunTable>,
}

impl RunDirectory {
    /// Reads `dir` as written by `helictl run`.
    pub fn load(dir: &std::path::Path) -> anyhow::Result<Self> {
        use anyhow::Context;
        let metrics: serde_json::Value = serde_json::from_str(&crate::files::read_bounded(
            &dir.join("metrics.json"),
            MAX_JSON_BYTES,
        )?)
        .context("metrics.json is not valid JSON")?;
        let entries = metrics["controllers"].as_array().map_or(&[][..], |a| a);
        if entries.is_empty() || entries.len() > crate::scenario::MAX_CONTROLLERS {
            anyhow::bail!(
                "metrics.json lists {} controllers: a run has 1 to {}",
                entries.len(),
                crate::scenario::MAX_CONTROLLERS
            );
        }
        let mut runs = Vec::with_capacity(entries.len());
        for (i, c) in entries.iter().enumerate() {
            let name = c["controller"]
                .as_str()
                .with_context(|| format!("metrics.json has no controllers[{i}].controller"))?;
            plain_directory(name, &format!("controllers[{i}].controller"))?;
            runs.push(RunTable::load(
                &dir.join(name).join("timeseries.csv"),
                name,
            )?);
        }
        let primary = metrics["reference_controller"]
            .as_str()
            .and_then(|n| runs.iter().position(|r| r.controller == n))
            .unwrap_or(0);
        let sampled = match metrics["sampled_comparison"]["directory"].as_str() {
            Some(d) => {
                plain_directory(d, "sampled_comparison.directory")?;
                Some(RunTable::load(&dir.join(d).join("timeseries.csv"), d)?)
            }
            None => None,
        };
        Ok(Self {
            sampled,
            runs,
            primary,
            scenario_toml: crate::files::read_bounded(
                &dir.join("scenario.toml"),
                crate::files::MAX_SCENARIO_BYTES,
            )?,
            metrics,
        })
    }

    /// The primary run ([`RunDirectory::primary`]).
    pub fn primary_run(&self) -> &RunTable {
        &self.runs[self.primary]
    }

    /// Stop time and reason of run `i`, if it stopped.
    pub fn stop(&self, i: usize) -> Option<(f64, String)> {
        let c = &self.metrics["controllers"][i];
        Some((
            c["stop_time_s"].as_f64()?,
            c["stop_reason"].as_str().unwrap_or("stopped").to_string(),
        ))
    }
}

/// A name metrics.json gives as a directory of the run is one, inside it: not empty, no
/// separator, not hidden (`..` included).
fn plain_directory(name: &str, key: &str) -> anyhow::Result<()> {
    if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
        anyhow::bail!("metrics.json's {key} `{name}` is not a directory name of the run");
    }
    Ok(())
}

/// Draws every figure into `DIR/figures/` and writes `DIR/report.html`, where `DIR` is a
/// run being written (a staging directory, [`crate::output::transaction`]). Returns the
/// PNG paths.
pub fn plot_into(dir: &std::path::Path) -> anyhow::Result<Vec<std::path::PathBuf>> {
    let run = RunDirectory::load(dir)?;
    let figures = render_figures(&run, &dir.join("figures"))?;
    write_report(&run, &figures, &dir.join("report.html"))?;
    Ok(figures.into_iter().map(|f| f.png).collect())
}

/// Redraws the figures and report of the saved run `dir` as a transaction: its other files
/// are kept, and an interrupted or failed redraw leaves `dir` as it was. Returns the PNG
/// paths.
pub fn plot_directory(dir: &std::path::Path) -> anyhow::Result<Vec<std::path::PathBuf>> {
    use crate::output::transaction::{OutputDir, Previous};
    use anyhow::Context;
    let tx = OutputDir::begin(dir)?;
    let Previous::Result(files) = tx.previous().clone() else {
        anyhow::bail!("{} holds no run written by helictl run", dir.display());
    };
    let inputs: Vec<std::path::PathBuf> = files
        .into_iter()
        .filter(|f| !f.starts_with("figures") && f != std::path::Path::new("report.html"))
        .collect();
    tx.carry(&inputs)?;
    let pngs = tx
        .within(plot_into)
        .with_context(|| format!("cannot redraw the figures of {}", dir.display()))?;
    let pngs = pngs
        .iter()
        .filter_map(|p| p.strip_prefix(tx.path()).ok().map(|r| dir.join(r)))
        .collect();
    tx.commit()?;
    Ok(pngs)
}
