//! Stiff implicit time integration of a [`System`] (the only file that uses `diffsol`).
//!
//! Methods: variable-order BDF (the NDF family of Matlab's ode15s, closest to ADAMS'
//! GSTIFF used by the seed) and the one-step ESDIRK34 / TR-BDF2 schemes, all with
//! adaptive steps under a relative tolerance and per-state absolute tolerances (one for
//! positions and angles, one for velocities). The Jacobian is the structural sparse one
//! of [`super::jacobian`] (grouped forward differences on element subsets), factorised by
//! a dense or a sparse LU ([`LinearSolver`]). The old scheme — one whole right-hand side
//! per column through a J·v product, dense LU — stays selectable
//! ([`JacobianScheme::DenseFd`]) so that benchmarks compare both in one run.
//!
//! Every run is bounded: at most `max_steps` steps and `max_wall_time` seconds; the
//! failure says which bound was hit.
//!
//! A failing solver does not lose the run: [`integrate`] returns the samples computed so
//! far, with the time, the element that produced a non-finite load (if any) and the
//! solver's reason.

use std::cell::RefCell;
use std::time::Instant;

use diffsol::{
    FaerSparseLU, FaerSparseMat, NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod,
    OdeSolverStopReason, Vector,
};
use serde::Serialize;

use super::equations::SystemEquations;
use crate::system::{System, Workspace};

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Variable-order backward differentiation (NDF), like ode15s / GSTIFF.
    #[default]
    Bdf,
    /// Four-stage third-order L-stable ESDIRK.
    Esdirk34,
    /// TR-BDF2 (trapezoidal + BDF2), second order.
    TrBdf2,
}

/// How the integrator forms the Jacobian of the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum JacobianScheme {
    /// The old scheme: one whole right-hand side per column (J·v products), dense LU.
    DenseFd,
    /// Structural sparse Jacobian, grouped differences on element subsets
    /// ([`super::jacobian`]).
    #[default]
    Structural,
}

/// Linear solver of the Newton iteration (with [`JacobianScheme::Structural`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LinearSolver {
    /// Per-body elimination of the position rows, then faer's dense LU of the rest
    /// ([`super::linear::BlockedLu`]): fastest for the ~90-state wagon (docs/multibody.md).
    #[default]
    Blocked,
    /// Dense LU of the whole matrix (nalgebra).
    Dense,
    /// Sparse LU (faer) on the structural pattern: for large systems.
    Sparse,
}

/// Solver settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OdeSettings {
    /// Method.
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance of positions [m] and angles [rad].
    pub atol_position: f64,
    /// Absolute tolerance of velocities [m/s] and angular velocities [rad/s].
    pub atol_velocity: f64,
    /// Initial step [s].
    pub h0: f64,
    /// Maximum number of steps before giving up.
    pub max_steps: usize,
    /// Maximum wall time of one run before giving up [s].
    pub max_wall_time: f64,
    /// Jacobian scheme.
    pub jacobian: JacobianScheme,
    /// Linear solver.
    pub linear_solver: LinearSolver,
}

impl Default for OdeSettings {
    fn default() -> Self {
        Self {
            method: Method::Bdf,
            rtol: 1e-6,
            atol_position: 1e-8,
            atol_velocity: 1e-6,
            h0: 1e-6,
            max_steps: 5_000_000,
            max_wall_time: 600.0,
            jacobian: JacobianScheme::Structural,
            linear_solver: LinearSolver::Blocked,
        }
    }
}

/// Closest two stops of a run may be, relative to its time scale (max(1 s, |t|)).
const STOP_GAP: f64 = 1e-9;

/// Where a run samples its output and the times inside it its steps must land on.
#[derive(Debug, Clone, Copy)]
struct Schedule<'s> {
    /// Output interval [s].
    dt_out: f64,
    /// Interior stops, ascending, inside (t0, t_end) [s].
    stops: &'s [f64],
}

/// Output samples of a run: times and states (row per sample).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// Sample times [s].
    pub t: Vec<f64>,
    /// State at each sample.
    pub y: Vec<Vec<f64>>,
}

impl Trajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The last state, if any.
    pub fn last(&self) -> Option<&[f64]> {
        self.y.last().map(|v| v.as_slice())
    }
}

