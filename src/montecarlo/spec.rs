//! `[montecarlo]`: what varies and how, and the per-run draw.

use super::template::TemplateCache;
use crate::math::Short;
use crate::scenario::keys::{get, materialize, paper_document, parse_path, set};
use crate::scenario::{Scenario, ScenarioError};
use rand::rngs::ChaCha8Rng;
use rand::RngExt;
use serde::Deserialize;
use std::borrow::Cow;

/// A distribution of one varied key.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Uniform on [low, high).
    Uniform {
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// Normal with mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
    /// log X uniform on [ln low, ln high).
    LogUniform {
        /// Lower bound (> 0).
        low: f64,
        /// Upper bound.
        high: f64,
    },
    /// One of the values, equally likely.
    Choice {
        /// The values (any TOML value: numbers, strings such as "moderate").
        values: Vec<toml::Value>,
    },
}

impl Distribution {
    /// One draw (a uniform number first, then a standard normal for `normal`: the order of
    /// the generator's outputs is part of what a seed reproduces).
    fn draw(&self, rng: &mut ChaCha8Rng) -> toml::Value {
        let u: f64 = rng.random();
        match self {
            Distribution::Uniform { low, high } => toml::Value::Float(low + (high - low) * u),
            Distribution::LogUniform { low, high } => toml::Value::Float(libm::exp(
                libm::log(*low) + (libm::log(*high) - libm::log(*low)) * u,
            )),
            Distribution::Normal { mean, sd } => {
                let n = crate::streams::standard_normal(rng);
                toml::Value::Float(mean + sd * n)
            }
            Distribution::Choice { values } => {
                values[((u * values.len() as f64) as usize).min(values.len() - 1)].clone()
            }
        }
    }

    /// Values that stand for the distribution when a spec is checked: a range's ends, a
    /// normal's mean, every choice (never empty).
    fn representatives(&self) -> Vec<toml::Value> {
        match self {
            Distribution::Uniform { low, high } | Distribution::LogUniform { low, high } => {
                vec![toml::Value::Float(*low), toml::Value::Float(*high)]
            }
            Distribution::Normal { mean, .. } => vec![toml::Value::Float(*mean)],
            Distribution::Choice { values } => values.clone(),
        }
    }
}

/// The 1-based line of the `index`-th `[[montecarlo.vary]]` block of `text`.
fn vary_line(text: &str, index: usize) -> Option<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with("[[montecarlo.vary]]"))
        .nth(index)
        .map(|(n, _)| n + 1)
}

/// One varied key.
#[derive(Debug, Clone, PartialEq)]
pub struct Variation {
    /// Dotted path of the scenario key, e.g. `initial.position_m[0]`.
    pub key: String,
    /// The draw multiplies the scenario's value instead of replacing it.
    pub relative: bool,
    /// The distribution.
    pub distribution: Distribution,
}

/// The `[montecarlo]` table of a scenario.
#[derive(Debug, Clone, Default)]
pub struct MonteCarloSpec {
    /// The varied keys, drawn in this order.
    pub vary: Vec<Variation>,
    /// What its draws share with the base scenario (a table reference, fitted once).
    template: TemplateCache,
}

impl MonteCarloSpec {
    /// The spec that varies `vary`, in this order.
    pub fn new(vary: Vec<Variation>) -> Self {
        Self {
            vary,
            template: TemplateCache::default(),
        }
    }
}

