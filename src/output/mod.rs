//! Run outputs: per-controller time series (CSV), metrics and verdicts (JSON and a table).
//!
//! * [`metrics`] — everything measured on a run;
//! * [`verdicts`] — holds, fails or not judged, on each of the paper's claims;
//! * [`timeseries`] — the CSV layout (SI units in every header);
//! * [`files`] — bounded reads, new files, single files replaced atomically;
//! * [`transaction`] — output directories written as transactions (staging, lock, swap);
//! * [`limits`] — bounds on the work and output a scenario asks for;
//! * [`provenance`] — what made an output (version, commit, command line).

pub mod files;
pub mod limits;
mod lock;
pub mod metrics;
mod previous;
pub mod provenance;
pub mod timeseries;
pub mod transaction;
pub mod verdicts;
