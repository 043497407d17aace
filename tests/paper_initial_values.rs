//! The controller's output at t = 0 on the paper scenario (values given in issue #3).

use helictl::control::{Backstepping, BacksteppingGains, Controller, Measurement};
use helictl::model::{rotor, HelicopterParams, PlantState, ThrustState};
use helictl::reference::{Helix, Reference};

fn paper_start() -> (
    Backstepping,
    Measurement,
    helictl::reference::ReferenceSample,
) {
    let params = HelicopterParams::default();
    let controller = Backstepping::proposed(params, BacksteppingGains::paper_scenario());
    let measurement = Measurement {
        plant: PlantState::at_rest([2.0, 2.0, 1.5], -0.1),
        thrust: ThrustState::hover(&params),
    };
    (controller, measurement, Helix::paper().sample(0.0))
}

#[test]
fn controller_output_at_t0_matches_the_reference_values() {
    let (controller, m, r) = paper_start();
    let mut state = [0.0; 16];
    controller.initial_state(0.0, &m, &r, &mut state).unwrap();
    let mut derivative = [0.0; 16];
    let eval = controller
        .evaluate(0.0, &m, &r, &state, None, &mut derivative)
        .unwrap();
    let e2 = eval.telemetry.errors.e2;
    let rotor = rotor::rotor_inputs_for_torque(
        &controller.params,
        m.thrust.thrust_n,
        &eval.command.torque_n_m,
    )
    .unwrap();
    println!(
        "T_M2 = {}, rotor = {rotor:?}, e2 = {e2:?}",
        eval.command.thrust_accel_n_s2
    );
    assert!((eval.command.thrust_accel_n_s2 - (-541.44)).abs() < 0.01);
    assert!((rotor.tail_thrust_n - 4.3253).abs() < 1e-4);
    assert!((rotor.flap_a_rad - (-0.028491)).abs() < 1e-6);
    assert!((rotor.flap_b_rad - 0.014344).abs() < 1e-6);
    for (got, want) in e2.iter().zip([-1.724, -0.914, -1.840]) {
        assert!((got - want).abs() < 1e-3, "e2 = {e2:?}");
    }
}
