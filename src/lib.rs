//! # raildyn
//!
//! A railway vehicle dynamics simulator: rigid multibody core with friction dampers,
//! wheel-rail contact, and the analyses of a vehicle dynamics study (axle-box free
//! response, twist tests, running stability, curving).
//!
//! ## Data flow
//! model file (TOML) → [`model`] (validated, typed) → `System` (assembled, state layout)
//! → solver / analysis → results → report (feature `report`). Nothing flows backwards.
//!
//! ## Cargo features
//! - `cli` (default): the `raildyn` command line (`clap`, `indicatif`, `anyhow`); needs `report`.
//! - `report` (default): the HTML/Markdown report and its SVG charts (`plotters`, `maud`).
//!
//! With `default-features = false` the crate is the simulation library alone.
//!
//! ## Frame convention
//! Right-handed, ISO 8855 / EN 14363 style: **x** in the running direction, **y** to the
//! left, **z** up. Gravity acts along −z. Angles in radians, SI units everywhere; a name
//! carries its unit when it is not SI (`speed_kmh`, `gap_mm`).
#![warn(missing_docs)]
#![deny(clippy::unwrap_used)]

pub mod analysis;
pub mod bodies;
pub mod cache;
pub mod cases;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
pub mod contact;
pub mod csvfile;
pub mod elements;
pub mod error;
pub mod friction;
pub mod math;
pub mod model;
pub mod motion;
#[doc(hidden)]
pub mod output;
#[cfg(feature = "report")]
pub mod report;
pub mod scenario;
pub mod seed;
pub mod side;
pub mod solver;
pub mod system;
pub mod track;

pub use error::{Error, Result};
