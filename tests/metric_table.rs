//! The one table of metric names (`output::metrics::descriptors::METRICS`): every key is a
//! metric a run writes, in the shape its parts say, and both tables that show metrics — the
//! terminal's and the report's — show each with the same heading.

use helictl::output::metrics::descriptors::{Of, Parts, AXES, METRICS};
use helictl::output::metrics::DISTRIBUTIONS;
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
            Parts::Joined { names, .. } => {
                assert_eq!(v.as_array().map(Vec::len), Some(names.len()), "{}", m.key)
            }
            Parts::One => assert!(!v.is_array(), "{}", m.key),
        }
    }
    // Every value of metrics.json has its descriptor but those with tables of their own.
    for key in json.as_object().unwrap().keys() {
        let own_table = ["controller", "barriers", "theorem1"].contains(&key.as_str());
        assert!(
            own_table || METRICS.iter().any(|m| m.key == key),
            "{key}: in metrics.json, not in METRICS"
        );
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

/// Each distribution a Monte Carlo summarises is one value of a metric, read from the run's
/// `runs.csv` columns as metrics.json has it, under a key and heading of that metric.
#[test]
fn every_distribution_is_a_value_of_its_metric() {
    let mut s = Scenario::from_toml(PAPER_SCENARIO_TOML).unwrap();
    s.simulation.horizon_s = 2.0;
    s.metrics.settling_time_s = 1.0;
    let c = helictl::experiment::run_comparison(&s).unwrap();
    let metrics = &c.runs[0].metrics;
    let json = serde_json::to_value(metrics).unwrap();
    let columns = helictl::montecarlo::flatten(metrics);
    let column = |k: &str| columns.get(k).map_or(f64::NAN, |v| v.parse().unwrap());
    let keys: Vec<String> = DISTRIBUTIONS.iter().map(|d| d.key()).collect();
    assert_eq!(
        keys,
        [
            "max_abs_e1_after_settling_worst_axis_m",
            "max_usage",
            "peak_thrust_accel_n_s2",
            "peak_tail_thrust_n",
            "peak_flapping_rad_0",
            "peak_flapping_rad_1",
            "peak_torque_n_m",
        ]
    );
    for d in &DISTRIBUTIONS {
        let v = &json[d.metric.key];
        let expected = match d.of {
            Of::Whole => v.as_f64().unwrap(),
            Of::Component(i) => v[i].as_f64().unwrap(),
            Of::WorstAxis => (0..3).map(|i| v[i].as_f64().unwrap()).fold(0.0, f64::max),
        };
        assert!(expected.is_finite() && expected > 0.0, "{}", d.key());
        assert_eq!(d.value(column), expected, "{}", d.key());
        assert!(d.heading().starts_with(d.metric.label), "{}", d.heading());
    }
    assert_eq!(DISTRIBUTIONS[4].heading(), "peak |a| [rad]");
    assert_eq!(
        DISTRIBUTIONS[0].heading(),
        "max |e1| after settling (worst axis) [m]"
    );
}

/// Every metric's number is short whatever the value (a metrics.json edited by hand, or an
/// astronomic run): at most 16 characters, and a count keeps every digit a run can reach.
#[test]
fn every_number_is_short_and_counts_keep_their_digits() {
    use helictl::output::metrics::descriptors::Format;
    for m in &METRICS {
        for v in [0.0, 1.5, -1234.5678, 1e300, -1e308, 1e-300, 123_456_789.0] {
            let shown = m.number(&serde_json::json!(v));
            assert!(shown.chars().count() <= 16, "{}: {v:e} as {shown}", m.key);
        }
        if m.format == Format::Count {
            assert_eq!(
                m.number(&serde_json::json!(123_456_789_012.0)),
                "123456789012"
            );
        }
    }
}
