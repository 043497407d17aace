//! Monte Carlo: determinism across threads and shards, the draw, the outputs.

mod common;

use helictl::montecarlo::{self, Distribution, MonteCarloSpec, Shard};
use helictl::scenario::Scenario;

fn small() -> (Scenario, MonteCarloSpec, String) {
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
        .unwrap()
        .replace(
            "controller_rate_hz = 1000.0",
            "controller_rate_hz = 1000.0\nhorizon_s = 3.0",
        )
        + "\n[metrics]\nsettling_time_s = 2.0\n";
    (
        Scenario::from_toml(&text).unwrap(),
        MonteCarloSpec::from_toml(&text).unwrap(),
        text,
    )
}

#[test]
fn results_are_identical_with_one_and_two_threads() {
    let (base, spec, _) = small();
    let one = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 1,
            ..montecarlo::StudyConfig::new(&base, &spec, 6, 11)
        },
        &|| {},
    )
    .unwrap();
    let two = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 2,
            ..montecarlo::StudyConfig::new(&base, &spec, 6, 11)
        },
        &|| {},
    )
    .unwrap();
    assert_eq!(one.len(), 12, "two controllers per run");
    assert_eq!(
        montecarlo::to_csv(&one).unwrap(),
        montecarlo::to_csv(&two).unwrap()
    );
}

/// One controller alone: its rows are those it has in the comparison, bit for bit, and the
/// summary makes no comparison.
#[test]
fn one_controller_alone_gives_its_rows_of_the_comparison() {
    use montecarlo::Controllers;
    let (base, spec, _) = small();
    let both = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 2,
            ..montecarlo::StudyConfig::new(&base, &spec, 4, 5)
        },
        &|| {},
    )
    .unwrap();
    for (choice, name) in [
        (Controllers::Named(vec!["blf".into()]), "blf"),
        (
            Controllers::Named(vec!["backstepping".into()]),
            "backstepping",
        ),
    ] {
        let alone = montecarlo::run(
            &montecarlo::StudyConfig {
                threads: 2,
                controllers: choice.clone(),
                ..montecarlo::StudyConfig::new(&base, &spec, 4, 5)
            },
            &|| {},
        )
        .unwrap();
        let of_both: Vec<_> = both
            .iter()
            .filter(|r| r.controller == name)
            .cloned()
            .collect();
        assert_eq!(alone.len(), 4);
        assert_eq!(
            montecarlo::to_csv(&alone).unwrap(),
            montecarlo::to_csv(&of_both).unwrap(),
            "{name}"
        );
        let summary = montecarlo::summarize(&alone);
        assert_eq!(summary.runs, 4);
        assert!(summary.exclusive_successes.is_empty());
        assert!(summary.controllers.contains_key(name));
    }
    let pairs = montecarlo::summarize(&both).exclusive_successes;
    assert_eq!(pairs.len(), 1);
    assert_eq!(
        (pairs[0].of.as_str(), pairs[0].against.as_str()),
        ("blf", "backstepping")
    );
}

/// The study of `small()` flown by the library into `out`.
fn fly(
    base: &Scenario,
    spec: &MonteCarloSpec,
    runs: u64,
    shard: Shard,
    keep: usize,
    out: &std::path::Path,
) {
    let cfg = montecarlo::StudyConfig {
        base,
        spec,
        runs,
        seed: 3,
        shard,
        threads: 2,
        controllers: montecarlo::Controllers::All,
        keep,
    };
    let stop = std::sync::atomic::AtomicBool::new(false);
    montecarlo::fly_to(out, &cfg, &|_| {}, &stop).unwrap();
}

