//! Disturbance and wind models against their specifications.

use approx::assert_relative_eq;
use helictl::disturbance::{DiscreteGust, Drag, DrydenTurbulence, MeanWind, Severity, Shear};
use helictl::math::{Mat3, Vec3};

fn autocorrelation(x: &[f64], lag: usize) -> f64 {
    let n = x.len() - lag;
    x[..n]
        .iter()
        .zip(&x[lag..])
        .map(|(a, b)| a * b)
        .sum::<f64>()
        / n as f64
}

/// Over a long record the Dryden components have the MIL-F-8785C variances and
/// correlation lengths: R_u(τ) = σ² e^{−Vτ/L_u}; R_w(τ) = σ² e^{−Vτ/L_w}(1 − Vτ/(2L_w)).
#[test]
fn dryden_statistics_match_mil_f_8785c() {
    let model = DrydenTurbulence {
        w20_m_s: Severity::Moderate.w20_m_s(5.0),
        altitude_m: 30.0,
        transport_speed_m_s: 5.0,
        seed: 7,
        sample_interval_s: 0.1,
    };
    let sigma = model.intensities_m_s();
    let scale = model.scales_m();
    // σ_w = 0.1 W20 with W20 = 30 kt.
    assert_relative_eq!(sigma[2], 0.1 * 30.0 * 0.514444, max_relative = 1e-6);
    assert_relative_eq!(scale[2], 30.0, max_relative = 1e-3);
    let series = model.generate(200_000.0);
    let dt = series.interval_s;
    for (axis, name) in [(0, "u"), (1, "v"), (2, "w")] {
        let x: Vec<f64> = series.samples.iter().map(|s| s[axis]).collect();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        assert!(mean.abs() < 0.1 * sigma[axis], "{name} mean {mean}");
        let var = autocorrelation(&x, 0);
        assert_relative_eq!(var.sqrt(), sigma[axis], max_relative = 0.08);
        let tau = scale[axis] / model.transport_speed_m_s;
        let lag = (tau / dt).round() as usize;
        let r1 = autocorrelation(&x, lag) / var;
        if axis == 0 {
            assert!(
                (r1 - (-1f64).exp()).abs() < 0.06,
                "{name}: R(τ)/R(0) = {r1}"
            );
        } else {
            assert!(
                (r1 - 0.5 * (-1f64).exp()).abs() < 0.06,
                "{name}: R(τ)/R(0) = {r1}"
            );
            let r2 = autocorrelation(&x, 2 * lag) / var;
            assert!(r2.abs() < 0.06, "{name}: R(2τ)/R(0) = {r2}");
        }
    }
}

#[test]
fn dryden_is_deterministic_per_seed() {
    let m = DrydenTurbulence {
        w20_m_s: Severity::Light.w20_m_s(5.0),
        altitude_m: 15.0,
        transport_speed_m_s: 3.0,
        seed: 42,
        sample_interval_s: 0.01,
    };
    assert_eq!(m.generate(10.0), m.generate(10.0));
    assert_ne!(
        m.generate(10.0),
        DrydenTurbulence { seed: 43, ..m }.generate(10.0)
    );
}

#[test]
fn severe_is_three_times_light() {
    let at = |severity: Severity| {
        DrydenTurbulence {
            w20_m_s: severity.w20_m_s(5.0),
            altitude_m: 20.0,
            transport_speed_m_s: 5.0,
            seed: 0,
            sample_interval_s: 0.01,
        }
        .intensities_m_s()
    };
    assert_relative_eq!(
        at(Severity::Severe),
        at(Severity::Light) * 3.0,
        epsilon = 1e-12
    );
}

/// `from-mean-wind` takes W20 from the scenario's mean wind (σ_w = 0.1 W20: 0.5 m/s on a
/// 5 m/s wind), and a named severity far from the mean wind is flagged, naming the key.
#[test]
fn turbulence_intensity_follows_the_mean_wind_or_says_it_does_not() {
    let with = |severity: &str, speed: f64| {
        helictl::scenario::Scenario::from_toml(&format!(
            "[wind]\nspeed_20ft_m_s = {speed}\n[wind.turbulence]\nseverity = \"{severity}\"\n"
        ))
        .unwrap()
    };
    let from_mean = with("from-mean-wind", 5.0);
    assert!(from_mean.notes.is_empty(), "{:?}", from_mean.notes);
    assert_eq!(Severity::FromMeanWind.w20_m_s(5.0), 5.0);
    let sigma_w = DrydenTurbulence {
        w20_m_s: 5.0,
        altitude_m: 20.0,
        transport_speed_m_s: 5.0,
        seed: 0,
        sample_interval_s: 0.01,
    }
    .intensities_m_s()[2];
    assert_relative_eq!(sigma_w, 0.5, max_relative = 1e-12);
    let moderate = with("moderate", 5.0);
    assert_eq!(moderate.notes.len(), 1);
    assert!(
        moderate.notes[0].contains("wind.turbulence.severity")
            && moderate.notes[0].contains("3.09×"),
        "{}",
        moderate.notes[0]
    );
    // Light is W20 = 15 kt = 7.7 m/s: within 2× of a 5 m/s wind, no note.
    assert!(with("light", 5.0).notes.is_empty());
    assert_eq!(with("light", 0.0).notes.len(), 1);
}

