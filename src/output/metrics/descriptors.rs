//! The one table of what a run's metrics are called: each metric's key (its field of
//! [`RunMetrics`], its key in metrics.json, the stem of its runs.csv columns), its words,
//! its SI unit, how its components are shown and how its numbers are written. The terminal
//! table of `helictl run` and the report's table are both drawn from it.
//!
//! [`RunMetrics`]: super::RunMetrics

use serde_json::Value;

/// How a metric's value is laid out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Parts {
    /// One value.
    One,
    /// x, y, z: a row each in the terminal, one row in the report.
    Axes,
    /// The components of a list, written in one cell joined by this.
    Joined(&'static str),
}

/// How a number is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Format {
    /// A word (status, reason); null is "—".
    Text,
    /// Fixed point, this many decimals.
    Fixed(usize),
    /// Scientific, this many decimals.
    Sci(usize),
    /// A value in rad written in degrees, fixed point.
    Degrees(usize),
    /// A count.
    Count,
    /// A time, fixed point; null (it never happened) is "never".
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

/// The metrics the tables show, in their order.
pub const METRICS: [Metric; 18] = [
    m("status", "status", "", Parts::One, Format::Text, true),
    m(
        "stop_reason",
        "stop reason",
        "",
        Parts::One,
        Format::Text,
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
        "peak |φ|, |θ|, |ψ − ψ_d|",
        "rad",
        Parts::Joined(", "),
        Format::Degrees(1),
        true,
    ),
    m(
        "thrust_range_n",
        "T_M range",
        "N",
        Parts::Joined(".."),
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
        "peak |a|, |b|",
        "rad",
        Parts::Joined(", "),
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
        "rhs_evaluations",
        "right-hand-side evaluations",
        "",
        Parts::One,
        Format::Count,
        false,
    ),
];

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

    /// Its heading: the label, the axis when given, the unit in brackets.
    pub fn heading(&self, axis: Option<&str>) -> String {
        let mut h = self.label.to_string();
        if let Some(a) = axis {
            h.push(' ');
            h.push_str(a);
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
            (Format::Fixed(p) | Format::TimeOrNever(p), Some(x)) => format!("{x:.p$}"),
            (Format::Sci(p), Some(x)) => format!("{x:.p$e}"),
            (Format::Degrees(p), Some(x)) => format!("{:.p$}", x.to_degrees()),
            (Format::Count, Some(x)) => format!("{x:.0}"),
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
            (Parts::Joined(by), Value::Array(a), _) => self.joined(a, by),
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
