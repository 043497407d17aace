//! A controller that declares more states than the built-in laws' layout
//! (`Controller::states` > `CONTROLLER_STATES`) flies on a closed-loop state sized at run
//! time: the plant flies bit for bit as under the controller it extends, and its extra
//! states are integrated (continuous time) or updated (discrete time) as it says.

mod common;

use helictl::control::{Command, ControlError, Controller, Evaluation, Measurement, Timing};
use helictl::control::{Telemetry, CONTROLLER_STATES, MAX_STATES};
use helictl::experiment::{closed_loop, run_controller};
use helictl::linearization::ExtendedInput;
use helictl::reference::ReferenceSample;
use helictl::scenario::Scenario;
use helictl::sim::{Integrator, RunResult, RunStatus, StopCause};
use std::cell::Cell;

/// Clocks each wrapper adds after its inner controller's states.
const CLOCKS: usize = 40;

/// `inner` with [`CLOCKS`] clocks after its states: clock i has the derivative i + 1
/// (continuous time) or adds i + 1 at each update (discrete time). It records the largest
/// distance between what a clock read and what it should read.
struct WithClocks<'a> {
    inner: &'a dyn Controller,
    period_s: f64,
    worst: Cell<f64>,
    reads: Cell<usize>,
}

impl<'a> WithClocks<'a> {
    fn new(inner: &'a dyn Controller, period_s: f64) -> Self {
        Self {
            inner,
            period_s,
            worst: Cell::new(0.0),
            reads: Cell::new(0),
        }
    }

    /// Records the clocks' distance from `ticks` × (i + 1).
    fn read(&self, clocks: &[f64], ticks: f64) {
        for (i, c) in clocks.iter().enumerate() {
            let off = (c - ticks * (i + 1) as f64).abs();
            self.worst.set(self.worst.get().max(off));
        }
        self.reads.set(self.reads.get() + 1);
    }
}

impl Controller for WithClocks<'_> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn states(&self) -> usize {
        self.inner.states() + CLOCKS
    }

    fn timing(&self) -> Timing {
        self.inner.timing()
    }

    fn initial_state(
        &self,
        t_s: f64,
        m: &Measurement,
        r: &ReferenceSample,
        state: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.inner.states();
        self.inner.initial_state(t_s, m, r, &mut state[..n])
    }

    fn evaluate(
        &self,
        t_s: f64,
        m: &Measurement,
        r: &ReferenceSample,
        state: &[f64],
        applied: Option<&ExtendedInput>,
        derivative: &mut [f64],
    ) -> Result<Evaluation, ControlError> {
        let n = self.inner.states();
        if self.inner.timing() == Timing::Continuous {
            self.read(&state[n..], t_s);
            for (i, d) in derivative[n..].iter_mut().enumerate() {
                *d = (i + 1) as f64;
            }
        }
        let (own, _) = derivative.split_at_mut(n);
        self.inner.evaluate(t_s, m, r, &state[..n], applied, own)
    }

    fn update(
        &self,
        t_s: f64,
        m: &Measurement,
        r: &ReferenceSample,
        state: &[f64],
        period_s: f64,
        next: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = self.inner.states();
        self.read(&state[n..], (t_s / self.period_s).round());
        for (i, c) in next[n..].iter_mut().enumerate() {
            *c = state[n + i] + (i + 1) as f64;
        }
        self.inner
            .update(t_s, m, r, &state[..n], period_s, &mut next[..n])
    }

    fn held_command(&self, state: &[f64]) -> Option<Command> {
        self.inner.held_command(&state[..self.inner.states()])
    }

    fn lyapunov(&self, telemetry: &Telemetry) -> Option<f64> {
        self.inner.lyapunov(telemetry)
    }
}

/// The runs' rows agree bit for bit in the plant, the thrust, the inner controller's states
/// and the rotor inputs.
fn assert_same_flight(a: &RunResult, b: &RunResult, inner_states: usize, name: &str) {
    assert_eq!(a.status, b.status, "{name}");
    assert_eq!(a.samples.len(), b.samples.len(), "{name}");
    let kept = 14 + inner_states;
    for (x, y) in a.samples.iter().zip(&b.samples) {
        let (xs, ys) = (&x.state.as_slice()[..kept], &y.state.as_slice()[..kept]);
        let same = xs.iter().zip(ys).all(|(p, q)| p.to_bits() == q.to_bits());
        assert!(same, "{name}: state differs at t = {} s", x.t_s);
        assert_eq!(
            x.evaluated.rotor, y.evaluated.rotor,
            "{name}: t = {} s",
            x.t_s
        );
    }
}

