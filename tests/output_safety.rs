//! What helictl promises about its files, tried as a hostile user would: no link followed,
//! nothing outside the output touched, the previous result intact after any interrupt or
//! failed write, one writer at a time, no hang or runaway allocation on hostile sizes, and
//! a closed stdout is no error.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn helictl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_helictl"))
}

fn run(args: &[&str], cwd: &Path) -> Output {
    helictl()
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run helictl")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A short paper run, without figures, into `dir/name`.
const SHORT: [&str; 4] = ["--no-plots", "--set", "simulation.horizon_s=1", "--out"];

fn short_run(dir: &Path, name: &str) -> Output {
    let mut args = vec!["run"];
    args.extend(SHORT);
    args.push(name);
    run(&args, dir)
}

/// Every file a result directory holds, with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            if meta.is_dir() {
                todo.push(p);
            } else {
                let bytes = if meta.is_file() {
                    std::fs::read(&p).unwrap()
                } else {
                    Vec::new()
                };
                out.push((p.strip_prefix(dir).unwrap().to_path_buf(), bytes));
            }
        }
    }
    out.sort();
    out
}

/// Names beside the results in `dir` that helictl leaves behind (staging, lock, aside).
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".helictl-"))
        .collect()
}

/// A victim outside the output: a directory with a file that must survive.
fn victim(dir: &Path) -> PathBuf {
    let v = dir.join("victim");
    std::fs::create_dir_all(&v).unwrap();
    std::fs::write(v.join("precious.txt"), b"keep me").unwrap();
    v
}

fn assert_victim_intact(v: &Path) {
    assert_eq!(
        std::fs::read(v.join("precious.txt")).unwrap(),
        b"keep me",
        "a file outside the output was changed"
    );
    assert_eq!(
        std::fs::read_dir(v).unwrap().count(),
        1,
        "the victim gained files"
    );
}

#[test]
fn no_link_inside_a_previous_result_is_followed() {
    let dir = common::scratch_dir("links");
    let v = victim(&dir);
    assert!(short_run(&dir, "out").status.success());
    let before = snapshot(&dir.join("out"));
    type Plant = fn(&Path, &Path);
    let plants: [(&str, Plant); 4] = [
        ("a link to a directory", |out, v| {
            std::os::unix::fs::symlink(v, out.join("blf").join("evil")).unwrap()
        }),
        ("a link in place of a result directory", |out, v| {
            std::fs::rename(out.join("blf"), out.join("blf-moved")).unwrap();
            std::os::unix::fs::symlink(v, out.join("blf")).unwrap();
        }),
        ("a link in place of a result file", |out, v| {
            std::fs::remove_file(out.join("metrics.json")).unwrap();
            std::os::unix::fs::symlink(v.join("precious.txt"), out.join("metrics.json")).unwrap();
        }),
        ("a link in place of the manifest", |out, v| {
            std::fs::remove_file(out.join(".helictl-manifest")).unwrap();
            std::os::unix::fs::symlink(v.join("precious.txt"), out.join(".helictl-manifest"))
                .unwrap();
        }),
    ];
    for (what, plant) in plants {
        let out = dir.join(format!("out-{}", what.len()));
        let _ = std::fs::remove_dir_all(&out);
        assert!(short_run(&dir, out.file_name().unwrap().to_str().unwrap())
            .status
            .success());
        plant(&out, &v);
        let o = short_run(&dir, out.file_name().unwrap().to_str().unwrap());
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{what}: {err}");
        assert!(
            err.contains("did not write") || err.contains("symbolic link"),
            "{what}: {err}"
        );
        assert_victim_intact(&v);
        assert!(leftovers(&dir).is_empty(), "{what}: {:?}", leftovers(&dir));
    }
    // The output itself a link: refused, the link and its target untouched.
    std::os::unix::fs::symlink(&v, dir.join("linked")).unwrap();
    let o = short_run(&dir, "linked");
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("symbolic link"),
        "{}",
        text(&o.stderr)
    );
    assert_victim_intact(&v);
    // A link planted where the lock goes, and one named like a stale staging directory.
    std::os::unix::fs::symlink(v.join("precious.txt"), dir.join(".out.helictl-lock")).unwrap();
    let o = short_run(&dir, "out");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("lock"), "{}", text(&o.stderr));
    std::fs::remove_file(dir.join(".out.helictl-lock")).unwrap();
    std::os::unix::fs::symlink(&v, dir.join(".out.helictl-staging-planted")).unwrap();
    assert!(short_run(&dir, "out").status.success());
    assert_victim_intact(&v);
    assert_ne!(snapshot(&dir.join("out")), Vec::new());
    assert_eq!(snapshot(&dir.join("out")).len(), before.len());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_single_file_output_refuses_what_is_not_a_regular_file() {
    let dir = common::scratch_dir("fifo");
    let v = victim(&dir);
    let fifo = dir.join("fifo");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    std::os::unix::fs::symlink(v.join("precious.txt"), dir.join("link.csv")).unwrap();
    let input = std::fs::canonicalize("data/hover_doublet_inputs.csv").unwrap();
    let replay_to = |target: &str| {
        let x0 = "0,0,-10,0,0,0,0,0,0,0,0,0";
        run(
            &[
                "replay",
                input.to_str().unwrap(),
                "--x0",
                x0,
                "--out",
                target,
            ],
            &dir,
        )
    };
    for target in ["fifo", "link.csv", "victim", "/dev/null"] {
        let o = replay_to(target);
        assert_eq!(o.status.code(), Some(1), "{target}: {}", text(&o.stderr));
        assert!(text(&o.stderr).contains("not a regular file"), "{target}");
    }
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo_like());
    assert_victim_intact(&v);
    // `-` is standard output.
    let o = replay_to("-");
    assert!(o.status.success());
    assert_eq!(text(&o.stdout).lines().count(), 252);
    // An input that is not a regular file is refused, not read until memory runs out.
    let o = run(
        &[
            "replay",
            "/dev/zero",
            "--x0",
            "0,0,-10,0,0,0,0,0,0,0,0,0",
            "--out",
            "x.csv",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("not a regular file"));
    let o = run(&["check", "/dev/zero"], &dir);
    assert_eq!(o.status.code(), Some(1));
    let _ = std::fs::remove_dir_all(&dir);
}

