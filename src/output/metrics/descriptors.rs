//! The one table of what a run's metrics are called: each metric's key (its field of
//! [`RunMetrics`], its key in metrics.json, the stem of its runs.csv columns), its words,
//! its SI unit, how its components are shown and how its numbers are written. The terminal
//! table of `helictl run`, the report's table, and the [`DISTRIBUTIONS`] a Monte Carlo
//! summarises (`summary.json`) and draws are all drawn from it.
//!
//! [`RunMetrics`]: super::RunMetrics

use crate::math::Short;
use serde_json::Value;

mod distributions;
pub use distributions::{distribution, Distribution, Of, DISTRIBUTIONS};

/// How a metric's value is laid out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Parts {
    /// One value.
    One,
    /// x, y, z: a row each in the terminal, one row in the report.
    Axes,
    /// The components of a list, each named (after the metric's label: "peak" + "|a|"),
    /// written in one cell joined by `by`.
    Joined {
        /// Between two components in a cell.
        by: &'static str,
        /// Each component's name.
        names: &'static [&'static str],
    },
}

/// How a number is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Format {
    /// A word (status, reason); null is "—".
    Text,
    /// Fixed point, this many decimals (scientific from 1e6 in magnitude, as
    /// [`Short`] writes it: an astronomic value is not hundreds of digits).
    Fixed(usize),
    /// Scientific, this many decimals.
    Sci(usize),
    /// A value in rad written in degrees, fixed point (as `Fixed`).
    Degrees(usize),
    /// A count.
    Count,
    /// A time, fixed point (as `Fixed`); null (it never happened) is "never".
    TimeOrNever(usize),
}

/// One metric.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metric {
    /// Field of `RunMetrics` and key in metrics.json.
    pub key: &'static str,
    /// In words.
    pub label: &'static str,
    /// SI unit as written ("" for none); [`Format::Degrees`] writes "deg" instead of rad.
    pub unit: &'static str,
    /// Its components.
    pub parts: Parts,
    /// Its numbers.
    pub format: Format,
    /// In the terminal table too (the report shows every metric).
    pub terminal: bool,
}

/// The metrics of a run (every field of `RunMetrics` but the controller's name, the barrier
/// records and Theorem 1's conditions, which have tables of their own), in the tables' order.
pub const METRICS: [Metric; 25] = [
    m("status", "status", "", Parts::One, Format::Text, true),
    m(
        "stop_kind",
        "stop kind",
        "",
        Parts::One,
        Format::Text,
        false,
    ),
    m(
        "stop_reason",
        "stop reason",
        "",
        Parts::One,
        Format::Text,
        false,
    ),
    m(
        "stop_time_s",
        "stopped at",
        "s",
        Parts::One,
        Format::Fixed(3),
        false,
    ),
    m(
        "simulated_until_s",
        "simulated until",
        "s",
        Parts::One,
        Format::Fixed(3),
        false,
    ),
    m(
        "time_to_tolerance_s",
        "time to ‖e1‖∞ < tolerance",
        "s",
        Parts::One,
        Format::TimeOrNever(2),
        true,
    ),
    m(
        "max_abs_e1_m",
        "max |e1|",
        "m",
        Parts::Axes,
        Format::Sci(4),
        false,
    ),
    m(
        "max_abs_e1_after_settling_m",
        "max |e1| after settling",
        "m",
        Parts::Axes,
        Format::Sci(4),
        true,
    ),
    m(
        "rmse_e1_m",
        "RMSE of e1",
        "m",
        Parts::Axes,
        Format::Sci(4),
        true,
    ),
    m(
        "rmse_e1_after_settling_m",
        "RMSE of e1 after settling",
        "m",
        Parts::Axes,
        Format::Sci(4),
        false,
    ),
    m(
        "overshoot_m",
        "transient position overshoot",
        "m",
        Parts::Axes,
        Format::Sci(4),
        true,
    ),
    m(
        "overshoot_after_settling_m",
        "overshoot after settling (ripple)",
        "m",
        Parts::Axes,
        Format::Sci(4),
        true,
    ),
    m(
        "velocity_overshoot_m_s",
        "velocity overshoot",
        "m/s",
        Parts::Axes,
        Format::Sci(4),
        false,
    ),
    m(
        "peak_velocity_error_m_s",
        "peak velocity error |x2|",
        "m/s",
        Parts::Axes,
        Format::Sci(4),
        true,
    ),
    m(
        "max_usage",
        "max usage |e|/kb (all errors)",
        "",
        Parts::One,
        Format::Fixed(3),
        true,
    ),
    m(
        "peak_attitude_rad",
        "peak",
        "rad",
        joined(", ", &["|φ|", "|θ|", "|ψ − ψ_d|"]),
        Format::Degrees(1),
        true,
    ),
    m(
        "thrust_range_n",
        "T_M",
        "N",
        joined("..", &["min", "max"]),
        Format::Fixed(1),
        true,
    ),
    m(
        "peak_tail_thrust_n",
        "peak |T_T|",
        "N",
        Parts::One,
        Format::Fixed(3),
        true,
    ),
    m(
        "peak_flapping_rad",
        "peak",
        "rad",
        joined(", ", &["|a|", "|b|"]),
        Format::Fixed(4),
        true,
    ),
    m(
        "peak_thrust_accel_n_s2",
        "peak |T_M2|",
        "N/s²",
        Parts::One,
        Format::Sci(3),
        false,
    ),
    m(
        "peak_torque_n_m",
        "peak ‖τ‖∞",
        "N·m",
        Parts::One,
        Format::Sci(3),
        false,
    ),
    m(
        "force_observer_rms_error_m_s2",
        "observer RMS error d1 after settling",
        "m/s²",
        Parts::One,
        Format::Sci(2),
        true,
    ),
    m(
        "moment_observer_rms_error_n_m",
        "observer RMS error d2 after settling",
        "N·m",
        Parts::One,
        Format::Sci(2),
        true,
    ),
    m(
        "lyapunov_initial_and_max",
        "Lyapunov function of Eq. (37)",
        "",
        joined(", ", &["V(0)", "max V"]),
        Format::Sci(3),
        false,
    ),
    m(
        "rhs_evaluations",
        "right-hand-side evaluations",
        "",
        Parts::One,
        Format::Count,
        false,
    ),
];