/// Sampled-data RK4 (`four-controllers.toml`): the BLF, the linear baseline and the
/// discrete-time cascade each fly the same flight with 40 clocks more, and every clock reads
/// its count.
#[test]
fn a_controller_of_many_states_flies_the_flight_of_the_one_it_extends() {
    let path = format!(
        "{}/scenarios/four-controllers.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut s = Scenario::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    s.simulation.horizon_s = 8.0;
    let Integrator::Rk4 {
        step_s,
        controller_period_steps: Some(steps),
        ..
    } = s.simulation.integrator
    else {
        panic!("four-controllers.toml is sampled data");
    };
    let period_s = step_s * f64::from(steps);
    for name in ["blf", "linear", "cascade-pid"] {
        let built = s.controller_named(name).unwrap().build(&s).unwrap();
        let inner = built.controller();
        let wide = WithClocks::new(inner, period_s);
        assert!(wide.states() > CONTROLLER_STATES);
        let (alone, extended) = (run_controller(&s, inner), run_controller(&s, &wide));
        assert_eq!(alone.status, RunStatus::Completed, "{name}");
        assert_same_flight(&alone, &extended, inner.states(), name);
        assert!(
            wide.reads.get() >= 800,
            "{name}: {} reads",
            wide.reads.get()
        );
        // A constant rate is integrated exactly by RK4 but for rounding; counts are exact.
        let tolerance = if inner.timing() == Timing::Discrete {
            0.0
        } else {
            1e-9
        };
        assert!(
            wide.worst.get() <= tolerance,
            "{name}: off by {}",
            wide.worst.get()
        );
    }
}

/// Dop853 (the paper's flight): with 40 clocks more its error norm and steps differ, so the
/// flight agrees to the tolerance, not to the bit; the clocks read t (i + 1).
#[test]
fn dop853_flies_a_controller_of_many_states() {
    let mut s = Scenario::paper();
    s.simulation.horizon_s = 10.0;
    let built = s.controller_named("blf").unwrap().build(&s).unwrap();
    let inner = built.controller();
    let wide = WithClocks::new(inner, 0.0);
    let (alone, extended) = (run_controller(&s, inner), run_controller(&s, &wide));
    assert_eq!(extended.status, RunStatus::Completed);
    assert_eq!(alone.samples.len(), extended.samples.len());
    let far = alone
        .samples
        .iter()
        .zip(&extended.samples)
        .map(|(a, b)| (a.state.fixed_rows::<3>(0) - b.state.fixed_rows::<3>(0)).amax())
        .fold(0.0, f64::max);
    assert!(far < 1e-6, "positions differ by {far} m");
    assert!(
        wide.worst.get() < 1e-8,
        "clocks off by {}",
        wide.worst.get()
    );
    assert!(extended.steps > 100);
}

/// The fixed-size state has no room for them: asking for it names the counts.
#[test]
fn the_fixed_size_state_refuses_a_controller_of_many_states() {
    let s = Scenario::paper();
    let built = s.controller_named("blf").unwrap().build(&s).unwrap();
    let wide = WithClocks::new(built.controller(), 0.0);
    let cl = closed_loop(&s, &wide);
    assert_eq!(cl.dimension().unwrap(), 14 + 16 + CLOCKS);
    let Err(StopCause::Integrator(why)) = cl.initial_state(0.0, &s.initial) else {
        panic!("a fixed-size state for 56 controller states");
    };
    assert!(
        why.contains("declares 56 states") && why.contains("holds 16"),
        "{why}"
    );
}

/// A controller that declares more than `MAX_STATES` states is refused at t = 0, before any
/// state is allocated (`usize::MAX` included: no overflow, no allocation).
#[test]
fn a_controller_declaring_too_many_states_stops_at_the_start() {
    struct Huge<'a>(&'a dyn Controller, usize);
    impl Controller for Huge<'_> {
        fn name(&self) -> &str {
            "huge"
        }
        fn states(&self) -> usize {
            self.1
        }
        fn initial_state(
            &self,
            _: f64,
            _: &Measurement,
            _: &ReferenceSample,
            _: &mut [f64],
        ) -> Result<(), ControlError> {
            unreachable!("never started")
        }
        fn evaluate(
            &self,
            t_s: f64,
            m: &Measurement,
            r: &ReferenceSample,
            state: &[f64],
            applied: Option<&ExtendedInput>,
            derivative: &mut [f64],
        ) -> Result<Evaluation, ControlError> {
            self.0.evaluate(t_s, m, r, state, applied, derivative)
        }
    }
    let s = Scenario::paper();
    let built = s.controller_named("blf").unwrap().build(&s).unwrap();
    for n in [MAX_STATES + 1, usize::MAX] {
        let run = run_controller(&s, &Huge(built.controller(), n));
        let RunStatus::Stopped { t_s, cause } = &run.status else {
            panic!("{n} states flew");
        };
        assert_eq!(*t_s, 0.0);
        let why = cause.to_string();
        assert!(why.contains(&format!("declares {n} states")), "{why}");
        assert!(why.contains(&format!("at most {MAX_STATES}")), "{why}");
        assert!(run.samples.is_empty());
    }
}

/// A state of the wrong dimension (too short for the plant, the thrust and the
/// controller's states) is refused by every entry point of the right-hand side, never
/// indexed past its end.
#[test]
fn a_state_of_the_wrong_dimension_is_refused() {
    let s = Scenario::paper();
    let built = s.controller_named("blf").unwrap().build(&s).unwrap();
    let cl = closed_loop(&s, built.controller());
    for len in [0, 5, 14, 29] {
        let mut y = nalgebra::DVector::<f64>::from_element(len, 1.0);
        let refused = |r: Result<(), StopCause>| match r {
            Err(StopCause::Integrator(why)) => assert!(why.contains("declares 16 states")),
            other => panic!("{len} values: {other:?}"),
        };
        refused(cl.derivative(0.0, &y, None, None).map(|_| ()));
        refused(cl.evaluate(0.0, &y, None).map(|_| ()));
        refused(cl.sample_discrete(0.0, &mut y, None, 0.01).map(|_| ()));
        refused(
            cl.initial_state_in(nalgebra::Dyn(len), 0.0, &s.initial)
                .map(|_| ()),
        );
        cl.reached(0.0, &y);
    }
}
