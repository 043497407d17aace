//! One controller on the paper scenario, 60 s, no log, repeated: a steady target for a
//! profiler (`perf record`, `valgrind --tool=callgrind`). Prints the best wall time of N runs.
//!
//! `cargo run --release --example profile_run -- rk4 20` (RK4 1 kHz, sampled-data) or
//! `-- dop 5` (Dop853 rtol = atol = 1e-9); a third argument `baseline` runs the baseline.
//! `HELICTL_PROFILE_LOG_S=0.01` logs every 10 ms (default: only at the end).

use helictl::experiment::{proposed_controller, run_controller};
use helictl::scenario::Scenario;
use helictl::sim::{Integrator, SimulationSettings};
fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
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
