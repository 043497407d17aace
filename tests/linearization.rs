//! The feedback linearization of Eq. (5)–(6) checked numerically against the model.

mod common;

use approx::assert_relative_eq;
use common::{wiggle, wiggle3};
use helictl::linearization::{ExtendedInput, Linearization, BETA1};
use helictl::math::{skew, Vec3};
use helictl::model::dynamics::{rigid_body_derivative, thrust_derivative};
use helictl::model::{rotor, Attitude, HelicopterParams, PlantState, ThrustState};
use helictl::reference::{Helix, Reference};
use helictl::sim::rk4::rk4_step;
use nalgebra::SVector;

type Ext = SVector<f64, 14>;

fn split(y: &Ext) -> (PlantState, ThrustState) {
    (
        PlantState::from_slice(&y.as_slice()[..12]),
        ThrustState {
            thrust_n: y[12],
            thrust_rate_n_s: y[13],
        },
    )
}

/// Arbitrary open-loop inputs of the extended plant, Eq. (4).
fn inputs(t: f64) -> (ExtendedInput, Vec3, Vec3) {
    let input = ExtendedInput {
        thrust_accel_n_s2: wiggle(t, 40.0, 0.2),
        torque_n_m: wiggle3(t, 0.05, 0.7),
    };
    (input, wiggle3(t, 0.8, 1.1), wiggle3(t, 0.3, 2.3))
}

/// Right-hand side of Eq. (4) with the torque applied directly.
fn extended_rhs(p: &HelicopterParams, t: f64, y: &Ext) -> Ext {
    let (plant, thrust) = split(y);
    let (input, d1, d2) = inputs(t);
    let force = Vec3::new(0.0, 0.0, -thrust.thrust_n);
    let dp = rigid_body_derivative(p, &plant, &force, &input.torque_n_m, &d1, &d2);
    let dt = thrust_derivative(&thrust, input.thrust_accel_n_s2);
    let mut out = Ext::zeros();
    dp.write_to(&mut out.as_mut_slice()[..12]);
    out[12] = dt.thrust_n;
    out[13] = dt.thrust_rate_n_s;
    out
}

fn outputs_vec(p: &HelicopterParams, y: &Ext, t: f64) -> SVector<f64, 14> {
    let (plant, thrust) = split(y);
    let x = Linearization::new(p, &plant, &thrust, &Helix::paper().sample(t))
        .unwrap()
        .outputs;
    let mut v = SVector::<f64, 14>::zeros();
    for (j, w) in [x.x1, x.x2, x.x3, x.x4].iter().enumerate() {
        v.fixed_rows_mut::<3>(3 * j).copy_from(w);
    }
    v[12] = x.x5;
    v[13] = x.x6;
    v
}

/// States along a simulated trajectory with arbitrary inputs, from a non-trivial start.
fn trajectory(p: &HelicopterParams) -> Vec<(f64, Ext)> {
    let mut y = Ext::zeros();
    let start = PlantState {
        position_m: Vec3::new(1.0, -2.0, 3.0),
        velocity_m_s: Vec3::new(0.5, -0.3, 0.2),
        attitude_rad: Vec3::new(0.2, -0.15, 0.4),
        body_rate_rad_s: Vec3::new(0.1, -0.2, 0.15),
    };
    start.write_to(&mut y.as_mut_slice()[..12]);
    y[12] = p.hover_thrust_n() * 1.1;
    y[13] = 3.0;
    let h = 1e-3;
    let mut out = Vec::new();
    for k in 0..=3000 {
        let t = k as f64 * h;
        if k % 500 == 0 {
            out.push((t, y));
        }
        y = rk4_step(t, &y, h, |t, y| Ok::<_, ()>(extended_rhs(p, t, y))).unwrap();
    }
    out
}

/// d/dt x(state(t), t) equals the right-hand side of Eq. (6): checked by a fourth-order
/// central difference along the flow direction, at points of a simulated trajectory.
#[test]
fn transformed_system_eq6_matches_the_time_derivative_of_eq5() {
    let p = HelicopterParams::default();
    for (t, y) in trajectory(&p) {
        let f = extended_rhs(&p, t, &y);
        let g = |h: f64| outputs_vec(&p, &(y + f * h), t + h);
        let h = 1e-3;
        let fd = (g(-2.0 * h) - g(2.0 * h) + (g(h) - g(-h)) * 8.0) / (12.0 * h);

        let (plant, thrust) = split(&y);
        let lin = Linearization::new(&p, &plant, &thrust, &Helix::paper().sample(t)).unwrap();
        let (input, d1, d2) = inputs(t);
        let (u1, u2) = lin.forward(&input);
        let x = lin.outputs;
        let mut rhs = SVector::<f64, 14>::zeros();
        let x4dot = u1 - lin.torque_to_x4 * d2;
        for (j, w) in [x.x2, x.x3 + d1, x.x4, x4dot].iter().enumerate() {
            rhs.fixed_rows_mut::<3>(3 * j).copy_from(w);
        }
        rhs[12] = x.x6;
        rhs[13] = u2 + lin.torque_to_x6.dot(&d2);
        for i in 0..14 {
            let scale = rhs[i].abs().max(1.0);
            assert!(
                (fd[i] - rhs[i]).abs() < 1e-8 * scale,
                "t = {t}: component {i}: finite difference {} vs Eq. (6) {}",
                fd[i],
                rhs[i]
            );
        }
    }
}

