//! Tabulated references: a CSV file read in with its scenario file, kept in the scenario as
//! the rows it holds, flown as the curve it samples; hostile files refused naming the line.

use helictl::reference::{Helix, Reference, ReferenceKind};
use helictl::scenario::{read_scenario_file, Scenario, PAPER_SCENARIO_TOML};
use std::fmt::Write as _;
use std::path::Path;

/// The paper's helix sampled every `step_s` over [0, `until_s`] as a CSV table.
fn helix_csv(step_s: f64, until_s: f64) -> String {
    let helix = Helix::paper();
    let mut csv = String::from("t_s,x_m,y_m,z_m,psi_rad\n");
    let rows = (until_s / step_s).round() as usize;
    for i in 0..=rows {
        let t = i as f64 * step_s;
        let s = helix.sample(t);
        let p = s.position[0];
        writeln!(csv, "{t},{},{},{},{}", p[0], p[1], p[2], s.yaw[0]).unwrap();
    }
    csv
}

/// Writes `scenario` and `csv` (as `flight.csv`) into `dir`, giving the scenario's path.
fn write_pair(dir: &Path, scenario: &str, csv: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("flight.csv"), csv).unwrap();
    let path = dir.join("tabulated.toml");
    std::fs::write(&path, scenario).unwrap();
    path
}

const CSV_SCENARIO: &str =
    "name = \"tabulated\"\n[reference]\nkind = \"csv\"\npath = \"flight.csv\"\n";

/// The helix sampled at 10 Hz flies as the analytic helix does: the BLF's errors, barrier
/// usage and control effort agree to well within what a metric reports. The scenario keeps
/// the rows, the file's name and its SHA-256, and reads back without the file.
#[test]
fn a_csv_helix_flies_as_the_analytic_helix() {
    let dir = tempfile::tempdir().unwrap();
    let csv = helix_csv(0.1, 60.0);
    let path = write_pair(dir.path(), CSV_SCENARIO, &csv);
    let text = read_scenario_file(&path).unwrap();
    assert!(text.contains("source = \"flight.csv\""), "{}", &text[..400]);
    let sha = helictl::files::sha256_hex(csv.as_bytes());
    assert!(text.contains(&format!("source_sha256 = \"{sha}\"")));
    std::fs::remove_file(dir.path().join("flight.csv")).unwrap();
    let tabulated = Scenario::from_toml(&text).unwrap();
    let ReferenceKind::Table(table) = &tabulated.reference else {
        panic!("flies {:?}", tabulated.reference);
    };
    assert_eq!(table.range_s(), (0.0, 60.0));

    let paper = Scenario::from_toml(PAPER_SCENARIO_TOML).unwrap();
    let analytic = helictl::experiment::run_comparison(&paper).unwrap();
    let sampled = helictl::experiment::run_comparison(&tabulated).unwrap();
    let (a, b) = (
        &analytic.run("blf").unwrap().metrics,
        &sampled.run("blf").unwrap().metrics,
    );
    assert_eq!(b.status, "completed");
    let close = |x: f64, y: f64, what: &str| {
        assert!(
            (x - y).abs() <= 1e-4 * x.abs().max(1e-3),
            "{what}: {x} vs {y}"
        );
    };
    close(a.max_usage, b.max_usage, "max usage");
    for k in 0..3 {
        close(a.max_abs_e1_m[k], b.max_abs_e1_m[k], "max |e1|");
        close(
            a.max_abs_e1_after_settling_m[k],
            b.max_abs_e1_after_settling_m[k],
            "max |e1| after settling",
        );
        close(a.overshoot_m[k], b.overshoot_m[k], "overshoot");
        // x2x(0) is 0 on the analytic helix and ~1e-14 on the tabulated one: no side either way.
        close(
            a.velocity_overshoot_m_s[k],
            b.velocity_overshoot_m_s[k],
            "velocity overshoot",
        );
    }
    close(a.peak_torque_n_m, b.peak_torque_n_m, "peak torque");
}

/// What is wrong with a file is named with its line, and nothing is flown.
#[test]
fn bad_csv_files_name_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = helix_csv(0.5, 60.0);
    let edited = |line: usize, with: &str| {
        let mut lines: Vec<&str> = good.lines().collect();
        lines[line - 1] = with;
        lines.join("\n")
    };
    let mut swapped: Vec<&str> = good.lines().collect();
    swapped.swap(5, 6);
    let cases: Vec<(String, &str)> = vec![
        (swapped.join("\n"), "line 7: t_s = 2 is not after"),
        (edited(3, "0.5,inf,0,0,0"), "line 3: x_m = \"inf\""),
        (edited(1, "t_s,x_m,y_m,z_m,yaw"), "line 1"),
        (edited(3, "0.5,1,2,3,4,5"), "line 3"),
        (helix_csv(0.5, 30.0), "reference.t_s"),
        (String::from("t_s,x_m,y_m,z_m\n0,0,0,0\n"), "at least 8"),
    ];
    for (csv, want) in cases {
        let path = write_pair(dir.path(), CSV_SCENARIO, &csv);
        let error = match read_scenario_file(&path) {
            Err(e) => format!("{e:#}"),
            Ok(text) => Scenario::from_toml(&text).unwrap_err().to_string(),
        };
        assert!(error.contains(want), "want {want:?} in: {error}");
    }
}