const fn joined(by: &'static str, names: &'static [&'static str]) -> Parts {
    Parts::Joined { by, names }
}

#[allow(clippy::too_many_arguments)]
const fn m(
    key: &'static str,
    label: &'static str,
    unit: &'static str,
    parts: Parts,
    format: Format,
    terminal: bool,
) -> Metric {
    Metric {
        key,
        label,
        unit,
        parts,
        format,
        terminal,
    }
}

/// The axes' names.
pub const AXES: [&str; 3] = ["x", "y", "z"];

impl Metric {
    /// The unit as shown.
    pub fn shown_unit(&self) -> &'static str {
        match self.format {
            Format::Degrees(_) => "deg",
            _ => self.unit,
        }
    }

    /// Its components' names: the axes, a list's names, or none.
    pub fn components(&self) -> &'static [&'static str] {
        match self.parts {
            Parts::One => &[],
            Parts::Axes => &AXES,
            Parts::Joined { names, .. } => names,
        }
    }

    /// Its heading: the label, the component (or components) when given, else a list's
    /// names, then the unit in brackets.
    pub fn heading(&self, component: Option<&str>) -> String {
        let mut h = self.label.to_string();
        let names = match self.parts {
            Parts::Joined { names, .. } => names.join(", "),
            _ => String::new(),
        };
        if let Some(part) = component.or((!names.is_empty()).then_some(names.as_str())) {
            h.push(' ');
            h.push_str(part);
        }
        if !self.shown_unit().is_empty() {
            h.push_str(&format!(" [{}]", self.shown_unit()));
        }
        h
    }

    /// One number (or word) of it.
    pub fn number(&self, v: &Value) -> String {
        let x = v.as_f64();
        match (self.format, x) {
            (Format::TimeOrNever(_), None) if v.is_null() => "never".into(),
            (_, None) => match v {
                Value::String(s) => s.clone(),
                Value::Null => "—".into(),
                other => other.to_string(),
            },
            (Format::Text, Some(_)) => v.to_string(),
            (Format::Fixed(p) | Format::TimeOrNever(p), Some(x)) => format!("{:.p$}", Short(x)),
            (Format::Sci(p), Some(x)) => format!("{x:.p$e}"),
            (Format::Degrees(p), Some(x)) => format!("{:.p$}", Short(x.to_degrees())),
            // Every digit of a count a run can reach; an astronomic one (a file written
            // by hand) short.
            (Format::Count, Some(x)) if x.abs() < 1e15 => format!("{x:.0}"),
            (Format::Count, Some(x)) => Short(x).to_string(),
        }
    }

    /// Its cell for `value` (its entry in metrics.json): component `axis` of an
    /// [`Parts::Axes`] metric, or all of a [`Parts::Joined`] one.
    pub fn cell(&self, value: &Value, axis: Option<usize>) -> String {
        match (self.parts, value, axis) {
            (Parts::Axes, Value::Array(a), Some(i)) => {
                a.get(i).map_or("—".into(), |v| self.number(v))
            }
            (Parts::Axes, Value::Array(a), None) => self.joined(a, " / "),
            (Parts::Joined { by, .. }, Value::Array(a), _) => self.joined(a, by),
            _ => self.number(value),
        }
    }

    fn joined(&self, values: &[Value], by: &str) -> String {
        values
            .iter()
            .map(|v| self.number(v))
            .collect::<Vec<_>>()
            .join(by)
    }
}