/// The gain from τ to ẋ4 is (T_M/m) R β1 J⁻¹ (Eq. (6)), and β1 ω̇ = ω̇ × e3.
#[test]
fn beta1_is_the_cross_product_with_e3() {
    let w = Vec3::new(0.3, -1.2, 0.7);
    assert_relative_eq!(BETA1 * w, w.cross(&Vec3::z()), epsilon = 1e-15);
    assert_relative_eq!(BETA1, -skew(&Vec3::z()), epsilon = 1e-15);
}

/// [T_M2; τ] → (u1, u2) → [T_M2; τ] round-trips to ~1e-12 at random states.
#[test]
fn decoupling_inverse_round_trips() {
    let p = HelicopterParams::default();
    for (k, (t, y)) in trajectory(&p).into_iter().enumerate() {
        let (plant, thrust) = split(&y);
        let lin = Linearization::new(&p, &plant, &thrust, &Helix::paper().sample(t)).unwrap();
        let input = ExtendedInput {
            thrust_accel_n_s2: -300.0 + 97.0 * k as f64,
            torque_n_m: Vec3::new(0.3, -0.7, 0.2 * k as f64),
        };
        let (u1, u2) = lin.forward(&input);
        let back = lin.inverse(&u1, u2).unwrap();
        assert_relative_eq!(
            back.thrust_accel_n_s2,
            input.thrust_accel_n_s2,
            max_relative = 1e-12,
            epsilon = 1e-9
        );
        assert_relative_eq!(back.torque_n_m, input.torque_n_m, epsilon = 1e-12);
    }
}

/// The inverse refuses T_M ≤ 0 and cos φ ≈ 0 with a typed error, never NaN.
#[test]
fn singular_decoupling_is_an_error() {
    let p = HelicopterParams::default();
    let r = Helix::paper().sample(0.0);
    let plant = PlantState::at_rest([0.0; 3], 0.0);
    let zero = ThrustState::default();
    let lin = Linearization::new(&p, &plant, &zero, &r).unwrap();
    let err = lin.inverse(&Vec3::zeros(), 0.0).unwrap_err();
    assert!(err.to_string().contains("not positive"), "{err}");

    let rolled = PlantState {
        attitude_rad: Vec3::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
        ..plant
    };
    let lin = Linearization::new(&p, &rolled, &ThrustState::hover(&p), &r).unwrap();
    assert!(lin.inverse(&Vec3::zeros(), 0.0).is_err());

    let pitched = PlantState {
        attitude_rad: Vec3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0),
        ..plant
    };
    let err = Linearization::new(&p, &pitched, &ThrustState::hover(&p), &r).unwrap_err();
    assert!(err.to_string().contains("cos θ"), "{err}");
}

/// R is orthonormal, and d/dt R(Ω(t)) with Ω̇ = Hω equals R ω×: R and H agree.
#[test]
fn rotation_is_orthonormal_and_consistent_with_h() {
    let w = Vec3::new(0.4, -0.3, 0.9);
    for &(phi, theta, psi) in &[(0.1, 0.2, 0.3), (-0.7, 0.5, 2.0), (1.2, -1.1, -2.5)] {
        let angles = Vec3::new(phi, theta, psi);
        let att = Attitude::new(&angles);
        let r = att.rotation();
        assert_relative_eq!(
            r.transpose() * r,
            nalgebra::Matrix3::identity(),
            epsilon = 1e-14
        );
        assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-14);
        let rate = att.attitude_matrix() * w;
        let h = 1e-5;
        let rp = Attitude::new(&(angles + rate * h)).rotation();
        let rm = Attitude::new(&(angles - rate * h)).rotation();
        assert_relative_eq!((rp - rm) / (2.0 * h), r * skew(&w), epsilon = 1e-8);
    }
}

