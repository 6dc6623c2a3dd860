//! # raildyn
//!
//! A railway vehicle dynamics simulator: rigid multibody core with friction dampers,
//! wheel-rail contact, and the analyses of a vehicle dynamics study (axle-box free
//! response, twist tests, running stability, curving).
//!
//! ## Data flow
//! model file (TOML) → [`model`] (validated, typed) → `System` (assembled, state layout)
//! → solver / analysis → results → [`report`]. Nothing flows backwards.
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
pub mod cli;
pub mod contact;
pub mod csvfile;
pub mod elements;
pub mod error;
pub mod friction;
pub mod math;
pub mod model;
pub mod motion;
pub mod report;
pub mod scenario;
pub mod seed;
pub mod side;
pub mod solver;
pub mod system;
pub mod track;

pub use error::{Error, Result};
