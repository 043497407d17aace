//! `helictl run` and `helictl check`.

use super::load_scenario;
use crate::experiment::{run_to, summary_table};
use crate::math::Short;
use crate::montecarlo::MonteCarloSpec;
use crate::scenario::check_feasibility;
use crate::scenario::limits;
use anyhow::{Context, Result};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

pub(super) fn run(
    scenario: Option<PathBuf>,
    out: PathBuf,
    no_plots: bool,
    set: &[String],
    allow_large: bool,
) -> Result<ExitCode> {
    let scenario = load_scenario(scenario.as_deref(), set)?;
    limits::check_run(&scenario, scenario.run_count(), allow_large)?;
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

pub(super) fn check(path: PathBuf, set: &[String], allow_large: bool) -> Result<ExitCode> {
    let scenario = load_scenario(Some(&path), set)?;
    // What `run` refuses before it simulates, `check` refuses too.
    let work = limits::check_run(&scenario, scenario.run_count(), allow_large)?;
    let feasibility = check_feasibility(&scenario).context("scenario refused")?;
    // What `montecarlo` will read: its table, every variation against the scenario.
    let spec = MonteCarloSpec::from_toml(&scenario.source)
        .and_then(|spec| spec.check(&scenario, &scenario.source).map(|()| spec))
        .with_context(|| format!("invalid scenario {}", path.display()))?;
    let flown: Vec<String> = scenario
        .controllers
        .iter()
        .map(|c| format!("{} ({})", c.name, c.kind.label()))
        .collect();
    say!(
        "scenario `{}` is valid; it flies {}",
        scenario.name,
        flown.join(", ")
    );
    say!(
        "each of its {} runs takes up to {} integration steps and logs {} rows",
        scenario.run_count(),
        Short(work.steps),
        Short(work.rows)
    );
    for note in &scenario.notes {
        say!("  WARNING: {note}");
    }
    match scenario.first_blf() {
        Some(i) => say!("barriers at t = 0 of {}:", scenario.controllers[i].name),
        None => say!("barriers at t = 0 (no blf controller flies: reported, not required):"),
    }
    for e in &feasibility.entries {
        say!(
            "  {:<6} e(0) = {:>11.5}   kb = {:<8} usage = {:.3}",
            e.name,
            Short(e.value),
            Short(e.bound),
            Short(e.usage())
        );
    }
    if !spec.vary.is_empty() {
        let n = spec.vary.len();
        say!(
            "[montecarlo]: {n} variation{}, valid at a range's ends, a normal's mean and every \
             choice (a normal's draws searched to 6 sd either side for invalid scenarios)",
            if n == 1 { "" } else { "s" }
        );
    }
    for tail in spec.refused_tails(&scenario) {
        say!("  WARNING: {tail}");
    }
    Ok(ExitCode::SUCCESS)
}

pub(super) fn suggest(path: PathBuf, set: &[String], margin: f64) -> Result<ExitCode> {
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
                Short(e.value.abs()),
                Short(e.bound),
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
