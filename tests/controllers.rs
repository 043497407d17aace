//! `[[controllers]]`: a scenario's list of controllers, flown side by side by `run`,
//! `plot` and `montecarlo`, validated with errors that name the entry and its line.

mod common;

use helictl::experiment::{run_comparison, run_to, summary_table};
use helictl::montecarlo::{self, Controllers, MonteCarloSpec, Shard};
use helictl::scenario::{Scenario, PAPER_SCENARIO_TOML};

/// The paper scenario with `extra` appended and a short horizon.
fn paper_plus(extra: &str, horizon_s: f64) -> String {
    let text = PAPER_SCENARIO_TOML.replace("horizon_s = 60.0", &format!("horizon_s = {horizon_s}"));
    format!("{text}\n{extra}")
}

fn entries(list: &[(&str, &str)]) -> String {
    list.iter()
        .map(|(name, kind)| format!("[[controllers]]\nname = \"{name}\"\nkind = \"{kind}\"\n\n"))
        .collect()
}

fn metrics_json(c: &helictl::experiment::Comparison) -> Vec<String> {
    c.runs
        .iter()
        .map(|r| serde_json::to_string(&r.metrics).unwrap())
        .collect()
}

/// Without `[[controllers]]` a scenario flies the paper pair: listing it changes nothing.
#[test]
fn the_default_is_the_listed_paper_pair() {
    let implicit = Scenario::from_toml(&paper_plus("", 2.0)).unwrap();
    let listed = Scenario::from_toml(&paper_plus(
        &entries(&[("blf", "blf"), ("backstepping", "backstepping")]),
        2.0,
    ))
    .unwrap();
    assert_eq!(implicit.controllers, listed.controllers);
    let (a, b) = (
        run_comparison(&implicit).unwrap(),
        run_comparison(&listed).unwrap(),
    );
    assert_eq!(metrics_json(&a), metrics_json(&b));
    assert_eq!(a.verdicts.len(), 4);
    // The resolved scenario names them.
    let resolved = implicit.resolved_toml().unwrap();
    assert!(resolved.contains("[[controllers]]"), "{resolved}");
    assert_eq!(
        Scenario::from_toml(&resolved).unwrap().controllers,
        implicit.controllers
    );
}

/// A controller's own gains fly exactly as the same gains in `[controller]`, and the
/// other controllers keep the shared ones.
#[test]
fn gain_overrides_fly_as_the_shared_gains_they_replace() {
    let k = "[0.0056, 0.5, 0.22, 0.059, 3.5, 3.3]";
    let own = Scenario::from_toml(&paper_plus(
        &format!(
            "{}[[controllers]]\nname = \"stiff\"\nkind = \"blf\"\n[controllers.gains]\nk = {k}\n",
            entries(&[("blf", "blf")])
        ),
        2.0,
    ))
    .unwrap();
    let shared = Scenario::from_toml(&paper_plus("", 2.0).replace(
        "k = [0.0056, 0.42, 0.22, 0.059, 3.5, 3.3]",
        &format!("k = {k}"),
    ))
    .unwrap();
    let (a, b) = (
        run_comparison(&own).unwrap(),
        run_comparison(&shared).unwrap(),
    );
    let stiff = a.run("stiff").unwrap();
    let mut expected = b.run("blf").unwrap().metrics.clone();
    expected.controller = "stiff".into();
    assert_eq!(
        serde_json::to_string(&stiff.metrics).unwrap(),
        serde_json::to_string(&expected).unwrap()
    );
    // The first controller kept the paper's gains: it flew differently.
    assert_ne!(
        a.run("blf").unwrap().metrics.rmse_e1_m,
        stiff.metrics.rmse_e1_m
    );
}

