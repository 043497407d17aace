//! Shared test models with known answers, reused by every test file.
#![allow(dead_code)]

use helictl::control::Measurement;
use helictl::math::Vec3;
use helictl::model::{HelicopterParams, PlantState, ThrustState};
use helictl::scenario::Scenario;

/// The paper's initial condition (Section 5).
pub fn paper_initial(params: &HelicopterParams) -> Measurement {
    Measurement {
        plant: PlantState::at_rest([2.0, 2.0, 1.5], -0.1),
        thrust: ThrustState::hover(params),
    }
}

/// The paper scenario with another horizon and integrator text appended to `[simulation]`.
pub fn paper_with(simulation_overrides: &str) -> Scenario {
    let text = helictl::scenario::PAPER_SCENARIO_TOML.replace(
        "[simulation]\n",
        &format!("[simulation]\n{simulation_overrides}\n"),
    );
    let text = dedupe_keys(&text);
    Scenario::from_toml(&text).expect("valid scenario")
}

/// Drops later duplicates of keys inside the `[simulation]` table so overrides win.
fn dedupe_keys(text: &str) -> String {
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut in_sim = false;
    for line in text.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            in_sim = trimmed == "[simulation]";
        } else if in_sim {
            if let Some((k, _)) = trimmed.split_once('=') {
                if !k.trim().starts_with('#') && !seen.insert(k.trim().to_string()) {
                    continue;
                }
            }
        }
        out.push(line);
    }
    out.join("\n")
}

/// Smooth, arbitrary test signals: a few incommensurate sinusoids.
pub fn wiggle(t: f64, amplitude: f64, seed: f64) -> f64 {
    amplitude * ((0.7 + seed) * t + seed).sin() * (1.0 + 0.3 * ((1.9 + 0.5 * seed) * t).cos())
}

/// A vector of [`wiggle`]s.
pub fn wiggle3(t: f64, amplitude: f64, seed: f64) -> Vec3 {
    Vec3::new(
        wiggle(t, amplitude, seed),
        wiggle(t, amplitude, seed + 1.3),
        wiggle(t, amplitude, seed + 2.9),
    )
}

/// `text` with the body of table `[name]` replaced by `body`.
pub fn replace_table(text: &str, name: &str, body: &str) -> String {
    let header = format!("[{name}]");
    let mut out = String::new();
    let mut skipping = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            skipping = t.starts_with(&header);
            if skipping {
                out.push_str(&format!("{header}\n{body}\n"));
                continue;
            }
        }
        if !skipping {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// A fresh scratch directory for a test.
pub fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("helictl-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// Runs the paper comparison with `[simulation]` overrides and writes it, figures
/// included, into a scratch directory.
pub fn written_run(name: &str, simulation_overrides: &str) -> std::path::PathBuf {
    let scenario = paper_with(simulation_overrides);
    let comparison = helictl::experiment::run_comparison(&scenario).expect("feasible");
    let dir = scratch_dir(name);
    helictl::experiment::write_outputs(&dir, &comparison).expect("write outputs");
    helictl::plot::plot_directory(&dir).expect("plot");
    dir
}

/// Asserts that the trees `a` and `b` hold the same files with the same bytes.
#[allow(dead_code)]
pub fn assert_same_tree(a: &std::path::Path, b: &std::path::Path) {
    fn files(root: &std::path::Path) -> Vec<std::path::PathBuf> {
        let mut out = Vec::new();
        let mut todo = vec![root.to_path_buf()];
        while let Some(d) = todo.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    todo.push(p);
                } else {
                    out.push(p.strip_prefix(root).unwrap().to_path_buf());
                }
            }
        }
        out.sort();
        out
    }
    let (fa, fb) = (files(a), files(b));
    assert_eq!(fa, fb, "the same files");
    for f in &fa {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{} differs",
            f.display()
        );
    }
}

