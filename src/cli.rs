//! `helictl`, the command line: it parses arguments, calls the library, prints. [`main`] is
//! the `helictl` binary; [`main_with`] is the same command line with controller kinds of
//! one's own registered ([`Registry`]): a crate's binary that calls it flies them in `run`,
//! `montecarlo`, `plot` and `check` like the built-in ones (`examples/own_controller.rs`).

use crate::experiment::{run_to, summary_table};
use crate::model::{HelicopterParams, PlantState};
use crate::montecarlo::{Controllers, MonteCarloSpec, Shard, StudyConfig};
use crate::output::files::{read_bounded, replace_file, MAX_TABLE_BYTES};
use crate::output::{limits, transaction};
use crate::plot::plot_directory;
use crate::scenario::{
    check_feasibility, read_scenario_file, Override, Registry, Scenario, PAPER_SCENARIO_TOML,
};
use crate::sim::replay::{parse_inputs, replay, states_to_csv, Hold, ReplayIntegrator};
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Prints to standard output; a closed or full stdout loses nothing that matters (the
/// results are files), so its errors are ignored.
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

/// Prints to standard error, ignoring its errors (a closed stderr is no reason to panic).
macro_rules! tell {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr().lock(), $($arg)*);
    }};
}

/// Set by the first Ctrl-C / SIGTERM while a Monte Carlo listens: it finishes the runs in
/// flight and keeps the complete rows as a partial study.
static STOP: AtomicBool = AtomicBool::new(false);
/// A Monte Carlo is flying and listens to [`STOP`].
static LISTENING: AtomicBool = AtomicBool::new(false);

#[derive(Parser)]
#[command(
    name = "helictl",
    version,
    about = "Simulate and control a 6-DOF unmanned helicopter under full state constraints \
             (Li, Huang, Liu & Li, Aerospace 2023)"
)]
struct Cli {
    /// On error, print every cause on its own line.
    #[arg(long, short, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fly a scenario's controllers (its [[controllers]]; without them the proposed BLF
    /// controller and the baseline) on one flight (default: the paper's Section 5) and
    /// write time series, metrics and verdicts.
    ///
    /// Exit status: 0 when every run completes, 3 when a run stopped early (its data up to
    /// the stop is written), 1 on bad input.
    Run {
        /// Scenario file (TOML); omit for the paper scenario.
        scenario: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Skip the figures and the HTML report.
        #[arg(long)]
        no_plots: bool,
        /// Override a scenario key, KEY=VALUE (repeatable), e.g. --set plant.mass_kg=8.8
        /// --set controller.k[0]=0.01 --set simulation.integrator=rk4. VALUE is a TOML
        /// value (numbers, arrays, quoted strings) or else a bare string.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Fly a scenario past the limits on steps, rows and output size (see the README,
        /// "What helictl promises").
        #[arg(long)]
        allow_large: bool,
    },
    /// Redraw the figures (DIR/figures/*.png, *.svg) and DIR/report.html of a saved run.
    Plot {
        /// A directory written by `helictl run`.
        dir: PathBuf,
    },
    /// Validate a scenario (its [montecarlo] table too) and check that every barrier is
    /// feasible at t = 0 as the run's first controller evaluation sees it (sensor bias and
    /// all), without simulating. An infeasible start names every infeasible barrier.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Print a [controller.bounds] block that makes the start feasible, each infeasible
        /// bound raised to --margin × |e(0)|, and the gains Theorem 1 then needs at t = 0.
        #[arg(long)]
        suggest_bounds: bool,
        /// Margin of --suggest-bounds (> 1).
        #[arg(long, default_value_t = crate::scenario::SUGGESTED_MARGIN, requires = "suggest_bounds")]
        margin: f64,
        /// Override a scenario key, KEY=VALUE (repeatable), e.g. --set plant.mass_kg=8.8
        /// --set controller.k[0]=0.01 --set simulation.integrator=rk4. VALUE is a TOML
        /// value (numbers, arrays, quoted strings) or else a bare string.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Many runs of a scenario with the parameters its [montecarlo] table varies, in
    /// parallel; writes runs.csv, summary.json and distribution figures.
    Montecarlo(MonteCarloArgs),
    /// Join the output directories of the shards of one Monte Carlo study into the output
    /// one job writes (byte for byte, worst/ included). Refuses shards of different studies,
    /// missing, repeated, partial or damaged shards, and an output that is an input.
    Merge {
        /// Shard directories written by `helictl montecarlo --shard K/M`.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Accept missing or partial shards; the result is marked partial.
        #[arg(long)]
        partial: bool,
    },
    /// Scenario utilities.
    Scenario {
        #[command(subcommand)]
        action: ScenarioAction,
    },
    /// Drive the open-loop plant (Table 1) with logged inputs [T_M, T_T, a, b] and write
    /// its states at every input time.
    Replay(ReplayArgs),
}

