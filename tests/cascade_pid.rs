//! Discrete-time, actuator-level controllers: the thrust servo's step response against its
//! closed form, updates exactly at the controller samples (and held, and delayed, between
//! them), the cascade PID's integral action against a step force, the paper's flight with
//! four kinds, and the refusals of `[controllers.pid]`.

mod common;

use helictl::control::{Command, Controller, Measurement};
use helictl::experiment::{closed_loop, run_controller};
use helictl::model::rotor::rotor_inputs_for_torque;
use helictl::model::{RotorInputs, ThrustServo};
use helictl::reference::Reference;
use helictl::scenario::Scenario;
use helictl::sim::closed_loop::unpack;
use helictl::sim::{simulate, RunStatus};
use nalgebra::Vector3;

const SAMPLED: &str =
    "\n[simulation]\nintegrator = \"rk4\"\nstep_s = 0.001\ncontroller_rate_hz = 100.0\n";

/// A discrete-time controller that counts its updates (state 0), records the time and the
/// period of the last (states 1, 2), and holds the thrust `thrust_n` with T_T = 10⁻³ × the
/// count, a = b = 0.
fn counting(scenario: &Scenario, thrust_n: f64) -> impl Controller {
    common::DiscreteTest {
        name: "counting",
        scenario: scenario.clone(),
        states: 3,
        update: |t_s: f64, _: &Measurement, state: &[f64], period_s: f64, next: &mut [f64]| {
            next[0] = state[0] + 1.0;
            next[1] = t_s;
            next[2] = period_s;
        },
        held: move |state: &[f64]| {
            Command::Rotor(RotorInputs {
                main_thrust_n: thrust_n,
                tail_thrust_n: 1e-3 * state[0],
                flap_a_rad: 0.0,
                flap_b_rad: 0.0,
            })
        },
    }
}

fn hover(extra: &str) -> Scenario {
    let text = format!(
        "name = \"hover\"\n{}{SAMPLED}{extra}",
        common::hover_at(-5.0, "[]")
    );
    Scenario::from_toml(&text).unwrap()
}

/// The rotor's thrust after a step of the thrust command follows the servo's closed form
/// T(t) = T_c − ΔT e^(−ζωt) (cos ω_d t + ζ/√(1 − ζ²) sin ω_d t), to RK4's accuracy.
#[test]
fn the_rotor_thrust_follows_a_commanded_step_through_the_servo() {
    let mut s = hover("");
    s.simulation.horizon_s = 1.0;
    let t0 = s.initial.thrust.thrust_n;
    let controller = counting(&s, t0 + 10.0);
    let run = run_controller(&s, &controller);
    assert_eq!(run.status, RunStatus::Completed);
    let ThrustServo {
        natural_rad_s: w,
        damping: z,
    } = ThrustServo::default();
    let wd = w * (1.0 - z * z).sqrt();
    let mut worst = 0.0f64;
    for sample in &run.samples {
        let t = sample.t_s;
        let expected = t0 + 10.0
            - 10.0
                * (-z * w * t).exp()
                * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
        worst = worst.max((sample.evaluated.rotor.main_thrust_n - expected).abs());
    }
    assert!(worst < 1e-6, "thrust off its closed form by {worst} N");
    // It did move: 90 % of the step within 0.15 s.
    let at = |t: f64| {
        run.samples
            .iter()
            .find(|s| (s.t_s - t).abs() < 1e-9)
            .unwrap()
            .evaluated
            .rotor
            .main_thrust_n
    };
    assert!(at(0.15) - t0 > 9.0, "{}", at(0.15) - t0);
}

/// Updates happen at the controller samples only, with the controller period; between them
/// the states and the command hold. With one sample of delay the plant receives the
/// previous sample's command.
#[test]
fn a_discrete_controller_updates_at_its_samples_and_its_commands_wait_out_the_delay() {
    for delay in [0u32, 1, 3] {
        let mut s = hover(&format!("delay_samples = {delay}\n"));
        s.simulation.horizon_s = 1.0;
        s.simulation.output_interval_s = 0.001;
        let controller = counting(&s, s.initial.thrust.thrust_n);
        let run = run_controller(&s, &controller);
        assert_eq!(run.status, RunStatus::Completed);
        assert_eq!(run.samples.len(), 1001);
        for (k, sample) in run.samples.iter().enumerate() {
            let (_, c) = unpack(&sample.state);
            let sample_index = k / 10;
            assert_eq!(c[0], (sample_index + 1) as f64, "updates by row {k}");
            assert_eq!(c[1], sample_index as f64 * 0.01, "time of the update");
            assert!((c[2] - 0.01).abs() < 1e-15, "period {}", c[2]);
            let applied = sample.evaluated.rotor.tail_thrust_n;
            let due = sample_index.saturating_sub(delay as usize) + 1;
            assert_eq!(applied, 1e-3 * due as f64, "delay {delay}, row {k}");
        }
    }
}

