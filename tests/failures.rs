//! One test per way a run can fail: the cause, the time, the exit code, the data kept.

mod common;

use helictl::experiment::{baseline_controller, proposed_controller, run_controller};
use helictl::sim::RunStatus;
use std::process::Command;

fn stop_kind(status: &RunStatus) -> &'static str {
    match status {
        RunStatus::Stopped { cause, .. } => cause.kind(),
        RunStatus::Completed => "completed",
    }
}

#[test]
fn singular_attitude_stops_the_run() {
    // A 5 Hz baseline tumbles: the attitude reaches ±90° in pitch or roll.
    let s = common::paper_with("integrator = \"rk4\"\ncontroller_rate_hz = 5.0\nhorizon_s = 2.0");
    let run = run_controller(&s, &baseline_controller(&s));
    assert_eq!(
        stop_kind(&run.status),
        "singular_attitude",
        "{}",
        run.status
    );
    assert!(
        run.status.to_string().contains("singular attitude"),
        "{}",
        run.status
    );
    assert!(!run.samples.is_empty());
}

#[test]
fn an_overflowing_state_is_a_nan_stop_not_a_panic() {
    let from = "x = [{ amplitude = 1.5, angular_rate_rad_s = 0.5, phase_rad = 0.0 }]";
    assert!(helictl::scenario::PAPER_SCENARIO_TOML.contains(from));
    let text = helictl::scenario::PAPER_SCENARIO_TOML
        .replace(
            from,
            "x = [{ amplitude = 1e300, angular_rate_rad_s = 0.5, phase_rad = 1.0 }]",
        )
        .replace("integrator = \"dop853\"", "integrator = \"rk4\"")
        .replace("horizon_s = 60.0", "horizon_s = 1.0");
    let s = helictl::scenario::Scenario::from_toml(&text).unwrap();
    let run = run_controller(&s, &proposed_controller(&s));
    let RunStatus::Stopped { t_s, cause } = &run.status else {
        panic!("expected a stop");
    };
    assert!(*t_s < 0.1, "{t_s}");
    assert!(
        matches!(
            cause.kind(),
            "nan" | "barrier" | "singular_attitude" | "thrust"
        ),
        "{cause}"
    );
}

#[test]
fn an_exhausted_step_budget_stops_the_adaptive_integrator() {
    let s = common::paper_with("max_steps = 50\nhorizon_s = 10.0");
    let run = run_controller(&s, &proposed_controller(&s));
    assert_eq!(stop_kind(&run.status), "integrator", "{}", run.status);
    assert!(
        run.status.to_string().contains("50 steps"),
        "{}",
        run.status
    );
    let RunStatus::Stopped { t_s, .. } = run.status else {
        unreachable!()
    };
    let last = run.samples.last().map_or(0.0, |s| s.t_s);
    assert!(
        last <= t_s && t_s < 10.0,
        "kept up to {last}, stopped at {t_s}"
    );
}