/// A directory, a FIFO or a missing file where the CSV should be: refused naming the path
/// (and a FIFO never blocks the read).
#[test]
fn a_csv_path_that_is_no_regular_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = |name: &str| format!("[reference]\nkind = \"csv\"\npath = \"{name}\"\n");
    std::fs::create_dir(dir.path().join("folder")).unwrap();
    #[cfg(unix)]
    {
        let fifo = std::ffi::CString::new(dir.path().join("pipe").to_str().unwrap()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(fifo.as_ptr(), 0o600) }, 0);
    }
    for name in ["folder", "pipe", "missing.csv"] {
        if name == "pipe" && cfg!(not(unix)) {
            continue;
        }
        let path = dir.path().join("s.toml");
        std::fs::write(&path, scenario(name)).unwrap();
        let error = format!("{:#}", read_scenario_file(&path).unwrap_err());
        assert!(error.contains(name), "{error}");
    }
}

/// Scenario text with `kind = "csv"` but no file to read it from (text given directly, or
/// a key the kind does not have) is an error naming the key.
#[test]
fn a_csv_reference_needs_its_file() {
    let e =
        Scenario::from_toml("[reference]\nkind = \"csv\"\npath = \"flight.csv\"\n").unwrap_err();
    assert_eq!(e.path, "reference.path", "{e}");
    // Rows written inline (kind = "table") name the row at fault.
    let t: Vec<String> = [0, 1, 2, 3, 3, 5, 6, 7]
        .iter()
        .map(|t| format!("{t}.0"))
        .collect();
    let inline = format!(
        "[reference]\nkind = \"table\"\nt_s = [{}]\nposition_m = [{}]\n",
        t.join(", "),
        ["[0.0, 0.0, 0.0]"; 8].join(", ")
    );
    let e = Scenario::from_toml(&inline).unwrap_err();
    assert_eq!(e.path, "reference.t_s[4]", "{e}");
    let dir = tempfile::tempdir().unwrap();
    let path = write_pair(
        dir.path(),
        "[reference]\nkind = \"csv\"\npath = \"flight.csv\"\nsmoothing = 1.0\n",
        &helix_csv(0.5, 60.0),
    );
    let error = format!("{:#}", read_scenario_file(&path).unwrap_err());
    assert!(error.contains("reference.smoothing"), "{error}");
}

/// A Monte Carlo of a tabulated flight fits the table once (`montecarlo::template`): each
/// draw's scenario is the one its own source reads back to (the same reference samples,
/// the same settings), a draw whose horizon outruns the rows is refused naming
/// `reference.t_s`, and a variation inside `[reference]` draws the slow way, as before.
#[test]
fn montecarlo_draws_of_a_table_are_the_scenarios_their_sources_read_back_to() {
    use helictl::montecarlo::MonteCarloSpec;
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
        .unwrap()
        .replacen(
            "[simulation]",
            "[reference]\nkind = \"csv\"\npath = \"flight.csv\"\n\n[simulation]",
            1,
        );
    let path = write_pair(dir.path(), &text, &helix_csv(0.1, 60.0));
    let text = read_scenario_file(&path).unwrap();
    let base = Scenario::from_toml(&text).unwrap();
    let spec = MonteCarloSpec::from_toml(&text).unwrap();
    for run in 0..3 {
        let (drawn, values) = spec.sample(&base, 5, run).unwrap();
        let again = Scenario::from_toml(&drawn.source).unwrap();
        for t in [0.0, 7.31, 59.99] {
            assert_eq!(
                drawn.reference.sample(t),
                again.reference.sample(t),
                "t = {t}"
            );
        }
        assert_eq!(drawn.initial, again.initial);
        assert_eq!(drawn.plant, again.plant);
        assert_eq!(drawn.simulation, again.simulation);
        assert!(
            values.iter().any(|(k, _)| k == "plant.mass_kg"),
            "{values:?}"
        );
    }
    // The template's path: the table comes last in a draw's source.
    let (drawn, _) = spec.sample(&base, 5, 0).unwrap();
    assert!(drawn.source.rfind("[reference]") > drawn.source.rfind("[simulation]"));
    // The rows stop at 60 s: a draw of a longer flight is refused, as loading it is.
    let longer = text.clone()
        + "\n[[montecarlo.vary]]\nkey = \"simulation.horizon_s\"\ndistribution = \"choice\"\nvalues = [61.0]\n";
    let base_longer = Scenario::from_toml(&longer).unwrap();
    let spec_longer = MonteCarloSpec::from_toml(&longer).unwrap();
    let e = spec_longer.sample(&base_longer, 5, 0).unwrap_err().1;
    assert_eq!(e.path, "reference.t_s", "{e}");
    assert!(e.message.contains("61"), "{e}");
    // A variation of a reference key: every draw parses the table itself.
    let shifted = text.clone()
        + "\n[[montecarlo.vary]]\nkey = \"reference.t_s[0]\"\ndistribution = \"choice\"\nvalues = [0.0]\n";
    let base = Scenario::from_toml(&shifted).unwrap();
    let spec = MonteCarloSpec::from_toml(&shifted).unwrap();
    let (drawn, _) = spec.sample(&base, 5, 0).unwrap();
    assert_eq!(drawn.reference.sample(3.0), base.reference.sample(3.0));
    assert!(drawn.source.rfind("[reference]") < drawn.source.rfind("[simulation]"));
}

