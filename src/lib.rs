//! # helictl
//!
//! Simulation and full-state-constrained flight-tracking control of a six-degree-of-freedom
//! unmanned helicopter, after Li, Huang, Liu and Li, *Full State Constrained Flight Tracking
//! Control for Helicopter Systems with Disturbances*, Aerospace 10 (2023) 471.
//!
//! The crate has two layers:
//!
//! * the **core** — [`model`], [`linearization`], [`reference`](mod@reference), [`observer`], [`control`] —
//!   pure mathematics on fixed-size `nalgebra` types, free of I/O and heap allocation, and
//!   `#![no_std]` when built with `--no-default-features`: fit for a flight computer;
//! * the **std layer** (feature `std`, on by default) — [`disturbance`], [`scenario`],
//!   [`sim`], [`output`], [`plot`], [`files`] — scenario files, closed-loop simulation, CSV/JSON output,
//!   figures and the HTML report.
//!
//! Every function that implements an equation of the paper names it (`Eq. (18)`); the
//! deviations from the printed paper are derived in `docs/derivation.md`.
//!
//! ```
//! use helictl::model::{HelicopterParams, PlantState, ThrustState};
//! use helictl::linearization::outputs;
//! use helictl::reference::{Helix, Reference};
//!
//! let params = HelicopterParams::default(); // Table 1
//! let plant = PlantState::at_rest([2.0, 2.0, 1.5], -0.1);
//! let thrust = ThrustState::hover(&params);
//! let reference = Helix::paper().sample(0.0);
//! let x = outputs(&params, &plant, &thrust, &reference).unwrap(); // Eq. (5)
//! assert!((x.x1[0] - (2.0 - 10.0)).abs() < 1e-12);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod control;
pub mod linearization;
pub mod math;
pub mod model;
pub mod num;
pub mod observer;
pub mod reference;

#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "std")]
pub mod disturbance;
#[cfg(feature = "std")]
pub mod experiment;
#[cfg(feature = "std")]
pub mod files;
#[cfg(feature = "std")]
pub mod montecarlo;
#[cfg(feature = "std")]
pub mod output;
#[cfg(feature = "std")]
pub mod plot;
#[cfg(feature = "std")]
pub mod scenario;
#[cfg(feature = "std")]
pub mod sim;
#[cfg(feature = "std")]
pub mod streams;