#[derive(clap::Args)]
struct MonteCarloArgs {
    /// Scenario file with a [montecarlo] table.
    #[arg(required_unless_present = "resume")]
    scenario: Option<PathBuf>,
    /// Number of runs (each with the --controllers asked for).
    #[arg(long, required_unless_present = "resume")]
    runs: Option<u64>,
    /// Which of the scenario's controllers fly each run: all, or names separated by
    /// commas, e.g. blf (half the time of the pair; a controller's rows are the same
    /// either way).
    #[arg(long, default_value = "all", value_parser = Controllers::parse)]
    controllers: Controllers,
    /// Seed; run i draws from (seed, i) alone.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// This job's share, K/M: the K-th of M contiguous blocks of runs.
    #[arg(long, default_value = "1/1")]
    shard: String,
    /// Worker threads (0: all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Keep full time series, figures and report of the K worst runs.
    #[arg(long, default_value_t = 0)]
    keep: usize,
    /// Output directory (with --resume: the directory resumed, unless given).
    #[arg(long, required_unless_present = "resume")]
    out: Option<PathBuf>,
    /// Finish the partial study in DIR (left by an interrupt) with the settings it records:
    /// the result is the bytes one uninterrupted job writes.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "runs", "set"])]
    resume: Option<PathBuf>,
    /// Override a scenario key, KEY=VALUE (repeatable), e.g. --set plant.mass_kg=8.8
    /// --set controller.k[0]=0.01 --set simulation.integrator=rk4. VALUE is a TOML
    /// value (numbers, arrays, quoted strings) or else a bare string.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Fly a study past the limits on its total work (see the README).
    #[arg(long)]
    allow_large: bool,
}

fn progress_bar(n: u64) -> indicatif::ProgressBar {
    indicatif::ProgressBar::new(n).with_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} runs, {per_sec}, ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    )
}

/// Flies (or resumes) the study; the output directory and what it gave.
fn fly_study(args: &MonteCarloArgs) -> Result<(crate::montecarlo::Outcome, PathBuf)> {
    if let Some(dir) = &args.resume {
        if args.threads > limits::MAX_THREADS {
            bail!(
                "--threads {} is more than the {} allowed",
                args.threads,
                limits::MAX_THREADS
            );
        }
        let out = args.out.clone().unwrap_or_else(|| dir.clone());
        let study = crate::montecarlo::read_study(dir)?;
        let todo = {
            let r = study.shard()?.range(study.runs);
            r.end - r.start
        };
        let bar = progress_bar(todo.saturating_sub(study.completed_runs));
        let outcome = crate::montecarlo::resume_to(dir, &out, args.threads, &|k| bar.inc(k), &STOP);
        bar.finish_and_clear();
        return Ok((outcome?, out));
    }
    let (Some(path), Some(runs), Some(out)) = (&args.scenario, args.runs, &args.out) else {
        bail!("give a scenario, --runs and --out, or --resume DIR");
    };
    let text = read_scenario_file(path)?;
    let overrides = parse_overrides(&args.set)?;
    let base = Scenario::from_toml_with(&text, &overrides)
        .with_context(|| format!("invalid scenario {}", path.display()))?;
    for note in &base.notes {
        tell!("WARNING: {note}");
    }
    let spec = MonteCarloSpec::from_toml(&base.source)
        .with_context(|| format!("invalid scenario {}", path.display()))?;
    let shard = Shard::parse(&args.shard).context("--shard")?;
    let controllers = args.controllers.clone();
    let flown = {
        let r = shard.range(runs.min(limits::MAX_RUNS));
        r.end - r.start
    };
    let per_run = controllers.select(&base)?.len();
    limits::check_montecarlo(
        &base,
        runs,
        flown,
        per_run,
        args.keep,
        args.threads,
        args.allow_large,
    )?;
    let cfg = StudyConfig {
        base: &base,
        spec: &spec,
        runs,
        seed: args.seed,
        shard,
        threads: args.threads,
        controllers,
        keep: args.keep,
    };
    let bar = progress_bar(flown);
    let outcome = crate::montecarlo::fly_to(out, &cfg, &|k| bar.inc(k), &STOP);
    bar.finish_and_clear();
    Ok((outcome?, out.clone()))
}

