//! Range checks: raw scenario → [`Scenario`]. Every error names the path, value and rule.

use super::error::short;
use super::error::{locate, ScenarioError};
use super::raw::{RawIntegrator, RawScenario, RawSensors, RawTurbulence, RawWind, TurbulenceModel};
use super::{ControllerSpec, Scenario};
use crate::control::{BacksteppingGains, Measurement};
use crate::disturbance::{
    Drag, DrydenFieldSpec, DrydenTurbulence, Environment, MeanWind, Severity, Shear, Sinusoid,
    SinusoidalDisturbance, Turbulence, Wind,
};
use crate::math::Vec3;
use crate::model::HelicopterParams;
use crate::model::{PlantState, ThrustState};
use crate::output::metrics::MetricsSettings;
use crate::reference::ReferenceKind;
use crate::sim::digital::{ActuatorLimits, SensorModel};
use crate::sim::{Integrator, SimulationSettings};

struct Checker<'a> {
    text: &'a str,
}

impl Checker<'_> {
    fn fail(&self, path: &str, message: String) -> ScenarioError {
        ScenarioError {
            path: path.to_string(),
            line: locate(self.text, path),
            message,
        }
    }

    fn finite(&self, path: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.fail(path, format!("must be a finite number, got {v}")))
        }
    }

    fn positive(&self, path: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.fail(path, format!("must be > 0, got {v}")))
        }
    }

    fn within(
        &self,
        path: &str,
        v: f64,
        lo: f64,
        hi: f64,
        unit: &str,
    ) -> Result<f64, ScenarioError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.fail(
                path,
                format!(
                    "must be within [{}, {}] {unit}, got {}",
                    short(lo),
                    short(hi),
                    short(v)
                ),
            ))
        }
    }

    fn non_negative(&self, path: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.fail(path, format!("must be ≥ 0, got {v}")))
        }
    }

    fn each<const N: usize>(
        &self,
        path: &str,
        v: &[f64; N],
        rule: fn(&Self, &str, f64) -> Result<f64, ScenarioError>,
    ) -> Result<[f64; N], ScenarioError> {
        for (i, x) in v.iter().enumerate() {
            rule(self, &format!("{path}[{i}]"), *x)?;
        }
        Ok(*v)
    }

    fn list<const N: usize>(
        &self,
        path: &str,
        v: &[f64],
        what: &str,
    ) -> Result<[f64; N], ScenarioError> {
        let arr: [f64; N] = v.try_into().map_err(|_| {
            self.fail(
                path,
                format!("needs exactly {N} values ({what}), got {}", v.len()),
            )
        })?;
        self.each(path, &arr, Self::positive)
    }

    fn sinusoids(&self, path: &str, terms: &[Sinusoid]) -> Result<Vec<Sinusoid>, ScenarioError> {
        for (i, s) in terms.iter().enumerate() {
            let p = format!("{path}[{i}]");
            self.finite(&format!("{p}.amplitude"), s.amplitude)?;
            self.finite(&format!("{p}.angular_rate_rad_s"), s.angular_rate_rad_s)?;
            self.finite(&format!("{p}.phase_rad"), s.phase_rad)?;
        }
        Ok(terms.to_vec())
    }
}

mod controllers;
mod reference;

/// A table reference must cover the flight, t = 0 … `horizon_s`; any other reference does.
pub fn table_covers(reference: &ReferenceKind, horizon_s: f64) -> Result<(), String> {
    if let ReferenceKind::Table(table) = reference {
        let (first, last) = table.range_s();
        if first > 0.0 || last < horizon_s {
            return Err(format!(
                "the rows cover t = {} … {} s, but the flight runs from 0 to {} s",
                short(first),
                short(last),
                short(horizon_s)
            ));
        }
    }
    Ok(())
}

