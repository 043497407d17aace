//! The `helictl` binary as a user runs it: exit codes, files, one-line errors.

use std::path::PathBuf;
use std::process::{Command, Output};

fn helictl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_helictl"))
        .args(args)
        .output()
        .expect("run helictl")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helictl-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn scenario_show_prints_the_paper_scenario() {
    let out = helictl(&["scenario", "show"]);
    assert!(out.status.success());
    let shown = helictl::scenario::Scenario::from_toml(&text(&out.stdout)).unwrap();
    assert_eq!(shown, helictl::scenario::Scenario::paper());
}

#[test]
fn run_writes_time_series_metrics_and_verdicts() {
    let dir = scratch("run");
    let scenario = dir.join("short.toml");
    std::fs::write(
        &scenario,
        "name = \"short\"\n[simulation]\nhorizon_s = 4.0\n[metrics]\nsettling_time_s = 2.0\n",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = helictl(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("verdicts on the paper's claims"),
        "{stdout}"
    );
    for controller in ["blf", "backstepping"] {
        let csv = std::fs::read_to_string(out_dir.join(controller).join("timeseries.csv")).unwrap();
        let mut lines = csv.lines();
        let header = lines.next().unwrap();
        assert!(header.starts_with("t_s,x_m,y_m,z_m,vx_m_s"), "{header}");
        assert!(header.contains("usage_e2x") && header.contains("lyapunov"));
        assert_eq!(lines.count(), 401, "4 s at 100 Hz");
    }
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("metrics.json")).unwrap())
            .unwrap();
    assert_eq!(metrics["controllers"].as_array().unwrap().len(), 2);
    assert_eq!(metrics["controllers"][0]["status"], "completed");
    assert!(metrics["verdicts"].as_array().unwrap().len() >= 3);
    assert!(out_dir.join("scenario.toml").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_infeasible_scenario_is_refused_in_one_line() {
    let dir = scratch("infeasible");
    let scenario = dir.join("bad.toml");
    std::fs::write(
        &scenario,
        "[controller.bounds]\nkb1_m = [7.0, 10.0, 10.0]\n",
    )
    .unwrap();
    let out = helictl(&["check", scenario.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("e1[x]") && err.contains("kb1_m[0]") && err.contains("line 2"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn set_overrides_keys_and_blames_itself_in_errors() {
    let dir = scratch("set");
    let scenario = dir.join("short.toml");
    std::fs::write(
        &scenario,
        "name = \"short\"\n[simulation]\nhorizon_s = 4.0\n",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = helictl(&[
        "run",
        scenario.to_str().unwrap(),
        "--no-plots",
        "--out",
        out_dir.to_str().unwrap(),
        "--set",
        "simulation.horizon_s=1.5",
        "--set",
        "simulation.output_rate_hz=20",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(out_dir.join("blf").join("timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 31, "1.5 s at 20 Hz and the header");
    // The written scenario records the overrides.
    let written = std::fs::read_to_string(out_dir.join("scenario.toml")).unwrap();
    let written = helictl::scenario::Scenario::from_toml(&written).unwrap();
    assert_eq!(written.simulation.horizon_s, 1.5);

    let out = helictl(&[
        "check",
        scenario.to_str().unwrap(),
        "--set",
        "controller.k[0]=-1",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("controller.k[0]") && err.contains("set by --set controller.k[0]=-1"),
        "{err}"
    );
    let out = helictl(&["check", scenario.to_str().unwrap(), "--set", "controller.k"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("KEY=VALUE"));
    let out = helictl(&[
        "check",
        scenario.to_str().unwrap(),
        "--set",
        "controller.bounds.kb1_m=[0.1, 10.0, 10.0]",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("infeasible") && err.contains("set by --set"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_files_and_arguments_exit_non_zero_without_a_panic() {
    let dir = scratch("bad");
    let csv = dir.join("in.csv");
    std::fs::write(
        &csv,
        "t_s,T_M_N,T_T_N,a_rad,b_rad\n0,78,4,0,0\n0.1,78,four,0,0\n",
    )
    .unwrap();
    let states = dir.join("states.csv");
    let x0 = "0,0,0,0,0,0,0,0,0,0,0,0";
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "replay",
                csv.to_str().unwrap(),
                "--x0",
                x0,
                "--out",
                states.to_str().unwrap(),
            ],
            "line 3",
        ),
        (
            vec![
                "replay",
                csv.to_str().unwrap(),
                "--x0",
                "1,2",
                "--out",
                states.to_str().unwrap(),
            ],
            "12 values",
        ),
        (
            vec!["run", "/nonexistent/scenario.toml"],
            "cannot read /nonexistent/scenario.toml: No such file",
        ),
    ];
    for (args, needle) in cases {
        let out = helictl(&args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(needle) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    assert!(!states.exists(), "nothing is written for a bad input");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_readme_replay_example_works() {
    let dir = scratch("replay");
    let states = dir.join("states.csv");
    let out = helictl(&[
        "replay",
        "data/hover_doublet_inputs.csv",
        "--x0",
        "0,0,-10,0,0,0,0,0,0,0,0,0",
        "--out",
        states.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(&states).unwrap();
    assert!(csv.starts_with(
        "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,phi_rad,theta_rad,psi_rad,p_rad_s,q_rad_s,r_rad_s\n"
    ));
    assert_eq!(csv.lines().count(), 252);
    assert!(csv.lines().nth(1).unwrap().starts_with("0,0,0,-10,"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scenario's controllers through the command line: `run` writes one directory and one
/// column each, `check` lists them, `montecarlo --controllers` selects by name and refuses
/// a name the scenario lacks, naming those it has.
#[test]
fn the_command_line_flies_a_scenarios_controllers() {
    let dir = scratch("controllers");
    let scenario = dir.join("three.toml");
    let montecarlo = std::fs::read_to_string("scenarios/montecarlo-paper.toml").unwrap();
    std::fs::write(
        &scenario,
        montecarlo.replace("controller_rate_hz = 1000.0", "controller_rate_hz = 1000.0\nhorizon_s = 1.0")
            + "\n[[controllers]]\nname = \"blf\"\nkind = \"blf\"\n\n[[controllers]]\nname = \"unit\"\nkind = \"backstepping\"\nbarrier = \"unit\"\n\n[[controllers]]\nname = \"lin\"\nkind = \"linear\"\n",
    )
    .unwrap();
    let path = scenario.to_str().unwrap();
    let check = helictl(&["check", path]);
    assert!(check.status.success(), "{}", text(&check.stderr));
    assert!(text(&check.stdout).contains("flies blf (blf), unit (backstepping), lin (linear)"));

    let out = dir.join("run");
    let run = helictl(&["run", path, "--no-plots", "--out", out.to_str().unwrap()]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let header = text(&run.stdout)
        .lines()
        .find(|l| l.starts_with("metric"))
        .map(str::to_string)
        .unwrap();
    for name in ["blf", "unit", "lin"] {
        assert!(header.contains(name), "{header}");
        assert!(out.join(name).join("timeseries.csv").is_file(), "{name}");
    }

    let mc = dir.join("mc");
    let chosen = helictl(&[
        "montecarlo",
        path,
        "--runs",
        "3",
        "--controllers",
        "lin,blf",
        "--out",
        mc.to_str().unwrap(),
    ]);
    assert!(chosen.status.success(), "{}", text(&chosen.stderr));
    let rows = std::fs::read_to_string(mc.join("runs.csv")).unwrap();
    let controllers: Vec<&str> = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap())
        .collect();
    assert_eq!(
        controllers,
        ["blf", "lin"].repeat(3),
        "the scenario's order"
    );
    let summary = std::fs::read_to_string(mc.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"controllers\": \"lin,blf\""),
        "{summary}"
    );

    let unknown = helictl(&[
        "montecarlo",
        path,
        "--runs",
        "3",
        "--controllers",
        "lqr",
        "--out",
        dir.join("mc2").to_str().unwrap(),
    ]);
    assert_eq!(unknown.status.code(), Some(1));
    let e = text(&unknown.stderr);
    assert!(
        e.contains("no controller `lqr`") && e.contains("blf, unit, lin"),
        "{e}"
    );
    assert!(!dir.join("mc2").exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An error quotes a megabyte-long key or cell by its start (`math::Brief`), in the
/// one-line and the `--verbose` form: the terminal gets a message, not the input back.
#[test]
fn a_huge_key_or_cell_is_quoted_by_its_start() {
    let dir = scratch("huge-text");
    let scenario = dir.join("huge.toml");
    std::fs::write(
        &scenario,
        format!("[plant]\n{} = 1.0\n", "k".repeat(1 << 20)),
    )
    .unwrap();
    let csv = dir.join("in.csv");
    let cell = "x".repeat(1 << 20);
    std::fs::write(
        &csv,
        format!("t_s,T_M_N,T_T_N,a_rad,b_rad\n0,{cell},4,0,0\n"),
    )
    .unwrap();
    let states = dir.join("states.csv");
    let replay = [
        "replay",
        csv.to_str().unwrap(),
        "--x0",
        "0,0,0,0,0,0,0,0,0,0,0,0",
        "--out",
        states.to_str().unwrap(),
    ];
    for args in [
        vec!["check", scenario.to_str().unwrap()],
        vec!["--verbose", "check", scenario.to_str().unwrap()],
        replay.to_vec(),
    ] {
        let out = helictl(&args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(err.len() < 2000, "{args:?}: {} bytes", err.len());
        assert!(err.contains("more characters]"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A normal variation whose draws the scenario can refuse: `check` and `montecarlo` say
/// where and for what share of the runs, and those runs are recorded as infeasible.
#[test]
fn a_normal_that_can_draw_an_invalid_scenario_is_named() {
    let dir = scratch("refused-tail");
    let scenario = dir.join("mass.toml");
    std::fs::write(
        &scenario,
        "name = \"mass\"\n[simulation]\nhorizon_s = 0.5\n\
         [[montecarlo.vary]]\nkey = \"plant.mass_kg\"\ndistribution = \"normal\"\nmean = 8.0\nsd = 8.0\n",
    )
    .unwrap();
    let path = scenario.to_str().unwrap();
    let warning = "montecarlo.vary[0] (`plant.mass_kg`, normal): draws below 0.0000 make an \
                   invalid scenario; 16 % of the runs";
    let check = helictl(&["check", path]);
    assert!(check.status.success(), "{}", text(&check.stderr));
    assert!(
        text(&check.stdout).contains(warning),
        "{}",
        text(&check.stdout)
    );
    assert!(text(&check.stdout).contains("[montecarlo]: 1 variation, valid"));
    let out = dir.join("mc");
    let mc = helictl(&[
        "montecarlo",
        path,
        "--runs",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(mc.status.success(), "{}", text(&mc.stderr));
    assert!(
        text(&mc.stderr).contains(&format!("WARNING: {warning}")),
        "{}",
        text(&mc.stderr)
    );
    let rows = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert!(rows.lines().any(|l| l.contains(",infeasible,")), "{rows}");
    let _ = std::fs::remove_dir_all(&dir);
}
