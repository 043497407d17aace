//! Run outputs: per-controller time series (CSV), metrics and verdicts (JSON and a table).
//!
//! * [`metrics`] — everything measured on a run;
//! * [`verdicts`] — holds, fails or not judged, on each of the paper's claims;
//! * [`timeseries`] — the CSV layout (SI units in every header);
//! * [`transaction`] — output directories written as transactions (staging, lock, swap);
//! * [`provenance`] — what made an output (version, commit, command line).

mod lock;
pub mod metrics;
mod previous;
pub mod provenance;
pub mod timeseries;
pub mod transaction;
pub mod verdicts;
