//! `helictl scenario show` documents every key a scenario can have, with its unit.

use helictl::scenario::{Override, Scenario, PAPER_SCENARIO_TOML};

/// The paper scenario with every optional table and key present: continuous-time under
/// Dop853 (with the sampled comparison) and sampled-data under RK4 (with delay and the rate
/// limits that need it).
fn every_key() -> [Scenario; 2] {
    let tables = r#"
[wind]
speed_20ft_m_s = 5.0
direction_rad = 0.0
ground_z_m = 20.0
shear = { kind = "logarithmic", roughness_m = 0.0457 }
[wind.gust]
start_s = 10.0
rise_time_s = 2.0
amplitude_m_s = [4.0, 0.0, 0.0]
returns = false
[wind.turbulence]
severity = "moderate"
model = "series"
seed = 1
altitude_m = 15.0
transport_speed_m_s = 5.0
sample_interval_s = 0.01
min_airspeed_m_s = 1.0
[wind.drag]
density_kg_m3 = 1.225
drag_coefficient = 1.0
area_m2 = [0.2, 0.5, 0.7]
center_of_pressure_m = [0.0, 0.0, 0.0]

[controller_model]
mass_kg = 8.8

[actuators]
told = true
thrust_n = [20.0, 120.0]
thrust_rate_n_s = 500.0
tail_thrust_n = [-8.0, 8.0]
flap_a_rad = [-0.05, 0.05]
flap_b_rad = [-0.05, 0.05]
RATE_LIMITS

[sensors]
seed = 1

[[disturbance.steps]]
time_s = 5.0
force_m_s2 = [0.5, 0.0, 0.0]
moment_n_m = [0.0, 0.0, 0.0]
"#;
    let with = |rate_limits: &str, overrides: &[&str]| {
        let text = format!(
            "{PAPER_SCENARIO_TOML}\n{}",
            tables.replace("RATE_LIMITS", rate_limits)
        );
        let overrides: Vec<Override> = overrides
            .iter()
            .map(|o| Override::parse(o).unwrap())
            .collect();
        Scenario::from_toml_with(&text, &overrides).expect("every key valid")
    };
    [
        with(
            "",
            &[
                "initial.thrust_n=78.48",
                "simulation.compare_sampled_hz=1000.0",
            ],
        ),
        with(
            "tail_thrust_rate_n_s = 50.0\nflap_rate_rad_s = 0.5",
            &[
                "simulation.integrator=rk4",
                "simulation.controller_rate_hz=1000.0",
                "simulation.delay_samples=1",
            ],
        ),
    ]
}

/// The dotted leaf keys of `value` (arrays of tables descend, without indices).
fn leaves(prefix: &str, value: &toml::Value, out: &mut Vec<String>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(&path, v, out);
            }
        }
        toml::Value::Array(a) if a.iter().any(|v| v.is_table()) => {
            for v in a {
                leaves(prefix, v, out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

/// A key name that carries its SI unit.
fn has_unit_suffix(name: &str) -> bool {
    const UNITS: [&str; 14] = [
        "_m", "_m_s", "_m_s2", "_m_s3", "_rad", "_rad_s", "_s", "_hz", "_n", "_n_s", "_n_m", "_kg",
        "_m2", "_kg_m3",
    ];
    UNITS.iter().any(|u| name.ends_with(u))
        || ["_kg_m2", "_per_s", "_per_rad", "_per_sqrt_n"]
            .iter()
            .any(|u| name.ends_with(u))
}

#[test]
fn scenario_show_documents_every_key_with_its_unit() {
    let mut keys = Vec::new();
    for scenario in every_key() {
        let resolved: toml::Table = toml::from_str(&scenario.resolved_toml().unwrap()).unwrap();
        leaves("", &toml::Value::Table(resolved), &mut keys);
    }
    keys.sort();
    keys.dedup();
    assert!(keys.len() > 80, "{} keys", keys.len());
    // The bias and noise keys of [sensors] are documented by one line for all four.
    let sensors_pattern = PAPER_SCENARIO_TOML
        .contains("(likewise velocity_*_m_s, attitude_*_rad, body_rate_*_rad_s)");
    let mut missing = Vec::new();
    let mut undocumented = Vec::new();
    for key in &keys {
        let name = key.rsplit('.').next().unwrap();
        if key.starts_with("sensors.") && name != "seed" && sensors_pattern {
            let kind = if name.contains("_bias_") {
                "bias"
            } else {
                "noise"
            };
            if !PAPER_SCENARIO_TOML.contains(&format!("position_{kind}_m")) {
                missing.push(key.clone());
            }
            continue;
        }
        let assignment = format!("{name} =");
        let Some(line) = PAPER_SCENARIO_TOML.lines().find(|l| {
            l.split(['{', ',', '#', ';'])
                .any(|part| part.trim_start().starts_with(&assignment))
        }) else {
            missing.push(key.clone());
            continue;
        };
        let commented = line
            .split_once(&assignment)
            .is_some_and(|(_, after)| after.contains('#'));
        if !has_unit_suffix(name) && !commented {
            undocumented.push(format!("{key}: {line}"));
        }
    }
    assert!(missing.is_empty(), "not in `scenario show`: {missing:#?}");
    assert!(
        undocumented.is_empty(),
        "no unit in the name and no comment: {undocumented:#?}"
    );
}
