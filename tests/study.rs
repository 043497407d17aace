//! Monte Carlo studies as files: an interrupt keeps a partial study that `--resume`
//! finishes into the bytes of one job, and `merge` joins only the complete, undamaged,
//! non-overlapping shards of one study.

mod common;

use helictl::montecarlo::{self, Controllers, MonteCarloSpec, Shard, StudyConfig};
use helictl::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// The bundled Monte Carlo scenario, with short runs.
fn small() -> (Scenario, MonteCarloSpec) {
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
        .unwrap()
        .replace(
            "controller_rate_hz = 1000.0",
            "controller_rate_hz = 1000.0\nhorizon_s = 1.0",
        )
        + "\n[metrics]\nsettling_time_s = 0.5\n";
    let base = Scenario::from_toml(&text).unwrap();
    let spec = MonteCarloSpec::from_toml(&base.source).unwrap();
    (base, spec)
}

fn config<'a>(
    base: &'a Scenario,
    spec: &'a MonteCarloSpec,
    runs: u64,
    seed: u64,
    shard: Shard,
) -> StudyConfig<'a> {
    StudyConfig {
        base,
        spec,
        runs,
        seed,
        shard,
        threads: 2,
        controllers: Controllers::All,
        keep: 2,
    }
}

fn fly(cfg: &StudyConfig, out: &Path) -> montecarlo::Outcome {
    montecarlo::fly_to(out, cfg, &|_| {}, &AtomicBool::new(false)).unwrap()
}

/// Flies `cfg` into `out`, stopping once `after` runs are written (the stop a Ctrl-C makes).
fn fly_interrupted(cfg: &StudyConfig, out: &Path, after: u64) -> montecarlo::Outcome {
    let (stop, written) = (AtomicBool::new(false), AtomicU64::new(0));
    let progress = |k: u64| {
        if written.fetch_add(k, Ordering::SeqCst) + k >= after {
            stop.store(true, Ordering::SeqCst);
        }
    };
    montecarlo::fly_to(out, cfg, &progress, &stop).unwrap()
}

