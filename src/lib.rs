//! # raildyn
//!
//! A railway vehicle dynamics simulator: rigid multibody core with friction dampers,
//! wheel-rail contact, and the analyses of a vehicle dynamics study (axle-box free
//! response, twist tests, running stability, curving).
//!
//! ## Using the library
//!
//! [`prelude`] holds what a study needs: load a vehicle ([`prelude::load_model`],
//! [`prelude::embedded_model`]) or a scenario (a vehicle on a track at a speed:
//! [`prelude::load_scenario`], [`prelude::embedded_scenario`], [`prelude::parse_scenario`]),
//! run it ([`prelude::run`] → [`prelude::RunResult`] with its [`prelude::RunOutcome`],
//! per-wheel summaries and time histories), search its critical speed
//! ([`prelude::scenario_critical_speed`]), find its modes ([`prelude::scenario_modes`],
//! [`prelude::linear_critical_speed`]), take it through a curve
//! ([`prelude::curving_run`]) or put the wagon on the twist rig ([`prelude::slant_tests`]).
//! A model can also be built in code from bodies, markers and force elements
//! ([`prelude::SystemBuilder`]) and integrated ([`prelude::integrate`]). Every failure
//! is one [`Error`]; [`Error::is_input`] tells bad input (file, field, reason) apart.
//!
//! The tare Y25 wagon on straight track for 0.2 s: the wheel loads carry the weight and
//! the centred wagon stays centred.
//!
//! ```
//! use raildyn::prelude::*;
//!
//! let mut s = embedded_scenario("y25_tare_straight")?;
//! s.duration = 0.2;
//! s.impulse = None;
//! let r = run(&s, &mut |_t| {})?;
//! assert!(r.outcome.is_completed(), "{:?}", r.failure);
//! // the static wheel loads sum to the weight
//! assert!((r.static_sum_q_n - r.weight_n).abs() < 1e-3 * r.weight_n);
//! // no impulse, no irregularities: every wheelset stays within 0.1 mm of the centre line
//! assert!(r.wheelsets.iter().all(|w| w.max_abs_y_m < 1e-4));
//! # Ok::<(), raildyn::Error>(())
//! ```
//!
//! `docs/library.md` describes the features, the prelude and the error type; `examples/`
//! has runnable programs (`cargo run --release --example run_scenario`).
//!
//! ## Cargo features
//! - `cli` (default): the `raildyn` command line (`clap`, `indicatif`, `anyhow`); needs `report`.
//! - `report` (default): the HTML/Markdown report and its SVG charts ([`report`]: `plotters`, `maud`).
//!
//! With `default-features = false` the crate is the simulation library alone.
//!
//! ## Data flow
//! model file (TOML) → [`model`] (validated, typed) → `System` (assembled, state layout)
//! → solver / analysis → results → report. Nothing flows backwards.
//!
//! ## Frame convention
//! Right-handed, ISO 8855 / EN 14363 style: **x** in the running direction, **y** to the
//! left, **z** up. Gravity acts along −z. Angles in radians, SI units everywhere; a name
//! carries its unit when it is not SI (`speed_kmh`, `gap_mm`).
#![warn(missing_docs)]
#![deny(clippy::unwrap_used)]

pub mod analysis;
pub mod bodies;
#[doc(hidden)]
pub mod cache;
#[doc(hidden)]
pub mod cases;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
pub mod contact;
#[doc(hidden)]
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

pub use error::{Error, InputError, InputErrors, Result};

/// What a study needs in one `use raildyn::prelude::*;`: loading vehicles and scenarios,
/// building a model in code, running, the critical-speed search, eigen, curving and slant
/// analyses, their results, and the error type.
pub mod prelude {
    pub use crate::error::{Error, InputError, InputErrors, Result};

    // vehicles and scenarios
    pub use crate::model::compose::Source;
    pub use crate::model::{embedded as embedded_model, load as load_model, Model};
    pub use crate::scenario::{
        embedded as embedded_scenario, load as load_scenario, parse as parse_scenario, Scenario,
    };

    // a model built in code
    pub use crate::bodies::{BodyId, MarkerId, RigidBody};
    pub use crate::elements::{Bushing, Element, ElementId};
    pub use crate::math::Vec3;
    pub use crate::system::{System, SystemBuilder, STANDARD_GRAVITY};

    // integration
    pub use crate::solver::{integrate, Method, OdeSettings, Outcome, Run, SolveError};

    // running on track
    pub use crate::analysis::running::{
        run, Failure, History, RunError, RunOutcome, RunResult, WheelSummary, WheelsetSummary,
    };

    // stability: transient critical speed and eigenvalues
    pub use crate::analysis::eigen::{
        linear_critical_speed, scenario_modes, Critical, EigenResult, FrictionTreatment, Mode,
    };
    pub use crate::analysis::stability::{
        scenario_critical_speed, DecayCriterion, DecayMeasure, SearchError, SearchSettings,
        SpeedSearch,
    };

    // curving and the twist rig
    pub use crate::analysis::curving::{curving_run, CurvingResult};
    pub use crate::analysis::slant::{run as slant_tests, SlantError, SlantResult, SlantSettings};
    pub use crate::analysis::statics::static_loads;
    pub use crate::side::Side;
    pub use crate::track::frame::SpeedProfile;
    pub use crate::track::geometry_file::embedded as embedded_track;
}
