//! Figures and report: every file, its size and content, reproducible from the CSVs.

mod common;

use helictl::plot::FIGURES;
use std::path::Path;

fn decode_png(path: &Path) -> (u32, u32, usize) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let bytes = &buf[..info.buffer_size()];
    let mut colors = std::collections::HashSet::new();
    for px in bytes.chunks(info.color_type.samples()) {
        colors.insert(px.to_vec());
        if colors.len() > 50 {
            break;
        }
    }
    (info.width, info.height, colors.len())
}

/// Curves drawn (stroke width 2) in `color` in an SVG.
fn curves(svg: &str, color: &str) -> usize {
    svg.split("<polyline")
        .skip(1)
        .filter(|p| {
            let tag = p.split('>').next().unwrap_or("");
            tag.contains(&format!("stroke=\"{color}\"")) && tag.contains("stroke-width=\"2\"")
        })
        .count()
}

const PROPOSED: &str = "#1F77B4";
const BASELINE: &str = "#E67814";

#[test]
fn every_figure_is_drawn_with_its_curves_and_plot_reproduces_them() {
    let dir = common::written_run("figures", "horizon_s = 8.0");
    let figures = dir.join("figures");
    // (figure, proposed curves, baseline curves)
    let expected = [
        (0, 1, 0),
        (1, 6, 0),
        (2, 3, 0),
        (3, 4, 0),
        (4, 0, 0),
        (5, 0, 0),
        (6, 3, 3),
        (7, 3, 3),
        (8, 3, 3),
        (9, 6, 6),
        (10, 1, 1),
    ];
    let mut before = Vec::new();
    for (i, p, b) in expected {
        let id = FIGURES[i];
        let (w, h, colors) = decode_png(&figures.join(format!("{id}.png")));
        assert_eq!((w, h), (1400, 1000), "{id}");
        assert!(colors > 10, "{id} looks blank ({colors} colours)");
        let svg = std::fs::read_to_string(figures.join(format!("{id}.svg"))).unwrap();
        assert_eq!(curves(&svg, PROPOSED), p, "{id}: proposed curves");
        assert_eq!(curves(&svg, BASELINE), b, "{id}: baseline curves");
        assert!(svg.contains("[s]") || i == 0, "{id}: time axis label");
        before.push((
            svg,
            std::fs::read(figures.join(format!("{id}.png"))).unwrap(),
        ));
    }
    // Disturbance figures draw the estimates in their own colour.
    let fig06 = std::fs::read_to_string(figures.join("fig06_force_disturbance.svg")).unwrap();
    assert_eq!(curves(&fig06, "#2CA02C"), 3);

    // `helictl plot DIR` redraws identical files from the saved CSVs.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_helictl"))
        .args(["plot", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for ((svg, png), id) in before.iter().zip(FIGURES) {
        assert_eq!(
            &std::fs::read_to_string(figures.join(format!("{id}.svg"))).unwrap(),
            svg,
            "{id}"
        );
        assert_eq!(
            &std::fs::read(figures.join(format!("{id}.png"))).unwrap(),
            png,
            "{id}"
        );
    }
    let report = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert_eq!(report.matches("<svg").count(), FIGURES.len());
    assert!(report.contains("Verdicts on the paper's claims"));
    assert!(!report.contains("<script"), "self-contained, no scripts");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_stopped_run_gets_its_figures_up_to_the_stop_marked_as_such() {
    let dir = common::written_run(
        "stopped",
        "integrator = \"rk4\"\ncontroller_rate_hz = 5.0\nhorizon_s = 5.0",
    );
    let report = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        report.contains("run STOPPED at t ="),
        "report says so at the top"
    );
    let fig03 = std::fs::read_to_string(dir.join("figures/fig03_position_error.svg")).unwrap();
    assert!(fig03.contains("STOPPED at t ="), "title marks the stop");
    assert!(
        curves(&fig03, "#D62728") >= 3,
        "a stop marker in each time panel"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sampled_comparison_adds_its_run_figure_and_numbers() {
    let dir = common::written_run("sampled", "horizon_s = 25.0\ncompare_sampled_hz = 1000.0");
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    let s = &metrics["sampled_comparison"];
    assert_eq!(s["controller_rate_hz"], 1000.0);
    let after = s["max_position_difference_after_settling_m"]
        .as_f64()
        .unwrap();
    assert!(after > 0.0 && after < 1e-4, "{after}");
    assert!(dir.join("blf-sampled/timeseries.csv").exists());
    let svg =
        std::fs::read_to_string(dir.join(format!("figures/{}.svg", helictl::plot::SAMPLED_FIGURE)))
            .unwrap();
    assert_eq!(curves(&svg, PROPOSED), 3);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_a_sampled_comparison_or_wind_there_is_no_fig13_or_fig14() {
    let dir = common::written_run("no-sampled", "horizon_s = 3.0");
    for id in [helictl::plot::SAMPLED_FIGURE, helictl::plot::WIND_FIGURE] {
        assert!(!dir.join(format!("figures/{id}.png")).exists(), "{id}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scenario with wind draws the air it flew through, in the figures and the report.
#[test]
fn a_scenario_with_wind_draws_its_wind() {
    let scenario = helictl::scenario::Scenario::from_toml(
        "[simulation]\nhorizon_s = 3.0\n[wind]\nspeed_20ft_m_s = 5.0\n[wind.turbulence]\nseverity = \"from-mean-wind\"\n",
    )
    .unwrap();
    let comparison = helictl::experiment::run_comparison(&scenario).unwrap();
    let dir = common::scratch_dir("wind-figure");
    helictl::experiment::write_outputs(&dir, &comparison).unwrap();
    helictl::plot::plot_directory(&dir).unwrap();
    let id = helictl::plot::WIND_FIGURE;
    let svg = std::fs::read_to_string(dir.join(format!("figures/{id}.svg"))).unwrap();
    assert!(svg.contains("z points down") && svg.contains("airspeed"));
    // Wind x, turbulence u and both airspeed and altitude panels in the proposed colour.
    assert_eq!(curves(&svg, PROPOSED), 4);
    let report = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert_eq!(report.matches("<svg").count(), FIGURES.len() + 1);
    let _ = std::fs::remove_dir_all(&dir);
}