/// Counters of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SolveInfo {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error test failures).
    pub error_test_failures: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Newton-matrix set-ups (LU factorisations).
    pub jacobian_setups: usize,
    /// Jacobian evaluations (each set-up either reuses the last Jacobian or evaluates one;
    /// not counted by the dense-difference reference integrator, 0 there).
    pub jacobian_evaluations: usize,
    /// Right-hand-side evaluations, including those for Jacobians (with the structural
    /// Jacobian its element-subset evaluations count as whole right-hand sides of element
    /// work, [`super::jacobian::Jacobian::rhs_equivalents`]).
    pub rhs_evaluations: usize,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// Reached the end time.
    Completed,
    /// Stopped early; the trajectory holds the samples up to `t`.
    Failed {
        /// Time at which the solver gave up [s].
        t: f64,
        /// Element that produced a non-finite load, if one did.
        element: Option<String>,
        /// The solver's reason.
        reason: String,
    },
}

/// Samples, outcome and counters of a run.
#[derive(Debug, Clone)]
pub struct Run {
    /// Output samples (complete or up to the failure).
    pub trajectory: Trajectory,
    /// How the run ended.
    pub outcome: Outcome,
    /// Counters.
    pub info: SolveInfo,
}

impl Run {
    /// `Ok(self)` if completed, otherwise an error naming time, element and reason.
    pub fn completed(self) -> Result<Self, crate::solver::SolveError> {
        match &self.outcome {
            Outcome::Completed => Ok(self),
            Outcome::Failed { t, element, reason } => Err(crate::solver::SolveError {
                t: *t,
                element: element.clone(),
                reason: reason.clone(),
            }),
        }
    }
}

struct JacobianCache {
    base_x: Vec<f64>,
    base_f: Vec<f64>,
    x: Vec<f64>,
    f: Vec<f64>,
    valid: bool,
    t: f64,
}

/// The structural-Jacobian integrator for one matrix / linear-solver pair.
macro_rules! structural {
    ($m:ty, $ls:ty, $system:expr, $y0:expr, $t0:expr, $t_end:expr, $schedule:expr, $settings:expr, $progress:expr) => {{
        let (system, settings, t0) = ($system, $settings, $t0);
        let eqn = SystemEquations::<$m>::new(system, $y0);
        let mut trajectory = Trajectory::default();
        let problem = OdeBuilder::<$m>::new()
            .t0(t0)
            .h0(settings.h0)
            .rtol(settings.rtol)
            .atol(tolerances(system, settings))
            .build_from_eqn(eqn);
        let fault = |eqn: &SystemEquations<'_, $m>| {
            eqn.workspace()
                .first_fault
                .map(|(e, _)| system.element_name(e).to_string())
        };
        match problem {
            Err(e) => Run {
                trajectory,
                outcome: Outcome::Failed {
                    t: t0,
                    element: None,
                    reason: format!("could not set up the solver: {e}"),
                },
                info: SolveInfo::default(),
            },
            Ok(mut problem) => {
                problem.ode_options.max_number_timesteps = settings.max_steps.saturating_add(1);
                let started = match settings.method {
                    Method::Bdf => problem.bdf::<$ls>().map(|mut s| {
                        drive(
                            &mut s,
                            t0,
                            $t_end,
                            $schedule,
                            settings,
                            &mut trajectory,
                            $progress,
                        )
                    }),
                    Method::Esdirk34 => problem.esdirk34::<$ls>().map(|mut s| {
                        drive(
                            &mut s,
                            t0,
                            $t_end,
                            $schedule,
                            settings,
                            &mut trajectory,
                            $progress,
                        )
                    }),
                    Method::TrBdf2 => problem.tr_bdf2::<$ls>().map(|mut s| {
                        drive(
                            &mut s,
                            t0,
                            $t_end,
                            $schedule,
                            settings,
                            &mut trajectory,
                            $progress,
                        )
                    }),
                };
                let eqn = &problem.eqn;
                let jac_cost = eqn.jacobian_rhs_equivalents();
                let calls = eqn.rhs_calls.get();
                let jacobians = eqn.jacobian_calls.get();
                match started {
                    Err(e) => Run {
                        trajectory,
                        outcome: Outcome::Failed {
                            t: t0,
                            element: fault(eqn),
                            reason: format!("could not start the solver: {e}"),
                        },
                        info: SolveInfo::default(),
                    },
                    Ok((result, mut info)) => {
                        info.rhs_evaluations = calls + jac_cost.round() as usize;
                        info.jacobian_evaluations = jacobians;
                        match result {
                            Ok(()) => Run {
                                trajectory,
                                outcome: Outcome::Completed,
                                info,
                            },
                            Err((t, reason)) => Run {
                                trajectory,
                                outcome: Outcome::Failed {
                                    t,
                                    element: fault(eqn),
                                    reason,
                                },
                                info,
                            },
                        }
                    }
                }
            }
        }
    }};
}