fn montecarlo(args: MonteCarloArgs) -> Result<ExitCode> {
    let started = std::time::Instant::now();
    LISTENING.store(true, Ordering::SeqCst);
    let flown = fly_study(&args);
    LISTENING.store(false, Ordering::SeqCst);
    let (outcome, out) = flown?;
    let width = outcome
        .summary
        .controllers
        .keys()
        .map(|n| n.chars().count())
        .max()
        .unwrap_or(0)
        .max(13);
    for (name, c) in &outcome.summary.controllers {
        say!(
            "{name:<width$} runs {:>6}  completed {:>6}  success (all barriers held) {:>6.1} %  stops {:?}",
            c.runs,
            c.completed,
            100.0 * c.success_rate,
            c.stops
        );
    }
    for p in &outcome.summary.exclusive_successes {
        say!(
            "runs only {} held every barrier in: {}; only {}: {}",
            p.of,
            p.only_of,
            p.against,
            p.only_against
        );
    }
    let flown_s = started.elapsed().as_secs_f64();
    let threads = match args.threads {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        t => t,
    };
    say!(
        "flew {} controller runs in {flown_s:.2} s on {threads} thread(s): {:.0} per minute",
        outcome.study.rows,
        outcome.study.rows as f64 / flown_s.max(1e-9) * 60.0
    );
    if !outcome.kept.is_empty() {
        say!(
            "kept the worst runs {:?} in {}",
            outcome.kept,
            out.join("worst").display()
        );
    }
    if !outcome.study.complete {
        tell!(
            "interrupted: the first {} runs of the share are in {} as a partial study; finish it with `helictl montecarlo --resume {}`",
            outcome.study.completed_runs,
            out.display(),
            out.display()
        );
        return Ok(ExitCode::from(130));
    }
    say!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

#[derive(clap::Args)]
struct ReplayArgs {
    /// Input CSV: t_s,T_M_N,T_T_N,a_rad,b_rad[,d1x_m_s2,…,d2z_N_m]; `#` comments.
    input: PathBuf,
    /// Initial state x,y,z,vx,vy,vz,phi,theta,psi,p,q,r (SI units).
    #[arg(long, allow_hyphen_values = true)]
    x0: String,
    /// Output CSV of states (`-`: standard output). An existing file is replaced
    /// atomically; anything else there (a link, FIFO, device) is refused.
    #[arg(long)]
    out: PathBuf,
    /// Inputs between rows: zero-order hold or linear interpolation.
    #[arg(long, value_enum, default_value_t = HoldArg::Zoh)]
    hold: HoldArg,
    /// Integrator.
    #[arg(long, value_enum, default_value_t = IntegratorArg::Dop853)]
    integrator: IntegratorArg,
    /// RK4 substeps per input interval.
    #[arg(long, default_value_t = 10)]
    substeps: u32,
    /// Dop853 relative tolerance.
    #[arg(long, default_value_t = 1e-12)]
    rtol: f64,
    /// Dop853 absolute tolerance.
    #[arg(long, default_value_t = 1e-12)]
    atol: f64,
    /// Plant force model.
    #[arg(long, value_enum, default_value_t = ForceArg::Simplified)]
    force_model: ForceArg,
    /// Replay past the limit on RK4 steps (rows × substeps).
    #[arg(long)]
    allow_large: bool,
}

#[derive(Subcommand)]
enum ScenarioAction {
    /// Print the paper scenario (TOML, every key documented) to copy and edit.
    Show,
}

#[derive(Clone, Copy, ValueEnum)]
enum HoldArg {
    Zoh,
    Linear,
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Dop853,
    Rk4,
}

#[derive(Clone, Copy, ValueEnum)]
enum ForceArg {
    Simplified,
    Flapping,
}

fn parse_overrides(set: &[String]) -> Result<Vec<Override>> {
    set.iter()
        .map(|o| Override::parse(o).with_context(|| format!("--set {o}")))
        .collect()
}

fn load_scenario(path: Option<&Path>, set: &[String]) -> Result<Scenario> {
    let overrides = parse_overrides(set)?;
    match path {
        None => Ok(Scenario::from_toml_with(PAPER_SCENARIO_TOML, &overrides)
            .context("invalid paper scenario with --set")?),
        Some(p) => {
            let text = read_scenario_file(p)?;
            Scenario::from_toml_with(&text, &overrides)
                .with_context(|| format!("invalid scenario {}", p.display()))
        }
    }
}

fn parse_x0(text: &str) -> Result<PlantState> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--x0 {text:?}: expected 12 comma-separated numbers"))?;
    if values.len() != 12 {
        bail!(
            "--x0 needs 12 values x,y,z,vx,vy,vz,phi,theta,psi,p,q,r, got {}",
            values.len()
        );
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        bail!("--x0 value {} ({}) is not finite", i + 1, values[i]);
    }
    Ok(PlantState::from_slice(&values))
}

