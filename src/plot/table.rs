//! A time-series CSV read back as named columns.

use anyhow::{anyhow, Context, Result};
use std::path::Path;

/// Columns of one `timeseries.csv`.
#[derive(Debug, Clone)]
pub struct RunTable {
    /// Controller name.
    pub controller: String,
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl RunTable {
    /// Reads a CSV written by [`crate::output::timeseries::to_csv`].
    pub fn load(path: &Path, controller: &str) -> Result<Self> {
        let file = crate::files::open_bounded(path, crate::files::MAX_TABLE_BYTES)?;
        Self::read(file, controller).with_context(|| format!("{}", path.display()))
    }

    /// Parses CSV text.
    pub fn parse(text: &str, controller: &str) -> Result<Self> {
        Self::read(text.as_bytes(), controller)
    }

    fn read(input: impl std::io::Read, controller: &str) -> Result<Self> {
        let mut r = csv::Reader::from_reader(input);
        let names: Vec<String> = r.headers()?.iter().map(str::to_string).collect();
        let mut columns = vec![Vec::new(); names.len()];
        for (k, rec) in r.records().enumerate() {
            let rec = rec?;
            for (i, f) in rec.iter().enumerate() {
                let v: f64 = f
                    .parse()
                    .map_err(|_| anyhow!("row {}: `{f}` is not a number", k + 2))?;
                if let Some(c) = columns.get_mut(i) {
                    c.push(v);
                }
            }
        }
        Ok(Self {
            controller: controller.to_string(),
            names,
            columns,
        })
    }

    /// The column `name`.
    pub fn col(&self, name: &str) -> Result<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| anyhow!("{}/timeseries.csv has no column `{name}`", self.controller))
    }

    /// Column names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Time, s.
    pub fn t(&self) -> Result<&[f64]> {
        self.col("t_s")
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
