//! The controller step and the closed-loop integrator steps (RK4, Dop853) allocate nothing: proved with a
//! counting global allocator.

use helictl::control::Controller;
use helictl::experiment::{closed_loop, proposed_controller, run_controller};
use helictl::model::rotor::rotor_inputs_for_torque;
use helictl::reference::Reference;
use helictl::scenario::Scenario;
use helictl::sim::dop853::{Dop853, Dop853Settings};
use helictl::sim::rk4::rk4_step;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    f();
    ALLOCATIONS.load(Ordering::SeqCst) - before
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

    let n = allocations_during(|| {
        for k in 0..1000 {
            let t = mid.t_s + k as f64 * 1e-6;
            let e = controller
                .evaluate(t, &measurement, &reference, &state, None)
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
                cl.evaluate(t, y, None).map(|e| e.derivative)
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
    let mut solver = Dop853::new(
        mid.t_s,
        mid.state,
        Dop853Settings {
            rtol: 1e-9,
            atol: 1e-9,
            max_steps: 1_000_000,
        },
        1e-3,
    );
    let n = allocations_during(|| {
        solver
            .advance_to(mid.t_s + 1.0, |t, y| {
                cl.derivative(t, y, None, None).map(|(d, _)| d)
            })
            .unwrap();
    });
    assert_eq!(n, 0, "Dop853 allocated {n} times over 1 s");
    assert!(solver.stats().accepted_steps > 100);
}
