//! The wind a run flies through is in its time series: total wind, turbulence, airspeed and
//! altitude, consistent with the state and the scenario.

use helictl::experiment::{proposed_controller, run_controller};
use helictl::output::timeseries::{header, row};
use helictl::scenario::Scenario;

fn column(name: &str) -> usize {
    header()
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn wind_turbulence_airspeed_and_altitude_are_logged() {
    let s = Scenario::from_toml(
        "[simulation]\nhorizon_s = 2.0\n[wind]\nspeed_20ft_m_s = 5.0\nground_z_m = 20.0\nshear = { kind = \"none\" }\n[wind.turbulence]\nseverity = \"from-mean-wind\"\nseed = 3\n",
    )
    .unwrap();
    let run = run_controller(&s, &proposed_controller(&s));
    let (vx, vy, vz, z) = (
        column("vx_m_s"),
        column("vy_m_s"),
        column("vz_m_s"),
        column("z_m"),
    );
    let (wx, wy, wz) = (
        column("windx_m_s"),
        column("windy_m_s"),
        column("windz_m_s"),
    );
    let (tu, tv, tw) = (
        column("turbu_m_s"),
        column("turbv_m_s"),
        column("turbw_m_s"),
    );
    let (airspeed, altitude) = (column("airspeed_m_s"), column("altitude_m"));
    let mut turbulence_seen = false;
    for sample in &run.samples {
        let r = row(sample);
        assert_eq!(r.len(), header().len());
        // No shear, direction +x: the wind is the mean wind plus the turbulence, with w up.
        assert!((r[wx] - (5.0 + r[tu])).abs() < 1e-12, "t = {}", r[0]);
        assert!((r[wy] - r[tv]).abs() < 1e-12);
        assert!((r[wz] + r[tw]).abs() < 1e-12);
        let rel = [r[vx] - r[wx], r[vy] - r[wy], r[vz] - r[wz]];
        let speed = (rel[0] * rel[0] + rel[1] * rel[1] + rel[2] * rel[2]).sqrt();
        assert!((r[airspeed] - speed).abs() < 1e-12);
        assert!((r[altitude] - (20.0 - r[z])).abs() < 1e-12);
        turbulence_seen |= r[tu] != 0.0 && r[tw] != 0.0;
    }
    assert!(turbulence_seen);
}

#[test]
fn still_air_logs_no_wind_and_the_ground_speed() {
    let s = Scenario::from_toml("[simulation]\nhorizon_s = 0.5\n").unwrap();
    let run = run_controller(&s, &proposed_controller(&s));
    let (vx, vy, vz) = (column("vx_m_s"), column("vy_m_s"), column("vz_m_s"));
    for sample in &run.samples {
        let r = row(sample);
        for name in [
            "windx_m_s",
            "windy_m_s",
            "windz_m_s",
            "turbu_m_s",
            "turbv_m_s",
            "turbw_m_s",
        ] {
            assert_eq!(r[column(name)], 0.0, "{name}");
        }
        let speed = (r[vx] * r[vx] + r[vy] * r[vy] + r[vz] * r[vz]).sqrt();
        assert!((r[column("airspeed_m_s")] - speed).abs() < 1e-12);
        assert_eq!(r[column("altitude_m")], -r[column("z_m")]);
    }
}

/// In-loop turbulence flies with the run: continuous-time RK4 and Dop853 meet the same
/// noise, each at its own trajectory's altitude and airspeed, so their logged turbulence
/// agrees to what their trajectories differ by; and a run is the same bits twice.
#[test]
fn in_loop_turbulence_is_the_same_for_either_integrator_and_deterministic() {
    let text = |integrator: &str| {
        format!(
            "[simulation]\nhorizon_s = 5.0\nintegrator = \"{integrator}\"\n[wind]\nspeed_20ft_m_s = 7.7\nground_z_m = 20.0\n[wind.turbulence]\nseverity = \"light\"\nseed = 4\n"
        )
    };
    let turbulence = |integrator: &str| -> Vec<[f64; 3]> {
        let s = Scenario::from_toml(&text(integrator)).unwrap();
        let run = run_controller(&s, &proposed_controller(&s));
        assert_eq!(run.samples.len(), 501, "{integrator}: {:?}", run.status);
        let cols = [
            column("turbu_m_s"),
            column("turbv_m_s"),
            column("turbw_m_s"),
        ];
        run.samples
            .iter()
            .map(|x| {
                let r = row(x);
                cols.map(|c| r[c])
            })
            .collect()
    };
    let (rk4, dop853) = (turbulence("rk4"), turbulence("dop853"));
    assert_eq!(rk4, turbulence("rk4"));
    let sigma = rk4.iter().map(|r| r[0] * r[0]).sum::<f64>() / rk4.len() as f64;
    assert!(
        sigma.sqrt() > 0.05,
        "turbulence present: σ_u ≈ {}",
        sigma.sqrt()
    );
    for (a, b) in rk4.iter().zip(&dop853) {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-3 * sigma.sqrt(), "{a:?} vs {b:?}");
        }
    }
}

/// A flight that leaves the Dryden model's 10–1000 ft while its turbulence follows it is
/// warned about, with the time and altitude; one that stays inside is not.
#[test]
fn leaving_the_low_altitude_model_mid_flight_is_a_warning() {
    let with_ground = |ground_z_m: f64| {
        Scenario::from_toml(&format!(
            "[simulation]\nhorizon_s = 8.0\n[wind]\nspeed_20ft_m_s = 1.0\nground_z_m = {ground_z_m}\nshear = {{ kind = \"none\" }}\n[wind.turbulence]\nseverity = \"from-mean-wind\"\nseed = 2\n"
        ))
        .unwrap()
    };
    // The start z = 1.5 m is 5.5 m above a ground at z = 7; the helix takes z to 5 and beyond
    // (down), below 10 ft = 3.05 m above ground.
    let low = helictl::experiment::run_comparison(&with_ground(7.0)).unwrap();
    let (t, altitude) = low
        .run("blf")
        .unwrap()
        .left_turbulence_model
        .expect("left the model");
    assert!(
        t > 0.0 && altitude < 3.048 && altitude > 2.9,
        "t = {t}, {altitude} m"
    );
    let said: Vec<&String> = low
        .warnings
        .iter()
        .filter(|w| w.contains("outside the Dryden low-altitude model"))
        .collect();
    assert_eq!(said.len(), 2, "{:?}", low.warnings);
    assert!(said[0].contains(&format!("t = {t:.3} s")), "{}", said[0]);
    let high = helictl::experiment::run_comparison(&with_ground(40.0)).unwrap();
    assert!(high.run("blf").unwrap().left_turbulence_model.is_none());
    assert!(!high
        .warnings
        .iter()
        .any(|w| w.contains("Dryden low-altitude")));
}
