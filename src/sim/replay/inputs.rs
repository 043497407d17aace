//! The input file of `helictl replay` (its format: [`super`]'s doc), parsed and checked
//! row by row; an error names its line.

use crate::math::{Short, Vec3};
use crate::model::RotorInputs;
use std::fmt;

/// One row of the input file.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InputRow {
    /// Time, s.
    pub t_s: f64,
    /// [T_M, T_T, a, b].
    pub rotor: RotorInputs,
    /// d1, m/s².
    pub d1_m_s2: Vec3,
    /// d2, N·m.
    pub d2_n_m: Vec3,
}

/// A malformed input file: the line and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// 1-based line in the file (0: the file as a whole).
    pub line: u64,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}: {}", self.line, self.message)
        } else {
            write!(f, "{}", self.message)
        }
    }
}

impl std::error::Error for InputError {}

const REQUIRED: [&str; 5] = ["t_s", "T_M_N", "T_T_N", "a_rad", "b_rad"];
const OPTIONAL: [&str; 6] = [
    "d1x_m_s2", "d1y_m_s2", "d1z_m_s2", "d2x_N_m", "d2y_N_m", "d2z_N_m",
];

/// The 1-based line of the record that starts at byte `offset` of `text` (the reader puts
/// it before the blank and comment lines it skips).
fn line_at(text: &str, offset: u64) -> u64 {
    let bytes = text.as_bytes();
    let mut at = (offset as usize).min(bytes.len());
    loop {
        while at < bytes.len() && bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        if bytes.get(at) != Some(&b'#') {
            break;
        }
        at = bytes[at..]
            .iter()
            .position(|b| *b == b'\n')
            .map_or(bytes.len(), |n| at + n + 1);
    }
    bytes[..at].iter().filter(|b| **b == b'\n').count() as u64 + 1
}

/// Parses an input CSV.
pub fn parse_inputs(text: &str) -> Result<Vec<InputRow>, InputError> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| InputError {
            line: e.position().map_or(0, |p| p.line()),
            message: format!("cannot read the header: {e}"),
        })?
        .clone();
    let line = text
        .lines()
        .position(|l| !l.trim_start().starts_with('#'))
        .map_or(1, |i| i as u64 + 1);
    let mut columns = [usize::MAX; 11];
    for (i, name) in headers.iter().enumerate() {
        let slot = REQUIRED
            .iter()
            .chain(OPTIONAL.iter())
            .position(|c| *c == name)
            .ok_or_else(|| InputError {
                line,
                message: format!(
                    "unknown column `{name}`; the columns are {} (required) and {} (optional)",
                    REQUIRED.join(", "),
                    OPTIONAL.join(", ")
                ),
            })?;
        if columns[slot] != usize::MAX {
            return Err(InputError {
                line,
                message: format!("column `{name}` appears twice"),
            });
        }
        columns[slot] = i;
    }
    for (slot, name) in REQUIRED.iter().enumerate() {
        if columns[slot] == usize::MAX {
            return Err(InputError {
                line,
                message: format!("missing required column `{name}`"),
            });
        }
    }
    let mut rows: Vec<InputRow> = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| InputError {
            line: e.position().map_or(0, |p| line_at(text, p.byte())),
            message: format!("malformed row: {e}"),
        })?;
        // From the byte offset: the reader's own line count skips blank lines.
        let line = record.position().map_or(0, |p| line_at(text, p.byte()));
        let mut values = [0.0; 11];
        for (slot, &col) in columns.iter().enumerate() {
            if col == usize::MAX {
                continue;
            }
            let name = if slot < 5 {
                REQUIRED[slot]
            } else {
                OPTIONAL[slot - 5]
            };
            let field = record.get(col).ok_or_else(|| InputError {
                line,
                message: format!("missing value for `{name}`"),
            })?;
            let v: f64 = field.parse().map_err(|_| InputError {
                line,
                message: format!("`{name}` = {field:?} is not a number"),
            })?;
            if !v.is_finite() {
                return Err(InputError {
                    line,
                    message: format!("`{name}` = {field} is not finite"),
                });
            }
            if slot == 1 && v <= 0.0 {
                return Err(InputError {
                    line,
                    message: format!("`{name}` = {field}: the main-rotor thrust must be > 0"),
                });
            }
            values[slot] = v;
        }
        if let Some(prev) = rows.last() {
            if values[0] <= prev.t_s {
                return Err(InputError {
                    line,
                    message: format!(
                        "time t_s = {} does not increase (previous row: {})",
                        Short(values[0]),
                        Short(prev.t_s)
                    ),
                });
            }
        }
        rows.push(InputRow {
            t_s: values[0],
            rotor: RotorInputs {
                main_thrust_n: values[1],
                tail_thrust_n: values[2],
                flap_a_rad: values[3],
                flap_b_rad: values[4],
            },
            d1_m_s2: Vec3::new(values[5], values[6], values[7]),
            d2_n_m: Vec3::new(values[8], values[9], values[10]),
        });
    }
    if rows.is_empty() {
        return Err(InputError {
            line: 0,
            message: "the file has no data rows".into(),
        });
    }
    Ok(rows)
}