pub(super) fn validate(raw: RawScenario, text: &str) -> Result<Scenario, ScenarioError> {
    let c = Checker { text };

    let p = raw.plant;
    helicopter_params(&c, "plant", &p)?;

    let i = &raw.initial;
    c.each("initial.position_m", &i.position_m, Checker::finite)?;
    c.each("initial.velocity_m_s", &i.velocity_m_s, Checker::finite)?;
    c.each("initial.attitude_rad", &i.attitude_rad, Checker::finite)?;
    c.each(
        "initial.body_rate_rad_s",
        &i.body_rate_rad_s,
        Checker::finite,
    )?;
    let half_pi = std::f64::consts::FRAC_PI_2;
    for (axis, name) in [(0, "roll φ"), (1, "pitch θ")] {
        let a = i.attitude_rad[axis];
        if a.abs() >= half_pi - 1e-3 {
            return Err(c.fail(
                &format!("initial.attitude_rad[{axis}]"),
                format!("{name} = {a} rad is at or beyond ±90°, where the Euler-angle model is singular"),
            ));
        }
    }
    let thrust_n = match i.thrust_n {
        Some(t) => c.positive("initial.thrust_n", t)?,
        None => p.hover_thrust_n(),
    };
    c.finite("initial.thrust_rate_n_s", i.thrust_rate_n_s)?;
    let initial = Measurement {
        plant: PlantState {
            position_m: Vec3::from(i.position_m),
            velocity_m_s: Vec3::from(i.velocity_m_s),
            attitude_rad: Vec3::from(i.attitude_rad),
            body_rate_rad_s: Vec3::from(i.body_rate_rad_s),
        },
        thrust: ThrustState {
            thrust_n,
            thrust_rate_n_s: i.thrust_rate_n_s,
        },
    };

    let reference = reference::reference(&c, raw.reference)?;

    let d = &raw.disturbance;
    let sinusoids = SinusoidalDisturbance {
        force_m_s2: [
            c.sinusoids("disturbance.force_m_s2.x", &d.force_m_s2.x)?,
            c.sinusoids("disturbance.force_m_s2.y", &d.force_m_s2.y)?,
            c.sinusoids("disturbance.force_m_s2.z", &d.force_m_s2.z)?,
        ],
        moment_n_m: [
            c.sinusoids("disturbance.moment_n_m.x", &d.moment_n_m.x)?,
            c.sinusoids("disturbance.moment_n_m.y", &d.moment_n_m.y)?,
            c.sinusoids("disturbance.moment_n_m.z", &d.moment_n_m.z)?,
        ],
    };
    for (k, step) in d.steps.iter().enumerate() {
        let path = format!("disturbance.steps[{k}]");
        c.non_negative(&format!("{path}.time_s"), step.time_s)?;
        c.each(
            &format!("{path}.force_m_s2"),
            &step.force_m_s2,
            Checker::finite,
        )?;
        c.each(
            &format!("{path}.moment_n_m"),
            &step.moment_n_m,
            Checker::finite,
        )?;
    }
    let rc = &raw.controller;
    let b = &rc.bounds;
    c.each("controller.bounds.kb1_m", &b.kb1_m, Checker::positive)?;
    c.each("controller.bounds.kb2_m_s", &b.kb2_m_s, Checker::positive)?;
    c.each("controller.bounds.kb3_m_s2", &b.kb3_m_s2, Checker::positive)?;
    c.each("controller.bounds.kb4_m_s3", &b.kb4_m_s3, Checker::positive)?;
    c.positive("controller.bounds.kb5_rad", b.kb5_rad)?;
    c.positive("controller.bounds.kb6_rad_s", b.kb6_rad_s)?;
    let gains = BacksteppingGains {
        k: c.list("controller.k", &rc.k, "k1..k6")?,
        epsilon: c.list("controller.epsilon", &rc.epsilon, "ε1..ε7")?,
        lambda_s: c.list("controller.lambda_s", &rc.lambda_s, "λ1..λ4")?,
        l1_per_s: c.positive("controller.l1_per_s", rc.l1_per_s)?,
        l2_per_s: c.positive("controller.l2_per_s", rc.l2_per_s)?,
        bounds: *b,
    };

    let s = &raw.simulation;
    let horizon_s = c.positive("simulation.horizon_s", s.horizon_s)?;
    let output_rate_hz = c.positive("simulation.output_rate_hz", s.output_rate_hz)?;
    let integrator = match s.integrator {
        RawIntegrator::Dop853 => {
            if s.controller_rate_hz.is_some() {
                return Err(c.fail(
                    "simulation.controller_rate_hz",
                    "has no effect with integrator = \"dop853\" (continuous-time control): set integrator = \"rk4\" for sampled-data control, or remove it".into(),
                ));
            }
            let rtol = c.positive("simulation.rtol", s.rtol)?;
            if rtol < 1e-14 {
                return Err(c.fail(
                    "simulation.rtol",
                    format!("{rtol} is below what double precision can deliver (≥ 1e-14)"),
                ));
            }
            Integrator::Dop853 {
                rtol,
                atol: c.positive("simulation.atol", s.atol)?,
                max_steps: s.max_steps,
            }
        }
        RawIntegrator::Rk4 => rk4(
            &c,
            s.step_s,
            output_rate_hz,
            s.controller_rate_hz,
            "simulation.controller_rate_hz",
        )?,
    };
    let sampled_data = integrator.is_sampled();
    let integrator = match integrator {
        Integrator::Rk4 {
            step_s,
            controller_period_steps,
            ..
        } => Integrator::Rk4 {
            step_s,
            controller_period_steps,
            delay_samples: s.delay_samples,
        },
        _ if s.delay_samples > 0 => {
            return Err(c.fail(
                "simulation.delay_samples",
                crate::sim::run::DELAY_NEEDS_SAMPLES.into(),
            ))
        }
        other => other,
    };
    if let Some((field, why)) = integrator.refusal() {
        return Err(c.fail(&format!("simulation.{field}"), why));
    }
    let sampled_comparison = match s.compare_sampled_hz {
        None => None,
        Some(rate) => {
            if s.integrator != RawIntegrator::Dop853 {
                return Err(c.fail(
                    "simulation.compare_sampled_hz",
                    "compares a sampled-data run with the continuous one: it needs integrator = \"dop853\"".into(),
                ));
            }
            Some(SimulationSettings {
                horizon_s,
                output_interval_s: 1.0 / output_rate_hz,
                integrator: rk4(
                    &c,
                    s.step_s,
                    output_rate_hz,
                    Some(rate),
                    "simulation.compare_sampled_hz",
                )?,
            })
        }
    };

    table_covers(&reference, horizon_s).map_err(|m| c.fail("reference.t_s", m))?;

    let mut notes = Vec::new();
    // The RK4 step the in-loop turbulence grid must be a whole number of, when RK4 flies.
    let grid_step_s = (matches!(s.integrator, RawIntegrator::Rk4)
        || s.compare_sampled_hz.is_some())
    .then_some(s.step_s);
    let wind = match &raw.wind {
        None => None,
        Some(w) => Some(wind(
            &c,
            w,
            p.mass_kg,
            initial.plant.position_m[2],
            horizon_s,
            grid_step_s,
            &mut notes,
        )?),
    };
    let disturbance = Environment {
        sinusoids,
        steps: d.steps.clone(),
        wind,
    };

    let m = &raw.metrics;
    let metrics = MetricsSettings {
        settling_time_s: c.non_negative("metrics.settling_time_s", m.settling_time_s)?,
        tolerance_m: c.positive("metrics.tolerance_m", m.tolerance_m)?,
    };
    let scenario = Scenario {
        notes,
        overrides: Vec::new(),
        name: raw.name.unwrap_or_else(|| "unnamed".to_string()),
        plant: p,
        initial,
        reference,
        disturbance,
        controller: ControllerSpec {
            gains,
            eq28: rc.eq28,
            baseline: rc.baseline,
            model: controller_model(&c, &p, raw.controller_model.as_ref())?,
        },
        controllers: controllers::controllers(&c, raw.controllers.as_deref())?,
        actuators: match &raw.actuators {
            Some(a) if a.has_rotor_rate_limits() && !sampled_data => {
                return Err(c.fail(
                    "actuators",
                    "rate limits on T_T, a, b act per controller sample: they need integrator = \"rk4\" with controller_rate_hz".into(),
                ))
            }
            Some(a) => Some(actuators(&c, a)?),
            None => None,
        },
        sensors: match &raw.sensors {
            Some(r) => Some(sensors(&c, r, sampled_data)?),
            None => None,
        },
        simulation: SimulationSettings {
            horizon_s,
            output_interval_s: 1.0 / output_rate_hz,
            integrator,
        },
        metrics,
        sampled_comparison,
        source: text.to_string(),
    };
    controllers::check_discrete(&c, &scenario)?;
    controllers::check_registered(&c, &scenario)?;
    Ok(scenario)
}

