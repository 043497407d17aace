//! The imperfect loop and the bundled scenarios: saturation, mismatch, delay, noise, wind.

mod common;

use helictl::experiment::{baseline_controller, proposed_controller, run_controller};
use helictl::scenario::{check_feasibility, Scenario};
use helictl::sim::RunStatus;

fn bundled(name: &str) -> Scenario {
    let text = std::fs::read_to_string(format!("scenarios/{name}.toml")).unwrap();
    Scenario::from_toml(&text).unwrap()
}

#[test]
fn every_bundled_scenario_is_valid_and_feasible() {
    let mut n = 0;
    for entry in std::fs::read_dir("scenarios").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).unwrap();
            let s =
                Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            check_feasibility(&s).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            n += 1;
        }
    }
    assert!(n >= 6, "{n} scenarios");
}

#[test]
fn saturation_is_respected_in_the_logged_inputs() {
    let s = bundled("saturated-flapping");
    for run in [
        run_controller(&s, &proposed_controller(&s)),
        run_controller(&s, &baseline_controller(&s)),
    ] {
        let (mut peak_a, mut peak_b, mut peak_tail) = (0.0f64, 0.0f64, 0.0f64);
        for x in &run.samples {
            let r = &x.evaluated.rotor;
            peak_a = peak_a.max(r.flap_a_rad.abs());
            peak_b = peak_b.max(r.flap_b_rad.abs());
            peak_tail = peak_tail.max(r.tail_thrust_n.abs());
        }
        assert!(peak_a <= 0.02 + 1e-15 && peak_b <= 0.02 + 1e-15 && peak_tail <= 8.0 + 1e-12);
        assert!(
            (peak_b - 0.02).abs() < 1e-12,
            "the limit is reached: {peak_b}"
        );
    }
}

#[test]
fn telling_the_controller_about_saturation_changes_its_observers() {
    // RK4 at 1 kHz: the untold run tumbles, and Dop853 would crawl into the singularity.
    let text = std::fs::read_to_string("scenarios/saturated-flapping.toml").unwrap()
        + "[simulation]\nintegrator = \"rk4\"\nhorizon_s = 2.0\n";
    let told = Scenario::from_toml(&text).unwrap();
    let untold = Scenario::from_toml(&text.replace("told = true", "told = false")).unwrap();
    let a = run_controller(&told, &proposed_controller(&told));
    let b = run_controller(&untold, &proposed_controller(&untold));
    let d2_hat = |r: &helictl::sim::RunResult| {
        r.samples[40]
            .evaluated
            .evaluation
            .telemetry
            .moment_estimate_n_m
    };
    assert!((d2_hat(&a) - d2_hat(&b)).norm() > 1e-3);
}

#[test]
fn a_mismatched_model_differs_from_the_nominal_run() {
    let mismatch = bundled("digital-100hz-mass-error");
    let nominal = common::paper_with("integrator = \"rk4\"\ncontroller_rate_hz = 100.0");
    assert_eq!(mismatch.controller.model.mass_kg, 7.2);
    assert_eq!(mismatch.plant.mass_kg, 8.0);
    let a = run_controller(&mismatch, &proposed_controller(&mismatch));
    let b = run_controller(&nominal, &proposed_controller(&nominal));
    assert_eq!(a.status, RunStatus::Completed);
    let at = |r: &helictl::sim::RunResult| r.samples[500].state.fixed_rows::<3>(0).into_owned();
    assert!(
        (at(&a) - at(&b)).amax() > 1e-3,
        "{:?} vs {:?}",
        at(&a),
        at(&b)
    );
}

#[test]
fn one_sample_of_delay_breaks_the_blf_at_these_gains() {
    let text = std::fs::read_to_string("scenarios/digital-delay-noise.toml").unwrap();
    let i = text.find("[sensors]").unwrap();
    let j = text.find("[simulation]").unwrap();
    let delay_only = format!("{}{}", &text[..i], &text[j..]);
    let s = Scenario::from_toml(&delay_only).unwrap();
    let blf = run_controller(&s, &proposed_controller(&s));
    let RunStatus::Stopped { t_s, cause } = &blf.status else {
        panic!("expected a stop: {}", blf.status);
    };
    assert_eq!(cause.kind(), "barrier");
    assert!(*t_s < 1.0);
    let base = run_controller(&s, &baseline_controller(&s));
    assert_eq!(base.status, RunStatus::Completed, "the baseline flies on");
}

#[test]
fn sensor_noise_is_seeded() {
    let text = std::fs::read_to_string("scenarios/digital-delay-noise.toml")
        .unwrap()
        .replace("delay_samples = 1", "delay_samples = 0")
        .replace("[simulation]", "[simulation]\nhorizon_s = 0.5");
    let noisy = |seed: u64| {
        let s = Scenario::from_toml(&text.replace("seed = 3", &format!("seed = {seed}"))).unwrap();
        run_controller(&s, &baseline_controller(&s))
    };
    let (a, b, c) = (noisy(3), noisy(3), noisy(4));
    let last = |r: &helictl::sim::RunResult| r.samples.last().unwrap().state;
    assert_eq!(last(&a).as_slice(), last(&b).as_slice());
    assert_ne!(last(&a).as_slice(), last(&c).as_slice());
}