trait FifoLike {
    fn is_fifo_like(&self) -> bool;
}

impl FifoLike for std::fs::FileType {
    fn is_fifo_like(&self) -> bool {
        use std::os::unix::fs::FileTypeExt;
        self.is_fifo()
    }
}

fn signal(child: &Child, sig: i32) {
    // SAFETY: kill(2) on a child we spawned and have not yet waited for.
    unsafe {
        libc::kill(child.id() as i32, sig);
    }
}

/// Checks that `out` holds a complete result: every file of its manifest, metrics.json
/// parses, and no file it does not list.
fn assert_complete(out: &Path) {
    let manifest = std::fs::read_to_string(out.join(".helictl-manifest")).unwrap();
    let listed: Vec<&str> = manifest.lines().collect();
    for f in &listed {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    assert!(json["controllers"][1]["status"].is_string());
    assert_eq!(snapshot(out).len(), listed.len() + 1, "only what it lists");
}

#[test]
fn an_interrupted_rerun_leaves_the_previous_result_at_every_instant() {
    let dir = common::scratch_dir("interrupt");
    assert!(short_run(&dir, "out").status.success());
    let before = snapshot(&dir.join("out"));
    // A longer run with figures, interrupted at many points (SIGINT, SIGTERM and SIGKILL).
    let args = ["run", "--set", "simulation.horizon_s=30", "--out", "out"];
    let delays_ms = [0u64, 20, 50, 100, 200, 350, 500, 800, 1200];
    let mut replaced = 0;
    for (i, delay) in delays_ms.iter().enumerate() {
        let sig = [libc::SIGINT, libc::SIGTERM, libc::SIGKILL][i % 3];
        let child = helictl()
            .args(args)
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(*delay));
        signal(&child, sig);
        let status = child.wait_with_output().unwrap().status;
        if snapshot(&dir.join("out")) != before {
            // The new result arrived whole before the signal.
            assert_complete(&dir.join("out"));
            replaced += 1;
        } else if sig != libc::SIGKILL {
            // 130 from the handler, or no code when the signal came before it was set.
            assert!(
                matches!(status.code(), Some(130) | None),
                "after {delay} ms: {status}"
            );
        }
        if sig != libc::SIGKILL {
            assert!(
                leftovers(&dir).is_empty(),
                "after {delay} ms: {:?}",
                leftovers(&dir)
            );
        }
        // What a killed process left is cleaned by the next run, not blamed on the user.
        let o = short_run(&dir, "out");
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
        assert_eq!(snapshot(&dir.join("out")), before);
    }
    assert!(replaced < delays_ms.len(), "no signal came during a run");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_writer_is_refused_while_the_first_writes() {
    let dir = common::scratch_dir("concurrent");
    let first = helictl()
        .args(["run", "--set", "simulation.horizon_s=120", "--out", "out"])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the first holds the lock.
    let start = Instant::now();
    while !dir.join(".out.helictl-lock").exists() && start.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = short_run(&dir, "out");
    let first = first.wait_with_output().unwrap();
    assert!(first.status.success());
    let err = text(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(err.contains("another helictl is writing"), "{err}");
    assert_complete(&dir.join("out"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `helictl` with RLIMIT_FSIZE set to `bytes`: a write past it fails with EFBIG.
fn with_file_size_limit(args: &[&str], cwd: &Path, bytes: u64) -> Output {
    use std::os::unix::process::CommandExt;
    let mut cmd = helictl();
    cmd.args(args).current_dir(cwd);
    // SAFETY: setrlimit is async-signal-safe; the closure touches nothing else.
    unsafe {
        cmd.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: bytes,
                rlim_max: bytes,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.output().unwrap()
}

#[test]
fn a_failed_write_stops_early_and_keeps_the_previous_result() {
    let dir = common::scratch_dir("fsize");
    assert!(short_run(&dir, "out").status.success());
    let before = snapshot(&dir.join("out"));
    // The time series past the limit; then, with a shorter run, the figures.
    for args in [
        vec![
            "run",
            "--no-plots",
            "--set",
            "simulation.horizon_s=20",
            "--out",
            "out",
        ],
        vec!["run", "--set", "simulation.horizon_s=0.5", "--out", "out"],
    ] {
        let o = with_file_size_limit(&args, &dir, 150_000);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("File too large") && err.contains("cannot write"),
            "{err}"
        );
        // The file the user will look for, not the staging copy that is removed.
        assert!(
            err.contains("/out/") && !err.contains(".helictl-staging-"),
            "the error names the file: {err}"
        );
        if args.len() == 5 {
            assert!(err.contains(".png"), "the figures fail: {err}");
        }
        assert_eq!(snapshot(&dir.join("out")), before, "{args:?}");
        assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    }
    // A Monte Carlo too.
    let mc = std::fs::canonicalize("scenarios/montecarlo-paper.toml").unwrap();
    let o = with_file_size_limit(
        &[
            "montecarlo",
            mc.to_str().unwrap(),
            "--runs",
            "400",
            "--set",
            "simulation.horizon_s=0.2",
            "--out",
            "out",
        ],
        &dir,
        100_000,
    );
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("/out/") && !err.contains(".helictl-staging-"),
        "{err}"
    );
    assert_eq!(snapshot(&dir.join("out")), before);
    assert!(leftovers(&dir).is_empty());
    // Without the permission to write beside the output (not as root, who has it anyway).
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o555)).unwrap();
        let o = short_run(&dir, "out");
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
        assert_eq!(o.status.code(), Some(1));
        assert!(text(&o.stderr).contains("ermission denied"));
        assert_eq!(snapshot(&dir.join("out")), before);
    }
    // A damaged input of `plot` is named where it is, not in the staging copy it is read
    // from.
    let series = dir.join("out").join("blf").join("timeseries.csv");
    std::fs::write(&series, "x_m\n1.0\n").unwrap();
    let o = run(&["plot", "out"], &dir);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("figures of out: blf/timeseries.csv has no column `t_s`"),
        "{err}"
    );
    std::fs::write(dir.join("out").join("metrics.json"), [0xff, 0xfe]).unwrap();
    let o = run(&["plot", "out"], &dir);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("out/metrics.json") && !err.contains(".helictl-staging-"),
        "{err}"
    );
    assert!(leftovers(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn hostile_sizes_are_refused_before_any_work() {
    let dir = common::scratch_dir("sizes");
    let mc = std::fs::canonicalize("scenarios/montecarlo-paper.toml").unwrap();
    let mc = mc.to_str().unwrap();
    let input = std::fs::canonicalize("data/hover_doublet_inputs.csv").unwrap();
    let input = input.to_str().unwrap();
    let x0 = "0,0,-10,0,0,0,0,0,0,0,0,0";
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "run",
                "--set",
                "simulation.integrator=rk4",
                "--set",
                "simulation.step_s=1e-9",
                "--out",
                "o",
            ],
            "simulation.step_s",
        ),
        (
            vec!["run", "--set", "simulation.horizon_s=1e9", "--out", "o"],
            "simulation.horizon_s",
        ),
        (
            vec![
                "run",
                "--set",
                "simulation.output_rate_hz=1e9",
                "--out",
                "o",
            ],
            "output_rate_hz",
        ),
        (
            vec![
                "replay",
                input,
                "--x0",
                x0,
                "--integrator",
                "rk4",
                "--substeps",
                "4294967295",
                "--out",
                "s.csv",
            ],
            "--substeps",
        ),
        (
            vec![
                "montecarlo",
                mc,
                "--runs",
                "18446744073709551615",
                "--out",
                "m",
            ],
            "--runs",
        ),
        (
            vec!["montecarlo", mc, "--runs", "10000000", "--out", "m"],
            "--runs",
        ),
        (
            vec![
                "montecarlo",
                mc,
                "--runs",
                "10",
                "--keep",
                "100000",
                "--out",
                "m",
            ],
            "--keep",
        ),
        (
            vec![
                "montecarlo",
                mc,
                "--runs",
                "10",
                "--threads",
                "100000",
                "--out",
                "m",
            ],
            "--threads",
        ),
        (
            vec![
                "replay", input, "--x0", x0, "--rtol", "1e-300", "--out", "s.csv",
            ],
            "--rtol",
        ),
        (
            vec![
                "replay", input, "--x0", x0, "--atol", "inf", "--out", "s.csv",
            ],
            "--atol",
        ),
    ];
    for (args, key) in cases {
        let o = run(&args, &dir);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(key) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    // Dryden series: parameters that would hang or exhaust memory are refused by `check`.
    for (line, key) in [
        ("transport_speed_m_s = 1e-9", "transport_speed_m_s"),
        ("sample_interval_s = 1e-12", "sample_interval_s"),
        ("altitude_m = 1e300", "altitude_m"),
    ] {
        let file = dir.join("dryden.toml");
        std::fs::write(
            &file,
            format!(
                "[wind]\nspeed_20ft_m_s = 5.0\n[wind.turbulence]\nseverity = \"light\"\nmodel = \"series\"\n{line}\n"
            ),
        )
        .unwrap();
        let o = run(&["check", file.to_str().unwrap()], &dir);
        assert_eq!(o.status.code(), Some(1), "{line}");
        assert!(text(&o.stderr).contains(key), "{}", text(&o.stderr));
    }
    std::fs::write(
        dir.join("long.toml"),
        "[simulation]\nhorizon_s = 1e9\n[wind]\nspeed_20ft_m_s = 5.0\n[wind.turbulence]\nseverity = \"light\"\nmodel = \"series\"\n",
    )
    .unwrap();
    let o = run(&["check", "long.toml"], &dir);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("samples, more than"),
        "{}",
        text(&o.stderr)
    );
    // `check` refuses what `run` would refuse before simulating; --allow-large lifts both.
    let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper.toml");
    let rows = ["--set", "simulation.output_rate_hz=1e9"];
    let refusal = |o: &std::process::Output| {
        assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
        let err = text(&o.stderr);
        assert!(err.contains("would log 6.000e10 rows"), "{err}");
        err
    };
    let checked = refusal(&run(&[&["check", paper][..], &rows].concat(), &dir));
    let ran = refusal(&run(
        &[&["run", paper, "--out", "o"][..], &rows].concat(),
        &dir,
    ));
    assert_eq!(checked, ran);
    let o = run(
        &[&["check", paper, "--allow-large"][..], &rows].concat(),
        &dir,
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("logs 6.0000000001e10 rows"),
        "{}",
        text(&o.stdout)
    );
    // --allow-large lets a large (but sane) run through.
    let o = run(
        &[
            "run",
            "--no-plots",
            "--allow-large",
            "--set",
            "simulation.horizon_s=0.5",
            "--out",
            "o",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_closed_or_full_stdout_loses_nothing() {
    let dir = common::scratch_dir("stdout");
    // `helictl run | true`: the reader is gone before helictl prints.
    let mut child = helictl()
        .args(["run", "--set", "simulation.horizon_s=1", "--out", "piped"])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(!text(&o.stderr).contains("panicked"));
    assert_complete(&dir.join("piped"));
    assert!(dir.join("piped/figures/fig03_position_error.png").exists());
    // `> /dev/full`.
    let o = helictl()
        .args(["run", "--set", "simulation.horizon_s=1", "--out", "full"])
        .current_dir(&dir)
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert_complete(&dir.join("full"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `helictl plot` of a run whose series have no row, or only non-finite ones, finishes
/// and draws empty panels with a note (it looped at 100 % CPU on the ranges).
#[test]
fn runs_with_no_finite_row_draw_empty_figures_instead_of_hanging() {
    let dir = common::scratch_dir("no-rows");
    assert!(short_run(&dir, "out").status.success());
    let header = |path: &Path| {
        let text = std::fs::read_to_string(path).unwrap();
        text.lines().next().unwrap().to_string()
    };
    for (case, body) in [("no row", None), ("only NaN", Some("NaN"))] {
        for c in ["blf", "backstepping"] {
            let path = dir.join("out").join(c).join("timeseries.csv");
            let h = header(&path);
            let mut text = format!("{h}\n");
            if let Some(v) = body {
                let row = vec![v; h.split(',').count()].join(",");
                text.push_str(&format!("{row}\n{row}\n"));
            }
            std::fs::write(&path, text).unwrap();
        }
        let mut child = helictl()
            .args(["plot", "out"])
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if start.elapsed() > Duration::from_secs(120) {
                let _ = child.kill();
                panic!("{case}: helictl plot hung");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        assert!(status.success(), "{case}");
        let svg =
            std::fs::read_to_string(dir.join("out/figures/fig03_position_error.svg")).unwrap();
        assert!(svg.contains("no finite values to draw"), "{case}");
        assert!(dir.join("out/figures/fig02_trajectory_3d.png").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
