//! A reference tabulated at sampled times (`kind = "table"`, or `kind = "csv"` read from a
//! file with columns `t_s,x_m,y_m,z_m[,psi_rad]`): P_d and ψ_d pass through every row, and
//! the derivatives Eq. (5)–(6) need (P_d to the 4th, ψ_d to the 2nd) are those of the
//! interpolating spline of degree 7 through the rows ([`super::spline`]), continuous to the
//! 6th.
//!
//! ψ_d is unwrapped first (each row moved by a whole number of turns to within π of the one
//! before), so a logged heading that wraps at ±π gives a continuous reference. Before the
//! first and after the last row the reference holds the end row, at rest; a scenario's table
//! must cover [0, horizon] (checked when it is read).

use super::spline::{Spline, SplineError};
use super::{Reference, ReferenceSample};
use crate::math::Short;
use crate::math::Vec3;
use core::f64::consts::{PI, TAU};

/// Most rows a table may have (its samples are kept in the scenario's text: at 50 Hz,
/// 400 s of flight).
pub const MAX_ROWS: usize = 20_000;
/// The columns a CSV table has, in this order (`psi_rad` may be left out: ψ_d = 0).
pub const COLUMNS: [&str; 5] = ["t_s", "x_m", "y_m", "z_m", "psi_rad"];

/// A tabulated reference (see the module's documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    spline: Spline<4>,
}

/// The rows of a table: times, positions and (unwrapped or not) yaw.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rows {
    /// t of each row, s.
    pub t_s: Vec<f64>,
    /// P_d of each row, m.
    pub position_m: Vec<[f64; 3]>,
    /// ψ_d of each row, rad (empty: 0 at every row).
    pub yaw_rad: Vec<f64>,
}

/// Why rows give no table.
#[derive(Debug, Clone, PartialEq)]
pub enum TableError {
    /// More than [`MAX_ROWS`] rows.
    TooManyRows(usize),
    /// `yaw_rad` has neither 0 nor one value per row.
    YawCount {
        /// Rows.
        rows: usize,
        /// Yaw values.
        yaw: usize,
    },
    /// The spline through the rows.
    Spline(SplineError),
}

impl core::fmt::Display for TableError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            TableError::TooManyRows(n) => write!(f, "{n} rows: at most {MAX_ROWS} are read"),
            TableError::YawCount { rows, yaw } => {
                write!(
                    f,
                    "{yaw} yaw values for {rows} rows (give one per row, or none)"
                )
            }
            TableError::Spline(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for TableError {}

/// `yaw` with each value moved by whole turns to within π of the one before.
fn unwrapped(yaw: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(yaw.len());
    for &psi in yaw {
        let value = match out.last() {
            Some(&previous) => psi - TAU * ((psi - previous + PI) / TAU).floor(),
            None => psi,
        };
        out.push(value);
    }
    out
}

impl Table {
    /// The table through `rows` (times strictly increasing, values finite).
    pub fn new(rows: &Rows) -> Result<Self, TableError> {
        Self::smoothed(rows, 0.0)
    }

    /// The table of `rows` smoothed at time scale `smoothing_s` ([`Spline::smooth`]: waves
    /// faster than 1/τ are filtered out, gain 1/(1 + (ωτ)⁸)); 0 passes through every row.
    pub fn smoothed(rows: &Rows, smoothing_s: f64) -> Result<Self, TableError> {
        let n = rows.t_s.len();
        if n > MAX_ROWS {
            return Err(TableError::TooManyRows(n));
        }
        let yaw = match rows.yaw_rad.len() {
            0 => vec![0.0; n],
            k if k == n => unwrapped(&rows.yaw_rad),
            k => return Err(TableError::YawCount { rows: n, yaw: k }),
        };
        let values: Vec<[f64; 4]> = rows
            .position_m
            .iter()
            .zip(&yaw)
            .map(|(p, psi)| [p[0], p[1], p[2], *psi])
            .collect();
        let spline = Spline::smooth(&rows.t_s, &values, smoothing_s).map_err(TableError::Spline)?;
        Ok(Self { spline })
    }

    /// The first and last row's time, s.
    pub fn range_s(&self) -> (f64, f64) {
        self.spline.range()
    }
}

impl Reference for Table {
    fn sample(&self, t_s: f64) -> ReferenceSample {
        let (first, last) = self.range_s();
        let d = self.spline.derivatives(t_s.clamp(first, last));
        let moving = (first..=last).contains(&t_s);
        let at = |k: usize| {
            if k == 0 || moving {
                Vec3::new(d[0][k], d[1][k], d[2][k])
            } else {
                Vec3::zeros()
            }
        };
        let yaw = |k: usize| if k == 0 || moving { d[3][k] } else { 0.0 };
        ReferenceSample {
            position: [at(0), at(1), at(2), at(3), at(4)],
            yaw: [yaw(0), yaw(1), yaw(2)],
        }
    }
}

/// Why a CSV table cannot be read: the line (1 is the header) and what is wrong there.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvError {
    /// The line, when one is to blame.
    pub line: Option<u64>,
    /// What is wrong.
    pub message: String,
}

