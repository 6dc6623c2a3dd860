//! Quasi-static equilibrium of a vehicle on track: at rest at its start position, and the
//! steady state at speed in a curve ([`steady_state_on_track`]).
//!
//! The static solver sets every velocity to zero, but a wheelset at speed has a spin: its
//! creep forces at rest relative to the track frame are not zero unless the nominal spin
//! matches the loaded rolling radius exactly (on profiles the load-weighted radius of two
//! patches differs from any fixed reference by a few hundredths of a millimetre, which is
//! 1e-4 creepage and kilonewtons of longitudinal force), and the spin perturbation that
//! balances them is a velocity, which a static solve cannot adjust. So the equilibrium is
//! found with the track frame at rest (V = 0: no creepage, only gravity, the field and the
//! normal contact), the vehicle seated into elastic contact first; the spin perturbation
//! settles in the first milliseconds of the run (its time constant is J_yy·V/(2f₁₁r₀²)).

use std::sync::Arc;

use crate::elements::wheel_rail::seat_on_rails;
use crate::elements::Element;
use crate::solver::equilibrium::solve_steady;
use crate::solver::{solve_static, SolveError, StaticInfo, StaticSettings};
use crate::system::System;
use crate::track::frame::SpeedProfile;

/// Depth the wheelsets are pressed into the rails before the solve [m] (50 µm, about the
/// Hertz approach under a 50 kN wheel load).
pub const SEAT_DEPTH: f64 = 5e-5;

/// Static equilibrium of `system` (on track or not) at t = 0 from its design state.
pub fn equilibrium_on_track(
    system: &System,
    settings: &StaticSettings,
) -> Result<(Vec<f64>, StaticInfo), SolveError> {
    let mut guess = system.initial_state();
    seat_on_rails(system, &mut guess, SEAT_DEPTH);
    solve_static(&at_rest(system), &guess, 0.0, settings)
}

/// A copy of `system` with its track frame at rest (V = 0: no creep), for the static
/// solve and for evaluating static loads.
pub fn at_rest(system: &System) -> System {
    match &system.track {
        Some(run) => {
            let mut s = system.clone();
            let mut r = (**run).clone();
            r.speed = SpeedProfile::Constant { speed: 0.0 };
            s.track = Some(Arc::new(r));
            s
        }
        None => system.clone(),
    }
}

/// Quasi-static (steady) state of `system` at time `t` on its track at the run's speed: every
/// body unaccelerated relative to the track frame, which is where the steady part of a
/// curving run ends up when the curvature is constant around the vehicle. The wheelsets
/// roll: each one's spin perturbation (pitch rate) replaces its pitch angle as an unknown
/// and balances the longitudinal creep forces; all other velocities are zero, so a
/// regularised friction element carries no force (the frictionless steady state). Started
/// from `guess` (e.g. the state at the end of a dynamic run).
pub fn steady_state_on_track(
    system: &System,
    guess: &[f64],
    t: f64,
    settings: &StaticSettings,
) -> Result<(Vec<f64>, StaticInfo), SolveError> {
    let rates: Vec<(usize, usize)> = system
        .elements
        .iter()
        .filter(|e| matches!(e.element, Element::WheelRail(_)))
        .filter_map(|e| system.markers[e.i.0].body)
        .map(|b| (system.q_index(b) + 4, system.u_index(b) + 4))
        .collect();
    solve_steady(system, guess, t, settings, &rates)
}