/// `(file text, path, line, words)` of scenarios the validation refuses.
#[test]
fn bad_entries_are_refused_naming_the_entry_and_line() {
    let base = paper_plus("", 2.0);
    let lines_before = base.lines().count();
    let cases: Vec<(String, &str, Option<usize>, &str)> = vec![
        (
            entries(&[("blf", "blf"), ("BLF", "backstepping")]),
            "controllers[1].name",
            Some(lines_before + 7),
            "already the name of controllers[0]",
        ),
        (
            entries(&[("a/b", "blf")]),
            "controllers[0].name",
            Some(lines_before + 3),
            "cannot name a controller",
        ),
        (
            entries(&[("blf-sampled", "blf")]),
            "controllers[0].name",
            Some(lines_before + 3),
            "outputs' own",
        ),
        (
            "[[controllers]]\nname = \"x\"\nkind = \"blf\"\nbarrier = \"unit\"\n".into(),
            "controllers[0].barrier",
            Some(lines_before + 5),
            "applies to kind = \"backstepping\"",
        ),
        (
            "[[controllers]]\nname = \"x\"\nkind = \"backstepping\"\neq28 = \"as-printed\"\n".into(),
            "controllers[0].eq28",
            Some(lines_before + 5),
            "applies to kind = \"blf\"",
        ),
        (
            "[[controllers]]\nname = \"x\"\nkind = \"backstepping\"\nbarrier = \"logarithmic\"\n"
                .into(),
            "controllers[0].barrier",
            Some(lines_before + 5),
            "kind = \"blf\"",
        ),
        (
            format!(
                "{}[[controllers]]\nname = \"y\"\nkind = \"blf\"\n[controllers.gains]\nk = [1.0, 2.0]\n",
                entries(&[("x", "blf")])
            ),
            "controllers[1].gains.k",
            Some(lines_before + 10),
            "exactly 6 values",
        ),
        (
            entries(&(0..9).map(|_| ("c", "blf")).collect::<Vec<_>>()),
            "controllers",
            None,
            "1 to 8",
        ),
    ];
    for (extra, path, line, words) in cases {
        let text = format!("{base}\n{extra}");
        let e = Scenario::from_toml(&text).expect_err(path);
        assert_eq!(e.path, path, "{e}");
        if line.is_some() {
            assert_eq!(e.line, line, "{e}");
        }
        assert!(e.message.contains(words), "{e}");
    }
    // Unknown kinds and keys are refused by the parser, naming the entry.
    let e = Scenario::from_toml(&format!("{base}\n{}", entries(&[("x", "lqr")]))).unwrap_err();
    assert!(e.path.starts_with("controllers[0]"), "{e}");
    assert!(
        e.message.contains("blf") && e.message.contains("backstepping"),
        "{e}"
    );
    let e = Scenario::from_toml(&format!(
        "{base}\n[[controllers]]\nname = \"x\"\nkind = \"blf\"\ngain = 1.0\n"
    ))
    .unwrap_err();
    assert!(e.to_string().contains("gain"), "{e}");
}