/// `[controller_model]`: the plant's parameters with the keys the table overrides.
fn controller_model(
    c: &Checker,
    plant: &HelicopterParams,
    overrides: Option<&toml::Table>,
) -> Result<HelicopterParams, ScenarioError> {
    let Some(overrides) = overrides else {
        return Ok(*plant);
    };
    let mut table =
        toml::Table::try_from(plant).map_err(|e| c.fail("controller_model", e.to_string()))?;
    for (k, v) in overrides {
        if !table.contains_key(k) {
            return Err(c.fail(
                &format!("controller_model.{k}"),
                format!(
                    "unknown key; the keys are those of [plant]: {}",
                    table.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        table.insert(k.clone(), v.clone());
    }
    let model: HelicopterParams = table
        .try_into()
        .map_err(|e: toml::de::Error| c.fail("controller_model", e.message().to_string()))?;
    helicopter_params(c, "controller_model", &model)?;
    Ok(model)
}

/// The one rule set of Table 1's parameters, for `[plant]` and `[controller_model]` alike.
fn helicopter_params(c: &Checker, table: &str, p: &HelicopterParams) -> Result<(), ScenarioError> {
    let key = |k: &str| format!("{table}.{k}");
    c.positive(&key("mass_kg"), p.mass_kg)?;
    if !(p.mass_kg * p.gravity_m_s2).is_finite() {
        return Err(c.fail(
            &key("mass_kg"),
            format!(
                "m·g = {} × {} overflows double precision",
                short(p.mass_kg),
                short(p.gravity_m_s2)
            ),
        ));
    }
    c.each(&key("inertia_kg_m2"), &p.inertia_kg_m2, Checker::positive)?;
    c.positive(&key("c_ma_n_m_per_rad"), p.c_ma_n_m_per_rad)?;
    c.positive(&key("c_mb_n_m_per_rad"), p.c_mb_n_m_per_rad)?;
    c.non_negative(&key("c_mq_m_per_sqrt_n"), p.c_mq_m_per_sqrt_n)?;
    c.finite(&key("d_mq_n_m"), p.d_mq_n_m)?;
    c.finite(&key("x_m_m"), p.x_m_m)?;
    c.finite(&key("z_m_m"), p.z_m_m)?;
    c.positive(&key("x_t_m"), p.x_t_m)?;
    c.finite(&key("z_t_m"), p.z_t_m)?;
    c.positive(&key("gravity_m_s2"), p.gravity_m_s2)?;
    Ok(())
}

fn range(c: &Checker, path: &str, r: Option<[f64; 2]>) -> Result<(), ScenarioError> {
    if let Some([lo, hi]) = r {
        c.finite(&format!("{path}[0]"), lo)?;
        c.finite(&format!("{path}[1]"), hi)?;
        if lo >= hi {
            return Err(c.fail(
                path,
                format!("[min, max] must be ordered, got [{lo}, {hi}]"),
            ));
        }
    }
    Ok(())
}

/// `[actuators]`: ordered ranges, positive rates.
fn actuators(c: &Checker, a: &ActuatorLimits) -> Result<ActuatorLimits, ScenarioError> {
    range(c, "actuators.thrust_n", a.thrust_n)?;
    if let Some([lo, _]) = a.thrust_n {
        c.positive("actuators.thrust_n[0]", lo)?;
    }
    if let Some(r) = a.thrust_rate_n_s {
        c.positive("actuators.thrust_rate_n_s", r)?;
    }
    range(c, "actuators.tail_thrust_n", a.tail_thrust_n)?;
    range(c, "actuators.flap_a_rad", a.flap_a_rad)?;
    range(c, "actuators.flap_b_rad", a.flap_b_rad)?;
    if let Some(r) = a.tail_thrust_rate_n_s {
        c.positive("actuators.tail_thrust_rate_n_s", r)?;
    }
    if let Some(r) = a.flap_rate_rad_s {
        c.positive("actuators.flap_rate_rad_s", r)?;
    }
    Ok(*a)
}

/// `[sensors]`: finite biases, non-negative noise; noise only under sampled data.
fn sensors(c: &Checker, r: &RawSensors, sampled_data: bool) -> Result<SensorModel, ScenarioError> {
    let v = |path: &str, a: &[f64; 3], rule| c.each(path, a, rule).map(Vec3::from);
    let bias = PlantState {
        position_m: v(
            "sensors.position_bias_m",
            &r.position_bias_m,
            Checker::finite,
        )?,
        velocity_m_s: v(
            "sensors.velocity_bias_m_s",
            &r.velocity_bias_m_s,
            Checker::finite,
        )?,
        attitude_rad: v(
            "sensors.attitude_bias_rad",
            &r.attitude_bias_rad,
            Checker::finite,
        )?,
        body_rate_rad_s: v(
            "sensors.body_rate_bias_rad_s",
            &r.body_rate_bias_rad_s,
            Checker::finite,
        )?,
    };
    let noise_sd = PlantState {
        position_m: v(
            "sensors.position_noise_m",
            &r.position_noise_m,
            Checker::non_negative,
        )?,
        velocity_m_s: v(
            "sensors.velocity_noise_m_s",
            &r.velocity_noise_m_s,
            Checker::non_negative,
        )?,
        attitude_rad: v(
            "sensors.attitude_noise_rad",
            &r.attitude_noise_rad,
            Checker::non_negative,
        )?,
        body_rate_rad_s: v(
            "sensors.body_rate_noise_rad_s",
            &r.body_rate_noise_rad_s,
            Checker::non_negative,
        )?,
    };
    let noisy = [
        noise_sd.position_m,
        noise_sd.velocity_m_s,
        noise_sd.attitude_rad,
        noise_sd.body_rate_rad_s,
    ]
    .iter()
    .any(|x| x.amax() > 0.0);
    if noisy && !sampled_data {
        return Err(c.fail(
            "sensors",
            "sensor noise is drawn per controller sample: it needs integrator = \"rk4\" with controller_rate_hz".into(),
        ));
    }
    Ok(SensorModel {
        bias,
        noise_sd,
        seed: r.seed,
    })
}

/// `[wind]` → [`Wind`], drawing the turbulence over the horizon.
fn wind(
    c: &Checker,
    w: &RawWind,
    mass_kg: f64,
    z0_m: f64,
    horizon_s: f64,
    grid_step_s: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<Wind, ScenarioError> {
    c.non_negative("wind.speed_20ft_m_s", w.speed_20ft_m_s)?;
    c.finite("wind.direction_rad", w.direction_rad)?;
    c.finite("wind.ground_z_m", w.ground_z_m)?;
    match w.shear {
        Shear::None {} => {}
        Shear::Linear { gradient_per_s } => {
            c.finite("wind.shear.gradient_per_s", gradient_per_s)?;
        }
        Shear::Logarithmic { roughness_m } => {
            c.positive("wind.shear.roughness_m", roughness_m)?;
        }
    }
    if let Some(g) = &w.gust {
        c.non_negative("wind.gust.start_s", g.start_s)?;
        c.positive("wind.gust.rise_time_s", g.rise_time_s)?;
        c.each("wind.gust.amplitude_m_s", &g.amplitude_m_s, Checker::finite)?;
    }
    let d = &w.drag;
    c.positive("wind.drag.density_kg_m3", d.density_kg_m3)?;
    c.non_negative("wind.drag.drag_coefficient", d.drag_coefficient)?;
    c.each("wind.drag.area_m2", &d.area_m2, Checker::non_negative)?;
    c.each(
        "wind.drag.center_of_pressure_m",
        &d.center_of_pressure_m,
        Checker::finite,
    )?;
    let mean = MeanWind {
        speed_20ft_m_s: w.speed_20ft_m_s,
        direction_rad: w.direction_rad,
        shear: w.shear,
        ground_z_m: w.ground_z_m,
    };
    let turbulence = match &w.turbulence {
        None => None,
        Some(t) => Some(turbulence(
            c,
            w,
            t,
            &mean,
            z0_m,
            horizon_s,
            grid_step_s,
            notes,
        )?),
    };
    Ok(Wind::new(mean, w.gust, turbulence, Drag { mass_kg, ..*d }))
}

/// `[wind.turbulence]` → [`Turbulence`]: in the loop (the default), or a series drawn over
/// the horizon. `grid_step_s`: the RK4 step the in-loop grid must be a whole number of.
#[allow(clippy::too_many_arguments)]
fn turbulence(
    c: &Checker,
    w: &RawWind,
    t: &RawTurbulence,
    mean: &MeanWind,
    z0_m: f64,
    horizon_s: f64,
    grid_step_s: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<Turbulence, ScenarioError> {
    use crate::disturbance::dryden::limits as dl;
    let interval = c.within(
        "wind.turbulence.sample_interval_s",
        t.sample_interval_s,
        dl::SAMPLE_INTERVAL_S[0],
        dl::SAMPLE_INTERVAL_S[1],
        "s",
    )?;
    let w20_m_s = t.severity.w20_m_s(w.speed_20ft_m_s);
    intensity_note(t.severity, w20_m_s, w.speed_20ft_m_s, notes);
    let start_altitude_m = w.ground_z_m - z0_m;
    if !crate::disturbance::dryden::within_model(start_altitude_m) && t.altitude_m.is_none() {
        notes.push(format!(
            "wind.turbulence: the flight starts {} m above ground (wind.ground_z_m − initial z), outside the low-altitude model's 10–1000 ft (3.05–305 m); σ and L are taken at the nearest end of that range",
            short(start_altitude_m)
        ));
    }
    if t.model == TurbulenceModel::InLoop {
        for (key, value) in [
            ("wind.turbulence.altitude_m", t.altitude_m),
            ("wind.turbulence.transport_speed_m_s", t.transport_speed_m_s),
        ] {
            if value.is_some() {
                return Err(c.fail(
                    key,
                    "has no effect with model = \"in-loop\" (the turbulence takes the altitude and airspeed of the flight): remove it, or set model = \"series\"".into(),
                ));
            }
        }
        if let Some(step_s) = grid_step_s {
            let n = interval / step_s;
            if (n - n.round()).abs() > 1e-9 || n.round() < 1.0 {
                return Err(c.fail(
                    "wind.turbulence.sample_interval_s",
                    format!(
                        "{} s must be a whole number of RK4 steps (simulation.step_s = {} s): the steps land on the noise grid",
                        short(interval),
                        short(step_s)
                    ),
                ));
            }
        }
        return Ok(Turbulence::InLoop(DrydenFieldSpec {
            w20_m_s,
            seed: t.seed,
            interval_s: interval,
            min_airspeed_m_s: c.within(
                "wind.turbulence.min_airspeed_m_s",
                t.min_airspeed_m_s,
                dl::TRANSPORT_SPEED_M_S[0],
                dl::TRANSPORT_SPEED_M_S[1],
                "m/s",
            )?,
        }));
    }
    let altitude_m = match t.altitude_m {
        Some(h) => c.within(
            "wind.turbulence.altitude_m",
            h,
            dl::ALTITUDE_M[0],
            dl::ALTITUDE_M[1],
            "m",
        )?,
        None => (w.ground_z_m - z0_m).clamp(3.048, dl::ALTITUDE_M[1]),
    };
    let transport_speed_m_s = match t.transport_speed_m_s {
        Some(v) => c.within(
            "wind.turbulence.transport_speed_m_s",
            v,
            dl::TRANSPORT_SPEED_M_S[0],
            dl::TRANSPORT_SPEED_M_S[1],
            "m/s",
        )?,
        None => mean
            .speed_at(altitude_m)
            .clamp(1.0, dl::TRANSPORT_SPEED_M_S[1]),
    };
    let dryden = DrydenTurbulence {
        w20_m_s,
        altitude_m,
        transport_speed_m_s,
        seed: t.seed,
        sample_interval_s: interval,
    };
    let samples = dryden.samples_for(horizon_s);
    if samples > dl::MAX_SAMPLES {
        return Err(c.fail(
            "wind.turbulence.sample_interval_s",
            format!(
                "the turbulence series over simulation.horizon_s = {} s at {} s needs {samples:.3e} samples, more than the {:e} allowed: sample less often or fly a shorter horizon",
                short(horizon_s),
                short(interval),
                dl::MAX_SAMPLES
            ),
        ));
    }
    Ok(Turbulence::Series(dryden.generate(horizon_s)))
}

/// A named severity whose W20 is more than 2× from the mean wind's: a note naming the key.
fn intensity_note(severity: Severity, w20_m_s: f64, mean_w20_m_s: f64, notes: &mut Vec<String>) {
    let ratio = w20_m_s / mean_w20_m_s;
    if severity == Severity::FromMeanWind || (0.5..=2.0).contains(&ratio) {
        return;
    }
    let name = toml::Value::try_from(severity)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default();
    let against = if ratio.is_finite() {
        format!(
            "{ratio:.2}× the mean wind at 20 ft (wind.speed_20ft_m_s = {} m/s)",
            short(mean_w20_m_s)
        )
    } else {
        "while the mean wind at 20 ft (wind.speed_20ft_m_s) is 0".into()
    };
    notes.push(format!(
        "wind.turbulence.severity = \"{name}\" sets the intensity of W20 = {w20_m_s:.2} m/s, {against}; severity = \"from-mean-wind\" takes the mean wind's"
    ));
}

/// RK4 settings: the log interval and the controller period must be whole numbers of steps.
fn rk4(
    c: &Checker,
    step_s: f64,
    output_rate_hz: f64,
    controller_rate_hz: Option<f64>,
    rate_path: &str,
) -> Result<Integrator, ScenarioError> {
    let step_s = c.positive("simulation.step_s", step_s)?;
    let whole = |n: f64| (n - n.round()).abs() <= 1e-9 && n.round() >= 1.0;
    if !whole(1.0 / (output_rate_hz * step_s)) {
        return Err(c.fail(
            "simulation.output_rate_hz",
            format!(
                "{output_rate_hz} Hz must divide the RK4 rate 1/step_s = {} Hz",
                1.0 / step_s
            ),
        ));
    }
    let controller_period_steps = match controller_rate_hz {
        None => None,
        Some(rate) => {
            let rate = c.positive(rate_path, rate)?;
            let n = 1.0 / (rate * step_s);
            if !whole(n) {
                return Err(c.fail(
                    rate_path,
                    format!(
                        "{rate} Hz must divide the RK4 rate 1/step_s = {} Hz (a whole number of steps per sample)",
                        1.0 / step_s
                    ),
                ));
            }
            Some(n.round() as u32)
        }
    };
    Ok(Integrator::Rk4 {
        step_s,
        controller_period_steps,
        delay_samples: 0,
    })
}
