//! `helictl replay`: input parsing with line-numbered errors, and the open-loop plant.

use helictl::math::Vec3;
use helictl::model::{rotor, HelicopterParams, PlantState};
use helictl::sim::replay::{parse_inputs, replay, Hold, InputRow, Replay, ReplayIntegrator};

fn trim_rows(n: usize, dt: f64) -> String {
    let p = HelicopterParams::default();
    let t = rotor::hover_trim(&p).unwrap();
    let mut s = String::from("# comment\nb_rad,t_s,T_T_N,a_rad,T_M_N\n");
    for k in 0..n {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            t.flap_b_rad,
            k as f64 * dt,
            t.tail_thrust_n,
            t.flap_a_rad,
            t.main_thrust_n
        ));
    }
    s
}

#[test]
fn columns_in_any_order_and_missing_disturbances_are_zero() {
    let rows = parse_inputs(&trim_rows(3, 0.1)).unwrap();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[2].t_s, 0.2);
    assert_eq!(rows[1].d1_m_s2, Vec3::zeros());
    assert!((rows[0].rotor.main_thrust_n - 78.48).abs() < 1e-12);
}

#[test]
fn malformed_inputs_name_the_line() {
    let good = "t_s,T_M_N,T_T_N,a_rad,b_rad\n0,78,4,0,0\n";
    for (text, line, needle) in [
        (
            "t_s,T_M_N,T_T_N,a_rad\n0,1,2,3\n",
            1,
            "missing required column `b_rad`",
        ),
        (
            "t_s,T_M_N,T_T_N,a_rad,b_rad,wind\n0,1,2,3,4,5\n",
            1,
            "unknown column `wind`",
        ),
        (
            &format!("{good}0.1,78,x,0,0\n"),
            3,
            "`T_T_N` = \"x\" is not a number",
        ),
        (&format!("{good}0.1,NaN,4,0,0\n"), 3, "not finite"),
        (&format!("{good}0.0,78,4,0,0\n"), 3, "does not increase"),
        (&format!("# c\n{good}0.1,78,4,0\n"), 4, "malformed row"),
        ("t_s,T_M_N,T_T_N,a_rad,b_rad\n", 0, "no data rows"),
    ] {
        let err = parse_inputs(text).unwrap_err();
        assert_eq!(err.line, line, "{text:?}: {err}");
        assert!(err.to_string().contains(needle), "{text:?}: {err}");
    }
}

#[test]
fn hover_trim_replays_to_the_same_state_with_both_integrators() {
    let rows = parse_inputs(&trim_rows(51, 0.1)).unwrap();
    let x0 = PlantState::at_rest([1.0, -2.0, -10.0], 0.3);
    let p = HelicopterParams::default();
    for integrator in [
        ReplayIntegrator::Dop853 {
            rtol: 1e-12,
            atol: 1e-12,
        },
        ReplayIntegrator::Rk4 { substeps: 5 },
    ] {
        let r = replay(&p, &x0, &rows, Hold::Zoh, integrator);
        assert!(r.stopped.is_none());
        assert_eq!(r.states.len(), 51);
        let (t, last) = r.states.last().unwrap();
        assert!((t - 5.0).abs() < 1e-12);
        assert!((last.position_m - x0.position_m).norm() < 1e-9, "{last:?}");
    }
}

#[test]
fn dop853_and_rk4_agree_on_a_manoeuvre_and_hold_modes_differ() {
    let text = std::fs::read_to_string("data/hover_doublet_inputs.csv").unwrap();
    let rows = parse_inputs(&text).unwrap();
    let p = HelicopterParams::default();
    let x0 = PlantState::at_rest([0.0, 0.0, -10.0], 0.0);
    let a = replay(
        &p,
        &x0,
        &rows,
        Hold::Zoh,
        ReplayIntegrator::Dop853 {
            rtol: 1e-12,
            atol: 1e-12,
        },
    );
    let b = replay(
        &p,
        &x0,
        &rows,
        Hold::Zoh,
        ReplayIntegrator::Rk4 { substeps: 20 },
    );
    let c = replay(
        &p,
        &x0,
        &rows,
        Hold::Linear,
        ReplayIntegrator::Dop853 {
            rtol: 1e-12,
            atol: 1e-12,
        },
    );
    let last = |r: &helictl::sim::replay::Replay| r.states.last().unwrap().1;
    assert!((last(&a).position_m - last(&b).position_m).norm() < 1e-8);
    assert!(
        (last(&a).position_m - x0.position_m).norm() > 1e-3,
        "the doublet moves it"
    );
    assert!((last(&a).position_m - last(&c).position_m).norm() > 1e-6);
}