/// Per-state absolute tolerances: positions/angles, velocities, the energy accumulator
/// kept out of the error control (a diagnostic).
fn tolerances(system: &System, settings: &OdeSettings) -> Vec<f64> {
    let mut atol = vec![settings.atol_velocity; system.n_states()];
    for a in atol.iter_mut().take(6 * system.n_bodies()) {
        *a = settings.atol_position;
    }
    if let Some(ei) = system.energy_index() {
        atol[ei] = 1e12;
    }
    atol
}

/// Watches a run: called with `(t, None)` after every step and with `(t, Some(state))` at
/// every output sample; returning a reason stops the run there (e.g. a derailment), the
/// samples so far kept.
pub type Monitor<'a> = dyn FnMut(f64, Option<&[f64]>) -> Option<String> + 'a;

/// Integrate `system` from `y0` at `t0` to `t_end`, sampling every `dt_out` (and at
/// `t_end`). `progress` is called with the current time after each step.
pub fn integrate(
    system: &System,
    y0: &[f64],
    t0: f64,
    t_end: f64,
    dt_out: f64,
    settings: &OdeSettings,
    progress: &mut dyn FnMut(f64),
) -> Run {
    let mut monitor = |t: f64, _: Option<&[f64]>| {
        progress(t);
        None
    };
    integrate_monitored(system, y0, t0, t_end, dt_out, settings, &mut monitor)
}

/// [`integrate`] under a [`Monitor`] that may stop the run at an output sample.
pub fn integrate_monitored(
    system: &System,
    y0: &[f64],
    t0: f64,
    t_end: f64,
    dt_out: f64,
    settings: &OdeSettings,
    progress: &mut Monitor<'_>,
) -> Run {
    integrate_with_stops(system, y0, t0, t_end, dt_out, &[], settings, progress)
}

/// [`integrate_monitored`] with times inside the run the solver must land on (without a
/// restart), besides the system's own ([`System::input_stops`], which every run lands
/// on): a step never crosses one, so an input that lives between two of them (a short
/// pulse) is evaluated there whatever the tolerance. Stops outside (t0, t_end) are
/// ignored; the output samples are those of [`integrate`].
#[allow(clippy::too_many_arguments)]
pub fn integrate_with_stops(
    system: &System,
    y0: &[f64],
    t0: f64,
    t_end: f64,
    dt_out: f64,
    stops: &[f64],
    settings: &OdeSettings,
    progress: &mut Monitor<'_>,
) -> Run {
    // stops closer than a nanosecond (scaled) to each other or to the ends are one point:
    // the solver could not land on them as separate times
    let gap = STOP_GAP * t0.abs().max(t_end.abs()).max(1.0);
    let mut inside: Vec<f64> = stops
        .iter()
        .copied()
        .chain(system.input_stops())
        .filter(|&t| t > t0 + gap && t < t_end - gap)
        .collect();
    inside.sort_by(f64::total_cmp);
    inside.dedup_by(|later, kept| *later - *kept < gap);
    let schedule = Schedule {
        dt_out,
        stops: &inside,
    };
    // the structural integrator for one matrix / linear-solver pair
    macro_rules! with {
        ($m:ty, $ls:ty) => {
            structural!($m, $ls, system, y0, t0, t_end, schedule, settings, progress)
        };
    }
    match (settings.jacobian, settings.linear_solver) {
        (JacobianScheme::DenseFd, _) => {
            integrate_dense_fd(system, y0, t0, t_end, schedule, settings, progress)
        }
        (JacobianScheme::Structural, LinearSolver::Blocked) => {
            let _bodies = super::linear::for_bodies(system.n_bodies());
            with!(NalgebraMat<f64>, super::linear::BlockedLu)
        }
        (JacobianScheme::Structural, LinearSolver::Dense) => {
            with!(NalgebraMat<f64>, NalgebraLU<f64>)
        }
        (JacobianScheme::Structural, LinearSolver::Sparse) => {
            with!(FaerSparseMat<f64>, FaerSparseLU<f64>)
        }
    }
}

