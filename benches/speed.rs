//! Speed of the controller core and of whole runs (criterion). `cargo bench`.
//!
//! Ratios to quote are printed by criterion side by side: the controller step against one
//! `sin_cos` (the floor of the trigonometry it needs), and whole runs against the number of
//! right-hand-side evaluations they make.

use criterion::{criterion_group, criterion_main, Criterion};
use helictl::control::Controller;
use helictl::experiment::{closed_loop, proposed_controller, run_controller};
use helictl::model::rotor::rotor_inputs_for_torque;
use helictl::reference::Reference;
use helictl::scenario::Scenario;
use helictl::sim::{Integrator, SimulationSettings};
use std::hint::black_box;

fn scenario_with(integrator: Integrator, output_interval_s: f64) -> Scenario {
    let mut s = Scenario::paper();
    s.simulation = SimulationSettings {
        horizon_s: 60.0,
        output_interval_s,
        integrator,
    };
    s
}

const RK4_1KHZ: Integrator = Integrator::Rk4 {
    step_s: 1e-3,
    controller_period_steps: Some(1),
    delay_samples: 0,
};

fn core(c: &mut Criterion) {
    let scenario = Scenario::paper();
    let controller = proposed_controller(&scenario);
    let run = run_controller(&scenario, &controller);
    let mid = run.samples[1000];
    let (m, state) = helictl::sim::closed_loop::unpack(&mid.state);
    let reference = scenario.reference.sample(mid.t_s);
    let cl = closed_loop(&scenario, &controller);
    let mut g = c.benchmark_group("core");
    g.bench_function("sin_cos (floor unit, libm as used)", |b| {
        b.iter(|| black_box(helictl::math::sin_cos(black_box(0.37f64))))
    });
    // The transcendental work one RK4 evaluation cannot avoid: the attitude's three sin_cos
    // (shared by controller and plant), half of the time-only signals (RK4 meets each time
    // twice: the helix's two sin_cos and the disturbance's four sines, one per distinct
    // frequency of its six terms) and two square roots.
    g.bench_function("trig + sqrt floor of one RK4 evaluation", |b| {
        use helictl::math::{sin, sin_cos, sqrt};
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            let x = black_box(0.1 + f64::from(k % 64) * 1e-3);
            let t = black_box(12.0 + f64::from(k % 64) * 1e-3);
            let a = sin_cos(x).0 + sin_cos(x * 0.5).1 + sin_cos(x * 0.3).0;
            let time = if k.is_multiple_of(2) {
                sin_cos(0.2 * t).0
                    + sin_cos(0.1 * t).1
                    + sin(0.5 * t)
                    + sin(0.4 * t)
                    + sin(0.6 * t)
                    + sin(0.45 * t)
            } else {
                0.0
            };
            black_box(a + time + sqrt(40.0 + x) + sqrt(41.0 + x))
        })
    });
    g.bench_function("sin_cos (glibc, for comparison)", |b| {
        b.iter(|| black_box(black_box(0.37f64).sin_cos()))
    });
    let mut derivative = [0.0; 16];
    g.bench_function("controller step (observers + law + inverse + rotor)", |b| {
        b.iter(|| {
            let e = controller
                .evaluate(
                    mid.t_s,
                    black_box(&m),
                    &reference,
                    state,
                    None,
                    &mut derivative,
                )
                .unwrap();
            rotor_inputs_for_torque(&controller.params, m.thrust.thrust_n, &e.command.torque_n_m)
                .unwrap()
        })
    });
    g.bench_function("controller stage (hot path: no telemetry)", |b| {
        b.iter(|| {
            controller
                .stage(
                    mid.t_s,
                    black_box(&m),
                    &reference,
                    state,
                    None,
                    &mut derivative,
                )
                .unwrap()
        })
    });
    let hold = mid.evaluated.evaluation.command;
    g.bench_function("controller stage, held command (no law)", |b| {
        b.iter(|| {
            let held = Some(&hold);
            controller
                .stage(
                    mid.t_s,
                    black_box(&m),
                    &reference,
                    state,
                    held,
                    &mut derivative,
                )
                .unwrap()
        })
    });
    g.bench_function("closed-loop right-hand side (full, for logging)", |b| {
        b.iter(|| {
            cl.evaluate(black_box(mid.t_s), black_box(&mid.state), None)
                .unwrap()
        })
    });
    g.bench_function("closed-loop derivative (hot path)", |b| {
        b.iter(|| {
            cl.derivative(black_box(mid.t_s), black_box(&mid.state), None, None)
                .unwrap()
        })
    });
    // The cascade PID of four-controllers.toml: one update at a sample (every loop and the
    // mixer), and one held stage of its closed loop (the thrust servo, no controller work).
    let text = std::fs::read_to_string("scenarios/four-controllers.toml").unwrap();
    let four = Scenario::from_toml(&text).unwrap();
    let built = four
        .controller_named("cascade-pid")
        .unwrap()
        .build(&four)
        .unwrap();
    let cascade = built.controller();
    let flown = run_controller(&four, cascade);
    let at = flown.samples[1000];
    let (cm, cs) = helictl::sim::closed_loop::unpack(&at.state);
    let cs = &cs[..cascade.states()];
    let cr = four.reference.sample(at.t_s);
    let mut next = [0.0; 16];
    g.bench_function("cascade-pid update (one controller sample)", |b| {
        b.iter(|| {
            let next = &mut next[..cs.len()];
            cascade
                .update(at.t_s, black_box(&cm), &cr, cs, 0.01, next)
                .unwrap()
        })
    });
    let ccl = closed_loop(&four, cascade);
    g.bench_function("closed-loop derivative, cascade-pid held", |b| {
        b.iter(|| {
            ccl.derivative(black_box(at.t_s), black_box(&at.state), None, None)
                .unwrap()
        })
    });
    g.finish();
}