/// The 1 − cos gust: zero before, half at mid-ramp, v_m at the end of the ramp and after.
#[test]
fn discrete_gust_peak_and_shape() {
    let g = DiscreteGust {
        start_s: 2.0,
        rise_time_s: 1.5,
        amplitude_m_s: [4.0, -2.0, 0.0],
        returns: false,
    };
    assert_eq!(g.velocity_m_s(1.9), Vec3::zeros());
    assert_relative_eq!(
        g.velocity_m_s(2.75),
        Vec3::new(2.0, -1.0, 0.0),
        epsilon = 1e-12
    );
    assert_relative_eq!(
        g.velocity_m_s(3.5),
        Vec3::new(4.0, -2.0, 0.0),
        epsilon = 1e-12
    );
    assert_relative_eq!(
        g.velocity_m_s(30.0),
        Vec3::new(4.0, -2.0, 0.0),
        epsilon = 1e-12
    );
    let peak = (0..1000)
        .map(|k| g.velocity_m_s(k as f64 * 0.01)[0])
        .fold(0.0, f64::max);
    assert_relative_eq!(peak, 4.0, epsilon = 1e-12);
    let back = DiscreteGust { returns: true, ..g };
    assert_relative_eq!(back.velocity_m_s(3.5)[0], 4.0, epsilon = 1e-12);
    assert_relative_eq!(back.velocity_m_s(5.0)[0], 0.0, epsilon = 1e-12);
    assert_eq!(back.velocity_m_s(6.0), Vec3::zeros());
}

#[test]
fn shear_profiles() {
    let log = MeanWind {
        speed_20ft_m_s: 6.0,
        direction_rad: std::f64::consts::FRAC_PI_2,
        shear: Shear::Logarithmic {
            roughness_m: 0.0457,
        },
        ground_z_m: 0.0,
    };
    assert_relative_eq!(log.speed_at(6.096), 6.0, epsilon = 1e-12);
    assert!(log.speed_at(30.0) > 6.0 && log.speed_at(2.0) < 6.0);
    assert_eq!(log.speed_at(0.01), 0.0);
    assert_relative_eq!(log.direction(), Vec3::y(), epsilon = 1e-15);
    let lin = MeanWind {
        shear: Shear::Linear {
            gradient_per_s: 0.1,
        },
        ..log
    };
    assert_relative_eq!(lin.speed_at(16.096), 7.0, epsilon = 1e-12);
}

/// Drag opposes the air-relative velocity with ½ρC_dA v²; an offset centre of pressure
/// gives r × F.
#[test]
fn drag_force_and_moment() {
    let d = Drag {
        density_kg_m3: 1.2,
        drag_coefficient: 1.0,
        area_m2: [0.5, 1.0, 2.0],
        center_of_pressure_m: [0.0, 0.0, -0.3],
        mass_kg: 10.0,
    };
    let (f, m) = d.force_and_moment(&Vec3::new(4.0, 0.0, 0.0), &Mat3::identity());
    assert_relative_eq!(
        f,
        Vec3::new(-0.5 * 1.2 * 0.5 * 16.0 / 10.0, 0.0, 0.0),
        epsilon = 1e-12
    );
    assert_relative_eq!(
        m,
        Vec3::new(0.0, 0.3 * 0.5 * 1.2 * 0.5 * 16.0, 0.0),
        epsilon = 1e-12
    );
    let yawed =
        helictl::model::Attitude::new(&Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)).rotation();
    let (f2, _) = d.force_and_moment(&Vec3::new(4.0, 0.0, 0.0), &yawed);
    assert!(
        f2[0] < 0.0 && f2.norm() > f.norm(),
        "the wider side faces the flow: {f2:?}"
    );
}