/// Torque-free rigid body: ‖Jω‖ and ωᵀJω are conserved.
#[test]
fn torque_free_rigid_body_conserves_momentum_and_energy() {
    let p = HelicopterParams::default();
    let j = Vec3::from(p.inertia_kg_m2);
    let mut s = PlantState {
        body_rate_rad_s: Vec3::new(0.3, -0.4, 0.25),
        ..PlantState::default()
    };
    let momentum = |s: &PlantState| j.component_mul(&s.body_rate_rad_s).norm();
    let energy = |s: &PlantState| s.body_rate_rad_s.dot(&j.component_mul(&s.body_rate_rad_s));
    let (m0, e0) = (momentum(&s), energy(&s));
    let zero = Vec3::zeros();
    let h = 1e-3;
    let mut y = SVector::<f64, 12>::zeros();
    s.write_to(y.as_mut_slice());
    for k in 0..3000 {
        y = rk4_step(k as f64 * h, &y, h, |_, y| {
            let st = PlantState::from_slice(y.as_slice());
            let mut d = SVector::<f64, 12>::zeros();
            rigid_body_derivative(&p, &st, &zero, &zero, &zero, &zero).write_to(d.as_mut_slice());
            Ok::<_, ()>(d)
        })
        .unwrap();
    }
    s = PlantState::from_slice(y.as_slice());
    assert!(
        s.body_rate_rad_s != Vec3::new(0.3, -0.4, 0.25),
        "the body tumbles"
    );
    assert_relative_eq!(momentum(&s), m0, max_relative = 1e-10);
    assert_relative_eq!(energy(&s), e0, max_relative = 1e-10);
}

/// Hover trim (T_M = m g, level, T_T balancing Q_m) is an equilibrium of Eq. (1).
#[test]
fn hover_trim_stays_put() {
    let p = HelicopterParams::default();
    let trim = rotor::hover_trim(&p).unwrap();
    assert_relative_eq!(
        p.x_t_m * trim.tail_thrust_n,
        rotor::main_rotor_torque_n_m(&p, trim.main_thrust_n),
        epsilon = 1e-12
    );
    let s = PlantState::at_rest([1.0, 2.0, -3.0], 0.7);
    let zero = Vec3::zeros();
    let d = helictl::model::dynamics::plant_derivative(&p, &s, &trim, &zero, &zero);
    let mut v = [0.0; 12];
    d.write_to(&mut v);
    assert!(v.iter().all(|x| x.abs() < 1e-12), "{v:?}");
}

/// Eq. (3) and its inverse round-trip; Eq. (2) reduces to [0, 0, −T_M] at zero flapping.
#[test]
fn rotor_maps_round_trip() {
    let p = HelicopterParams::default();
    let tau = Vec3::new(0.4, -0.9, 0.3);
    let inputs = rotor::rotor_inputs_for_torque(&p, 81.0, &tau).unwrap();
    assert_relative_eq!(rotor::body_torque_n_m(&p, &inputs), tau, epsilon = 1e-13);
    let flat = helictl::model::RotorInputs {
        main_thrust_n: 80.0,
        ..Default::default()
    };
    assert_relative_eq!(
        rotor::body_force_n(helictl::model::ForceModel::Flapping, &flat),
        rotor::body_force_n(helictl::model::ForceModel::Simplified, &flat),
        epsilon = 1e-15
    );
}

/// F and G as matrices (what the Python package's `linearize` hands out) are Eq. (6):
/// F + G [T_M2; τ] equals `forward` at points of a simulated trajectory, and G's columns are
/// the responses to unit inputs.
#[test]
fn drift_and_gain_matrices_are_eq6() {
    let p = HelicopterParams::default();
    for (t, y) in trajectory(&p) {
        let (plant, thrust) = split(&y);
        let lin = Linearization::new(&p, &plant, &thrust, &Helix::paper().sample(t)).unwrap();
        let (input, _, _) = inputs(t);
        let v = nalgebra::Vector4::new(
            input.thrust_accel_n_s2,
            input.torque_n_m[0],
            input.torque_n_m[1],
            input.torque_n_m[2],
        );
        let u = lin.drift() + lin.gain() * v;
        let (u1, u2) = lin.forward(&input);
        let expected = [u1[0], u1[1], u1[2], u2];
        for i in 0..4 {
            let scale = expected[i].abs().max(1.0);
            assert!(
                (u[i] - expected[i]).abs() < 1e-12 * scale,
                "t = {t}: u[{i}] = {} from F + G v, {} from forward",
                u[i],
                expected[i]
            );
        }
        assert_eq!(lin.gain()[(3, 0)], 0.0, "T_M2 does not reach u2");
    }
}
