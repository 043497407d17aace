//! A second, independent implementation — `tools/numpy_reference.py`, written in numpy from
//! the equations of docs/derivation.md — against helictl's sampled-data RK4, step for step,
//! for both controllers.
//!
//! Needs `python3` with numpy. `.ci/run` installs numpy, and under CI (`CI` set) a missing
//! numpy fails the test; elsewhere it is skipped with a note.

mod common;

use helictl::experiment::{baseline_controller, proposed_controller, run_controller};
use helictl::scenario::Scenario;
use std::collections::HashMap;
use std::process::Command;

const HORIZON_S: f64 = 2.0;

fn numpy_available() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "python3 with numpy is needed under CI (.ci/run installs it)"
        );
        eprintln!("skipped: python3 with numpy not found (pip install numpy)");
    }
    ok
}

fn reference_run(baseline: bool) -> Vec<HashMap<String, f64>> {
    let dir = common::scratch_dir(if baseline {
        "numpy-baseline"
    } else {
        "numpy-blf"
    });
    let out = dir.join("reference.csv");
    let script = format!("{}/tools/numpy_reference.py", env!("CARGO_MANIFEST_DIR"));
    let mut cmd = Command::new("python3");
    cmd.arg(&script)
        .args(["--horizon", &HORIZON_S.to_string(), "--output-every", "10"])
        .arg("--out")
        .arg(&out);
    if baseline {
        cmd.arg("--baseline");
    }
    let status = cmd.status().expect("run python3");
    assert!(status.success(), "numpy reference failed");
    let mut reader = csv::Reader::from_path(&out).expect("reference CSV");
    let header: Vec<String> = reader
        .headers()
        .expect("header")
        .iter()
        .map(String::from)
        .collect();
    let rows = reader
        .records()
        .map(|r| {
            let r = r.expect("row");
            header
                .iter()
                .cloned()
                .zip(r.iter().map(|v| v.parse::<f64>().expect("number")))
                .collect()
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    rows
}

fn sampled_paper_scenario() -> Scenario {
    common::paper_with(&format!(
        "integrator = \"rk4\"\ncontroller_rate_hz = 1000.0\nstep_s = 0.001\nhorizon_s = {HORIZON_S}\noutput_rate_hz = 100.0"
    ))
}

/// x..r (the replay's state header without t_s), then T_M and T_M1.
fn state_columns() -> Vec<&'static str> {
    let mut c = helictl::sim::replay::STATE_HEADER[1..].to_vec();
    c.extend(["T_M_N", "T_M1_N_per_s"]);
    c
}

#[test]
fn helictl_matches_the_independent_numpy_implementation() {
    if !numpy_available() {
        return;
    }
    let s = sampled_paper_scenario();
    let columns = state_columns();
    for baseline in [false, true] {
        let controller = if baseline {
            baseline_controller(&s)
        } else {
            proposed_controller(&s)
        };
        let run = run_controller(&s, &controller);
        let reference = reference_run(baseline);
        assert_eq!(run.samples.len(), reference.len(), "same log times");
        // The commands amplify state differences strongly (x2 → u1 has a gain of ~2e6, see
        // docs/derivation.md §8): they are compared relative to their range over the run.
        let range = |name: &str| reference.iter().map(|r| r[name].abs()).fold(0.0, f64::max);
        let mut worst_position_m = 0.0f64;
        for (sample, row) in run.samples.iter().zip(&reference) {
            assert!((sample.t_s - row["t_s"]).abs() < 1e-12);
            let close_within = |what: &str, ours: f64, theirs: f64, scale: f64| {
                assert!(
                    (ours - theirs).abs() <= 1e-9 * (1.0 + scale),
                    "baseline = {baseline}: {what} at t = {}: helictl {ours} vs numpy {theirs}",
                    sample.t_s
                );
            };
            for (i, name) in columns.iter().enumerate() {
                close_within(name, sample.state[i], row[*name], row[*name].abs());
            }
            let command = sample.evaluated.evaluation.command;
            let t_m2 = "T_M2_N_per_s2";
            close_within(t_m2, command.thrust_accel_n_s2, row[t_m2], range(t_m2));
            for (i, name) in ["tau_x_n_m", "tau_y_n_m", "tau_z_n_m"].iter().enumerate() {
                close_within(name, command.torque_n_m[i], row[*name], range(name));
            }
            for i in 0..3 {
                worst_position_m = worst_position_m.max((sample.state[i] - row[columns[i]]).abs());
            }
        }
        eprintln!("baseline = {baseline}: largest position difference {worst_position_m:.2e} m");
    }
}
