//! Verdicts that are true: a claim is judged only on data that exist, and the numbers
//! behind each are the ones the paper's figures show.

mod common;

use helictl::experiment::run_comparison;
use helictl::output::verdicts::Judgement;

#[test]
fn a_horizon_shorter_than_the_settling_time_is_not_judged() {
    let c = run_comparison(&common::paper_with("horizon_s = 10.0")).unwrap();
    let [accuracy, barriers, overshoot, excursions] = &c.verdicts[..] else {
        panic!("four claims");
    };
    assert_eq!(
        accuracy.verdict,
        Judgement::NotJudged,
        "{}",
        accuracy.evidence
    );
    assert!(
        accuracy.evidence.contains("no sample at t ≥ 20 s")
            && accuracy.evidence.contains("simulation.horizon_s"),
        "{}",
        accuracy.evidence
    );
    assert!(!accuracy.evidence.contains("NaN"));
    assert_eq!(overshoot.verdict, Judgement::NotJudged);
    // The claims over the whole run are judged on the 10 s that exist.
    assert_eq!(barriers.verdict, Judgement::Holds);
    assert_eq!(excursions.verdict, Judgement::Holds);
    for v in &c.verdicts {
        assert!(!v.data.is_empty(), "{} names its data", v.claim);
    }
    // metrics.json carries the three values.
    let dir = common::scratch_dir("not-judged");
    helictl::experiment::write_outputs(&dir, &c).unwrap();
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(json["verdicts"][0]["verdict"], "not-judged");
    assert_eq!(json["verdicts"][1]["verdict"], "holds");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Fig. 8 is about the transient: the overshoot is measured up to the settling time, the
/// ripple after it is its own metric, and the two controllers' positions differ by metres
/// during the transient (not "indistinguishable").
#[test]
fn overshoot_is_the_transient_and_the_positions_differ_early() {
    let c = run_comparison(&common::paper_with("horizon_s = 30.0")).unwrap();
    let (p, b) = (
        &c.run("blf").unwrap().metrics,
        &c.run("backstepping").unwrap().metrics,
    );
    for m in [p, b] {
        for i in 0..3 {
            assert!(m.overshoot_m[i] >= 0.0 && m.overshoot_after_settling_m[i] >= 0.0);
            // The ripple is no larger than the error after settling.
            assert!(m.overshoot_after_settling_m[i] <= m.max_abs_e1_after_settling_m[i]);
        }
    }
    let d = &c.position_differences[0].difference;
    assert!(d.max_m[0] > 0.5, "x differs by {} m", d.max_m[0]);
    assert!(
        d.at_s[0] > 0.5 && d.at_s[0] < 5.0,
        "during the transient: {}",
        d.at_s[0]
    );
    let after = d.max_after_settling_m.unwrap();
    assert!(after < 1e-2, "after settling both track: {after}");
    assert_eq!(d.compared_until_s, 30.0);
    // Sub-millimetre differences do not make the claim hold.
    let v = &c.verdicts[2];
    let diff = (0..3)
        .map(|i| (p.overshoot_m[i] - b.overshoot_m[i]).abs())
        .fold(0.0, f64::max);
    if diff <= 1e-3 {
        assert_eq!(v.verdict, Judgement::Fails, "{}", v.evidence);
        assert!(v.evidence.contains("no measurable difference"));
    }
}

#[test]
fn a_sampled_run_that_stops_early_reports_no_difference_after_settling() {
    let c = run_comparison(&common::paper_with(
        "horizon_s = 25.0\ncompare_sampled_hz = 5.0",
    ))
    .unwrap();
    let s = c.sampled.as_ref().unwrap();
    assert_eq!(s.run.metrics.status, "stopped");
    assert_eq!(s.max_position_difference_after_settling_m, None);
    assert!(
        c.warnings
            .iter()
            .any(|w| w.contains("sampled-data blf run at 5 Hz STOPPED")),
        "{:?}",
        c.warnings
    );
    let table = helictl::experiment::summary_table(&c);
    assert!(table.contains("after settling not judged"), "{table}");
}

/// A claim quotes the scenario's numbers as written: a 3 mm tolerance is "0.3 cm" (not the
/// product's 0.30000000000000004), and an astronomic settling time is short.
#[test]
fn claims_quote_the_settings_as_written() {
    let mut s = common::paper_with("horizon_s = 1.0\nintegrator = \"rk4\"");
    s.metrics.tolerance_m = 0.003;
    s.metrics.settling_time_s = 1e300;
    let c = run_comparison(&s).unwrap();
    let accuracy = &c.verdicts[0];
    assert_eq!(
        accuracy.claim,
        "position error below 0.3 cm after the transient (t ≥ 1e300 s)"
    );
    for v in &c.verdicts {
        for text in [&v.claim, &v.evidence, &v.data] {
            assert!(text.len() < 400 && !text.contains("0000000"), "{text}");
        }
    }
}