fn run(
    scenario: Option<PathBuf>,
    out: PathBuf,
    no_plots: bool,
    set: &[String],
    allow_large: bool,
) -> Result<ExitCode> {
    let scenario = load_scenario(scenario.as_deref(), set)?;
    let runs = scenario.controllers.len() + usize::from(scenario.sampled_comparison.is_some());
    limits::check_run(&scenario, runs, allow_large)?;
    let comparison = run_to(&scenario, &out, !no_plots)
        .with_context(|| format!("run refused or outputs not written to {}", out.display()))?;
    let _ = write!(std::io::stdout().lock(), "{}", summary_table(&comparison));
    if !no_plots {
        say!(
            "\nwrote the figures to {} and {}",
            out.join("figures").display(),
            out.join("report.html").display()
        );
    }
    say!("\nwrote {}", out.display());
    let stopped = comparison
        .runs
        .iter()
        .any(|r| r.metrics.stop_time_s.is_some());
    Ok(if stopped {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}

fn check(path: PathBuf, set: &[String]) -> Result<ExitCode> {
    let scenario = load_scenario(Some(&path), set)?;
    let feasibility = check_feasibility(&scenario).context("scenario refused")?;
    // What `montecarlo` will read: its table, every variation against the scenario.
    let spec = MonteCarloSpec::from_toml(&scenario.source)
        .and_then(|spec| spec.check(&scenario, &scenario.source).map(|()| spec))
        .with_context(|| format!("invalid scenario {}", path.display()))?;
    say!("scenario `{}` is valid; barriers at t = 0:", scenario.name);
    for note in &scenario.notes {
        say!("  WARNING: {note}");
    }
    for e in &feasibility.entries {
        say!(
            "  {:<6} e(0) = {:>11.5}   kb = {:<8} usage = {:.3}",
            e.name,
            e.value,
            e.bound,
            e.usage()
        );
    }
    if !spec.vary.is_empty() {
        say!(
            "[montecarlo]: {} variations, each valid at every value it can take",
            spec.vary.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn suggest(path: PathBuf, set: &[String], margin: f64) -> Result<ExitCode> {
    let scenario = load_scenario(Some(&path), set)?;
    let start = crate::scenario::start(&scenario, margin).context("scenario refused")?;
    if start.infeasible.is_empty() {
        say!(
            "every barrier of `{}` is feasible at t = 0; no bound to raise",
            scenario.name
        );
    } else {
        say!("infeasible at t = 0 (each with the bounds before it raised):");
        for e in &start.infeasible {
            say!(
                "  {:<6} |e(0)| = {:.6}  kb = {}  ({})",
                e.name,
                e.value.abs(),
                e.bound,
                e.bound_path
            );
        }
        let b = &start.bounds;
        say!("\n# feasible at t = 0 with margin {margin}: paste into the scenario");
        say!("[controller.bounds]");
        say!("kb1_m = {:?}", b.kb1_m);
        say!("kb2_m_s = {:?}", b.kb2_m_s);
        say!("kb3_m_s2 = {:?}", b.kb3_m_s2);
        say!("kb4_m_s3 = {:?}", b.kb4_m_s3);
        say!("kb5_rad = {:?}", b.kb5_rad);
        say!("kb6_rad_s = {:?}", b.kb6_rad_s);
    }
    let errors: Vec<f64> = start.entries.iter().map(|e| e.value).collect();
    let errors: [f64; 14] = errors.try_into().unwrap_or([f64::NAN; 14]);
    let need = crate::output::metrics::theorem1_need(&start.bounds.to_array(), &errors);
    let k = scenario.controller.gains.k;
    say!("\nTheorem 1 at t = 0 with these bounds needs k_j ≥ 1/(kb_j² − e_j(0)²):");
    for j in 0..6 {
        say!(
            "  k{} ≥ {:.4e}  (the scenario has {}{})",
            j + 1,
            need[j],
            k[j],
            if k[j] >= need[j] { "" } else { ": too small" }
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn integrator_of(arg: IntegratorArg, rtol: f64, atol: f64, substeps: u32) -> ReplayIntegrator {
    match arg {
        IntegratorArg::Dop853 => ReplayIntegrator::Dop853 { rtol, atol },
        IntegratorArg::Rk4 => ReplayIntegrator::Rk4 { substeps },
    }
}

fn run_replay(args: ReplayArgs) -> Result<ExitCode> {
    let ReplayArgs {
        input,
        x0,
        out,
        hold,
        integrator,
        substeps,
        rtol,
        atol,
        force_model,
        allow_large,
    } = args;
    let x0 = parse_x0(&x0)?;
    if !(1e-15..=0.1).contains(&rtol) {
        bail!("--rtol {rtol:e} must be within [1e-15, 0.1]");
    }
    if !(1e-300..=1e3).contains(&atol) {
        bail!("--atol {atol:e} must be within [1e-300, 1e3]");
    }
    if substeps == 0 {
        bail!("--substeps must be ≥ 1");
    }
    if out != Path::new("-") {
        if let Ok(m) = std::fs::symlink_metadata(&out) {
            if !m.file_type().is_file() {
                bail!(
                    "--out {}: it exists and is not a regular file (a link, FIFO, device or directory); name another file, or - for standard output",
                    out.display()
                );
            }
        }
    }
    let text = read_bounded(&input, MAX_TABLE_BYTES)?;
    let rows = parse_inputs(&text).with_context(|| format!("{}", input.display()))?;
    if let ReplayIntegrator::Rk4 { .. } = integrator_of(integrator, rtol, atol, substeps) {
        limits::check_replay(rows.len(), substeps, allow_large)?;
    }
    let params = HelicopterParams {
        force_model: match force_model {
            ForceArg::Simplified => crate::model::ForceModel::Simplified,
            ForceArg::Flapping => crate::model::ForceModel::Flapping,
        },
        ..HelicopterParams::default()
    };
    let hold = match hold {
        HoldArg::Zoh => Hold::Zoh,
        HoldArg::Linear => Hold::Linear,
    };
    let integrator = integrator_of(integrator, rtol, atol, substeps);
    let result = replay(&params, &x0, &rows, hold, integrator);
    let csv = states_to_csv(&result.states)?;
    if out == Path::new("-") {
        // Standard output: a closed pipe ends the output, quietly.
        let _ = std::io::stdout().lock().write_all(&csv);
    } else {
        replace_file(&out, &csv)?;
    }
    match result.stopped {
        None => {
            if out != Path::new("-") {
                say!("wrote {} states to {}", result.states.len(), out.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Some((t, reason)) => {
            tell!(
                "error: replay stopped at t = {t} s: {reason}; the {} states before it are in {}",
                result.states.len(),
                out.display()
            );
            Ok(ExitCode::from(3))
        }
    }
}

/// Ctrl-C / SIGTERM: a listening Monte Carlo finishes its runs in flight and keeps the
/// complete rows (the first signal); otherwise, or at a second signal, every output being
/// written is abandoned (its directory keeps its previous result) and helictl exits.
fn on_interrupt() {
    if LISTENING.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
        tell!("\ninterrupted: finishing the runs in flight to keep a partial study (Ctrl-C again to abandon it)");
        return;
    }
    transaction::abandon_all();
    tell!("\ninterrupted: nothing was changed in the output directory being written");
    std::process::exit(130);
}

/// A write past RLIMIT_FSIZE fails with EFBIG (reported, cleaned up) instead of killing
/// the process midway: SIGXFSZ is ignored. The crate's one `unsafe` block.
#[allow(unsafe_code)]
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to "ignore" has no preconditions.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// The `helictl` command line, with the built-in controller kinds.
pub fn main() -> ExitCode {
    main_with(Registry::new())
}

/// The `helictl` command line with the kinds of `registry` besides the built-in ones
/// (scenarios name them in `[[controllers]]`, `kind = "..."`).
pub fn main_with(registry: Registry) -> ExitCode {
    if let Err(e) = registry.install() {
        tell!("error: {e}");
        return ExitCode::FAILURE;
    }
    let cli = Cli::parse();
    let _ = ctrlc::set_handler(on_interrupt);
    ignore_file_size_signal();
    let verbose = cli.verbose;
    let result = match cli.command {
        Command::Run {
            scenario,
            out,
            no_plots,
            set,
            allow_large,
        } => run(scenario, out, no_plots, &set, allow_large),
        Command::Plot { dir } => plot_directory(&dir).map(|figures| {
            say!(
                "wrote {} figures and {}",
                figures.len(),
                dir.join("report.html").display()
            );
            ExitCode::SUCCESS
        }),
        Command::Check {
            scenario,
            set,
            suggest_bounds,
            margin,
        } => {
            if suggest_bounds {
                suggest(scenario, &set, margin)
            } else {
                check(scenario, &set)
            }
        }
        Command::Scenario {
            action: ScenarioAction::Show,
        } => {
            let _ = write!(std::io::stdout().lock(), "{PAPER_SCENARIO_TOML}");
            Ok(ExitCode::SUCCESS)
        }
        Command::Replay(args) => run_replay(args),
        Command::Montecarlo(args) => montecarlo(args),
        Command::Merge { dirs, out, partial } => crate::montecarlo::merge_to(&dirs, &out, partial)
            .map(|merged| {
                say!(
                    "merged {} runs ({} rows) into {}{}",
                    merged.study.completed_runs,
                    merged.study.rows,
                    out.display(),
                    if merged.study.complete {
                        String::new()
                    } else {
                        format!(
                            " — a PARTIAL study (missing shards {:?})",
                            merged.missing_shards
                        )
                    }
                );
                ExitCode::SUCCESS
            }),
    };
    if result.is_err() && transaction::abandoned() {
        // An interrupt abandoned the output and this failure is its consequence: the
        // handler owns the exit (its message, code 130); give it a moment, then exit so.
        std::thread::sleep(std::time::Duration::from_secs(2));
        return ExitCode::from(130);
    }
    match result {
        Ok(code) => code,
        Err(e) if verbose => {
            tell!("error: {e}");
            for cause in e.chain().skip(1) {
                tell!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
        Err(e) => {
            tell!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