const DOP853_1E9: Integrator = Integrator::Dop853 {
    rtol: 1e-9,
    atol: 1e-9,
    max_steps: 10_000_000,
};

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("paper scenario, 60 s, one controller");
    g.sample_size(10);
    for (name, integrator, out) in [
        ("RK4 1 kHz, log 100 Hz", RK4_1KHZ, 0.01),
        ("RK4 1 kHz, log 1 kHz", RK4_1KHZ, 0.001),
        ("RK4 1 kHz, log 20 Hz", RK4_1KHZ, 0.05),
        ("RK4 1 kHz, no log (end only)", RK4_1KHZ, 60.0),
        ("Dop853 rtol 1e-9, log 100 Hz", DOP853_1E9, 0.01),
        ("Dop853 rtol 1e-9, no log (end only)", DOP853_1E9, 60.0),
    ] {
        let s = scenario_with(integrator, out);
        let controller = proposed_controller(&s);
        g.bench_function(name, |b| b.iter(|| run_controller(&s, &controller)));
    }
    g.finish();

    let mut g = c.benchmark_group("helictl run --no-plots (process, both controllers)");
    g.sample_size(10);
    let dir = std::env::temp_dir().join(format!("helictl-bench-{}", std::process::id()));
    let exe = env!("CARGO_BIN_EXE_helictl");
    let rk4 = [
        "--set",
        "simulation.integrator=rk4",
        "--set",
        "simulation.controller_rate_hz=1000",
    ];
    for (name, extra) in [
        ("paper scenario (Dop853 rtol 1e-9)", &[][..]),
        (
            "paper scenario, --set RK4 1 kHz sampled-data (the numpy's)",
            &rk4[..],
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let out = std::process::Command::new(exe)
                    .args(["run", "--no-plots", "--out"])
                    .arg(&dir)
                    .args(extra)
                    .output()
                    .unwrap();
                assert!(out.status.success());
            })
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

