//! Solvers: stiff time integration ([`ode`]), static equilibrium ([`equilibrium`]) and the
//! sparse Jacobian of the right-hand side they share ([`jacobian`]).

mod equations;
pub mod equilibrium;
pub mod jacobian;
pub mod linear;
pub mod ode;

pub use equilibrium::{solve_static, StaticInfo, StaticSettings};
pub use jacobian::{structural_pattern, Differences, Jacobian, Pattern};
pub use ode::{
    integrate, integrate_monitored, integrate_with_stops, JacobianScheme, LinearSolver, Method,
    Monitor, OdeSettings, Outcome, Run, SolveInfo, Trajectory,
};

/// A solver that could not finish: where (time), which element blew up, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("solver failed at t = {t:.6} s{}: {reason}", element.as_ref().map(|e| format!(" (element `{e}` produced a non-finite load)")).unwrap_or_default())]
pub struct SolveError {
    /// Time of failure [s].
    pub t: f64,
    /// Element whose load became non-finite, if any.
    pub element: Option<String>,
    /// Reason given by the solver.
    pub reason: String,
}