/// RK4 (10 substeps a row) and Dop853 (rtol 1e-10, atol 1e-12).
const BOTH: [ReplayIntegrator; 2] = [
    ReplayIntegrator::Rk4 { substeps: 10 },
    ReplayIntegrator::Dop853 {
        rtol: 1e-10,
        atol: 1e-12,
    },
];

/// The replay of `rows` from rest at the origin, zero-order hold.
fn from_rest(rows: &[InputRow], integrator: ReplayIntegrator) -> Replay {
    replay(
        &HelicopterParams::default(),
        &PlantState::at_rest([0.0; 3], 0.0),
        rows,
        Hold::Zoh,
        integrator,
    )
}

#[test]
fn a_replay_that_tumbles_stops_and_keeps_its_states() {
    // Full pitch flapping: θ passes 90° within a few seconds.
    let mut text = String::from("t_s,T_M_N,T_T_N,a_rad,b_rad\n");
    for k in 0..=100 {
        text.push_str(&format!("{},78.48,4.03,0.05,0.0019\n", k as f64 * 0.05));
    }
    let rows = parse_inputs(&text).unwrap();
    // Dop853's adaptive steps cross θ = 90° between two rows (0.40 s: 84.7°; 0.45 s: 72.9°
    // with φ near 180°, the other side of the singularity): each accepted step is checked.
    for integrator in BOTH {
        let r = from_rest(&rows, integrator);
        let (t, reason) = r.stopped.clone().expect("must stop");
        assert!(
            reason.contains("singular attitude"),
            "{integrator:?}: {reason}"
        );
        assert!(t < 5.0 && r.states.len() > 2 && r.states.len() < 101);
        // The stop is where θ passed 90° (a substep or a step), after the last kept row and
        // within the interval to the next.
        let last_kept = r.states.last().unwrap().0;
        assert!(
            t > last_kept && t <= last_kept + 0.05 + 1e-12,
            "{t} after {last_kept}"
        );
        assert!(
            (last_kept - 0.4).abs() < 1e-9,
            "{integrator:?} kept rows to {last_kept}"
        );
        assert!(reason.contains(&format!("at t = {} s", helictl::math::Short(last_kept))));
    }
}

/// Errors give the true line, blank lines and comments counted; a non-positive main-rotor
/// thrust is refused.
#[test]
fn input_errors_give_true_lines_and_refuse_non_positive_thrust() {
    use helictl::sim::replay::parse_inputs;
    let text = "# inputs\nt_s,T_M_N,T_T_N,a_rad,b_rad\n\n0.0,78.5,0,0,0\n\n\n0.1,x,0,0,0\n";
    let e = parse_inputs(text).unwrap_err();
    assert_eq!(e.line, 7, "{}", e.message);
    let text = "t_s,T_M_N,T_T_N,a_rad,b_rad\n\n0.0,-1.0,0,0,0\n";
    let e = parse_inputs(text).unwrap_err();
    assert_eq!(e.line, 3);
    assert!(e.message.contains("must be > 0"), "{}", e.message);
}

/// A replay whose input rows lie at astronomic times names them short: the stop reason
/// quotes times in scientific form, not hundreds of digits.
#[test]
fn a_replay_at_astronomic_times_names_them_short() {
    let text = "t_s,T_M_N,T_T_N,a_rad,b_rad\n1e300,80,4.03,0,0\n2e300,80,4.03,0,0\n";
    let rows = parse_inputs(text).unwrap();
    for integrator in BOTH {
        let r = from_rest(&rows, integrator);
        let (t, reason) = r.stopped.clone().expect("an astronomic step must stop");
        assert!(reason.contains("e300"), "{reason}");
        // Where it stopped: inside the interval, not its end row.
        assert!((1e300..2e300).contains(&t), "{t}: {reason}");
        assert!(reason.len() < 300, "{reason}");
        assert!(!reason.contains("00000000"), "{reason}");
    }
}
