//! The one table of metric names (`output::metrics::descriptors::METRICS`): every key is a
//! metric a run writes, in the shape its parts say, and both tables that show metrics — the
//! terminal's and the report's — show each with the same heading.

use helictl::output::metrics::descriptors::{Parts, AXES, METRICS};
use helictl::scenario::{Scenario, PAPER_SCENARIO_TOML};

#[test]
fn every_metric_is_written_and_shown_under_its_one_heading() {
    let mut s = Scenario::from_toml(PAPER_SCENARIO_TOML).unwrap();
    s.simulation.horizon_s = 2.0;
    let c = helictl::experiment::run_comparison(&s).unwrap();
    let json = serde_json::to_value(&c.runs[0].metrics).unwrap();
    for m in &METRICS {
        let v = &json[m.key];
        assert!(json.get(m.key).is_some(), "{}: no such metric", m.key);
        match m.parts {
            Parts::Axes => assert_eq!(v.as_array().map(Vec::len), Some(3), "{}", m.key),
            Parts::Joined(_) => assert!(v.is_array(), "{}", m.key),
            Parts::One => assert!(!v.is_array(), "{}", m.key),
        }
    }
    let table = helictl::experiment::summary_table(&c);
    for m in METRICS.iter().filter(|m| m.terminal) {
        let heading = match m.parts {
            Parts::Axes => m.heading(Some(AXES[2])),
            _ => m.heading(None),
        };
        assert!(
            table.contains(&heading),
            "terminal lacks `{heading}`:\n{table}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    helictl::experiment::run_to(&s, &out, true).unwrap();
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    for m in &METRICS {
        let axes = (m.parts == Parts::Axes).then(|| AXES.join(" / "));
        let heading = m
            .heading(axes.as_deref())
            .replace('&', "&amp;")
            .replace('<', "&lt;");
        assert!(report.contains(&heading), "report lacks `{heading}`");
    }
    // A value in rad shown in degrees says so.
    let attitude = METRICS
        .iter()
        .find(|m| m.key == "peak_attitude_rad")
        .unwrap();
    assert!(attitude.heading(None).ends_with("[deg]"));
    let cell = attitude.cell(&serde_json::json!([0.5, 0.25, 0.0]), None);
    assert_eq!(cell, "28.6, 14.3, 0.0");
}
