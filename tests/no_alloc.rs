//! The controller step and the closed-loop integrator steps (RK4, Dop853, and both on the
//! SIMD lanes of `sim::lanes`) allocate nothing: proved with a counting global allocator.

use helictl::control::Controller;
use helictl::experiment::{closed_loop, proposed_controller, run_controller};
use helictl::model::rotor::rotor_inputs_for_torque;
use helictl::reference::Reference;
use helictl::scenario::Scenario;
use helictl::sim::dop853::{Dop853, Dop853Settings};
use helictl::sim::lanes::{eligible, simulate_lanes, LaneRun, OneLane, LANES};
use helictl::sim::rk4::rk4_step;
use helictl::sim::{Integrator, RunStatus};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Per thread: the tests of this file run in parallel, each counts its own.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    ALLOCATIONS.with(|n| n.set(n.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn controller_and_integrator_steps_do_not_allocate() {
    // Everything that may allocate (scenario, warm-up run) happens before counting.
    let scenario = Scenario::paper();
    let controller = proposed_controller(&scenario);
    let warm = run_controller(&scenario, &controller);
    let mid = warm.samples[500];
    let (measurement, state) = helictl::sim::closed_loop::unpack(&mid.state);
    let reference = scenario.reference.sample(mid.t_s);
    let cl = closed_loop(&scenario, &controller);

    let mut derivative = [0.0; 16];
    let n = allocations_during(|| {
        for k in 0..1000 {
            let t = mid.t_s + k as f64 * 1e-6;
            let e = controller
                .evaluate(t, &measurement, &reference, state, None, &mut derivative)
                .unwrap();
            let rotor = rotor_inputs_for_torque(
                &controller.params,
                measurement.thrust.thrust_n,
                &e.command.torque_n_m,
            )
            .unwrap();
            std::hint::black_box(rotor);
        }
    });
    assert_eq!(n, 0, "controller step allocated {n} times in 1000 steps");

    let mut y = mid.state;
    let n = allocations_during(|| {
        for k in 0..1000 {
            let t = mid.t_s + k as f64 * 1e-3;
            y = rk4_step(t, &y, 1e-3, |t, y| {
                cl.evaluate(t, y, None).map(|(derivative, _)| derivative)
            })
            .unwrap();
        }
    });
    assert_eq!(
        n, 0,
        "RK4 closed-loop step allocated {n} times in 1000 steps"
    );
    assert!(y.iter().all(|v| v.is_finite()));

    // The hot path (Controller::stage, ClosedLoop::derivative) and Dop853 over 1 s.
    let tight = Dop853Settings {
        rtol: 1e-9,
        atol: 1e-9,
        max_steps: 1_000_000,
    };
    let mut solver = Dop853::new(mid.t_s, mid.state, tight, 1e-3);
    let n = allocations_during(|| {
        solver
            .advance_to(mid.t_s + 1.0, |t, y| {
                cl.derivative(t, y, None, None).map(|(d, _)| d)
            })
            .unwrap();
    });
    assert_eq!(n, 0, "Dop853 allocated {n} times over 1 s");
    assert!(solver.stats().accepted_steps > 100);

    // Dop853 on one lane of the kernel (what `simulate_with` uses for this run).
    let run = LaneRun {
        closed_loop: &cl,
        controller: helictl::control::RealLaw::Backstepping(&controller),
        initial: &scenario.initial,
    };
    let one_lane = OneLane::new(run).expect("the kernel takes the paper's controller");
    let mut solver = Dop853::new(mid.t_s, mid.state, tight, 1e-3);
    let n = allocations_during(|| {
        solver
            .advance_to(mid.t_s + 1.0, |t, y| one_lane.derivative(t, y))
            .unwrap();
    });
    assert_eq!(n, 0, "Dop853 on one lane allocated {n} times over 1 s");
}

/// Four sampled-data runs in SIMD lanes allocate a fixed number of times to set up, however
/// long they fly: nothing per step or per logged sample (handed to a sink that keeps none).
#[test]
fn lane_batches_allocate_nothing_per_step() {
    let scenario = Scenario::paper();
    let controller = proposed_controller(&scenario);
    let cl = closed_loop(&scenario, &controller);
    let runs: [LaneRun; LANES] = std::array::from_fn(|_| LaneRun {
        closed_loop: &cl,
        controller: helictl::control::RealLaw::Backstepping(&controller),
        initial: &scenario.initial,
    });
    let mut logged = 0usize;
    let mut count_for = |horizon_s: f64| {
        let mut settings = scenario.simulation;
        settings.horizon_s = horizon_s;
        settings.output_interval_s = 0.01;
        settings.integrator = Integrator::Rk4 {
            step_s: 1e-3,
            controller_period_steps: Some(1),
            delay_samples: 0,
        };
        assert!(runs.iter().all(|r| eligible(r, &settings)));
        let go = || helictl::sim::Flow::Continue(());
        let mut sinks: [&mut helictl::sim::Sink; LANES] = [
            &mut |_| {
                logged += 1;
                go()
            },
            &mut |_| go(),
            &mut |_| go(),
            &mut |_| go(),
        ];
        let mut results = None;
        let n = allocations_during(|| {
            results = Some(simulate_lanes(
                &runs,
                &settings,
                Default::default(),
                &mut sinks,
            ));
        });
        let results = results.expect("ran");
        assert!(results.iter().all(|r| r.status == RunStatus::Completed));
        n
    };
    let short = count_for(0.5);
    let long = count_for(2.0);
    assert_eq!(short, long, "0.5 s: {short} allocations, 2 s: {long}");
    assert!(logged > 250, "the sink saw {logged} samples");
}

/// The discrete-time cascade's update and a sampled-data RK4 step of its closed loop (the
/// held actuator command, the thrust servo) allocate nothing either.
#[test]
fn the_cascade_update_and_its_held_steps_do_not_allocate() {
    let text = std::fs::read_to_string("scenarios/four-controllers.toml").unwrap();
    let scenario = Scenario::from_toml(&text).unwrap();
    let built = scenario
        .controller_named("cascade-pid")
        .unwrap()
        .build(&scenario)
        .unwrap();
    let controller = built.controller();
    let warm = run_controller(&scenario, controller);
    assert_eq!(warm.status, RunStatus::Completed);
    let mid = warm.samples[500];
    let (measurement, state) = helictl::sim::closed_loop::unpack(&mid.state);
    let reference = scenario.reference.sample(mid.t_s);
    let cl = closed_loop(&scenario, controller);
    let n = allocations_during(|| {
        let (mut s, mut next) = ([0.0; 16], [0.0; 16]);
        let n = controller.states();
        s[..n].copy_from_slice(&state[..n]);
        for k in 0..1000 {
            let t = mid.t_s + k as f64 * 0.01;
            controller
                .update(t, &measurement, &reference, &s[..n], 0.01, &mut next[..n])
                .unwrap();
            s = next;
            std::hint::black_box(controller.held_command(&s[..n]));
        }
    });
    assert_eq!(n, 0, "cascade update allocated {n} times in 1000 updates");
    let mut y = mid.state;
    let n = allocations_during(|| {
        for k in 0..1000 {
            let t = mid.t_s + k as f64 * 1e-3;
            y = rk4_step(t, &y, 1e-3, |t, y| {
                cl.derivative(t, y, None, None).map(|(d, _)| d)
            })
            .unwrap();
        }
    });
    assert_eq!(n, 0, "the cascade's held RK4 steps allocated {n} times");
}