#[test]
fn gusty_hover_logs_the_true_wind_force_and_the_observer_finds_it() {
    let s = bundled("gusty-hover");
    let run = run_controller(&s, &proposed_controller(&s));
    assert_eq!(run.status, RunStatus::Completed);
    let mut worst_gap = 0.0f64;
    let mut peak = 0.0f64;
    for x in run.samples.iter().filter(|x| x.t_s >= 8.0) {
        let (m, _) = helictl::sim::closed_loop::unpack(&x.state);
        let (d1, _) = s.disturbance.evaluate(x.t_s, &m.plant);
        assert_eq!(
            d1, x.evaluated.d1_m_s2,
            "the logged d1 is the environment's"
        );
        peak = peak.max(d1.amax());
        let est = x.evaluated.evaluation.telemetry.force_estimate_m_s2;
        worst_gap = worst_gap.max((d1 - est).amax());
    }
    assert!(peak > 0.05, "the wind pushes: {peak}");
    assert!(
        worst_gap < 0.1 * peak,
        "observer error {worst_gap} vs force {peak}"
    );
}

#[test]
fn rate_limits_bound_the_change_of_the_logged_inputs_per_sample() {
    let text = common::replace_table(
        helictl::scenario::PAPER_SCENARIO_TOML,
        "simulation",
        "integrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 100.0\nhorizon_s = 10.0",
    ) + "[actuators]\ntold = true\nflap_rate_rad_s = 0.5\ntail_thrust_rate_n_s = 50.0\n";
    let s = Scenario::from_toml(&text).unwrap();
    // The BLF controller flies through these limits (the baseline loses thrust at 1.3 s).
    let run = run_controller(&s, &proposed_controller(&s));
    assert_eq!(run.status, RunStatus::Completed);
    let mut limited = false;
    for w in run.samples.windows(2) {
        let (a, b) = (&w[0].evaluated.rotor, &w[1].evaluated.rotor);
        let da = (b.flap_a_rad - a.flap_a_rad).abs();
        let db = (b.flap_b_rad - a.flap_b_rad).abs();
        let dt = (b.tail_thrust_n - a.tail_thrust_n).abs();
        assert!(
            da <= 0.5 * 0.01 + 1e-9 && db <= 0.5 * 0.01 + 1e-9,
            "{da} {db} at {}",
            w[1].t_s
        );
        assert!(dt <= 50.0 * 0.01 + 1e-9, "{dt} at {}", w[1].t_s);
        limited |=
            (db - 0.005).abs() < 1e-9 || (da - 0.005).abs() < 1e-9 || (dt - 0.5).abs() < 1e-9;
    }
    assert!(limited, "the rate limit is reached");
    // Continuous-time control cannot rate-limit per sample.
    let continuous =
        helictl::scenario::PAPER_SCENARIO_TOML.to_string() + "[actuators]\nflap_rate_rad_s = 0.2\n";
    let err = Scenario::from_toml(&continuous).unwrap_err();
    assert_eq!(err.path, "actuators", "{err}");
}

/// A barrier reached between two logged samples: the run reports its usage at the stop
/// (≥ 1, not the last logged one), and the verdict fails naming the stop.
#[test]
fn the_barrier_verdict_of_a_stopped_run_names_the_stop() {
    use helictl::output::verdicts::Judgement;
    let s = bundled("digital-delay-noise");
    let c = helictl::experiment::run_comparison(&s).unwrap();
    let m = &c.run("blf").unwrap().metrics;
    assert_eq!(m.stop_kind.as_deref(), Some("barrier"));
    let reason = m.stop_reason.as_deref().unwrap_or_default();
    let stopped = m
        .barriers
        .iter()
        .find(|b| reason.contains(&format!("|{}|", b.error)))
        .unwrap_or_else(|| panic!("no barrier named in {reason}"));
    assert!(
        stopped.max_usage >= 1.0,
        "usage at the stop: {}",
        stopped.max_usage
    );
    assert!(m.max_usage >= 1.0);
    assert_eq!(stopped.first_crossing_s, m.stop_time_s);
    let v = &c.verdicts[1];
    assert_eq!(v.claim, "every constrained error stays inside its barrier");
    assert_eq!(v.verdict, Judgement::Fails);
    assert!(
        v.evidence.starts_with("the blf run stopped at t = ")
            && v.evidence.contains(&stopped.error),
        "{}",
        v.evidence
    );
}

/// Peaks of a run that stopped within milliseconds say nothing against the baseline's 1.2 s of
/// flight: the comparisons are not judged, and say why.
#[test]
fn comparison_verdicts_need_the_same_span() {
    use helictl::output::verdicts::Judgement;
    let s = bundled("digital-delay-noise");
    let c = helictl::experiment::run_comparison(&s).unwrap();
    let stop_s = c
        .run("blf")
        .unwrap()
        .metrics
        .stop_time_s
        .expect("the BLF run stops");
    assert!(stop_s < 0.01, "stops within the first samples: {stop_s}");
    let stopped_at = format!("the blf run stopped at t = {stop_s:.4} s");
    for v in &c.verdicts[2..] {
        assert_eq!(
            v.verdict,
            Judgement::NotJudged,
            "{}: {}",
            v.claim,
            v.evidence
        );
        assert!(v.evidence.contains(&stopped_at), "{}", v.evidence);
    }
    // The accuracy claim needs samples after the settling time: not judged either.
    assert_eq!(c.verdicts[0].verdict, Judgement::NotJudged);
}
