//! `helictl`, the command line: it parses arguments, calls the library, prints. [`main`] is
//! the `helictl` binary; [`main_with`] is the same command line with controller kinds of
//! one's own registered ([`Registry`]): a crate's binary that calls it flies them in `run`,
//! `montecarlo`, `plot` and `check` like the built-in ones (`examples/own_controller.rs`).

use crate::math::Brief;
use crate::output::transaction;
use crate::plot::plot_directory;
use crate::scenario::{read_scenario_file, Override, Registry, Scenario, PAPER_SCENARIO_TOML};
use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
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

mod montecarlo;
mod replay;
mod run;

use montecarlo::{montecarlo, MonteCarloArgs};
use replay::{run_replay, ReplayArgs};
use run::{check, run, suggest};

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
    /// all), without simulating. An infeasible start names every infeasible barrier; a run
    /// past the limits on steps, rows and output size is refused as `run` refuses it.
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
        /// Accept a scenario past the limits on steps, rows and output size, as `run
        /// --allow-large` does (without it, `check` refuses what `run` would refuse).
        #[arg(long)]
        allow_large: bool,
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

#[derive(Subcommand)]
enum ScenarioAction {
    /// Print the paper scenario (TOML, every key documented) to copy and edit.
    Show,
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

/// Ctrl-C / SIGTERM: a listening Monte Carlo finishes its batches in flight and keeps the
/// complete rows (the first signal); otherwise, or at a second signal, every output being
/// written is abandoned (its directory keeps its previous result) and helictl exits.
fn on_interrupt() {
    if LISTENING.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
        tell!("\ninterrupted: finishing the batches in flight to keep a partial study (Ctrl-C again to abandon it)");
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
            allow_large,
        } => {
            if suggest_bounds {
                suggest(scenario, &set, margin)
            } else {
                check(scenario, &set, allow_large)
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
    if result.is_err() && crate::files::abandoned() {
        // An interrupt abandoned the output and this failure is its consequence: the
        // handler owns the exit (its message, code 130); give it a moment, then exit so.
        std::thread::sleep(std::time::Duration::from_secs(2));
        return ExitCode::from(130);
    }
    match result {
        Ok(code) => code,
        // Brief: a megabyte-long key or cell echoed back is cut, not printed whole.
        Err(e) if verbose => {
            tell!("error: {}", Brief(&e.to_string()));
            for cause in e.chain().skip(1) {
                tell!("  caused by: {}", Brief(&cause.to_string()));
            }
            ExitCode::FAILURE
        }
        Err(e) => {
            tell!("error: {}", Brief(&format!("{e:#}")));
            ExitCode::FAILURE
        }
    }
}
