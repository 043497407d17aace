//! The range rules every key of a scenario is checked by, each error naming the key's path,
//! its line in the scenario's text, the value and the rule.

use crate::disturbance::{Sinusoid, MAX_TERMS};
use crate::math::Short;
use crate::scenario::error::{locate, ScenarioError};

/// What every check reports against: the scenario's text, to locate a failing key.
pub(super) struct Checker<'a> {
    pub(super) text: &'a str,
}

impl Checker<'_> {
    pub(super) fn fail(&self, path: &str, message: String) -> ScenarioError {
        ScenarioError {
            path: path.to_string(),
            line: locate(self.text, path),
            message,
        }
    }

    pub(super) fn finite(&self, path: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.fail(path, format!("must be a finite number, got {}", Short(v))))
        }
    }

    pub(super) fn positive(&self, path: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.fail(path, format!("must be > 0, got {}", Short(v))))
        }
    }

    pub(super) fn within(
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
                    Short(lo),
                    Short(hi),
                    Short(v)
                ),
            ))
        }
    }

    pub(super) fn non_negative(&self, path: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.fail(path, format!("must be ≥ 0, got {}", Short(v))))
        }
    }

    pub(super) fn each<const N: usize>(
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

    pub(super) fn list<const N: usize>(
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

    /// A list of disturbance terms no longer than [`MAX_TERMS`].
    pub(super) fn at_most_terms(&self, path: &str, count: usize) -> Result<(), ScenarioError> {
        if count > MAX_TERMS {
            return Err(self.fail(
                path,
                format!("has {count} terms: at most {MAX_TERMS} (every evaluation sums them all)"),
            ));
        }
        Ok(())
    }

    pub(super) fn sinusoids(
        &self,
        path: &str,
        terms: &[Sinusoid],
    ) -> Result<Vec<Sinusoid>, ScenarioError> {
        self.at_most_terms(path, terms.len())?;
        for (i, s) in terms.iter().enumerate() {
            let p = format!("{path}[{i}]");
            self.finite(&format!("{p}.amplitude"), s.amplitude)?;
            self.finite(&format!("{p}.angular_rate_rad_s"), s.angular_rate_rad_s)?;
            self.finite(&format!("{p}.phase_rad"), s.phase_rad)?;
        }
        Ok(terms.to_vec())
    }
}
