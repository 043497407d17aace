//! Calling the controller from a flight loop: state in, [T_M2; τ] and [T_M, T_T, a, b] out.
//!
//! Only the core is used here (`model`, `control`, `reference`, `linearization`): the same
//! calls compile with `--no-default-features` for a `#![no_std]` target. The "plant" below
//! is a crude Euler integration standing in for the real helicopter and its sensors.
//!
//! `cargo run --release --example flight_loop`

use helictl::control::{Backstepping, BacksteppingGains, Controller, ControllerState, Measurement};
use helictl::model::dynamics::{plant_derivative, thrust_derivative};
use helictl::model::rotor::rotor_inputs_for_torque;
use helictl::model::{HelicopterParams, PlantState, ThrustState};
use helictl::reference::{Reference, Setpoint};

fn main() {
    let params = HelicopterParams::default();
    let controller = Backstepping::proposed(params, BacksteppingGains::paper_scenario());
    let reference = Setpoint {
        position_m: [1.0, -1.0, -5.0],
        yaw_rad: 0.05,
    };

    // Sensors at start-up.
    let mut measurement = Measurement {
        plant: PlantState::at_rest([0.0, 0.0, -4.5], 0.0),
        thrust: ThrustState::hover(&params),
    };
    // The controller's states (observers, filters): `controller.states()` of them, here the
    // built-in laws' fixed layout.
    let mut state = ControllerState::zeros();
    let start = reference.sample(0.0);
    if let Err(e) = controller.initial_state(0.0, &measurement, &start, state.as_mut_slice()) {
        return eprintln!("cannot start: {e}");
    }
    let mut state_derivative = ControllerState::zeros();

    let dt = 1e-3; // 1 kHz loop
    for k in 0..20_000 {
        let t = k as f64 * dt;
        // 1. Controller step: reads the state, returns the command and writes its own
        //    derivative. (`controller.stage` gives the same two without the telemetry printed
        //    below, about 20 % cheaper: the call for a loop that logs nothing.)
        let (r, ds) = (reference.sample(t), state_derivative.as_mut_slice());
        let step = match controller.evaluate(t, &measurement, &r, state.as_slice(), None, ds) {
            Ok(s) => s,
            Err(e) => return eprintln!("t = {t:.3} s: {e} — hand over to the safety pilot"),
        };
        // 2. Actuators: τ → (T_T, a, b) by the inverse of Eq. (3); T_M is integrated from T_M2.
        let rotor = match rotor_inputs_for_torque(
            &params,
            measurement.thrust.thrust_n,
            &step.command.torque_n_m,
        ) {
            Ok(r) => r,
            Err(e) => return eprintln!("t = {t:.3} s: {e}"),
        };
        // 3. The controller's own states (observers, filters) advance with the loop.
        state += state_derivative * dt;

        // Stand-in plant (Euler), no disturbance.
        let zero = helictl::math::Vec3::zeros();
        let dp = plant_derivative(&params, &measurement.plant, &rotor, &zero, &zero);
        let dt_thrust = thrust_derivative(&measurement.thrust, step.command.thrust_accel_n_s2);
        let p = &mut measurement.plant;
        p.position_m += dp.position_m * dt;
        p.velocity_m_s += dp.velocity_m_s * dt;
        p.attitude_rad += dp.attitude_rad * dt;
        p.body_rate_rad_s += dp.body_rate_rad_s * dt;
        measurement.thrust.thrust_n += dt_thrust.thrust_n * dt;
        measurement.thrust.thrust_rate_n_s += dt_thrust.thrust_rate_n_s * dt;

        if k % 5000 == 0 {
            println!(
                "t = {t:5.1} s  P = [{:6.3}, {:6.3}, {:6.3}] m  T_M = {:6.2} N  T_T = {:5.3} N  a = {:7.4} rad  b = {:7.4} rad  max |e|/kb = {:.3}",
                p.position_m[0],
                p.position_m[1],
                p.position_m[2],
                rotor.main_thrust_n,
                rotor.tail_thrust_n,
                rotor.flap_a_rad,
                rotor.flap_b_rad,
                step.telemetry.usage.to_array().iter().copied().fold(0.0, f64::max)
            );
        }
    }
}