impl PartialEq for MonteCarloSpec {
    /// The same variations (the cache is not part of the spec).
    fn eq(&self, other: &Self) -> bool {
        self.vary == other.vary
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    #[serde(default)]
    vary: Vec<RawVariation>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVariation {
    key: String,
    distribution: String,
    #[serde(default)]
    relative: bool,
    low: Option<f64>,
    high: Option<f64>,
    mean: Option<f64>,
    sd: Option<f64>,
    values: Option<Vec<toml::Value>>,
}

fn fail(path: String, message: String) -> ScenarioError {
    ScenarioError {
        path,
        line: None,
        message,
    }
}

/// The seed of run `index` of a Monte Carlo with seed `seed` (SplitMix64 of both).
pub fn run_seed(seed: u64, index: u64) -> u64 {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    mix(seed ^ mix(index))
}

impl MonteCarloSpec {
    /// Reads `[montecarlo]` from a scenario's TOML text (absent: nothing varies).
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let doc: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| fail(String::new(), e.message().to_string()))?;
        let Some(table) = doc.get("montecarlo") else {
            return Ok(Self::default());
        };
        let raw: RawSpec = table
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| fail("montecarlo".into(), e.message().to_string()))?;
        let mut vary = Vec::new();
        for (i, v) in raw.vary.into_iter().enumerate() {
            let at = |k: &str| format!("montecarlo.vary[{i}].{k}");
            let need = |x: Option<f64>, k: &str| {
                x.filter(|v| v.is_finite()).ok_or_else(|| {
                    fail(at(k), format!("`{}` needs a finite `{k}`", v.distribution))
                })
            };
            if parse_path(&v.key).is_none() {
                return Err(fail(
                    at("key"),
                    format!("`{}` is not a dotted key path", v.key),
                ));
            }
            let distribution = match v.distribution.as_str() {
                "uniform" | "log-uniform" => {
                    let (low, high) = (need(v.low, "low")?, need(v.high, "high")?);
                    if low >= high {
                        return Err(fail(at("low"), format!("low = {} must be below high = {}", Short(low), Short(high))));
                    }
                    if v.distribution == "uniform" {
                        Distribution::Uniform { low, high }
                    } else if low <= 0.0 {
                        return Err(fail(at("low"), format!("log-uniform needs low > 0, got {}", Short(low))));
                    } else {
                        Distribution::LogUniform { low, high }
                    }
                }
                "normal" if v.key.starts_with("simulation.") => {
                    return Err(fail(
                        at("distribution"),
                        format!("`{}` sets how long and finely a run flies (its work): vary it over a bounded range (uniform, log-uniform or choice), not a normal", v.key),
                    ))
                }
                "normal" => {
                    let sd = need(v.sd, "sd")?;
                    if sd <= 0.0 {
                        return Err(fail(at("sd"), format!("must be > 0, got {}", Short(sd))));
                    }
                    Distribution::Normal { mean: need(v.mean, "mean")?, sd }
                }
                "choice" => match v.values {
                    Some(values) if !values.is_empty() => Distribution::Choice { values },
                    _ => return Err(fail(at("values"), "`choice` needs a non-empty `values` list".into())),
                },
                other => {
                    return Err(fail(
                        at("distribution"),
                        format!("unknown distribution `{other}`; expected uniform, normal, log-uniform or choice"),
                    ))
                }
            };
            vary.push(Variation {
                key: v.key,
                relative: v.relative,
                distribution,
            });
        }
        Ok(Self::new(vary))
    }

    /// The scenario of run `index`, and the values drawn for it (as written in the file).
    /// Errors name the key and come with what was drawn so far.
    #[allow(clippy::type_complexity)]
    pub fn sample(
        &self,
        base: &Scenario,
        seed: u64,
        index: u64,
    ) -> Result<(Scenario, Vec<(String, String)>), (Vec<(String, String)>, ScenarioError)> {
        let s = run_seed(seed, index);
        let mut rng = crate::streams::stream(s, crate::streams::Source::Variations);
        let values: Vec<toml::Value> = self
            .vary
            .iter()
            .map(|v| v.distribution.draw(&mut rng))
            .collect();
        self.scenario_with(base, s, &values)
    }

    /// The draws that stand for the study: each variation at each of its representative
    /// values (a range's ends, a normal's mean, every choice), the ones before it at their
    /// first. Each as (the variation, its value, the values of variations 0..=i).
    fn representative_draws(&self) -> Vec<(usize, toml::Value, Vec<toml::Value>)> {
        let nominal = self.nominal_values();
        let mut draws = Vec::new();
        for (i, v) in self.vary.iter().enumerate() {
            for value in v.distribution.representatives() {
                let mut values = nominal[..=i].to_vec();
                values[i] = value.clone();
                draws.push((i, value, values));
            }
        }
        draws
    }

    /// Each variation's nominal value: its first representative (a range's low end, a
    /// normal's mean, the first choice).
    pub(super) fn nominal_values(&self) -> Vec<toml::Value> {
        self.vary
            .iter()
            .map(|v| v.distribution.representatives()[0].clone())
            .collect()
    }

    /// The scenario of a representative draw (variations 0..=i at `values`).
    pub(super) fn representative(
        &self,
        base: &Scenario,
        i: usize,
        values: &[toml::Value],
    ) -> Result<Scenario, ScenarioError> {
        let first = MonteCarloSpec {
            vary: self.vary[..=i].to_vec(),
            template: self.template.clone(),
        };
        first
            .scenario_with(base, 0, values)
            .map(|(scenario, _)| scenario)
            .map_err(|(_, e)| e)
    }

    /// Checks every variation against `base` before anything flies: its key resolves to a
    /// key of the scenario and every value it can take (a choice's values, a range's ends,
    /// a normal's mean) makes a valid scenario. `text` is the scenario file, for the line of
    /// the `[[montecarlo.vary]]` block an error names.
    pub fn check(&self, base: &Scenario, text: &str) -> Result<(), ScenarioError> {
        for (i, value, values) in self.representative_draws() {
            // An error is blamed on the first variation that makes it.
            if let Err(e) = self.representative(base, i, &values) {
                let inner = if e.path.is_empty() {
                    e.message
                } else {
                    format!("`{}`: {}", e.path, e.message)
                };
                return Err(ScenarioError {
                    path: format!("montecarlo.vary[{i}]"),
                    line: vary_line(text, i),
                    message: format!("{}: {inner}", self.describe(i, &value)),
                });
            }
        }
        Ok(())
    }

    /// The scenarios whose work bounds every run's, each named for a message (`base` with
    /// no name): `base`, each representative draw, and the draw with every variation at its
    /// representative of most work. A run's steps and rows are monotone in each key that
    /// sets them (`simulation.*`, which varies only over bounded ranges), so no draw asks
    /// for more than the last. Draws the check refuses are left out.
    pub fn work_bounds<'s>(&self, base: &'s Scenario) -> Vec<(String, Cow<'s, Scenario>)> {
        let work = |s: &Scenario| {
            let e = crate::scenario::limits::estimate(s);
            e.steps + e.rows
        };
        let mut out = vec![(String::new(), Cow::Borrowed(base))];
        let mut most: Vec<(f64, toml::Value)> = self
            .vary
            .iter()
            .map(|v| {
                (
                    f64::NEG_INFINITY,
                    v.distribution.representatives()[0].clone(),
                )
            })
            .collect();
        for (i, value, values) in self.representative_draws() {
            if let Ok(s) = self.representative(base, i, &values) {
                let w = work(&s);
                if w > most[i].0 {
                    most[i] = (w, value.clone());
                }
                let name = format!("montecarlo.vary[{i}], {}", self.describe(i, &value));
                out.push((name, Cow::Owned(s)));
            }
        }
        let values: Vec<toml::Value> = most.into_iter().map(|(_, v)| v).collect();
        if let Some(last) = values.len().checked_sub(1).filter(|&n| n > 0) {
            if let Ok(s) = self.representative(base, last, &values) {
                let name = "every variation at its value of most work".to_string();
                out.push((name, Cow::Owned(s)));
            }
        }
        out
    }

    /// "key `k` with the value v (relative)", of variation `i`.
    fn describe(&self, i: usize, value: &toml::Value) -> String {
        let v = &self.vary[i];
        let relative = if v.relative { " (relative)" } else { "" };
        let value = match value {
            toml::Value::Float(x) => Short(*x).to_string(),
            other => other.to_string(),
        };
        format!("key `{}` with the value {value}{relative}", v.key)
    }

    /// The scenario with the variations set to `values` (in order), and the run seed `s`
    /// for its own random sources.
    #[allow(clippy::type_complexity)]
    fn scenario_with(
        &self,
        base: &Scenario,
        s: u64,
        values: &[toml::Value],
    ) -> Result<(Scenario, Vec<(String, String)>), (Vec<(String, String)>, ScenarioError)> {
        let template = self
            .template
            .for_base(base, self.vary.iter().map(|v| v.key.as_str()));
        let mut doc: toml::Value = match template {
            Some(t) => toml::Value::Table(t.doc.clone()),
            None => match base.source.parse::<toml::Table>() {
                Ok(t) => toml::Value::Table(t),
                Err(e) => return Err((Vec::new(), fail(String::new(), e.message().to_string()))),
            },
        };
        let fallback = paper_document();
        let mut drawn = Vec::new();
        for (v, value) in self.vary.iter().zip(values) {
            let value = value.clone();
            let path = parse_path(&v.key).unwrap_or_default();
            materialize(&mut doc, &fallback, &path);
            let value =
                if v.relative {
                    // The scenario's value, else the plant's for a controller_model key, else
                    // the paper scenario's.
                    let plant_path = v
                        .key
                        .strip_prefix("controller_model.")
                        .and_then(|k| parse_path(&format!("plant.{k}")));
                    let base_value = get(&doc, &path)
                        .or_else(|| plant_path.as_ref().and_then(|p| get(&doc, p)))
                        .or_else(|| get(&fallback, &path))
                        .or_else(|| plant_path.as_ref().and_then(|p| get(&fallback, p)))
                        .and_then(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)));
                    match (base_value, value.as_float()) {
                        (Some(b), Some(f)) => toml::Value::Float(b * f),
                        _ => return Err((
                            drawn,
                            fail(
                                v.key.clone(),
                                "relative needs a numeric value in the scenario and a numeric draw"
                                    .into(),
                            ),
                        )),
                    }
                } else {
                    value
                };
            // As written in the file; a string plain, without its TOML quotes.
            drawn.push((
                v.key.clone(),
                match &value {
                    toml::Value::String(s) => s.clone(),
                    other => other.to_string(),
                },
            ));
            if let Err(e) = set(&mut doc, &path, value) {
                return Err((drawn, fail(v.key.clone(), e)));
            }
        }
        // Per-run randomness inside the run, unless the file varies it itself.
        let varied = |k: &str| self.vary.iter().any(|v| v.key == k);
        let seed_value = toml::Value::Integer((s >> 1) as i64);
        for (table, key) in [
            ("wind.turbulence", "wind.turbulence.seed"),
            ("sensors", "sensors.seed"),
        ] {
            let tpath = parse_path(table).unwrap_or_default();
            if get(&doc, &tpath).is_some() && !varied(key) {
                let _ = set(
                    &mut doc,
                    &parse_path(key).unwrap_or_default(),
                    seed_value.clone(),
                );
            }
        }
        if let Some(t) = doc.as_table_mut() {
            t.remove("montecarlo");
        }
        if let (Some(template), toml::Value::Table(table)) = (template, &doc) {
            return template
                .scenario(table)
                .map(|sc| (sc, drawn.clone()))
                .map_err(|e| (drawn, e));
        }
        let text = match &doc {
            toml::Value::Table(t) => toml::to_string(t).unwrap_or_default(),
            other => other.to_string(),
        };
        Scenario::from_toml(&text)
            .map(|sc| (sc, drawn.clone()))
            .map_err(|e| (drawn, e))
    }
}