#[test]
fn a_stopped_run_exits_3_and_keeps_its_files() {
    let dir = common::scratch_dir("exit3");
    let scenario = dir.join("slow.toml");
    std::fs::write(
        &scenario,
        "[simulation]\nintegrator = \"rk4\"\ncontroller_rate_hz = 5.0\nhorizon_s = 3.0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_helictl"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("WARNING: the blf run STOPPED at t ="),
        "{stdout}"
    );
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["controllers"][0]["status"], "stopped");
    assert_eq!(metrics["controllers"][0]["stop_kind"], "barrier");
    let csv = std::fs::read_to_string(out.join("blf/timeseries.csv")).unwrap();
    assert!(csv.lines().count() > 5, "data up to the stop is kept");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn output_directories_are_never_mixed() {
    let dir = common::scratch_dir("mixed");
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let short = dir.join("short.toml");
    std::fs::write(
        &short,
        "[simulation]\nhorizon_s = 2.0\ncompare_sampled_hz = 100.0\n",
    )
    .unwrap();
    let helictl = |scenario: &str, out: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_helictl"))
            .args([
                "run",
                scenario,
                "--no-plots",
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    // A directory with someone else's files is refused before anything is written.
    let o = helictl(short.to_str().unwrap(), &foreign);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did not write"));
    assert_eq!(std::fs::read_dir(&foreign).unwrap().count(), 1);

    // A previous helictl run is replaced, its stale files removed.
    let ours = dir.join("ours");
    assert!(helictl(short.to_str().unwrap(), &ours).status.success());
    assert!(ours.join("blf-sampled/timeseries.csv").exists());
    let plain = dir.join("plain.toml");
    std::fs::write(&plain, "[simulation]\nhorizon_s = 2.0\n").unwrap();
    assert!(helictl(plain.to_str().unwrap(), &ours).status.success());
    assert!(
        !ours.join("blf-sampled").exists(),
        "the stale sampled run is gone"
    );
    assert!(ours.join("blf/timeseries.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_same_scenario_twice_gives_byte_identical_files() {
    let a = common::written_run("det-a", "horizon_s = 3.0");
    let b = common::written_run("det-b", "horizon_s = 3.0");
    assert_same_files_then_remove(
        &a,
        &b,
        &[
            "blf/timeseries.csv",
            "backstepping/timeseries.csv",
            "metrics.json",
            "report.html",
            "figures/fig03_position_error.png",
            "figures/fig08_positions_compared.svg",
        ],
    );
}

#[test]
fn sigterm_stops_cleanly_without_half_written_files() {
    let dir = common::scratch_dir("sigterm");
    let long = dir.join("long.toml");
    std::fs::write(&long, "[simulation]\nhorizon_s = 3000.0\n").unwrap();
    let out = dir.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_helictl"))
        .args([
            "run",
            long.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(600));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("interrupted"));
    let leftovers: Vec<_> = walk(&dir)
        .into_iter()
        .filter(|p| p.to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// A controller that fails for good after 1 s: Dop853 rejects, shrinks the step until it
/// underflows, and the run reports the controller's own error at that time.
#[test]
fn a_persistent_rhs_failure_underflows_dop853_and_reports_its_cause() {
    use helictl::control::{ControlError, Controller, Evaluation, Measurement};
    use helictl::linearization::ExtendedInput;
    use helictl::reference::ReferenceSample;

    struct FailsAfterOneSecond(helictl::control::Backstepping);
    impl Controller for FailsAfterOneSecond {
        fn name(&self) -> &str {
            "fails"
        }
        fn states(&self) -> usize {
            self.0.states()
        }
        fn initial_state(
            &self,
            t: f64,
            m: &Measurement,
            r: &ReferenceSample,
            state: &mut [f64],
        ) -> Result<(), ControlError> {
            self.0.initial_state(t, m, r, state)
        }
        fn evaluate(
            &self,
            t: f64,
            m: &Measurement,
            r: &ReferenceSample,
            s: &[f64],
            applied: Option<&ExtendedInput>,
            derivative: &mut [f64],
        ) -> Result<Evaluation, ControlError> {
            if t > 1.0 {
                return Err(ControlError::BarrierReached {
                    error: "e3",
                    axis: 2,
                    value: 3.9,
                    bound: 3.8,
                });
            }
            self.0.evaluate(t, m, r, s, applied, derivative)
        }
    }
    let s = common::paper_with("horizon_s = 3.0");
    let run = run_controller(&s, &FailsAfterOneSecond(proposed_controller(&s)));
    let RunStatus::Stopped { t_s, cause } = &run.status else {
        panic!("expected a stop, got {}", run.status);
    };
    assert_eq!(cause.kind(), "barrier", "{cause}");
    assert!(cause.to_string().contains("e3[z]"), "{cause}");
    assert!((t_s - 1.0).abs() < 1e-6, "stopped at {t_s}");
    let last = run.samples.last().unwrap().t_s;
    assert!(last <= 1.0 && last > 0.98, "data kept up to {last}");
}

/// Approaching a barrier without crossing it makes the BLF right-hand side too stiff to
/// integrate: the underflow says which barrier is the cause.
#[test]
fn a_step_size_underflow_names_the_closest_barrier() {
    let path = format!(
        "{}/scenarios/saturated-flapping.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("told = true", "told = false");
    let mut s = helictl::scenario::Scenario::from_toml(&text).unwrap();
    s.simulation.horizon_s = 2.0;
    let run = run_controller(&s, &proposed_controller(&s));
    let RunStatus::Stopped { t_s, cause } = &run.status else {
        panic!("expected a stop, got {}", run.status);
    };
    let text = cause.to_string();
    assert_eq!(cause.kind(), "integrator", "{text}");
    assert!(text.contains("step size underflow"), "{text}");
    assert!(text.contains("closest barrier: e4[x] at "), "{text}");
    assert!(*t_s > 0.3 && *t_s < 1.0, "stopped at {t_s}");
}

#[test]
fn streamed_and_in_memory_runs_write_the_same_files() {
    let scenario = common::paper_with("horizon_s = 4.0\ncompare_sampled_hz = 100.0");
    let a = common::scratch_dir("stream-a");
    let b = common::scratch_dir("stream-b");
    let memory = helictl::experiment::run_comparison(&scenario).unwrap();
    helictl::experiment::write_outputs(&a, &memory).unwrap();
    let streamed = helictl::experiment::run_to(&scenario, &b, false).unwrap();
    assert!(streamed.streamed && streamed.run("blf").unwrap().result.samples.is_empty());
    assert_eq!(memory.run("blf").unwrap().result.samples.len(), 401);
    assert_same_files_then_remove(
        &a,
        &b,
        &[
            "blf/timeseries.csv",
            "backstepping/timeseries.csv",
            "blf-sampled/timeseries.csv",
            "metrics.json",
            helictl::output::transaction::MANIFEST,
        ],
    );
}

/// Asserts that `files` are byte-identical under `a` and `b`, then removes both directories.
fn assert_same_files_then_remove(a: &std::path::Path, b: &std::path::Path, files: &[&str]) {
    for f in files {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    let _ = std::fs::remove_dir_all(a);
    let _ = std::fs::remove_dir_all(b);
}

/// Settings built in Rust with a controller period of zero steps stop at t = 0 and say why
/// (the loop would divide by it); a scenario's period is validated before.
#[test]
fn a_controller_period_of_zero_steps_stops_instead_of_panicking() {
    let mut s = helictl::scenario::Scenario::paper();
    s.simulation.horizon_s = 0.1;
    s.simulation.integrator = helictl::sim::Integrator::Rk4 {
        step_s: 1e-3,
        controller_period_steps: Some(0),
        delay_samples: 0,
    };
    let c = helictl::experiment::proposed_controller(&s);
    let run = helictl::experiment::run_controller(&s, &c);
    match &run.status {
        helictl::sim::RunStatus::Stopped { t_s, cause } => {
            assert_eq!(*t_s, 0.0);
            assert!(
                cause.to_string().contains("controller_period_steps = 0"),
                "{cause}"
            );
        }
        other => panic!("{other:?}"),
    }
    // The lanes, called with such settings directly, stop the same way.
    let cl = helictl::experiment::closed_loop(&s, &c);
    let lane = helictl::sim::lanes::LaneRun {
        closed_loop: &cl,
        controller: helictl::control::RealLaw::Backstepping(&c),
        initial: &s.initial,
    };
    let mut sink = |_: &helictl::sim::LogSample| helictl::sim::Flow::Continue(());
    let [on_lanes] = helictl::sim::lanes::simulate_lanes(
        &[lane],
        &s.simulation,
        helictl::sim::lanes::Shared::default(),
        &mut [&mut sink],
    );
    assert_eq!(on_lanes.status, run.status);
}

/// Settings built in Rust whose loop would never end or mean nothing — a step of zero or
/// NaN, an infinite horizon, a log interval of zero, NaN tolerances, a delay longer than
/// the ring or without samples (once clamped or ignored) — stop every run at t = 0 naming
/// the field, on the scalar path and on the lanes, instead of hanging or flying another
/// delay; the lanes' trigonometry table refuses them too.
#[test]
fn settings_that_cannot_fly_stop_at_once_naming_the_field() {
    use helictl::sim::{Integrator, RunStatus, SimulationSettings};
    let s = helictl::scenario::Scenario::paper();
    let rk4 = |step_s: f64| Integrator::Rk4 {
        step_s,
        controller_period_steps: Some(1),
        delay_samples: 0,
    };
    let dop = |rtol: f64| Integrator::Dop853 {
        rtol,
        atol: 1e-9,
        max_steps: 1000,
    };
    let delayed = |controller_period_steps, delay_samples| Integrator::Rk4 {
        step_s: 1e-3,
        controller_period_steps,
        delay_samples,
    };
    let settings = |horizon_s: f64, output_interval_s: f64, integrator| SimulationSettings {
        horizon_s,
        output_interval_s,
        integrator,
    };
    let cases = [
        (settings(1.0, 0.01, rk4(0.0)), "step_s = 0"),
        (settings(1.0, 0.01, rk4(f64::NAN)), "step_s = NaN"),
        (settings(1.0, 0.01, rk4(-1e-3)), "step_s = -0.001"),
        (settings(f64::INFINITY, 0.01, rk4(1e-3)), "horizon_s = inf"),
        (settings(-1.0, 0.01, dop(1e-9)), "horizon_s = -1"),
        (settings(1.0, 0.0, dop(1e-9)), "output_interval_s = 0"),
        (
            settings(1.0, f64::NAN, rk4(1e-3)),
            "output_interval_s = NaN",
        ),
        (settings(1.0, 0.01, dop(f64::NAN)), "rtol = NaN"),
        (
            settings(1.0, 0.01, delayed(Some(1), 17)),
            "delay_samples = 17 exceeds",
        ),
        (
            settings(1.0, 0.01, delayed(None, 2)),
            "needs sampled-data control",
        ),
    ];
    let c = helictl::experiment::proposed_controller(&s);
    for (simulation, field) in cases {
        let s = helictl::scenario::Scenario {
            simulation,
            ..s.clone()
        };
        let cl = helictl::experiment::closed_loop(&s, &c);
        let mut sink = |_: &helictl::sim::LogSample| helictl::sim::Flow::Continue(());
        let run = helictl::sim::simulate_with(&cl, &s.initial, &s.simulation, &mut sink);
        match &run.status {
            RunStatus::Stopped { t_s, cause } => {
                assert_eq!(*t_s, 0.0, "{field}");
                assert!(cause.to_string().contains(field), "{field}: {cause}");
            }
            other => panic!("{field}: {other:?}"),
        }
        assert_eq!(run.rhs_evaluations, 0, "{field}");
        let lane = helictl::sim::lanes::LaneRun {
            closed_loop: &cl,
            controller: helictl::control::RealLaw::Backstepping(&c),
            initial: &s.initial,
        };
        let [on_lanes] = helictl::sim::lanes::simulate_lanes(
            &[lane],
            &s.simulation,
            helictl::sim::lanes::Shared::default(),
            &mut [&mut sink],
        );
        assert_eq!(on_lanes.status, run.status, "{field}");
        let table = helictl::sim::lanes::TimeTable::new(&s.simulation, &s.reference, &[1.0, 2.0]);
        assert!(table.is_none(), "{field}");
    }
}