/// A discrete-time controller in a continuous-time run stops at t = 0 and says why.
#[test]
fn a_discrete_controller_without_controller_samples_stops_with_its_reason() {
    let mut s = hover("");
    s.simulation.integrator = helictl::sim::Integrator::Rk4 {
        step_s: 0.001,
        controller_period_steps: None,
        delay_samples: 0,
    };
    let controller = counting(&s, 80.0);
    let run = simulate(&closed_loop(&s, &controller), &s.initial, &s.simulation);
    match &run.status {
        RunStatus::Stopped { t_s, cause } => {
            assert_eq!(*t_s, 0.0);
            assert!(cause.to_string().contains("discrete-time"), "{cause}");
        }
        other => panic!("{other:?}"),
    }
}

/// The cascade holds a hover against a step force: back within 1 mm, its velocity integral
/// at −d/K_vi (what cancels the force), the peak deviation bounded.
#[test]
fn the_cascade_holds_hover_against_a_step_force() {
    let s = hover(
        "horizon_s = 40.0\n\n[[disturbance.steps]]\ntime_s = 2.0\nforce_m_s2 = [1.0, -0.5, 0.8]\nmoment_n_m = [0.05, -0.05, 0.1]\n\n[[controllers]]\nname = \"pid\"\nkind = \"cascade-pid\"\n",
    );
    let built = s.controllers[0].build(&s).unwrap();
    let run = run_controller(&s, built.controller());
    assert_eq!(run.status, RunStatus::Completed);
    let peak = run
        .samples
        .iter()
        .map(|x| x.state.fixed_rows::<3>(0).into_owned() - Vector3::new(0.0, 0.0, -5.0))
        .map(|e| e.amax())
        .fold(0.0, f64::max);
    assert!(peak > 0.02 && peak < 0.5, "peak deviation {peak} m");
    let last = run.samples.last().unwrap();
    let (m, c) = unpack(&last.state);
    let error = m.plant.position_m - Vector3::new(0.0, 0.0, -5.0);
    assert!(error.amax() < 1e-3, "error at the end {error:?}");
    // At rest under d1 the rotor's force cancels it: (T/m) R e3 = g e3 + d1, so with ψ = 0
    // θ = atan2(d1x, g + d1z), φ = asin(−d1y / |f|), T = m |f| (§11 (d)).
    let g = s.plant.gravity_m_s2;
    let f = Vector3::new(1.0, -0.5, g + 0.8);
    let att = m.plant.attitude_rad;
    assert!((att[1] - f[0].atan2(f[2])).abs() < 1e-5, "pitch {att:?}");
    assert!(
        (att[0] - (-f[1] / f.norm()).asin()).abs() < 1e-5,
        "roll {att:?}"
    );
    assert!(att[2].abs() < 1e-5, "yaw {att:?}");
    let thrust = s.plant.mass_kg * f.norm();
    assert!(
        (m.thrust.thrust_n - thrust).abs() < 1e-4,
        "{} vs {thrust}",
        m.thrust.thrust_n
    );
    let k_vi = helictl::control::CascadeGains::default().velocity_integral_per_s2;
    for (axis, d) in [1.0, -0.5, 0.8].into_iter().enumerate() {
        let expected = -d / k_vi;
        assert!(
            (c[axis] - expected).abs() < 2e-3,
            "velocity integral {axis}: {} against {expected}",
            c[axis]
        );
    }
}

/// A hover under d1x = A sin ωt: the position error's steady amplitude is that of the outer
/// loops' transfer function with the inner loops taken as exact, §11 (h) (measured 0.2 %
/// off at ω = 0.5, 0.8 % at 1 rad/s; 11 % at 2 rad/s, where the inner loops' lag shows),
/// |E/D| = ω / |(jω)³ + K_v (jω)² + (K_v K_p + K_vi) jω + K_vi K_p|.
#[test]
fn the_cascade_rejects_a_sinusoidal_force_as_its_outer_loops_predict() {
    let g = helictl::control::CascadeGains::default();
    for (amplitude, w) in [(1.5, 0.5), (1.0, 1.0)] {
        let force = format!("[{{ amplitude = {amplitude}, angular_rate_rad_s = {w} }}]");
        let text = format!(
            "name = \"sine\"\n{}{SAMPLED}horizon_s = 60.0\n\n[[controllers]]\nname = \"pid\"\nkind = \"cascade-pid\"\n",
            common::hover_at(-5.0, &force)
        );
        let s = Scenario::from_toml(&text).unwrap();
        let built = s.controllers[0].build(&s).unwrap();
        let run = run_controller(&s, built.controller());
        assert_eq!(run.status, RunStatus::Completed);
        let measured = run
            .samples
            .iter()
            .filter(|x| x.t_s >= 30.0)
            .map(|x| x.state[0].abs())
            .fold(0.0, f64::max);
        let (re, im) = (
            g.velocity_integral_per_s2 * g.position_per_s - g.velocity_per_s * w * w,
            (g.velocity_per_s * g.position_per_s + g.velocity_integral_per_s2) * w - w * w * w,
        );
        let predicted = amplitude * w / (re * re + im * im).sqrt();
        let off = (measured - predicted).abs() / predicted;
        assert!(
            off < 0.03,
            "ω = {w}: {measured} m against {predicted} m ({off})"
        );
    }
}

