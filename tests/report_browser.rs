//! The HTML report renders in a real browser (headless Chromium): title, every figure,
//! a non-blank screenshot. `.ci/run` installs Debian's chromium; elsewhere, without a
//! browser, the test says so and passes unless `CI` is set.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .map(|name| Path::new("/usr/bin").join(name))
        .find(|p| p.exists())
}

fn headless(browser: &Path, profile: &Path) -> Command {
    let mut c = Command::new(browser);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-quic",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

#[test]
fn the_report_renders_in_headless_chromium() {
    let Some(browser) = chromium() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must provide chromium (.ci/run installs it)"
        );
        eprintln!("no chromium found: skipping the browser check");
        return;
    };
    let dir = common::written_run("browser", "horizon_s = 6.0");
    let report = dir.join("report.html");
    let url = format!("file://{}", report.display());

    let dom = headless(&browser, &dir.join("profile-dom"))
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .expect("run chromium");
    assert!(
        dom.status.success(),
        "{}",
        String::from_utf8_lossy(&dom.stderr)
    );
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("<title>helictl report — paper</title>"),
        "title missing"
    );
    assert_eq!(
        dom.matches("<svg").count(),
        helictl::plot::FIGURES.len(),
        "figures in the DOM"
    );
    assert!(dom.contains("Verdicts on the paper's claims"));

    let shot = dir.join("screenshot.png");
    let out = headless(&browser, &dir.join("profile-shot"))
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1280,2400")
        .arg(&url)
        .output()
        .expect("run chromium");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let decoder = png::Decoder::new(std::fs::File::open(&shot).expect("screenshot written"));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1280, 2400));
    let samples = info.color_type.samples();
    let pixels = &buf[..info.buffer_size()];
    let white = pixels
        .chunks(samples)
        .filter(|px| px.iter().take(3).all(|c| *c > 245))
        .count();
    let total = pixels.len() / samples;
    assert!(
        white < total * 98 / 100,
        "the screenshot is (nearly) blank: {white}/{total} white"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
