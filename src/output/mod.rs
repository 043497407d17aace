//! Run outputs: per-controller time series (CSV), metrics and verdicts (JSON and a table).
//!
//! * [`metrics`] — everything measured on a run, and the verdicts on the paper's claims;
//! * [`timeseries`] — the CSV layout (SI units in every header);
//! * [`files`] — atomic writes (temporary file + rename).

pub mod files;
pub mod metrics;
pub mod timeseries;