/// The paper's flight with the four built-in kinds at 100 Hz: every one completes, the
/// cascade inside every barrier and within 0.2 m after settling.
#[test]
fn four_kinds_fly_the_paper_helix() {
    let text = std::fs::read_to_string("scenarios/four-controllers.toml").unwrap();
    let s = Scenario::from_toml(&text).unwrap();
    let kinds: Vec<_> = s.controllers.iter().map(|c| c.kind.label()).collect();
    assert_eq!(kinds, ["blf", "backstepping", "linear", "cascade-pid"]);
    let cascade = s
        .controller_named("cascade-pid")
        .unwrap()
        .build(&s)
        .unwrap();
    let m = helictl::experiment::run_metrics_of(&s, cascade.controller());
    assert_eq!(m.status, helictl::output::metrics::Status::Completed);
    assert!(m.max_usage < 1.0, "cascade usage {}", m.max_usage);
    let after = m
        .max_abs_e1_after_settling_m
        .into_iter()
        .fold(0.0, f64::max);
    assert!(after < 0.2 && after > 1e-3, "{after}");
}

fn refused(extra: &str) -> String {
    let text = format!(
        "name = \"x\"\n{SAMPLED}\n[[controllers]]\nname = \"pid\"\nkind = \"cascade-pid\"\n{extra}"
    );
    Scenario::from_toml(&text).unwrap_err().to_string()
}

#[test]
fn cascade_settings_are_checked_naming_the_key_and_line() {
    let e = refused("[controllers.pid]\nrate_per_s = -1.0\n");
    assert!(
        e.contains("controllers[0].pid.rate_per_s") && e.contains("line 12"),
        "{e}"
    );
    let e = refused("[controllers.pid]\nthrust_per_hover = [1.5, 0.5]\n");
    assert!(
        e.contains("controllers[0].pid.thrust_per_hover") && e.contains("not a range"),
        "{e}"
    );
    let e = refused("[controllers.pid]\nkp = 1.0\n");
    assert!(e.contains("kp"), "{e}");
    let e = refused("[controllers.gains]\nl1_per_s = 10.0\n");
    assert!(
        e.contains("controllers[0].gains") && e.contains("[controllers.pid]"),
        "{e}"
    );
    let e = refused("eq28 = \"as-printed\"\n");
    assert!(e.contains("controllers[0].eq28"), "{e}");
    // A blf does not take the cascade's table.
    let text = format!("name = \"x\"\n{SAMPLED}\n[[controllers]]\nname = \"b\"\nkind = \"blf\"\n[controllers.pid]\nrate_per_s = 1.0\n");
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(
        e.contains("controllers[0].pid") && e.contains("cascade-pid"),
        "{e}"
    );
    // Continuous-time integration has no controller samples.
    let text = "name = \"x\"\n[[controllers]]\nname = \"pid\"\nkind = \"cascade-pid\"\n";
    let e = Scenario::from_toml(text).unwrap_err().to_string();
    assert!(
        e.contains("controllers[0].kind") && e.contains("controller_rate_hz"),
        "{e}"
    );
}

/// The cascade's mixer is the inverse of Eq. (3): its held (T_T, a, b) give the moment it
/// asked for at the thrust it measured.
#[test]
fn the_cascade_mixes_through_the_inverse_of_eq3() {
    let s = hover("\n[[controllers]]\nname = \"pid\"\nkind = \"cascade-pid\"\n");
    let trim =
        rotor_inputs_for_torque(&s.plant, s.initial.thrust.thrust_n, &Vector3::zeros()).unwrap();
    let built = s.controllers[0].build(&s).unwrap();
    let c = built.controller();
    let r = s.reference.sample(0.0);
    let mut state = vec![0.0; c.states()];
    c.initial_state(0.0, &s.initial, &r, &mut state).unwrap();
    // At rest on the setpoint the cascade asks for no moment beyond the rotor's torque.
    let mut next = vec![0.0; c.states()];
    c.update(0.0, &s.initial, &r, &state, 0.01, &mut next)
        .unwrap();
    let Some(Command::Rotor(held)) = c.held_command(&next) else {
        panic!("actuator commands");
    };
    assert!(
        (held.tail_thrust_n - trim.tail_thrust_n).abs() < 1e-12,
        "{held:?} vs {trim:?}"
    );
    assert!((held.flap_a_rad - trim.flap_a_rad).abs() < 1e-12);
    assert!((held.flap_b_rad - trim.flap_b_rad).abs() < 1e-12);
    assert!(
        trim.flap_b_rad.abs() > 1e-4,
        "the tail rotor's roll moment is trimmed by b"
    );
    assert!((held.main_thrust_n - s.initial.thrust.thrust_n).abs() < 1e-9);
}
