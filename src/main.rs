//! `helictl`: the command line. It parses arguments, calls the library, prints.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use helictl::experiment::{run_comparison_to, summary_table};
use helictl::model::{HelicopterParams, PlantState};
use helictl::montecarlo::{Controllers, MonteCarloSpec, Shard};
use helictl::output::files::{check_run_directory, remove_in_flight, write_atomic};
use helictl::plot::plot_directory;
use helictl::scenario::{check_feasibility, Override, Scenario, PAPER_SCENARIO_TOML};
use helictl::sim::replay::{parse_inputs, replay, states_to_csv, Hold, ReplayIntegrator};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    /// Run the proposed BLF controller and the baseline on a scenario (default: the
    /// paper's Section 5) and write time series, metrics and verdicts.
    ///
    /// Exit status: 0 when both runs complete, 3 when a run stopped early (its data up to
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
    },
    /// Redraw the figures (DIR/figures/*.png, *.svg) and DIR/report.html of a saved run.
    Plot {
        /// A directory written by `helictl run`.
        dir: PathBuf,
    },
    /// Validate a scenario and check that every barrier is feasible at t = 0, without
    /// simulating.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Override a scenario key, KEY=VALUE (repeatable), e.g. --set plant.mass_kg=8.8
        /// --set controller.k[0]=0.01 --set simulation.integrator=rk4. VALUE is a TOML
        /// value (numbers, arrays, quoted strings) or else a bare string.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Many runs of a scenario with the parameters its [montecarlo] table varies, in
    /// parallel; writes runs.csv, summary.json and distribution figures.
    Montecarlo(MonteCarloArgs),
    /// Join the output directories of Monte Carlo shards into one.
    Merge {
        /// Shard directories written by `helictl montecarlo --shard K/M`.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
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

#[derive(Clone, Copy, ValueEnum)]
enum ControllersArg {
    Both,
    Blf,
    Backstepping,
}

#[derive(clap::Args)]
struct MonteCarloArgs {
    /// Scenario file with a [montecarlo] table.
    scenario: PathBuf,
    /// Number of runs (each with the --controllers asked for).
    #[arg(long)]
    runs: u64,
    /// Which controllers fly each run: both (the comparison), blf or backstepping alone
    /// (half the time; a controller's rows are the same either way).
    #[arg(long, value_enum, default_value = "both")]
    controllers: ControllersArg,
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
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Override a scenario key, KEY=VALUE (repeatable), e.g. --set plant.mass_kg=8.8
    /// --set controller.k[0]=0.01 --set simulation.integrator=rk4. VALUE is a TOML
    /// value (numbers, arrays, quoted strings) or else a bare string.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

fn parse_shard(text: &str) -> Result<Shard> {
    let (k, m) = text
        .split_once('/')
        .with_context(|| format!("--shard {text:?}: expected K/M, e.g. 2/8"))?;
    let (index, count): (u64, u64) = (
        k.trim()
            .parse()
            .with_context(|| format!("--shard {text:?}: K is not a number"))?,
        m.trim()
            .parse()
            .with_context(|| format!("--shard {text:?}: M is not a number"))?,
    );
    if count == 0 || index == 0 || index > count {
        bail!("--shard {text:?}: need 1 ≤ K ≤ M");
    }
    Ok(Shard { index, count })
}

fn montecarlo(args: MonteCarloArgs) -> Result<ExitCode> {
    let text = std::fs::read_to_string(&args.scenario)
        .with_context(|| format!("cannot read scenario {}", args.scenario.display()))?;
    let overrides = parse_overrides(&args.set)?;
    let base = Scenario::from_toml_with(&text, &overrides)
        .with_context(|| format!("invalid scenario {}", args.scenario.display()))?;
    let spec = MonteCarloSpec::from_toml(&base.source)
        .with_context(|| format!("invalid scenario {}", args.scenario.display()))?;
    let shard = parse_shard(&args.shard)?;
    if args.runs == 0 {
        bail!("--runs must be ≥ 1");
    }
    check_run_directory(&args.out)?;
    let n = shard.range(args.runs).count() as u64;
    let bar = indicatif::ProgressBar::new(n).with_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} runs, {per_sec}, ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let controllers = match args.controllers {
        ControllersArg::Both => Controllers::Both,
        ControllersArg::Blf => Controllers::Proposed,
        ControllersArg::Backstepping => Controllers::Baseline,
    };
    let started = std::time::Instant::now();
    let rows = helictl::montecarlo::run_controllers(
        &base,
        &spec,
        args.runs,
        args.seed,
        shard,
        args.threads,
        controllers,
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    let flown_s = started.elapsed().as_secs_f64();
    let summary = helictl::montecarlo::write_outputs(&args.out, &rows)?;
    let kept =
        helictl::montecarlo::keep_worst(&args.out, &base, &spec, args.seed, &rows, args.keep)?;
    for (name, c) in &summary.controllers {
        println!(
            "{name:<13} runs {:>6}  completed {:>6}  success (all barriers held) {:>6.1} %  stops {:?}",
            c.runs,
            c.completed,
            100.0 * c.success_rate,
            c.stops
        );
    }
    let threads = match args.threads {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        t => t,
    };
    println!(
        "flew {} controller runs in {flown_s:.2} s on {threads} thread(s): {:.0} per minute",
        rows.len(),
        rows.len() as f64 / flown_s.max(1e-9) * 60.0
    );
    if !kept.is_empty() {
        println!(
            "kept the worst runs {kept:?} in {}",
            args.out.join("worst").display()
        );
    }
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

#[derive(clap::Args)]
struct ReplayArgs {
    /// Input CSV: t_s,T_M_N,T_T_N,a_rad,b_rad[,d1x_m_s2,…,d2z_N_m]; `#` comments.
    input: PathBuf,
    /// Initial state x,y,z,vx,vy,vz,phi,theta,psi,p,q,r (SI units).
    #[arg(long, allow_hyphen_values = true)]
    x0: String,
    /// Output CSV of states.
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
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read scenario {}", p.display()))?;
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
) -> Result<ExitCode> {
    let scenario = load_scenario(scenario.as_deref(), set)?;
    check_run_directory(&out)?;
    let comparison = run_comparison_to(&scenario, &out)
        .with_context(|| format!("run refused or outputs not written to {}", out.display()))?;
    print!("{}", summary_table(&comparison));
    if !no_plots {
        let figures = plot_directory(&out)?;
        println!(
            "\nwrote {} figures to {} and {}",
            figures.len(),
            out.join("figures").display(),
            out.join("report.html").display()
        );
    }
    println!("\nwrote {}", out.display());
    let stopped = comparison.proposed.metrics.stop_time_s.is_some()
        || comparison.baseline.metrics.stop_time_s.is_some();
    Ok(if stopped {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
    })
}

fn check(path: PathBuf, set: &[String]) -> Result<ExitCode> {
    let scenario = load_scenario(Some(&path), set)?;
    let feasibility = check_feasibility(&scenario).context("scenario refused")?;
    println!("scenario `{}` is valid; barriers at t = 0:", scenario.name);
    for e in &feasibility.entries {
        println!(
            "  {:<6} e(0) = {:>11.5}   kb = {:<8} usage = {:.3}",
            e.name,
            e.value,
            e.bound,
            e.usage()
        );
    }
    Ok(ExitCode::SUCCESS)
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
    } = args;
    let x0 = parse_x0(&x0)?;
    if !(rtol > 0.0 && atol > 0.0) {
        bail!("--rtol and --atol must be > 0");
    }
    if substeps == 0 {
        bail!("--substeps must be ≥ 1");
    }
    let text = std::fs::read_to_string(&input)
        .with_context(|| format!("cannot read {}", input.display()))?;
    let rows = parse_inputs(&text).with_context(|| format!("{}", input.display()))?;
    let params = HelicopterParams {
        force_model: match force_model {
            ForceArg::Simplified => helictl::model::ForceModel::Simplified,
            ForceArg::Flapping => helictl::model::ForceModel::Flapping,
        },
        ..HelicopterParams::default()
    };
    let hold = match hold {
        HoldArg::Zoh => Hold::Zoh,
        HoldArg::Linear => Hold::Linear,
    };
    let integrator = match integrator {
        IntegratorArg::Dop853 => ReplayIntegrator::Dop853 { rtol, atol },
        IntegratorArg::Rk4 => ReplayIntegrator::Rk4 { substeps },
    };
    let result = replay(&params, &x0, &rows, hold, integrator);
    write_atomic(&out, &states_to_csv(&result.states)?)
        .with_context(|| format!("cannot write {}", out.display()))?;
    match result.stopped {
        None => {
            println!("wrote {} states to {}", result.states.len(), out.display());
            Ok(ExitCode::SUCCESS)
        }
        Some((t, reason)) => {
            eprintln!(
                "error: replay stopped at t = {t} s: {reason}; the {} states before it are in {}",
                result.states.len(),
                out.display()
            );
            Ok(ExitCode::from(3))
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Ctrl-C / SIGTERM: finished files are complete (written atomically); remove the ones
    // still in flight and stop.
    let _ = ctrlc::set_handler(|| {
        remove_in_flight();
        eprintln!("interrupted: files already written are complete; nothing half-written is left");
        std::process::exit(130);
    });
    let verbose = cli.verbose;
    let result = match cli.command {
        Command::Run {
            scenario,
            out,
            no_plots,
            set,
        } => run(scenario, out, no_plots, &set),
        Command::Plot { dir } => plot_directory(&dir).map(|figures| {
            println!(
                "wrote {} figures and {}",
                figures.len(),
                dir.join("report.html").display()
            );
            ExitCode::SUCCESS
        }),
        Command::Check { scenario, set } => check(scenario, &set),
        Command::Scenario {
            action: ScenarioAction::Show,
        } => {
            print!("{PAPER_SCENARIO_TOML}");
            Ok(ExitCode::SUCCESS)
        }
        Command::Replay(args) => run_replay(args),
        Command::Montecarlo(args) => montecarlo(args),
        Command::Merge { dirs, out } => helictl::montecarlo::merge(&dirs)
            .and_then(|rows| {
                check_run_directory(&out)?;
                helictl::montecarlo::write_outputs(&out, &rows)
            })
            .map(|summary| {
                println!("merged {} runs into {}", summary.runs, out.display());
                ExitCode::SUCCESS
            }),
    };
    match result {
        Ok(code) => code,
        Err(e) if verbose => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
