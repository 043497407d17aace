//! `helictl montecarlo`: a study flown into its directory, with a progress bar, the
//! summary printed, and Ctrl-C keeping the complete rows.

use super::{parse_overrides, LISTENING, STOP};
use crate::montecarlo::{Controllers, MonteCarloSpec, Shard, StudyConfig};
use crate::scenario::limits;
use crate::scenario::{read_scenario_file, Scenario};
use anyhow::{bail, Context, Result};

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::Ordering;

#[derive(clap::Args)]
pub(super) struct MonteCarloArgs {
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
    for tail in spec.refused_tails(&base) {
        tell!("WARNING: {tail}");
    }
    let shard = Shard::parse(&args.shard).context("--shard")?;
    let controllers = args.controllers.clone();
    let flown = {
        let r = shard.range(runs.min(limits::MAX_RUNS));
        r.end - r.start
    };
    let per_run = controllers.select(&base)?.len();
    let bounds = spec.work_bounds(&base);
    limits::check_montecarlo(
        bounds.iter().map(|(name, s)| (name.as_str(), s.as_ref())),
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

pub(super) fn montecarlo(args: MonteCarloArgs) -> Result<ExitCode> {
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
    let threads = crate::montecarlo::threads_for(args.threads);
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