/// Run a started solver to the end and collect its counters (right-hand-side count left
/// for the caller).
fn drive<'a, Eqn, S>(
    solver: &mut S,
    t0: f64,
    t_end: f64,
    schedule: Schedule<'_>,
    settings: &OdeSettings,
    out: &mut Trajectory,
    progress: &mut Monitor<'_>,
) -> (Result<(), (f64, String)>, SolveInfo)
where
    Eqn: diffsol::OdeEquations<T = f64> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let r = run_loop(solver, t0, t_end, schedule, settings, out, progress);
    let st = solver.get_statistics();
    let info = SolveInfo {
        steps: st.number_of_steps,
        error_test_failures: st.number_of_error_test_failures,
        newton_iterations: st.number_of_nonlinear_solver_iterations,
        jacobian_setups: st.number_of_linear_solver_setups,
        jacobian_evaluations: 0,
        rhs_evaluations: 0,
    };
    (r, info)
}

/// The old integrator: J·v by forward differences, diffsol builds the dense Jacobian one
/// column (one right-hand side) at a time, dense LU.
fn integrate_dense_fd(
    system: &System,
    y0: &[f64],
    t0: f64,
    t_end: f64,
    schedule: Schedule<'_>,
    settings: &OdeSettings,
    progress: &mut Monitor<'_>,
) -> Run {
    let n = system.n_states();
    let ws = RefCell::new(Workspace::new(system));
    let evals = RefCell::new(0usize);
    let cache = RefCell::new(JacobianCache {
        base_x: vec![0.0; n],
        base_f: vec![0.0; n],
        x: vec![0.0; n],
        f: vec![0.0; n],
        valid: false,
        t: f64::NAN,
    });
    let rhs = |x: &[f64], _p: &[f64], t: f64, dy: &mut [f64]| {
        *evals.borrow_mut() += 1;
        system.rhs_into(t, x, &mut ws.borrow_mut(), dy);
    };
    let jac = |x: &[f64], _p: &[f64], t: f64, v: &[f64], jv: &mut [f64]| {
        let mut c = cache.borrow_mut();
        let c = &mut *c;
        if !c.valid || c.t != t || c.base_x.as_slice() != x {
            c.base_x.copy_from_slice(x);
            system.rhs_into(t, x, &mut ws.borrow_mut(), &mut c.base_f);
            *evals.borrow_mut() += 1;
            c.valid = true;
            c.t = t;
        }
        // step size: per-component for unit vectors (the Jacobian-building case)
        let sqrt_eps = f64::EPSILON.sqrt();
        let mut nnz = 0;
        let mut idx = 0;
        for (k, &vk) in v.iter().enumerate() {
            if vk != 0.0 {
                nnz += 1;
                idx = k;
            }
        }
        if nnz == 0 {
            jv.fill(0.0);
            return;
        }
        let eps = if nnz == 1 {
            sqrt_eps * x[idx].abs().max(1.0) / v[idx].abs()
        } else {
            let xn: f64 = x.iter().map(|a| a * a).sum::<f64>().sqrt();
            let vn: f64 = v.iter().map(|a| a * a).sum::<f64>().sqrt();
            sqrt_eps * (1.0 + xn) / vn
        };
        for ((xp, xk), vk) in c.x.iter_mut().zip(x).zip(v) {
            *xp = xk + eps * vk;
        }
        system.rhs_into(t, &c.x, &mut ws.borrow_mut(), &mut c.f);
        *evals.borrow_mut() += 1;
        for ((j, f), f0) in jv.iter_mut().zip(&c.f).zip(&c.base_f) {
            *j = (f - f0) / eps;
        }
    };
    let atol = tolerances(system, settings);
    let y_init = y0.to_vec();
    let mut trajectory = Trajectory::default();
    let fail = |trajectory: Trajectory, t: f64, reason: String, info: SolveInfo| Run {
        trajectory,
        outcome: Outcome::Failed {
            t,
            element: ws
                .borrow()
                .first_fault
                .map(|(e, _)| system.element_name(e).to_string()),
            reason,
        },
        info,
    };
    let problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .t0(t0)
        .h0(settings.h0)
        .rtol(settings.rtol)
        .atol(atol)
        .rhs_implicit(rhs, jac)
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y_init),
            n,
        )
        .build();
    let mut problem = match problem {
        Ok(p) => p,
        Err(e) => {
            return fail(
                trajectory,
                t0,
                format!("could not set up the solver: {e}"),
                SolveInfo::default(),
            )
        }
    };
    problem.ode_options.max_number_timesteps = settings.max_steps.saturating_add(1);
    macro_rules! drive {
        ($solver:expr) => {{
            match $solver {
                Err(e) => {
                    return fail(
                        trajectory,
                        t0,
                        format!("could not start the solver: {e}"),
                        SolveInfo::default(),
                    )
                }
                Ok(mut s) => {
                    let (r, mut info) = drive(
                        &mut s,
                        t0,
                        t_end,
                        schedule,
                        settings,
                        &mut trajectory,
                        progress,
                    );
                    info.rhs_evaluations = *evals.borrow();
                    (r, info)
                }
            }
        }};
    }
    let (result, info) = match settings.method {
        Method::Bdf => drive!(problem.bdf::<NalgebraLU<f64>>()),
        Method::Esdirk34 => drive!(problem.esdirk34::<NalgebraLU<f64>>()),
        Method::TrBdf2 => drive!(problem.tr_bdf2::<NalgebraLU<f64>>()),
    };
    match result {
        Ok(()) => Run {
            trajectory,
            outcome: Outcome::Completed,
            info,
        },
        Err((t, reason)) => fail(trajectory, t, reason, info),
    }
}

