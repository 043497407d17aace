//! Monte Carlo peak memory at 1,000 / 10,000 / 100,000 short runs: `helictl montecarlo`
//! streams its rows to runs.csv and keeps seven numbers per run and controller, so its peak
//! stays flat (the promise is ≤ 60 MB at 100,000 runs). Each study is one `helictl`
//! process; its peak resident set comes from wait4(2). Prints a table (no criterion: the
//! number is a size, not a time).
//!
//! `cargo bench --bench memory` (HELICTL_MEMORY_RUNS=1000,10000 for a subset).

use std::process::Command;

// The child is reaped by wait4(2), which clippy does not see.
#[allow(clippy::zombie_processes)]
fn peak_kib_of(mut cmd: Command) -> (i64, std::process::ExitStatus, f64) {
    use std::os::unix::process::ExitStatusExt;
    let started = std::time::Instant::now();
    let child = cmd.spawn().expect("spawn helictl");
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value for wait4 to fill.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: wait4 on our own child, with valid pointers.
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as i32, "wait4");
    (
        usage.ru_maxrss,
        std::process::ExitStatus::from_raw(status),
        started.elapsed().as_secs_f64(),
    )
}

fn main() {
    let runs: Vec<u64> = std::env::var("HELICTL_MEMORY_RUNS")
        .ok()
        .map(|v| v.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![1_000, 10_000, 100_000]);
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/montecarlo-paper.toml"
    );
    let dir = std::env::temp_dir().join(format!("helictl-memory-{}", std::process::id()));
    println!("Monte Carlo peak memory (montecarlo-paper, horizon 0.2 s, both controllers)");
    println!(
        "{:>10} {:>12} {:>10} {:>14}",
        "runs", "peak [MiB]", "time [s]", "rows per run"
    );
    for n in runs {
        let _ = std::fs::remove_dir_all(&dir);
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_helictl"));
        cmd.args(["montecarlo", scenario, "--runs", &n.to_string()])
            .args(["--set", "simulation.horizon_s=0.2", "--out"])
            .arg(&dir)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null());
        let (kib, status, secs) = peak_kib_of(cmd);
        assert!(status.success(), "helictl montecarlo --runs {n}: {status}");
        let rows = std::fs::read_to_string(dir.join("runs.csv"))
            .map(|t| t.lines().count() - 1)
            .unwrap_or(0);
        println!(
            "{n:>10} {:>12.1} {secs:>10.2} {:>14}",
            kib as f64 / 1024.0,
            rows as u64 / n
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