/// A hover at rest, level, at its setpoint (0, 0, `z_m`) (z down), with d1 = [`force_x`,
/// 0, 0] (a TOML list of sinusoids, `[]` for none) and no moment: the start of a scenario
/// whose other tables follow.
pub fn hover_at(z_m: f64, force_x: &str) -> String {
    format!(
        r#"
[initial]
position_m = [0.0, 0.0, {z_m:?}]
attitude_rad = [0.0, 0.0, 0.0]

[reference]
kind = "setpoint"
position_m = [0.0, 0.0, {z_m:?}]

[disturbance.force_m_s2]
x = {force_x}
y = []
z = []

[disturbance.moment_n_m]
x = []
y = []
z = []
"#
    )
}

/// The first four draws (seed `seed`) of `scenarios/montecarlo-paper.toml` flown for
/// `horizon_s` with the controller at `rate_hz`, `extra` TOML appended.
pub fn monte_carlo_draws(horizon_s: f64, rate_hz: f64, extra: &str, seed: u64) -> Vec<Scenario> {
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml")
        .unwrap()
        .replace(
            "controller_rate_hz = 1000.0",
            &format!("controller_rate_hz = {rate_hz}\nhorizon_s = {horizon_s}"),
        )
        + extra;
    let base = Scenario::from_toml(&text).unwrap();
    let spec = helictl::montecarlo::MonteCarloSpec::from_toml(&text).unwrap();
    (0..4)
        .map(|i| spec.sample(&base, seed, i).unwrap().0)
        .collect()
}

/// What a test's discrete-time controller reports at a point: the command applied and the
/// telemetry of Eq. (5)'s outputs against `scenario`'s bounds.
pub fn outputs_evaluation(
    scenario: &Scenario,
    m: &Measurement,
    r: &helictl::reference::ReferenceSample,
    applied: Option<&helictl::linearization::ExtendedInput>,
) -> Result<helictl::control::Evaluation, helictl::control::ControlError> {
    let x = helictl::linearization::outputs(&scenario.plant, &m.plant, &m.thrust, r)?;
    Ok(helictl::control::Evaluation {
        command: applied.copied().unwrap_or_default(),
        telemetry: helictl::control::Telemetry::of_outputs(x, &scenario.controller.gains.bounds),
    })
}

/// A test's discrete-time controller: `states` states starting at zero, `update(t_s, m,
/// state, period_s, next)` at each controller sample, the command `held(state)` held until
/// the next, and [`outputs_evaluation`] at a point.
pub struct DiscreteTest<U, H> {
    /// Its name.
    pub name: &'static str,
    /// The scenario whose bounds its telemetry reads.
    pub scenario: Scenario,
    /// How many states it declares.
    pub states: usize,
    /// The update at a sample.
    pub update: U,
    /// The command its states hold.
    pub held: H,
}

impl<U, H> helictl::control::Controller for DiscreteTest<U, H>
where
    U: Fn(f64, &Measurement, &[f64], f64, &mut [f64]),
    H: Fn(&[f64]) -> helictl::control::Command,
{
    fn name(&self) -> &str {
        self.name
    }
    fn timing(&self) -> helictl::control::Timing {
        helictl::control::Timing::Discrete
    }
    fn states(&self) -> usize {
        self.states
    }
    fn initial_state(
        &self,
        _: f64,
        _: &Measurement,
        _: &helictl::reference::ReferenceSample,
        _: &mut [f64],
    ) -> Result<(), helictl::control::ControlError> {
        Ok(())
    }
    fn update(
        &self,
        t_s: f64,
        m: &Measurement,
        _: &helictl::reference::ReferenceSample,
        state: &[f64],
        period_s: f64,
        next: &mut [f64],
    ) -> Result<(), helictl::control::ControlError> {
        (self.update)(t_s, m, state, period_s, next);
        Ok(())
    }
    fn held_command(&self, state: &[f64]) -> Option<helictl::control::Command> {
        Some((self.held)(state))
    }
    fn evaluate(
        &self,
        _: f64,
        m: &Measurement,
        r: &helictl::reference::ReferenceSample,
        _: &[f64],
        applied: Option<&helictl::linearization::ExtendedInput>,
        _: &mut [f64],
    ) -> Result<helictl::control::Evaluation, helictl::control::ControlError> {
        outputs_evaluation(&self.scenario, m, r, applied)
    }
}