impl core::fmt::Display for CsvError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.line {
            Some(line) => write!(f, "line {line}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// The rows of CSV `text` with the header `t_s,x_m,y_m,z_m[,psi_rad]`: every value a
/// finite number, times strictly increasing, at most [`MAX_ROWS`] rows (errors name the
/// line). The spline is built by [`Table::new`].
pub fn parse_csv(text: &str) -> Result<Rows, CsvError> {
    let fail = |line: Option<u64>, message: String| CsvError { line, message };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| fail(Some(1), e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let width = header.len();
    if !(4..=5).contains(&width) || header.iter().zip(COLUMNS).any(|(h, c)| h != c) {
        return Err(fail(
            Some(1),
            format!(
                "the header must be {} (psi_rad optional), got {}",
                COLUMNS.join(","),
                header.join(",")
            ),
        ));
    }
    let mut rows = Rows::default();
    for record in reader.records() {
        let record = record.map_err(|e| fail(e.position().map(|p| p.line()), e.to_string()))?;
        let line = record.position().map(|p| p.line());
        if rows.t_s.len() == MAX_ROWS {
            return Err(fail(line, format!("more than {MAX_ROWS} rows")));
        }
        let mut v = [0.0; 5];
        for (j, field) in record.iter().enumerate() {
            v[j] = match field.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => {
                    return Err(fail(
                        line,
                        format!("{} = {field:?} is not a finite number", COLUMNS[j]),
                    ))
                }
            };
        }
        if let Some(&previous) = rows.t_s.last() {
            if v[0] <= previous {
                return Err(fail(
                    line,
                    format!(
                        "t_s = {} is not after the row before ({})",
                        Short(v[0]),
                        Short(previous)
                    ),
                ));
            }
        }
        rows.t_s.push(v[0]);
        rows.position_m.push([v[1], v[2], v[3]]);
        if width == 5 {
            rows.yaw_rad.push(v[4]);
        }
    }
    if rows.t_s.len() < super::spline::MIN_POINTS {
        return Err(fail(
            None,
            format!(
                "{} rows: a table needs at least {}",
                rows.t_s.len(),
                super::spline::MIN_POINTS
            ),
        ));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Helix;

    /// The spline through the paper's helix sampled at 10 Hz reproduces its analytic
    /// derivatives (P_d to the 4th, ψ_d to the 2nd) to 1e-6 of each derivative's peak.
    #[test]
    fn a_sampled_helix_gives_the_helix_derivatives() {
        let helix = Helix::paper();
        let t_s: Vec<f64> = (0..=600).map(|i| i as f64 * 0.1).collect();
        let samples: Vec<ReferenceSample> = t_s.iter().map(|t| helix.sample(*t)).collect();
        let rows = Rows {
            t_s: t_s.clone(),
            position_m: samples.iter().map(|s| s.position[0].into()).collect(),
            yaw_rad: samples.iter().map(|s| s.yaw[0]).collect(),
        };
        let table = Table::new(&rows).unwrap();
        let mut peak = [0.0f64; 8];
        let mut worst = [0.0f64; 8];
        for i in 0..5900 {
            let t = 0.5 + i as f64 * 0.00999;
            let (want, got) = (helix.sample(t), table.sample(t));
            for k in 0..5 {
                peak[k] = peak[k].max(want.position[k].amax());
                worst[k] = worst[k].max((want.position[k] - got.position[k]).amax());
            }
            for k in 0..3 {
                peak[5 + k] = peak[5 + k].max(want.yaw[k].abs());
                worst[5 + k] = worst[5 + k].max((want.yaw[k] - got.yaw[k]).abs());
            }
        }
        for k in 0..8 {
            assert!(
                worst[k] <= 1e-6 * peak[k],
                "derivative {k}: {} of {}",
                worst[k],
                peak[k]
            );
        }
    }

    #[test]
    fn yaw_that_wraps_is_unwrapped() {
        let yaw = [3.0, -3.1, -2.9, 3.1, 0.0];
        let u = unwrapped(&yaw);
        for w in u.windows(2) {
            assert!((w[1] - w[0]).abs() <= PI);
        }
        for (a, b) in u.iter().zip(yaw) {
            let turns = (a - b) / TAU;
            assert!((turns - turns.round()).abs() < 1e-12);
        }
    }

    #[test]
    fn csv_errors_name_the_line() {
        let head = "t_s,x_m,y_m,z_m,psi_rad\n";
        let body: String = (0..8).map(|i| format!("{i},0,0,0,0\n")).collect();
        assert_eq!(parse_csv(&format!("{head}{body}")).unwrap().t_s.len(), 8);
        let e = parse_csv(&format!("{head}{body}2,0,0,0,0\n")).unwrap_err();
        assert_eq!(e.line, Some(10), "{e}");
        let e = parse_csv(&format!("{head}0,0,nan,0,0\n")).unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.message.contains("y_m"), "{e}");
        let e = parse_csv(&format!("t,x,y,z\n{body}")).unwrap_err();
        assert_eq!(e.line, Some(1), "{e}");
        let e = parse_csv(&format!("{head}0,0,0,0\n")).unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        let e = parse_csv(&format!("{head}0,0,0,0,0\n")).unwrap_err();
        assert_eq!(e.line, None, "{e}");
        let no_yaw: String = (0..8).map(|i| format!("{i},1,2,3\n")).collect();
        let rows = parse_csv(&format!("t_s,x_m,y_m,z_m\n{no_yaw}")).unwrap();
        assert!(rows.yaw_rad.is_empty());
        assert_eq!(Table::new(&rows).unwrap().sample(2.0).yaw[0], 0.0);
    }
}