/// A recorded flight is noisy: the helix at 100 Hz with 5 mm of noise on each position (and
/// 1 mrad on yaw). Through every row its 4th derivative is ~10¹⁰ m/s⁴ and the start is
/// refused, naming the barriers; smoothed at τ = 0.5 s (`smoothing_s`) the reference's
/// derivatives are the helix's to a few per cent of their size, and the BLF flies it as it
/// flies the analytic helix.
#[test]
fn a_noisy_csv_flies_once_smoothed() {
    let helix = Helix::paper();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut noise = |sd: f64| {
        // xorshift, then a sum of 12 uniforms: a seeded, portable near-normal draw.
        (0..12)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64
            })
            .sum::<f64>()
            .mul_add(sd, -6.0 * sd)
    };
    let mut csv = String::from("t_s,x_m,y_m,z_m,psi_rad\n");
    for i in 0..=6000 {
        let t = i as f64 * 0.01;
        let s = helix.sample(t);
        let p = s.position[0];
        let (nx, ny, nz, npsi) = (noise(0.005), noise(0.005), noise(0.005), noise(0.001));
        writeln!(
            csv,
            "{t},{},{},{},{}",
            p[0] + nx,
            p[1] + ny,
            p[2] + nz,
            s.yaw[0] + npsi
        )
        .unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let raw = write_pair(dir.path(), CSV_SCENARIO, &csv);
    let through = Scenario::from_toml(&read_scenario_file(&raw).unwrap()).unwrap();
    let e = helictl::scenario::check_feasibility(&through).unwrap_err();
    assert!(e.to_string().contains("kb4"), "{e}");

    let smoothed_path = dir.path().join("smoothed.toml");
    std::fs::write(&smoothed_path, format!("{CSV_SCENARIO}smoothing_s = 0.5\n")).unwrap();
    let text = read_scenario_file(&smoothed_path).unwrap();
    let smoothed = Scenario::from_toml(&text).unwrap();
    for i in 0..=40 {
        let t = 10.0 + i as f64;
        let (a, b) = (helix.sample(t), smoothed.reference.sample(t));
        for k in 0..5 {
            let size = helix.radius_m * helix.angular_rate_rad_s.powi(k as i32);
            let off = (a.position[k] - b.position[k]).amax() / size;
            let limit = [2e-4, 1e-3, 1e-2, 0.1, 0.6][k];
            assert!(
                off < limit,
                "t = {t}: derivative {k} off by {off} of its size {size}"
            );
        }
    }
    let analytic =
        helictl::experiment::run_comparison(&Scenario::from_toml(PAPER_SCENARIO_TOML).unwrap())
            .unwrap();
    let flown = helictl::experiment::run_comparison(&smoothed).unwrap();
    let (a, b) = (
        &analytic.run("blf").unwrap().metrics,
        &flown.run("blf").unwrap().metrics,
    );
    assert_eq!(b.status, "completed");
    assert!(b.max_usage < 1.0, "{}", b.max_usage);
    for axis in 0..3 {
        assert!(
            (a.rmse_e1_m[axis] - b.rmse_e1_m[axis]).abs() < 0.01,
            "{:?} {:?}",
            a.rmse_e1_m,
            b.rmse_e1_m
        );
    }

    // A negative or too long time scale is refused, naming the key and its line.
    for bad in ["-0.1", "100.0"] {
        std::fs::write(
            &smoothed_path,
            format!("{CSV_SCENARIO}smoothing_s = {bad}\n"),
        )
        .unwrap();
        let e = Scenario::from_toml(&read_scenario_file(&smoothed_path).unwrap()).unwrap_err();
        assert_eq!(e.path, "reference.smoothing_s", "{e}");
    }
}
