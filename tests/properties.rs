//! Property tests: random states and inputs, random initial conditions, random bytes and
//! mutated files. Case counts are bounded so CI stays fast; cargo-fuzz targets in `fuzz/`
//! explore the parsers further.

mod common;

use helictl::experiment::{proposed_controller, run_controller};
use helictl::linearization::{ExtendedInput, Linearization};
use helictl::math::Vec3;
use helictl::model::dynamics::rigid_body_derivative;
use helictl::model::{HelicopterParams, PlantState, ThrustState};
use helictl::reference::{Helix, Reference};
use helictl::scenario::{check_feasibility, Scenario, PAPER_SCENARIO_TOML};
use helictl::sim::replay::parse_inputs;
use helictl::sim::RunStatus;
use proptest::prelude::*;

fn vec3(r: f64) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(a, b, c)| Vec3::new(a, b, c))
}

prop_compose! {
    fn plant_state()(p in vec3(20.0), v in vec3(5.0), phi in -1.2..1.2f64, theta in -1.2..1.2f64,
                     psi in -3.0..3.0f64, w in vec3(2.0)) -> PlantState {
        PlantState { position_m: p, velocity_m_s: v, attitude_rad: Vec3::new(phi, theta, psi), body_rate_rad_s: w }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// At random states and inputs, d/dt of x1..x6 along the flow equals Eq. (6) and the
    /// decoupling inverse round-trips.
    #[test]
    fn linearization_identity_and_inverse_at_random_states(
        plant in plant_state(),
        thrust in 20.0..150.0f64,
        thrust_rate in -50.0..50.0f64,
        tm2 in -500.0..500.0f64,
        tau in vec3(2.0),
        d1 in vec3(2.0),
        d2 in vec3(1.0),
        t in 0.0..60.0f64,
    ) {
        let p = HelicopterParams::default();
        let ts = ThrustState { thrust_n: thrust, thrust_rate_n_s: thrust_rate };
        let helix = Helix::paper();
        let lin = Linearization::new(&p, &plant, &ts, &helix.sample(t)).unwrap();
        let input = ExtendedInput { thrust_accel_n_s2: tm2, torque_n_m: tau };

        let (u1, u2) = lin.forward(&input);
        let back = lin.inverse(&u1, u2).unwrap();
        prop_assert!((back.thrust_accel_n_s2 - tm2).abs() <= 1e-9 * (1.0 + tm2.abs()));
        prop_assert!((back.torque_n_m - tau).amax() <= 1e-10 * (1.0 + tau.amax()));

        // Flow direction of the extended plant.
        let force = Vec3::new(0.0, 0.0, -thrust);
        let dp = rigid_body_derivative(&p, &plant, &force, &tau, &d1, &d2);
        let outputs = |h: f64| {
            let s = PlantState {
                position_m: plant.position_m + dp.position_m * h,
                velocity_m_s: plant.velocity_m_s + dp.velocity_m_s * h,
                attitude_rad: plant.attitude_rad + dp.attitude_rad * h,
                body_rate_rad_s: plant.body_rate_rad_s + dp.body_rate_rad_s * h,
            };
            let th = ThrustState { thrust_n: thrust + thrust_rate * h, thrust_rate_n_s: thrust_rate + tm2 * h };
            Linearization::new(&p, &s, &th, &helix.sample(t + h)).unwrap().outputs
        };
        let h = 1e-4;
        let (a, b, c, d) = (outputs(-2.0 * h), outputs(-h), outputs(h), outputs(2.0 * h));
        let fd = |f: fn(&helictl::linearization::LinearizedOutputs) -> Vec3| {
            (f(&a) - f(&d) + (f(&c) - f(&b)) * 8.0) / (12.0 * h)
        };
        let x = lin.outputs;
        let x4dot = u1 - lin.torque_to_x4 * d2;
        let checks = [
            (fd(|o| o.x1), x.x2),
            (fd(|o| o.x2), x.x3 + d1),
            (fd(|o| o.x3), x.x4),
            (fd(|o| o.x4), x4dot),
        ];
        for (i, (num, rhs)) in checks.iter().enumerate() {
            prop_assert!((num - rhs).amax() <= 1e-6 * (1.0 + rhs.amax()), "x{}: {num:?} vs {rhs:?}", i + 2);
        }
        let yaw = |o: &helictl::linearization::LinearizedOutputs| Vec3::new(o.x5, o.x6, 0.0);
        let num = (yaw(&a) - yaw(&d) + (yaw(&c) - yaw(&b)) * 8.0) / (12.0 * h);
        prop_assert!((num[0] - x.x6).abs() <= 1e-6 * (1.0 + x.x6.abs()));
        let x6dot = u2 + lin.torque_to_x6.dot(&d2);
        prop_assert!((num[1] - x6dot).abs() <= 1e-6 * (1.0 + x6dot.abs()));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// Random feasible initial conditions near the paper's, each error at most 95 % of its
    /// barrier: the BLF run keeps every barrier. (From a start at the barrier's edge the
    /// flow may leave at once: with ψ(0) 0.0236 rad further from ψ_d, e6(0) is 0.99958 kb6
    /// and e6 passes kb6 within the first 1 ms step; Theorem 1 assumes a start inside.)
    #[test]
    fn blf_keeps_every_barrier_from_random_feasible_starts(
        dp in vec3(0.6),
        dv in vec3(0.2),
        dyaw in -0.04..0.04f64,
    ) {
        let text = PAPER_SCENARIO_TOML
            .replace(
                "position_m = [2.0, 2.0, 1.5]",
                &format!("position_m = [{}, {}, {}]", 2.0 + dp[0], 2.0 + dp[1], 1.5 + dp[2]),
            )
            .replace(
                "velocity_m_s = [0.0, 0.0, 0.0]",
                &format!("velocity_m_s = [{}, {}, {}]", dv[0], dv[1], dv[2]),
            )
            .replace("attitude_rad = [0.0, 0.0, -0.1]", &format!("attitude_rad = [0.0, 0.0, {}]", -0.1 + dyaw))
            .replace("integrator = \"dop853\"", "integrator = \"rk4\"")
            .replace("horizon_s = 60.0", "horizon_s = 12.0");
        let s = Scenario::from_toml(&text).unwrap();
        let start = check_feasibility(&s);
        prop_assume!(start.is_ok_and(|f| f.entries.iter().all(|e| e.usage() <= 0.95)));
        let run = run_controller(&s, &proposed_controller(&s));
        prop_assert_eq!(&run.status, &RunStatus::Completed);
        let worst = run
            .samples
            .iter()
            .flat_map(|x| x.evaluated.evaluation.telemetry.usage.to_array())
            .fold(0.0, f64::max);
        prop_assert!(worst < 1.0, "max usage {worst}");
    }
}

fn mutate(text: &str, ops: &[(u8, usize, char)]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for &(op, at, c) in ops {
        if s.is_empty() {
            s.push(c);
            continue;
        }
        let i = at % s.len();
        match op % 4 {
            0 => {
                s.remove(i);
            }
            1 => s.insert(i, c),
            2 => s[i] = c,
            _ => {
                let j = (i + 17) % s.len();
                s.swap(i, j);
            }
        }
    }
    s.into_iter().collect()
}

fn chars() -> impl Strategy<Value = char> {
    prop_oneof![
        Just('['),
        Just(']'),
        Just('='),
        Just('"'),
        Just('\n'),
        Just(','),
        Just('-'),
        Just('.'),
        Just('e'),
        Just('0'),
        Just('9'),
        Just('#'),
        Just(' '),
        any::<char>()
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Random bytes never panic the scenario parser.
    #[test]
    fn random_text_is_an_error_or_a_scenario(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Scenario::from_toml(&text);
        let _ = parse_inputs(&text);
    }

    /// Mutations of the paper scenario are an error naming something, or a scenario whose
    /// feasibility check answers (never a panic).
    #[test]
    fn mutated_scenarios_never_panic(ops in proptest::collection::vec((any::<u8>(), any::<usize>(), chars()), 1..6)) {
        let text = mutate(PAPER_SCENARIO_TOML, &ops);
        match Scenario::from_toml(&text) {
            Ok(s) => { let _ = check_feasibility(&s); }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// Mutations of the example input CSV are an error with a line, or rows.
    #[test]
    fn mutated_csv_never_panics(ops in proptest::collection::vec((any::<u8>(), any::<usize>(), chars()), 1..6)) {
        let base = std::fs::read_to_string("data/hover_doublet_inputs.csv").unwrap();
        let text = mutate(&base, &ops);
        match parse_inputs(&text) {
            Ok(rows) => prop_assert!(!rows.is_empty()),
            Err(e) => prop_assert!(!e.message.is_empty()),
        }
    }
}

/// A `runs.csv` as a Monte Carlo writes it (three short runs, both controllers).
fn runs_csv() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        use helictl::montecarlo::{self, MonteCarloSpec};
        let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
            .unwrap()
            .replace(
                "controller_rate_hz = 1000.0",
                "controller_rate_hz = 1000.0\nhorizon_s = 0.2",
            );
        let base = Scenario::from_toml(&text).unwrap();
        let spec = MonteCarloSpec::from_toml(&base.source).unwrap();
        let rows = montecarlo::run(
            &montecarlo::StudyConfig {
                threads: 1,
                ..montecarlo::StudyConfig::new(&base, &spec, 3, 1)
            },
            &|| {},
        )
        .unwrap();
        String::from_utf8(montecarlo::to_csv(&rows).unwrap()).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// A `runs.csv` reads back to rows that write the same bytes; a mutated one is an error
    /// naming its line, or rows that read back to themselves (what merge and resume rely on).
    #[test]
    fn runs_csv_round_trips_and_mutations_never_panic(ops in proptest::collection::vec((any::<u8>(), any::<usize>(), chars()), 0..6)) {
        use helictl::montecarlo::{from_csv, to_csv};
        let base = runs_csv();
        let rows = from_csv(base).unwrap();
        prop_assert_eq!(to_csv(&rows).unwrap(), base.as_bytes());
        let text = mutate(base, &ops);
        match from_csv(&text) {
            Ok(rows) => {
                if let Ok(bytes) = to_csv(&rows) {
                    let again = from_csv(std::str::from_utf8(&bytes).unwrap()).unwrap();
                    prop_assert_eq!(again, rows);
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

/// A random term: a frequency from a short list (so that terms share frequencies), a phase
/// that is zero half the time.
fn sinusoid() -> impl Strategy<Value = helictl::disturbance::Sinusoid> {
    (
        -3.0..3.0f64,
        prop::sample::select(vec![0.1, 0.4, 0.45, 0.5, 0.6, 2.0, 7.5]),
        prop_oneof![Just(0.0), -7.0..7.0f64],
    )
        .prop_map(|(amplitude, angular_rate_rad_s, phase_rad)| {
            helictl::disturbance::Sinusoid {
                amplitude,
                angular_rate_rad_s,
                phase_rad,
            }
        })
}

fn environment() -> impl Strategy<Value = helictl::disturbance::Environment> {
    let axis = || proptest::collection::vec(sinusoid(), 0..4);
    (
        [axis(), axis(), axis()],
        [axis(), axis(), axis()],
        proptest::collection::vec((0.0..50.0f64, vec3(1.0), vec3(1.0)), 0..3),
    )
        .prop_map(|(force, moment, steps)| helictl::disturbance::Environment {
            sinusoids: helictl::disturbance::SinusoidalDisturbance {
                force_m_s2: force,
                moment_n_m: moment,
            },
            steps: steps
                .into_iter()
                .map(|(time_s, f, m)| helictl::disturbance::StepDisturbance {
                    time_s,
                    force_m_s2: f.into(),
                    moment_n_m: m.into(),
                })
                .collect(),
            wind: None,
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// The prepared disturbance layouts are `Environment::time_dependent` bit for bit, alone
    /// and with the waves of four environments' shared frequencies (a lane batch).
    #[test]
    fn prepared_disturbances_are_time_dependent_bit_for_bit(
        environments in proptest::collection::vec(environment(), 4),
        times in proptest::collection::vec(0.0..100.0f64, 1..20),
    ) {
        use helictl::disturbance::{SharedFrequencies, TimeDisturbance, STACK_FREQUENCIES};
        let prepared: Vec<TimeDisturbance> = environments.iter().map(TimeDisturbance::new).collect();
        let banks: Vec<_> = prepared.iter().map(|p| p.sinusoids()).collect();
        let shared = SharedFrequencies::new(&banks);
        prop_assert!(shared.len() <= STACK_FREQUENCIES);
        let mut waves = [(0.0, 0.0); STACK_FREQUENCIES];
        let bits = |v: Vec3| v.map(f64::to_bits);
        for &t_s in &times {
            shared.waves(t_s, &mut waves);
            for (i, (e, p)) in environments.iter().zip(&prepared).enumerate() {
                let (d1, d2) = e.time_dependent(t_s);
                let (a1, a2) = p.evaluate(t_s);
                prop_assert_eq!(bits(a1), bits(d1));
                prop_assert_eq!(bits(a2), bits(d2));
                let map = shared.map(i);
                let (b1, b2) = p.evaluate_with(t_s, |f| waves[map[f]]);
                prop_assert_eq!(bits(b1), bits(d1));
                prop_assert_eq!(bits(b2), bits(d2));
            }
        }
    }
}