#[test]
fn two_shards_merged_equal_one_job_byte_for_byte() {
    let (base, spec, _) = small();
    let dir = common::scratch_dir("shards");
    fly(&base, &spec, 5, Shard::WHOLE, 2, &dir.join("whole"));
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let d = dir.join(format!("shard{k}"));
        fly(&base, &spec, 5, Shard { index: k, count: 2 }, 2, &d);
        dirs.push(d);
    }
    let merged = dir.join("merged");
    montecarlo::merge_to(&dirs, &merged, false).unwrap();
    common::assert_same_tree(&dir.join("whole"), &merged);
    // The rows are those the library's Vec API gives.
    let rows = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 2,
            ..montecarlo::StudyConfig::new(&base, &spec, 5, 3)
        },
        &|| {},
    )
    .unwrap();
    assert_eq!(
        std::fs::read(merged.join("runs.csv")).unwrap(),
        montecarlo::to_csv(&rows).unwrap()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_draw_follows_the_spec() {
    let (base, spec, _) = small();
    assert!(matches!(
        spec.vary[0].distribution,
        Distribution::Normal { .. }
    ));
    let mass: Vec<f64> = (0..2000)
        .map(|i| spec.sample(&base, 9, i).unwrap().0.plant.mass_kg)
        .collect();
    assert!(mass.iter().all(|m| (7.2..8.8).contains(m)), "±10 % of 8 kg");
    let mean = mass.iter().sum::<f64>() / mass.len() as f64;
    assert!((mean - 8.0).abs() < 0.05, "{mean}");
    let (s, drawn) = spec.sample(&base, 9, 0).unwrap();
    assert_eq!(
        s.controller.model.mass_kg, 8.0,
        "the controllers keep the nominal model"
    );
    assert_eq!(drawn.len(), spec.vary.len());
    // The same (seed, run) always draws the same scenario; another run differs.
    assert_eq!(
        spec.sample(&base, 9, 4).unwrap().1,
        spec.sample(&base, 9, 4).unwrap().1
    );
    assert_ne!(
        spec.sample(&base, 9, 4).unwrap().1,
        spec.sample(&base, 9, 5).unwrap().1
    );
}

#[test]
fn bad_specs_name_the_entry() {
    for (bad, path) in [
        (
            "key = \"plant.mass_kg\"\ndistribution = \"gamma\"\n",
            "montecarlo.vary[0].distribution",
        ),
        (
            "key = \"plant.mass_kg\"\ndistribution = \"uniform\"\nlow = 2.0\nhigh = 1.0\n",
            "montecarlo.vary[0].low",
        ),
        (
            "key = \"plant.mass_kg\"\ndistribution = \"normal\"\nmean = 1.0\nsd = -1.0\n",
            "montecarlo.vary[0].sd",
        ),
        (
            "key = \"plant.mass_kg\"\ndistribution = \"choice\"\nvalues = []\n",
            "montecarlo.vary[0].values",
        ),
        // A run's work is bounded only by a bounded range of the keys that set it.
        (
            "key = \"simulation.horizon_s\"\ndistribution = \"normal\"\nmean = 1.0\nsd = 0.1\n",
            "montecarlo.vary[0].distribution",
        ),
    ] {
        let text = format!("[[montecarlo.vary]]\n{bad}");
        let err = MonteCarloSpec::from_toml(&text).unwrap_err();
        assert_eq!(err.path, path, "{err}");
    }
}

#[test]
fn the_cli_writes_runs_summary_figures_and_the_worst_runs() {
    let (_, _, text) = small();
    let dir = common::scratch_dir("mc-cli");
    let scenario = dir.join("mc.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_helictl"))
        .args([
            "montecarlo",
            scenario.to_str().unwrap(),
            "--runs",
            "4",
            "--seed",
            "5",
            "--keep",
            "1",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("flew 8 controller runs in") && stdout.contains("per minute"),
        "the throughput line: {stdout}"
    );
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8);
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .contains("sampled:plant.mass_kg"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["runs"], 4);
    assert!(summary["controllers"]["blf"]["success_rate"].is_number());
    for f in [
        "figures/mc_max_usage.png",
        "figures/mc_error_after_settling.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let worst: Vec<_> = std::fs::read_dir(out.join("worst")).unwrap().collect();
    assert_eq!(worst.len(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A batch of runs whose controllers differ in what the kernel holds once per batch (the
/// baseline's barrier kind, varied) is split: each run's row is its row alone.
#[test]
fn mixed_batches_give_each_run_its_own_row() {
    use helictl::experiment::{baseline_controller, run_metrics};
    let text = "[simulation]\nintegrator = \"rk4\"\ncontroller_rate_hz = 1000.0\nhorizon_s = 1.0\n\n[[montecarlo.vary]]\nkey = \"controller.baseline\"\ndistribution = \"choice\"\nvalues = [\"quadratic\", \"unit\"]\n";
    let base = Scenario::from_toml(text).unwrap();
    let spec = MonteCarloSpec::from_toml(text).unwrap();
    let rows = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 1,
            controllers: montecarlo::Controllers::Named(vec!["backstepping".into()]),
            ..montecarlo::StudyConfig::new(&base, &spec, 8, 4)
        },
        &|| {},
    )
    .unwrap();
    let kinds: std::collections::BTreeSet<String> =
        rows.iter().map(|r| r.sampled[0].1.clone()).collect();
    assert_eq!(kinds.len(), 2, "both kinds drawn: {kinds:?}");
    for r in &rows {
        let (s, _) = spec.sample(&base, 4, r.run).unwrap();
        let alone = montecarlo::flatten(&run_metrics(&s, &baseline_controller(&s)));
        assert_eq!(r.metrics, alone, "run {} ({})", r.run, r.sampled[0].1);
    }
}

/// Shards partition the runs in order, for any sizes (no overflow of runs × K).
#[test]
fn shards_partition_the_runs_without_overflow() {
    for (runs, count) in [(100u64, 7u64), (5, 8), (u64::MAX, 3), (u64::MAX, u64::MAX)] {
        let mut next = 0u64;
        for index in [1, 2, count.min(3), count]
            .into_iter()
            .filter(|k| *k <= count)
        {
            let r = Shard { index, count }.range(runs);
            assert!(
                r.start <= r.end && r.end <= runs,
                "{runs} {index}/{count}: {r:?}"
            );
            if index == 1 {
                assert_eq!(r.start, 0);
            }
            if index == count {
                assert_eq!(r.end, runs);
            }
            next = next.max(r.end);
        }
        if count <= 8 {
            let total: u64 = (1..=count)
                .map(|k| {
                    let r = Shard { index: k, count }.range(runs);
                    r.end - r.start
                })
                .sum();
            assert_eq!(total, runs);
        }
        let _ = next;
    }
}

/// A study that draws configuration branches (the baseline's barrier kind, the force model)
/// flies its runs in batches of one class (`experiment::batches_of`), four batches' worth at
/// a time on one thread; its rows are those of consecutive batches of four (two threads: one
/// batch at a time) and of every run flown alone (a shard of one run each), byte for byte.
#[test]
fn runs_drawn_into_mixed_configurations_get_the_rows_they_have_alone() {
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
        .unwrap()
        .replace(
            "controller_rate_hz = 1000.0",
            "controller_rate_hz = 1000.0\nhorizon_s = 1.0",
        )
        + r#"
[[montecarlo.vary]]
key = "controller.baseline"
distribution = "choice"
values = ["quadratic", "unit"]

[[montecarlo.vary]]
key = "plant.force_model"
distribution = "choice"
values = ["simplified", "flapping"]
"#;
    let (base, spec) = (
        Scenario::from_toml(&text).unwrap(),
        MonteCarloSpec::from_toml(&text).unwrap(),
    );
    let runs = 70;
    let study = |threads: usize, shard: Shard| {
        let cfg = montecarlo::StudyConfig {
            threads,
            shard,
            ..montecarlo::StudyConfig::new(&base, &spec, runs, 8)
        };
        montecarlo::run(&cfg, &|| {}).unwrap()
    };
    let grouped = montecarlo::to_csv(&study(1, Shard::WHOLE)).unwrap();
    assert_eq!(
        grouped,
        montecarlo::to_csv(&study(2, Shard::WHOLE)).unwrap()
    );
    let alone: Vec<_> = (1..=runs)
        .flat_map(|index| study(1, Shard { index, count: runs }))
        .collect();
    assert_eq!(grouped, montecarlo::to_csv(&alone).unwrap());
}

/// A study is refused before any work when a draw it can make asks for more than a run may
/// take: a variation's own range, or several together (a long horizon and a fine step);
/// `--allow-large` lets it through.
#[test]
fn every_draw_of_a_study_is_within_the_run_limits() {
    let rk4 = "[simulation]\nintegrator = \"rk4\"\nstep_s = 0.001\nhorizon_s = 1.0\noutput_rate_hz = 1.0\n";
    let vary = |key: &str, range: &str| {
        format!("[[montecarlo.vary]]\nkey = \"{key}\"\ndistribution = \"uniform\"\n{range}\n")
    };
    let horizon = vary("simulation.horizon_s", "low = 0.5\nhigh = 5e4");
    let step = "[[montecarlo.vary]]\nkey = \"simulation.step_s\"\ndistribution = \"choice\"\nvalues = [0.001, 0.0001]\n";
    let cases = [
        (
            vary("simulation.horizon_s", "low = 0.5\nhigh = 1e9"),
            Some("montecarlo.vary[0]"),
        ),
        (horizon.clone(), None),
        (step.to_string(), None),
        (
            format!("{horizon}{step}"),
            Some("every variation at its value of most work"),
        ),
    ];
    let dir = common::scratch_dir("mc-work-bounds");
    for (table, blamed) in cases {
        let file = dir.join("study.toml");
        std::fs::write(&file, format!("{rk4}{table}")).unwrap();
        let text = std::fs::read_to_string(&file).unwrap();
        let base = Scenario::from_toml(&text).unwrap();
        let spec = MonteCarloSpec::from_toml(&text).unwrap();
        let bounds = spec.work_bounds(&base);
        let named = bounds.iter().map(|(n, s)| (n.as_str(), s.as_ref()));
        let checked = helictl::scenario::limits::check_montecarlo(named, 10, 10, 2, 0, 1, false);
        match blamed {
            None => assert!(checked.is_ok(), "{table}: {checked:?}"),
            Some(name) => {
                let e = format!("{:#}", checked.unwrap_err());
                assert!(e.contains(name) && e.contains("allowed"), "{table}: {e}");
                // The command line refuses it the same way, before any work; --allow-large
                // lifts the limits.
                let o = std::process::Command::new(env!("CARGO_BIN_EXE_helictl"))
                    .args([
                        "montecarlo",
                        file.to_str().unwrap(),
                        "--runs",
                        "10",
                        "--out",
                    ])
                    .arg(dir.join("out"))
                    .output()
                    .unwrap();
                assert_eq!(o.status.code(), Some(1));
                assert!(String::from_utf8_lossy(&o.stderr).contains(name));
                assert!(!dir.join("out").exists());
                let bounds = spec.work_bounds(&base);
                let named = bounds.iter().map(|(n, s)| (n.as_str(), s.as_ref()));
                let large =
                    helictl::scenario::limits::check_montecarlo(named, 10, 10, 2, 0, 1, true);
                assert!(large.is_ok());
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