/// helictl against `tools/numpy_reference.py` (the same equations in plain numpy), the
/// first 2 s of the paper scenario, RK4 1 kHz sampled-data, BLF: a baseline measured in the
/// same run. The Python time is the script's own (process start and imports excluded).
fn numpy_baseline(c: &mut Criterion) {
    let numpy = std::process::Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    let mut s = scenario_with(RK4_1KHZ, 2.0);
    s.simulation.horizon_s = 2.0;
    let controller = proposed_controller(&s);
    let mut g = c.benchmark_group("paper scenario, first 2 s, RK4 1 kHz, BLF");
    g.sample_size(10);
    g.bench_function("helictl", |b| b.iter(|| run_controller(&s, &controller)));
    if numpy {
        g.bench_function("tools/numpy_reference.py", |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..iters {
                    let out = std::process::Command::new("python3")
                        .args(["tools/numpy_reference.py", "--horizon", "2"])
                        .output()
                        .unwrap();
                    let text = String::from_utf8_lossy(&out.stderr);
                    let seconds: f64 = text
                        .split(" in ")
                        .nth(1)
                        .and_then(|t| t.trim().trim_end_matches(" s").parse().ok())
                        .expect("the script prints its run time");
                    total += std::time::Duration::from_secs_f64(seconds);
                }
                total
            })
        });
    } else {
        eprintln!("numpy not found: the numpy baseline is skipped (pip install numpy)");
    }
    g.finish();
}

