//! One controller on the paper scenario, 60 s, no log, repeated: a steady target for a
//! profiler (`perf record`, `valgrind --tool=callgrind`). Prints the best wall time of N runs.
//!
//! `cargo run --release --example profile_run -- rk4 20` (RK4 1 kHz, sampled-data) or
//! `-- dop 5` (Dop853 rtol = atol = 1e-9); a third argument `baseline` runs the baseline.
//! `-- mc 5`: the first `LANES` draws of `scenarios/montecarlo-paper.toml` (or of the file
//! `HELICTL_PROFILE_SCENARIO` names), BLF (or the baseline: `-- mc 5 baseline`), in SIMD lanes
//! with their metrics (as a Monte Carlo batch runs them; `HELICTL_PROFILE_LOG_S` overrides
//! the scenario's log interval; `HELICTL_PROFILE_NO_TABLE=1` leaves out the time grid's
//! trigonometry table a Monte Carlo shares between its batches).
//! `HELICTL_PROFILE_LOG_S=0.01` logs every 10 ms (default: only at the end).
//! `-- ratio 10`: the realistic Monte Carlo's rate as a fraction of the paper's (#16): eight
//! baseline runs of each (`benches/realistic.toml` appended to the paper Monte Carlo, as
//! `cargo bench` flies them), alternated ten times in one process on one thread, so that a
//! shared machine's drift slows both alike; prints each one's best and their ratio.

use helictl::experiment::{proposed_controller, run_controller};
use helictl::scenario::Scenario;
use helictl::sim::{Integrator, SimulationSettings};
fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    if which == "mc" {
        return monte_carlo_batch(n);
    }
    if which == "ratio" {
        return realistic_ratio(n);
    }
    let mut s = Scenario::paper();
    s.simulation = SimulationSettings {
        horizon_s: 60.0,
        output_interval_s: std::env::var("HELICTL_PROFILE_LOG_S")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(60.0),
        integrator: if which == "dop" {
            Integrator::Dop853 {
                rtol: 1e-9,
                atol: 1e-9,
                max_steps: 10_000_000,
            }
        } else {
            Integrator::Rk4 {
                step_s: 1e-3,
                controller_period_steps: Some(1),
                delay_samples: 0,
            }
        },
    };
    let baseline = std::env::args().nth(3).is_some_and(|a| a == "baseline");
    let c = if baseline {
        helictl::experiment::baseline_controller(&s)
    } else {
        proposed_controller(&s)
    };
    let mut ev = 0;
    let mut steps = 0;
    let mut best = std::time::Duration::MAX;
    for _ in 0..n {
        let t = std::time::Instant::now();
        let r = run_controller(&s, &c);
        best = best.min(t.elapsed());
        ev = r.rhs_evaluations;
        steps = r.steps;
    }
    println!(
        "best {:?} per run, {} evals, {} accepted steps",
        best, ev, steps
    );
}

fn monte_carlo_batch(n: usize) {
    use helictl::montecarlo::MonteCarloSpec;
    let path = std::env::var("HELICTL_PROFILE_SCENARIO").unwrap_or_else(|_| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/montecarlo-paper.toml"
        )
        .into()
    });
    let text = std::fs::read_to_string(&path).expect("a Monte Carlo scenario");
    let base = Scenario::from_toml(&text).expect("a valid scenario");
    let spec = MonteCarloSpec::from_toml(&text).expect("a valid Monte Carlo spec");
    let log_s: Option<f64> = std::env::var("HELICTL_PROFILE_LOG_S")
        .ok()
        .and_then(|v| v.parse().ok());
    let draws: Vec<Scenario> = (0..helictl::sim::lanes::LANES as u64)
        .map(|i| {
            let mut s = spec.sample(&base, 1, i).expect("a draw").0;
            if let Some(interval) = log_s {
                s.simulation.output_interval_s = interval;
            }
            s
        })
        .collect();
    let baseline = std::env::args().nth(3).is_some_and(|a| a == "baseline");
    let blf: Vec<_> = draws
        .iter()
        .map(|s| {
            if baseline {
                helictl::experiment::baseline_controller(s)
            } else {
                proposed_controller(s)
            }
        })
        .collect();
    // The time grid's trigonometry table, built once as a Monte Carlo builds it
    // (`HELICTL_PROFILE_NO_TABLE=1`: each batch computes its own).
    let bank = helictl::disturbance::SinusoidBank::new(&draws[0].disturbance.sinusoids);
    let table = std::env::var_os("HELICTL_PROFILE_NO_TABLE")
        .is_none()
        .then(|| {
            helictl::sim::lanes::TimeTable::new(
                &draws[0].simulation,
                &draws[0].reference,
                bank.frequencies(),
            )
        })
        .flatten();
    let mut best = std::time::Duration::MAX;
    for _ in 0..n {
        let t = std::time::Instant::now();
        let metrics = helictl::experiment::run_metrics_lanes(
            std::array::from_fn(|i| &draws[i]),
            std::array::from_fn(|i| &blf[i] as &dyn helictl::control::Controller),
            table.as_ref(),
        );
        best = best.min(t.elapsed());
        assert!(metrics.is_some(), "the draws run in lanes");
    }
    println!("best {best:?} per batch of {} runs", draws.len());
}

fn realistic_ratio(n: usize) {
    use helictl::montecarlo::{run, Controllers, MonteCarloSpec, StudyConfig};
    let root = env!("CARGO_MANIFEST_DIR");
    let paper = std::fs::read_to_string(format!("{root}/scenarios/montecarlo-paper.toml"))
        .expect("the paper Monte Carlo");
    let realistic = format!("{paper}{}", include_str!("../benches/realistic.toml"));
    let study = |text: &str| {
        let base = Scenario::from_toml(text).expect("a valid scenario");
        let spec = MonteCarloSpec::from_toml(text).expect("a valid Monte Carlo spec");
        (base, spec)
    };
    let studies = [study(&paper), study(&realistic)];
    let eight_runs_ms = |(base, spec): &(Scenario, MonteCarloSpec)| {
        let cfg = StudyConfig {
            threads: 1,
            controllers: Controllers::Named(vec!["backstepping".into()]),
            ..StudyConfig::new(base, spec, 8, 1)
        };
        let t = std::time::Instant::now();
        std::hint::black_box(run(&cfg, &|| {}).expect("the study flies"));
        t.elapsed().as_secs_f64() * 1e3
    };
    let mut best = [f64::INFINITY; 2];
    for _ in 0..n {
        for (b, s) in best.iter_mut().zip(&studies) {
            *b = b.min(eight_runs_ms(s));
        }
    }
    println!(
        "8 runs, best of {n} alternated: paper {:.1} ms, realistic {:.1} ms; the realistic rate {:.3}x the paper's",
        best[0],
        best[1],
        best[0] / best[1]
    );
}