/// 1, 3 and 8 controllers: each its directory, metrics, column, verdicts against the first
/// BLF, figures and report; `plot` redraws the directory.
#[test]
fn one_to_eight_controllers_write_and_redraw() {
    let dir = common::scratch_dir("controllers-n");
    let kinds = ["backstepping", "blf", "backstepping", "blf"];
    for n in [1usize, 3, 8] {
        let list: Vec<(String, &str)> = (0..n)
            .map(|i| (format!("c{i}"), kinds[i % kinds.len()]))
            .collect();
        let refs: Vec<(&str, &str)> = list.iter().map(|(a, b)| (a.as_str(), *b)).collect();
        let scenario = Scenario::from_toml(&paper_plus(&entries(&refs), 1.0)).unwrap();
        let out = dir.join(format!("n{n}"));
        let c = run_to(&scenario, &out, true).unwrap();
        assert_eq!(c.runs.len(), n);
        let metrics: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
        assert_eq!(metrics["controllers"].as_array().unwrap().len(), n);
        let table = summary_table(&c);
        let header = table.lines().find(|l| l.starts_with("metric")).unwrap();
        let report = std::fs::read_to_string(out.join("report.html")).unwrap();
        for (name, _) in &list {
            assert!(out.join(name).join("timeseries.csv").is_file(), "{name}");
            assert!(header.contains(name.as_str()), "{header}");
            assert!(report.contains(&format!("<th>{name}</th>")), "{name}");
        }
        // The first BLF (c1) is judged against each other controller.
        match n {
            1 => {
                assert!(c.verdicts.is_empty());
                assert!(table.contains("flies no blf controller"));
                assert_eq!(metrics["reference_controller"], "c0");
            }
            _ => {
                assert_eq!(c.verdicts.len(), 2 + 2 * (n - 1));
                assert_eq!(metrics["reference_controller"], "c1");
                assert_eq!(c.position_differences.len(), n - 1);
                assert!(c.position_differences.iter().all(|d| d.of == "c1"));
                let against: Vec<_> = c
                    .verdicts
                    .iter()
                    .filter_map(|v| v.against.clone())
                    .collect();
                assert_eq!(against.len(), 2 * (n - 1));
                assert!(!against.contains(&"c1".to_string()));
            }
        }
        let before = std::fs::read(out.join("figures/fig08_positions_compared.svg")).unwrap();
        let pngs = helictl::plot::plot_directory(&out).unwrap();
        assert!(pngs.len() >= 11);
        assert_eq!(
            std::fs::read(out.join("figures/fig08_positions_compared.svg")).unwrap(),
            before,
            "plot redraws the same figure"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The Monte Carlo of a scenario with five controllers (two not backstepping ones, flown
/// outside the SIMD lanes: a linear one and a discrete-time, actuator-level cascade).
fn five() -> (Scenario, MonteCarloSpec) {
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
        .unwrap()
        .replace(
            "controller_rate_hz = 1000.0",
            "controller_rate_hz = 1000.0\nhorizon_s = 2.0",
        )
        + "\n[metrics]\nsettling_time_s = 1.0\n\n"
        + &entries(&[("blf", "blf"), ("backstepping", "backstepping")])
        + "[[controllers]]\nname = \"stiff\"\nkind = \"blf\"\n[controllers.gains]\nk = [0.0056, 0.5, 0.22, 0.059, 3.5, 3.3]\n"
        + "\n[[controllers]]\nname = \"linear\"\nkind = \"linear\"\n"
        + "\n[[controllers]]\nname = \"pid\"\nkind = \"cascade-pid\"\n";
    (
        Scenario::from_toml(&text).unwrap(),
        MonteCarloSpec::from_toml(&text).unwrap(),
    )
}

/// Every controller flies the same draws, a run's rows in the scenario's order; a
/// selection's rows are those it has among all, bit for bit; runs batched in SIMD lanes
/// equal runs flown one by one.
#[test]
fn montecarlo_flies_every_controller_on_the_same_draws() {
    let (base, spec) = five();
    let all = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 2,
            ..montecarlo::StudyConfig::new(&base, &spec, 4, 7)
        },
        &|| {},
    )
    .unwrap();
    assert_eq!(all.len(), 20);
    for (i, r) in all.iter().enumerate() {
        assert_eq!(r.run, (i / 5) as u64);
        assert_eq!(
            r.controller,
            ["blf", "backstepping", "stiff", "linear", "pid"][i % 5]
        );
        assert_eq!(r.sampled, all[5 * (i / 5)].sampled);
    }
    let chosen = Controllers::Named(vec![
        "stiff".into(),
        "linear".into(),
        "blf".into(),
        "pid".into(),
    ]);
    let some = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 2,
            controllers: chosen.clone(),
            ..montecarlo::StudyConfig::new(&base, &spec, 4, 7)
        },
        &|| {},
    )
    .unwrap();
    let of_all: Vec<_> = all
        .iter()
        .filter(|r| r.controller != "backstepping")
        .cloned()
        .collect();
    assert_eq!(
        montecarlo::to_csv(&some).unwrap(),
        montecarlo::to_csv(&of_all).unwrap()
    );
    // One run per shard: no batch of lanes, each run flown alone.
    let mut alone = Vec::new();
    for k in 1..=4 {
        let shard = Shard { index: k, count: 4 };
        alone.extend(
            montecarlo::run(
                &montecarlo::StudyConfig {
                    shard,
                    threads: 1,
                    ..montecarlo::StudyConfig::new(&base, &spec, 4, 7)
                },
                &|| {},
            )
            .unwrap(),
        );
    }
    assert_eq!(
        montecarlo::to_csv(&alone).unwrap(),
        montecarlo::to_csv(&all).unwrap()
    );
    let summary = montecarlo::summarize(&all);
    let pairs: Vec<_> = summary
        .exclusive_successes
        .iter()
        .map(|p| (p.of.as_str(), p.against.as_str()))
        .collect();
    assert_eq!(
        pairs,
        [
            ("blf", "backstepping"),
            ("blf", "stiff"),
            ("blf", "linear"),
            ("blf", "pid")
        ]
    );
    let e = Controllers::Named(vec!["lqr".into()])
        .select(&base)
        .unwrap_err();
    assert!(
        e.to_string().contains("blf, backstepping, stiff, linear"),
        "{e}"
    );
}

/// The start is checked against the first BLF's own gains; a scenario without a BLF has no
/// barrier to start inside and is reported, not refused.
#[test]
fn the_start_is_judged_by_the_first_blf() {
    let steep = "[[controllers]]\nname = \"blf\"\nkind = \"blf\"\n[controllers.gains]\nk = [0.01, 0.42, 0.22, 0.059, 3.5, 3.3]\n";
    let e = run_comparison(&Scenario::from_toml(&paper_plus(steep, 1.0)).unwrap()).unwrap_err();
    assert_eq!(e.path, "controller.bounds.kb2_m_s[0]", "{e}");
    // Its e2x(0) = −α1(0): with k1 = 0.01, e1x(0) = −8 m and kb1 = 10 m,
    // α1 = 0.01 · 36 · 8 + (1/2)(8/36) = 2.991 m/s.
    assert!(e.message.contains("2.991"), "{e}");
    let tight = paper_plus(&entries(&[("backstepping", "backstepping")]), 1.0)
        .replace("kb2_m_s = [2.4, 2.4, 2.4]", "kb2_m_s = [1.0, 1.0, 1.0]");
    let c = run_comparison(&Scenario::from_toml(&tight).unwrap()).unwrap();
    let e2x = &c.feasibility.entries[3];
    assert_eq!((e2x.name.as_str(), e2x.bound), ("e2[x]", 1.0));
    assert!(e2x.usage() > 1.0);
    assert!(c.run("backstepping").unwrap().metrics.stop_time_s.is_none());
}