fn run_loop<'a, Eqn, S>(
    solver: &mut S,
    t0: f64,
    t_end: f64,
    schedule: Schedule<'_>,
    settings: &OdeSettings,
    out: &mut Trajectory,
    progress: &mut Monitor<'_>,
) -> Result<(), (f64, String)>
where
    Eqn: diffsol::OdeEquations<T = f64> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let clock = Instant::now();
    let mut steps = 0usize;
    let dt_out = schedule.dt_out;
    let mut stops = schedule.stops.iter().copied();
    let mut stop_at = stops.next().unwrap_or(t_end);
    let n_out = (((t_end - t0) / dt_out).floor() as usize).max(1);
    let sample_time = |k: usize| {
        if k >= n_out {
            t_end
        } else {
            t0 + k as f64 * dt_out
        }
    };
    let mut next = 0usize;
    let mut buf = Eqn::V::zeros(solver.state().y.len(), solver.state().y.context().clone());
    // first sample: the initial state
    out.t.push(t0);
    out.y.push(solver.state().y.clone_as_vec());
    next += 1;
    if let Err(e) = solver.set_stop_time(stop_at) {
        return Err((t0, format!("{e}")));
    }
    loop {
        if steps >= settings.max_steps {
            return Err((
                solver.state().t,
                format!(
                    "step bound hit: {} steps without reaching the end time",
                    settings.max_steps
                ),
            ));
        }
        if clock.elapsed().as_secs_f64() > settings.max_wall_time {
            return Err((
                solver.state().t,
                format!(
                    "wall-time bound hit: {:.0} s without reaching the end time",
                    settings.max_wall_time
                ),
            ));
        }
        steps += 1;
        let reason = solver
            .step()
            .map_err(|e| (solver.state().t, format!("{e}")))?;
        let t_now = solver.state().t;
        // the finiteness check, without allocating a copy of the state
        buf.copy_from(solver.state().y);
        let mut finite = true;
        buf.for_each_batch_host([], |y, [], _| {
            finite &= y.iter().all(|v| v.is_finite());
        });
        if !finite {
            return Err((t_now, "the state became non-finite".into()));
        }
        while next <= n_out && sample_time(next) <= t_now {
            let ts = sample_time(next);
            if ts == t_now {
                out.t.push(ts);
                out.y.push(solver.state().y.clone_as_vec());
            } else {
                solver
                    .interpolate_inplace(ts, &mut buf)
                    .map_err(|e| (t_now, format!("interpolation failed: {e}")))?;
                out.t.push(ts);
                out.y.push(buf.clone_as_vec());
            }
            next += 1;
            if let Some(stop) = out.y.last().and_then(|y| progress(ts, Some(y))) {
                return Err((ts, stop));
            }
        }
        if let Some(stop) = progress(t_now, None) {
            return Err((t_now, stop));
        }
        if t_now >= t_end
            || (stop_at == t_end && matches!(reason, OdeSolverStopReason::TstopReached))
        {
            return Ok(());
        }
        if matches!(reason, OdeSolverStopReason::TstopReached) {
            // an interior stop reached: on to the next one, the solver's history kept
            stop_at = stops.next().unwrap_or(t_end);
            if let Err(e) = solver.set_stop_time(stop_at) {
                return Err((t_now, format!("{e}")));
            }
        }
    }
}
