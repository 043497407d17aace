//! The integrators' hot path (`ClosedLoop::derivative`, `Controller::stage`) gives the same
//! bits as the full evaluation that logging uses, in every configuration the scenarios
//! switch on: ideal and biased sensors, told actuator limits, held commands, both
//! controllers.

use helictl::control::{Command, Controller};
use helictl::experiment::{baseline_controller, closed_loop, proposed_controller, run_controller};
use helictl::linearization::ExtendedInput;
use helictl::reference::Reference;
use helictl::scenario::Scenario;
use helictl::sim::closed_loop::unpack;
use helictl::sim::LogSample;
use nalgebra::Vector3;

fn scenario(name: &str) -> Scenario {
    let path = format!("{}/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("bundled scenario");
    Scenario::from_toml(&text).expect("valid bundled scenario")
}

/// A held command that differs from the one computed now (as a sampled-data hold does).
fn held(sample: &LogSample) -> ExtendedInput {
    let c = sample.evaluated.evaluation.command;
    ExtendedInput {
        thrust_accel_n_s2: c.thrust_accel_n_s2 * 0.9 + 0.3,
        torque_n_m: c.torque_n_m * 1.1 + Vector3::new(0.01, -0.02, 0.005),
    }
}

fn check(name: &str, controller: &dyn Controller, s: &Scenario) -> usize {
    let run = run_controller(s, controller);
    let cl = closed_loop(s, controller);
    let offset = s.sensors.map(|m| m.bias);
    let mut checked = 0;
    let every = (run.samples.len() / 20).max(1);
    for sample in run.samples.iter().step_by(every) {
        let hold = held(sample);
        for h in [None, Some(&hold)] {
            let hc = h.map(|e| Command::Extended(*e));
            let Ok((full_derivative, full)) =
                cl.evaluate_with(sample.t_s, &sample.state, hc.as_ref(), offset.as_ref())
            else {
                continue;
            };
            let (derivative, command) = cl
                .derivative(sample.t_s, &sample.state, hc.as_ref(), offset.as_ref())
                .expect("the hot path fails where the full evaluation does");
            let same = derivative
                .iter()
                .zip(full_derivative.iter())
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(
                same,
                "{name}: derivative differs at t = {} (hold {h:?})",
                sample.t_s
            );
            let expected = Command::Extended(h.copied().unwrap_or(full.evaluation.command));
            assert_eq!(command, expected, "{name}: command at t = {}", sample.t_s);

            let (m, c) = unpack(&sample.state);
            let c = &c[..controller.states()];
            let reference = s.reference.sample(sample.t_s);
            if offset.is_none() {
                let (mut de, mut ds) = (vec![0.0; c.len()], vec![0.0; c.len()]);
                let e = controller
                    .evaluate(sample.t_s, &m, &reference, c, h, &mut de)
                    .unwrap();
                let st = controller
                    .stage(sample.t_s, &m, &reference, c, h, &mut ds)
                    .unwrap();
                assert_eq!(ds, de, "{name}: stage");
                assert_eq!(
                    st.command,
                    h.copied().unwrap_or(e.command),
                    "{name}: stage command"
                );
            }
            checked += 1;
        }
    }
    checked
}

#[test]
fn hot_path_equals_full_evaluation_bit_for_bit() {
    for name in [
        "paper",
        "saturated-flapping",
        "digital-delay-noise",
        "dryden-moderate-helix",
        "digital-100hz-mass-error",
    ] {
        let s = scenario(name);
        let mut s_short = s.clone();
        s_short.simulation.horizon_s = s.simulation.horizon_s.min(3.0);
        s_short.simulation.output_interval_s = 1e-3;
        for controller in [proposed_controller(&s_short), baseline_controller(&s_short)] {
            let n = check(name, &controller, &s_short);
            assert!(n >= 4, "{name}: only {n} points checked");
        }
    }
}

/// Biased attitude and rate sensors: the plant must not reuse the controller's trigonometry.
#[test]
fn hot_path_with_biased_attitude_sensors() {
    let mut s = scenario("paper");
    s.simulation.horizon_s = 2.0;
    let bias = helictl::model::PlantState {
        attitude_rad: Vector3::new(0.002, -0.001, 0.003),
        body_rate_rad_s: Vector3::new(0.001, 0.0, -0.001),
        ..Default::default()
    };
    s.sensors = Some(helictl::sim::digital::SensorModel {
        bias,
        ..Default::default()
    });
    let controller = proposed_controller(&s);
    assert!(check("biased", &controller, &s) >= 20);
}

/// A discrete-time, actuator-level controller (the cascade of `four-controllers.toml`, with
/// noisy sensors and actuator limits): between samples its states do not move, and the hot
/// path gives the full evaluation's bits with the command it holds and with another.
#[test]
fn hot_path_of_a_discrete_actuator_level_controller() {
    let mut s = scenario("four-controllers");
    s.simulation.horizon_s = 3.0;
    s.simulation.output_interval_s = 1e-3;
    s.sensors = Some(helictl::sim::digital::SensorModel {
        noise_sd: helictl::model::PlantState {
            position_m: Vector3::new(0.01, 0.01, 0.01),
            ..Default::default()
        },
        seed: 3,
        ..Default::default()
    });
    s.actuators = Some(helictl::sim::digital::ActuatorLimits {
        thrust_n: Some([40.0, 90.0]),
        flap_a_rad: Some([-0.05, 0.05]),
        ..Default::default()
    });
    let built = s
        .controller_named("cascade-pid")
        .unwrap()
        .build(&s)
        .unwrap();
    let controller = built.controller();
    let run = run_controller(&s, controller);
    assert_eq!(run.status, helictl::sim::RunStatus::Completed);
    let cl = closed_loop(&s, controller);
    let mut checked = 0;
    for sample in run.samples.iter().step_by(37) {
        let (_, c) = unpack(&sample.state);
        let Some(Command::Rotor(own)) = controller.held_command(&c[..controller.states()]) else {
            panic!("the cascade holds actuator commands");
        };
        let other = Command::Rotor(helictl::model::RotorInputs {
            main_thrust_n: own.main_thrust_n + 2.0,
            flap_b_rad: own.flap_b_rad - 0.01,
            ..own
        });
        for h in [None, Some(&other)] {
            let (full_derivative, _) = cl
                .evaluate_with(sample.t_s, &sample.state, h, None)
                .unwrap();
            let (derivative, command) = cl.derivative(sample.t_s, &sample.state, h, None).unwrap();
            assert_eq!(derivative, full_derivative, "t = {}", sample.t_s);
            assert_eq!(command, h.copied().unwrap_or(Command::Rotor(own)));
            let states = &derivative.as_slice()[helictl::sim::CLOSED_LOOP_STATES - 16..];
            assert!(states.iter().all(|d| *d == 0.0), "discrete states move");
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
}