#[test]
fn an_interrupted_study_resumes_into_the_bytes_of_one_job() {
    let (base, spec) = small();
    let dir = common::scratch_dir("resume");
    let cfg = config(&base, &spec, 41, 7, Shard::WHOLE);
    fly(&cfg, &dir.join("whole"));
    for after in [1u64, 8, 20] {
        let out = dir.join(format!("cut-{after}"));
        let partial = fly_interrupted(&cfg, &out, after);
        assert!(!partial.study.complete);
        assert!(partial.study.completed_runs >= after && partial.study.completed_runs < 41);
        assert_eq!(
            partial.study.completed_runs % 4,
            0,
            "whole batches, in run order"
        );
        assert!(
            partial.kept.is_empty(),
            "a partial study keeps no worst runs yet"
        );
        let rows = std::fs::read_to_string(out.join("runs.csv")).unwrap();
        assert_eq!(
            rows.lines().count() as u64,
            1 + 2 * partial.study.completed_runs
        );
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["study"]["complete"], false);
        // Interrupted again while resuming, then finished (with another thread count).
        let again = dir.join(format!("again-{after}"));
        montecarlo::resume_to(&out, &again, 1, &|_| {}, &AtomicBool::new(true)).unwrap();
        let done = montecarlo::resume_to(&again, &again, 1, &|_| {}, &AtomicBool::new(false));
        assert!(done.unwrap().study.complete);
        common::assert_same_tree(&dir.join("whole"), &again);
        montecarlo::resume_to(&out, &out, 2, &|_| {}, &AtomicBool::new(false)).unwrap();
        common::assert_same_tree(&dir.join("whole"), &out);
    }
    // A complete study has nothing to resume; a damaged partial one is refused.
    let e = montecarlo::resume_to(
        &dir.join("whole"),
        &dir.join("x"),
        1,
        &|_| {},
        &AtomicBool::new(false),
    );
    assert!(e.unwrap_err().to_string().contains("nothing to resume"));
    let out = dir.join("damaged");
    fly_interrupted(&cfg, &out, 8);
    let csv = out.join("runs.csv");
    let text = std::fs::read_to_string(&csv)
        .unwrap()
        .replacen("completed", "stopped", 1);
    std::fs::write(&csv, text).unwrap();
    let e = montecarlo::resume_to(&out, &out, 1, &|_| {}, &AtomicBool::new(false)).unwrap_err();
    assert!(format!("{e:#}").contains("checksum"), "{e:#}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_cli_keeps_a_partial_study_on_ctrl_c_and_resumes_it() {
    let dir = common::scratch_dir("mc-interrupt");
    let mc = std::fs::canonicalize("scenarios/montecarlo-paper.toml").unwrap();
    let args = |out: &str| -> Vec<String> {
        [
            mc.to_str().unwrap(),
            "--runs",
            "400",
            "--seed",
            "2",
            "--threads",
            "2",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([
            "--set".into(),
            "simulation.horizon_s=2".into(),
            "--out".into(),
            out.into(),
        ])
        .collect()
    };
    let o = Command::new(env!("CARGO_BIN_EXE_helictl"))
        .arg("montecarlo")
        .args(args("whole"))
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success());
    let child = Command::new(env!("CARGO_BIN_EXE_helictl"))
        .arg("montecarlo")
        .args(args("cut"))
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once the first rows are written.
    let start = std::time::Instant::now();
    while start.elapsed() < std::time::Duration::from_secs(30) {
        let staged: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.to_string_lossy().contains(".cut.helictl-staging-"))
            .collect();
        if staged
            .iter()
            .any(|s| std::fs::metadata(s.join("runs.csv")).is_ok_and(|m| m.len() > 50_000))
        {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // SAFETY: kill(2) on our own child.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    if o.status.code() == Some(0) {
        // The study finished before the signal: nothing to resume, and it is the job.
        common::assert_same_tree(&dir.join("whole"), &dir.join("cut"));
    } else {
        assert_eq!(o.status.code(), Some(130), "{err}");
        assert!(err.contains("--resume"), "{err}");
        let o = Command::new(env!("CARGO_BIN_EXE_helictl"))
            .args(["montecarlo", "--resume", "cut"])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        common::assert_same_tree(&dir.join("whole"), &dir.join("cut"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Three shards of one study (5 runs), and the same study as one job.
fn shards(dir: &Path, base: &Scenario, spec: &MonteCarloSpec) -> Vec<PathBuf> {
    fly(&config(base, spec, 7, 1, Shard::WHOLE), &dir.join("whole"));
    (1..=3)
        .map(|k| {
            let d = dir.join(format!("shard{k}"));
            fly(&config(base, spec, 7, 1, Shard { index: k, count: 3 }), &d);
            d
        })
        .collect()
}

fn merge_error(dirs: &[PathBuf], out: &Path, partial: bool) -> String {
    format!(
        "{:#}",
        montecarlo::merge_to(dirs, out, partial).unwrap_err()
    )
}

#[test]
fn merge_joins_only_the_shards_of_one_study() {
    let (base, spec) = small();
    let dir = common::scratch_dir("merge");
    let parts = shards(&dir, &base, &spec);
    // In any order, the merge is the job, worst/ included.
    let reversed: Vec<PathBuf> = parts.iter().rev().cloned().collect();
    montecarlo::merge_to(&reversed, &dir.join("merged"), false).unwrap();
    common::assert_same_tree(&dir.join("whole"), &dir.join("merged"));
    let out = dir.join("out");
    // Another seed, run count or scenario.
    for (name, cfg_seed, runs, scenario) in [
        ("seed", 2, 7, base.clone()),
        ("runs", 1, 8, base.clone()),
        (
            "scenario",
            1,
            7,
            Scenario::from_toml(&base.source.replace("horizon_s = 1.0", "horizon_s = 0.8"))
                .unwrap(),
        ),
    ] {
        let other = dir.join(format!("other-{name}"));
        fly(
            &config(
                &scenario,
                &spec,
                runs,
                cfg_seed,
                Shard { index: 3, count: 3 },
            ),
            &other,
        );
        let e = merge_error(&[parts[0].clone(), parts[1].clone(), other], &out, false);
        assert!(e.contains("another study"), "{name}: {e}");
    }
    // Shards of another split.
    let two = dir.join("of-two");
    fly(
        &config(&base, &spec, 7, 1, Shard { index: 2, count: 2 }),
        &two,
    );
    assert!(merge_error(&[parts[0].clone(), two], &out, false).contains("one of 3"));
    // A missing shard; with --partial it is accepted and marked.
    let e = merge_error(&parts[..2], &out, false);
    assert!(e.contains("missing"), "{e}");
    let m = montecarlo::merge_to(&parts[..2], &out, true).unwrap();
    assert!(!m.study.complete && m.missing_shards == [3]);
    // A shard twice.
    let e = merge_error(
        &[parts[0].clone(), parts[0].clone(), parts[1].clone()],
        &dir.join("o2"),
        false,
    );
    assert!(e.contains("same shard"), "{e}");
    // The output one of the inputs, or inside one.
    for target in [parts[0].clone(), parts[0].join("sub")] {
        let e = merge_error(&parts, &target, false);
        assert!(e.contains("merge into a new directory"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merge_refuses_damaged_shards() {
    let (base, spec) = small();
    let dir = common::scratch_dir("merge-damaged");
    let parts = shards(&dir, &base, &spec);
    let csv = parts[1].join("runs.csv");
    let original = std::fs::read_to_string(&csv).unwrap();
    type Damage = Box<dyn Fn(&str) -> String>;
    let damage: [(&str, Damage); 4] = [
        ("truncated", Box::new(|t| t[..t.len() - 40].to_string())),
        (
            "a row dropped",
            Box::new(|t| {
                let mut l: Vec<&str> = t.lines().collect();
                l.pop();
                l.join("\n") + "\n"
            }),
        ),
        (
            "a value altered",
            Box::new(|t| t.replacen(",completed,", ",stopped,", 1)),
        ),
        (
            "a digit altered",
            Box::new(|t| {
                let i = t.rfind('7').unwrap();
                format!("{}8{}", &t[..i], &t[i + 1..])
            }),
        ),
    ];
    for (what, damage) in damage {
        std::fs::write(&csv, damage(&original)).unwrap();
        let e = merge_error(&parts, &dir.join("out"), false);
        assert!(
            e.contains("truncated or altered") || e.contains("fields") || e.contains("CSV"),
            "{what}: {e}"
        );
        assert!(!dir.join("out").exists(), "{what}: nothing is written");
    }
    std::fs::write(&csv, &original).unwrap();
    // A shard without its study (a library rows file) is not a shard.
    let rows = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 1,
            ..montecarlo::StudyConfig::new(&base, &spec, 7, 1)
        },
        &|| {},
    )
    .unwrap();
    montecarlo::write_rows(&dir.join("rows"), &rows).unwrap();
    let e = merge_error(
        &[parts[0].clone(), dir.join("rows")],
        &dir.join("out"),
        false,
    );
    assert!(e.contains("no valid `study`"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_hundred_thousand_run_study_holds_no_row_in_memory() {
    // The summary keeps seven numbers per run and controller; rows go to the file.
    let mut b = montecarlo::SummaryBuilder::default();
    let (base, spec) = small();
    let rows = montecarlo::run(
        &montecarlo::StudyConfig {
            threads: 1,
            ..montecarlo::StudyConfig::new(&base, &spec, 1, 1)
        },
        &|| {},
    )
    .unwrap();
    assert_eq!(rows.len(), 2);
    for i in 0..100_000u64 {
        for r in &rows {
            let mut r = r.clone();
            r.run = i;
            b.push(&r);
        }
    }
    let s = b.finish();
    assert_eq!(s.runs, 100_000);
    assert_eq!(s.controllers["blf"].runs, 100_000);
    let kept: usize = b
        .controllers
        .iter()
        .map(|(_, t)| t.values.iter().map(Vec::len).sum::<usize>())
        .sum();
    assert_eq!(kept, 2 * 7 * 100_000);
}
