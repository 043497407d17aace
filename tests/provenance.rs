//! Every output says what made it: the resolved scenario, the command line, helictl's
//! version and commit; a Monte Carlo its study; sampled values as written.

mod common;

use helictl::scenario::Scenario;

#[test]
fn a_run_records_its_resolved_scenario_and_what_made_it() {
    let dir = common::scratch_dir("provenance");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_helictl"))
        .args([
            "run",
            "--no-plots",
            "--set",
            "simulation.horizon_s=0.5",
            "--out",
        ])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("out");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    let p = &json["provenance"];
    assert_eq!(p["helictl_version"], env!("CARGO_PKG_VERSION"));
    let commit = p["git_commit"].as_str().unwrap();
    assert_eq!(commit, helictl::output::provenance::GIT_COMMIT);
    let hex = |s: &str, n: usize| s.len() == n && s.chars().all(|c| c.is_ascii_hexdigit());
    let (head, modified) = commit.split_at(commit.len().min(40));
    assert!(
        commit == "unknown"
            || (hex(head, 40)
                && (modified.is_empty()
                    || modified
                        .strip_prefix("-modified-")
                        .is_some_and(|h| hex(h, 16)))),
        "{commit}"
    );
    let argv: Vec<&str> = p["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert_eq!(
        &argv[1..5],
        ["run", "--no-plots", "--set", "simulation.horizon_s=0.5"]
    );
    // The resolved scenario has every key and reads back to the scenario flown.
    let resolved = std::fs::read_to_string(out.join("scenario.resolved.toml")).unwrap();
    let given = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    assert_eq!(
        Scenario::from_toml(&resolved).unwrap(),
        Scenario {
            source: resolved.clone(),
            ..Scenario::from_toml(&given).unwrap()
        }
    );
    for key in [
        "mass_kg",
        "inertia_kg_m2",
        "l1_per_s",
        "rtol",
        "settling_time_s",
        "radius_m",
    ] {
        assert!(
            resolved.contains(key),
            "{key} missing from the resolved scenario"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The commit an output names is HEAD's, marked `-modified-…` when the tree the build read
/// had changes: a clean checkout's build names HEAD alone, and a build with a change to
/// `src/` never does.
#[test]
fn the_commit_says_whether_the_build_was_modified() {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = helictl::output::provenance::GIT_COMMIT;
    let Some(head) = git(&["rev-parse", "HEAD"]) else {
        assert_eq!(commit, "unknown");
        return;
    };
    assert!(commit.starts_with(&head), "{commit} is not of HEAD {head}");
    let status = |paths: &[&str]| {
        let mut args = vec!["status", "--porcelain", "--"];
        args.extend(paths);
        git(&args).unwrap_or_default()
    };
    if status(&["."]).is_empty() {
        assert_eq!(commit, head, "a clean tree");
    }
    if !status(&["src"]).is_empty() {
        assert!(commit.contains("-modified-"), "{commit}: src/ has changes");
    }
}

#[test]
fn every_bundled_scenario_resolves_to_itself() {
    for entry in std::fs::read_dir("scenarios").unwrap() {
        let path = entry.unwrap().path();
        let s = Scenario::from_toml(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let resolved = s.resolved_toml().unwrap();
        let back = Scenario::from_toml(&resolved).unwrap();
        assert_eq!(
            back,
            Scenario {
                source: resolved,
                ..s
            },
            "{}",
            path.display()
        );
    }
}

#[test]
fn sampled_strings_are_plain_and_the_study_names_its_build() {
    use helictl::montecarlo::{self, Controllers, MonteCarloSpec, Shard, StudyConfig};
    let text = "[simulation]\nhorizon_s = 0.2\n\n[[montecarlo.vary]]\nkey = \"controller.baseline\"\ndistribution = \"choice\"\nvalues = [\"quadratic\", \"unit\"]\n";
    let base = Scenario::from_toml(text).unwrap();
    let spec = MonteCarloSpec::from_toml(text).unwrap();
    let dir = common::scratch_dir("plain");
    let cfg = StudyConfig {
        base: &base,
        spec: &spec,
        runs: 4,
        seed: 0,
        shard: Shard::WHOLE,
        threads: 1,
        controllers: Controllers::Named(vec!["backstepping".into()]),
        keep: 0,
    };
    let outcome = montecarlo::fly_to(
        &dir.join("mc"),
        &cfg,
        &|_| {},
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    let csv = std::fs::read_to_string(dir.join("mc/runs.csv")).unwrap();
    assert!(!csv.contains("\"\"\""), "{csv}");
    let column: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap())
        .collect();
    assert!(
        column.iter().all(|v| *v == "quadratic" || *v == "unit"),
        "{column:?}"
    );
    assert_eq!(
        outcome.study.git_commit,
        helictl::output::provenance::GIT_COMMIT
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("mc/scenario.toml")).unwrap(),
        base.source
    );
    let _ = std::fs::remove_dir_all(&dir);
}