fn montecarlo(c: &mut Criterion) {
    use helictl::montecarlo::MonteCarloSpec;
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml").unwrap();
    let base = Scenario::from_toml(&text).unwrap();
    let spec = MonteCarloSpec::from_toml(&text).unwrap();
    let mut g = c.benchmark_group("montecarlo-paper, 60 s, RK4 1 kHz, both controllers");
    g.sample_size(10);
    for threads in [1, 2] {
        g.bench_function(format!("8 runs, {threads} thread(s)"), |b| {
            b.iter(|| {
                helictl::montecarlo::run(
                    &helictl::montecarlo::StudyConfig {
                        threads,
                        ..helictl::montecarlo::StudyConfig::new(&base, &spec, 8, 1)
                    },
                    &|| {},
                )
                .unwrap()
            })
        });
    }
    // The same four draws one by one (scalar) and together in SIMD lanes (the same metrics).
    use helictl::experiment::{run_metrics, run_metrics_lanes};
    let draws: Vec<Scenario> = (0..4)
        .map(|i| spec.sample(&base, 1, i).unwrap().0)
        .collect();
    let blf: Vec<_> = draws.iter().map(proposed_controller).collect();
    g.bench_function("4 runs, BLF, one by one, scalar reference path", |b| {
        use helictl::output::metrics::MetricsAccumulator;
        b.iter(|| {
            draws
                .iter()
                .zip(&blf)
                .map(|(s, c)| {
                    let mut acc =
                        MetricsAccumulator::new(&s.controller.gains, c.barrier, &s.metrics);
                    let r = helictl::sim::simulate_reference_with(
                        &closed_loop(s, c),
                        &s.initial,
                        &s.simulation,
                        &mut |x| {
                            acc.push(x);
                            helictl::sim::Flow::Continue(())
                        },
                    );
                    acc.finish(&r.controller, &r.status, r.rhs_evaluations)
                })
                .collect::<Vec<_>>()
        })
    });
    g.bench_function("4 runs, BLF, one by one (one lane each)", |b| {
        b.iter(|| {
            draws
                .iter()
                .zip(&blf)
                .map(|(s, c)| run_metrics(s, c))
                .collect::<Vec<_>>()
        })
    });
    let bank = helictl::disturbance::SinusoidBank::new(&draws[0].disturbance.sinusoids);
    let table = helictl::sim::lanes::TimeTable::new(
        &draws[0].simulation,
        &draws[0].reference,
        bank.frequencies(),
    );
    assert!(table.is_some());
    for (name, table) in [
        ("4 runs, BLF, in SIMD lanes", None),
        (
            "4 runs, BLF, in SIMD lanes, time grid's trigonometry from a table (as Monte Carlo)",
            table.as_ref(),
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                run_metrics_lanes(
                    std::array::from_fn(|i| &draws[i]),
                    std::array::from_fn(|i| &blf[i] as &dyn helictl::control::Controller),
                    table,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

/// What turbulence costs a run: the paper helix for 10 s, sampled-data RK4 at 1 kHz (on one
/// SIMD lane, as every single sampled-data run of the paper's controllers), in a 5 m/s mean
/// wind without turbulence, with the series drawn before the run, and with the filters in
/// the loop. Divide the differences by the run's 40,000 evaluations for the cost per
/// evaluation.
fn turbulence(c: &mut Criterion) {
    let mut g = c.benchmark_group("helix 10 s in wind, RK4 1 kHz sampled (one lane)");
    g.sample_size(10);
    let base = "[simulation]\nhorizon_s = 10.0\nintegrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 1000.0\n[wind]\nspeed_20ft_m_s = 5.0\nground_z_m = 20.0\n";
    for (name, turbulence) in [
        ("mean wind only", ""),
        (
            "Dryden light, series",
            "[wind.turbulence]\nseverity = \"light\"\nmodel = \"series\"\n",
        ),
        (
            "Dryden light, in the loop",
            "[wind.turbulence]\nseverity = \"light\"\n",
        ),
    ] {
        let s = Scenario::from_toml(&format!("{base}{turbulence}")).expect("valid");
        let controller = proposed_controller(&s);
        g.bench_function(name, |b| b.iter(|| run_controller(&s, &controller)));
    }
    g.finish();
}

/// Eight runs of the Monte Carlo `spec` on `base`, `controller` alone, on one thread.
fn eight_runs(
    base: &Scenario,
    spec: &helictl::montecarlo::MonteCarloSpec,
    controller: &str,
) -> Vec<helictl::montecarlo::RunRow> {
    use helictl::montecarlo::{run, Controllers, StudyConfig};
    let cfg = StudyConfig {
        threads: 1,
        controllers: Controllers::Named(vec![controller.into()]),
        ..StudyConfig::new(base, spec, 8, 1)
    };
    run(&cfg, &|| {}).unwrap()
}

/// The realistic Monte Carlo of #16 and #19 against the paper's, the same draws: the paper
/// Monte Carlo plus a 5 m/s mean wind with Dryden turbulence from it, drag, sensor noise and
/// actuator magnitude limits. The baseline controller flies both (at these noise levels the
/// BLF stops on e4 within 30 ms, which would flatter the realistic rate). The ratio of the
/// two times is the realistic rate as a fraction of the paper's.
fn montecarlo_realistic(c: &mut Criterion) {
    use helictl::montecarlo::MonteCarloSpec;
    let paper = std::fs::read_to_string("scenarios/montecarlo-paper.toml").unwrap();
    let realistic = format!("{paper}{REALISTIC}");
    let mut g = c.benchmark_group("montecarlo 60 s, RK4 1 kHz, backstepping, 8 runs, 1 thread");
    g.sample_size(10);
    for (name, text) in [("paper", paper.clone()), ("realistic", realistic)] {
        let base = Scenario::from_toml(&text).unwrap();
        let spec = MonteCarloSpec::from_toml(&text).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| eight_runs(&base, &spec, "backstepping"))
        });
    }
    g.finish();
}

/// A discrete-time controller's Monte Carlo (the cascade PID at 1 kHz: its updates and points
/// on the scalar path, its held RK4 stages on the lanes) beside the baseline's on the same
/// draws of the paper Monte Carlo.
fn montecarlo_discrete(c: &mut Criterion) {
    use helictl::montecarlo::MonteCarloSpec;
    let paper = std::fs::read_to_string("scenarios/montecarlo-paper.toml").unwrap();
    let text = format!(
        "{paper}\n[[controllers]]\nname = \"backstepping\"\nkind = \"backstepping\"\n\n\
         [[controllers]]\nname = \"cascade-pid\"\nkind = \"cascade-pid\"\n"
    );
    let base = Scenario::from_toml(&text).unwrap();
    let spec = MonteCarloSpec::from_toml(&text).unwrap();
    let mut g = c.benchmark_group("montecarlo 60 s, RK4 1 kHz, 8 runs, 1 thread, by controller");
    g.sample_size(10);
    for name in ["backstepping", "cascade-pid"] {
        g.bench_function(name, |b| b.iter(|| eight_runs(&base, &spec, name)));
    }
    g.finish();
}

/// What `montecarlo_realistic` adds to the paper Monte Carlo.
const REALISTIC: &str = include_str!("realistic.toml");

criterion_group!(
    benches,
    core,
    runs,
    numpy_baseline,
    montecarlo,
    montecarlo_realistic,
    montecarlo_discrete,
    turbulence
);
criterion_main!(benches);
