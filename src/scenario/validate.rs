//! Range checks: raw scenario → [`Scenario`]. Every error names the path, value and rule.

use super::error::ScenarioError;
use super::raw::{RawController, RawDisturbance, RawInitial, RawScenario};
use super::{ControllerSpec, Scenario};
use crate::control::{BacksteppingGains, Measurement};
use crate::disturbance::{Environment, SinusoidalDisturbance};
use crate::math::{Brief, Short, Vec3};
use crate::model::HelicopterParams;
use crate::model::{PlantState, ThrustState};
use crate::output::metrics::MetricsSettings;
use crate::reference::ReferenceKind;

mod checker;
mod controllers;
mod devices;
mod kinds;
mod reference;
mod simulation;
mod wind;

use checker::Checker;

/// The longest scenario name: it titles every output, figure and report.
pub const MAX_SCENARIO_NAME: usize = 128;

/// `name`, 1 to [`MAX_SCENARIO_NAME`] characters without control characters (a newline
/// would break a title or a table row); absent, "unnamed".
fn scenario_name(c: &Checker, name: Option<String>) -> Result<String, ScenarioError> {
    let Some(name) = name else {
        return Ok("unnamed".to_string());
    };
    let count = name.chars().count();
    if count == 0 || count > MAX_SCENARIO_NAME || name.chars().any(char::is_control) {
        return Err(c.fail(
            "name",
            format!(
                "\"{}\" cannot name a scenario: 1 to {MAX_SCENARIO_NAME} characters, no control characters (it titles every output); this one has {count} characters",
                Brief(&name.escape_debug().to_string())
            ),
        ));
    }
    Ok(name)
}

/// A table reference must cover the flight, t = 0 … `horizon_s`; any other reference does.
pub fn table_covers(reference: &ReferenceKind, horizon_s: f64) -> Result<(), String> {
    if let ReferenceKind::Table(table) = reference {
        let (first, last) = table.range_s();
        if first > 0.0 || last < horizon_s {
            return Err(format!(
                "the rows cover t = {} … {} s, but the flight runs from 0 to {} s",
                Short(first),
                Short(last),
                Short(horizon_s)
            ));
        }
    }
    Ok(())
}

/// The scenario `raw` describes, every key checked; `text` is its source (errors give the
/// line of the key they name).
pub(super) fn validate(raw: RawScenario, text: &str) -> Result<Scenario, ScenarioError> {
    let c = Checker { text };

    let p = raw.plant;
    helicopter_params(&c, "plant", &p)?;
    let initial = initial(&c, &raw.initial, &p)?;
    let reference = reference::reference(&c, raw.reference)?;
    let sinusoids = disturbance_terms(&c, &raw.disturbance)?;
    let gains = gains(&c, &raw.controller)?;
    let sim = simulation::simulation(&c, &raw.simulation)?;
    let horizon_s = sim.settings.horizon_s;
    table_covers(&reference, horizon_s).map_err(|m| c.fail("reference.t_s", m))?;

    let mut notes = Vec::new();
    let wind = match &raw.wind {
        None => None,
        Some(w) => Some(wind::wind(
            &c,
            w,
            p.mass_kg,
            initial.plant.position_m[2],
            horizon_s,
            sim.grid_step_s,
            &mut notes,
        )?),
    };
    let disturbance = Environment {
        sinusoids,
        steps: raw.disturbance.steps.clone(),
        wind,
    };

    let m = &raw.metrics;
    let metrics = MetricsSettings {
        settling_time_s: c.non_negative("metrics.settling_time_s", m.settling_time_s)?,
        tolerance_m: c.positive("metrics.tolerance_m", m.tolerance_m)?,
    };
    let rc = &raw.controller;
    let scenario = Scenario {
        notes,
        overrides: Vec::new(),
        name: scenario_name(&c, raw.name)?,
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
            Some(a) if a.has_rotor_rate_limits() && !sim.sampled_data => {
                return Err(c.fail(
                    "actuators",
                    "rate limits on T_T, a, b act per controller sample: they need integrator = \"rk4\" with controller_rate_hz".into(),
                ))
            }
            Some(a) => Some(devices::actuators(&c, a)?),
            None => None,
        },
        sensors: match &raw.sensors {
            Some(r) => Some(devices::sensors(&c, r, sim.sampled_data)?),
            None => None,
        },
        simulation: sim.settings,
        metrics,
        sampled_comparison: sim.sampled_comparison,
        source: text.to_string(),
    };
    controllers::check_discrete(&c, &scenario)?;
    controllers::check_registered(&c, &scenario)?;
    Ok(scenario)
}

/// `[initial]`: a finite state away from the Euler angles' singularity, T_M > 0 (hover
/// thrust when absent).
fn initial(
    c: &Checker,
    i: &RawInitial,
    p: &HelicopterParams,
) -> Result<Measurement, ScenarioError> {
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
                format!(
                    "{name} = {} rad is at or beyond ±90°, where the Euler-angle model is singular",
                    Short(a)
                ),
            ));
        }
    }
    let thrust_n = match i.thrust_n {
        Some(t) => c.positive("initial.thrust_n", t)?,
        None => p.hover_thrust_n(),
    };
    c.finite("initial.thrust_rate_n_s", i.thrust_rate_n_s)?;
    Ok(Measurement {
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
    })
}

/// `[disturbance]`: finite sinusoid terms and steps.
fn disturbance_terms(
    c: &Checker,
    d: &RawDisturbance,
) -> Result<SinusoidalDisturbance, ScenarioError> {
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
    c.at_most_terms("disturbance.steps", d.steps.len())?;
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
    Ok(sinusoids)
}

/// `[controller]`: positive bounds and gains of the right counts.
fn gains(c: &Checker, rc: &RawController) -> Result<BacksteppingGains, ScenarioError> {
    let b = &rc.bounds;
    c.each("controller.bounds.kb1_m", &b.kb1_m, Checker::positive)?;
    c.each("controller.bounds.kb2_m_s", &b.kb2_m_s, Checker::positive)?;
    c.each("controller.bounds.kb3_m_s2", &b.kb3_m_s2, Checker::positive)?;
    c.each("controller.bounds.kb4_m_s3", &b.kb4_m_s3, Checker::positive)?;
    c.positive("controller.bounds.kb5_rad", b.kb5_rad)?;
    c.positive("controller.bounds.kb6_rad_s", b.kb6_rad_s)?;
    Ok(BacksteppingGains {
        k: c.list("controller.k", &rc.k, "k1..k6")?,
        epsilon: c.list("controller.epsilon", &rc.epsilon, "ε1..ε7")?,
        lambda_s: c.list("controller.lambda_s", &rc.lambda_s, "λ1..λ4")?,
        l1_per_s: c.positive("controller.l1_per_s", rc.l1_per_s)?,
        l2_per_s: c.positive("controller.l2_per_s", rc.l2_per_s)?,
        bounds: *b,
    })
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
                Short(p.mass_kg),
                Short(p.gravity_m_s2)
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
