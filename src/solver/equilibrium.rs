//! Static equilibrium: the configuration where every body is at rest and unaccelerated.
//!
//! Unknowns are the body coordinates q (velocities are zero; [`solve_steady`] swaps chosen
//! cyclic coordinates for their rates, a wheelset's spin on track). The residual is the
//! generalised force r(q) = [m·v̇; J·ω̇] at u = 0, i.e. the net force [N] and moment
//! [N·m] on each body including gravity. With the regularised friction law the friction
//! forces vanish at zero velocity, so this is the frictionless equilibrium.
//!
//! Pseudo-transient continuation with switched evolution relaxation (Kelley & Keyes
//! 1998): each iteration solves (D/δ − J)·Δq = r, an implicit-Euler step of the
//! overdamped motion D·q̇ = r(q) with D = diag|J|, J = ∂r/∂q by central differences of
//! the shared sparse Jacobian ([`super::jacobian`], coordinate columns only).
//! The pseudo-time step δ grows as the residual falls, so the iteration turns into
//! Newton's method near the solution, and shrinks when a step fails, so large changes of
//! contact state (a wheel lifting off its pad) are crossed in small, gradient-like steps.
//! The linear solve uses a pseudo-inverse (SVD): neutral directions (a free spin) stay put.
//! The iteration matrix is checked finite and scaled to unit largest entry before the SVD,
//! whose iterations are bounded; a non-finite matrix (an absurd stiffness or mass) is an
//! error, not a hang. The solver stops at `max_iterations` or `max_wall_time`, saying which.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::system::{System, Workspace};

use super::jacobian::{Differences, Jacobian};
use super::SolveError;

/// Settings of the static solver.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticSettings {
    /// Convergence when the largest residual force or moment is below `tolerance × scale`,
    /// where scale is the total weight (or 1 N without gravity) [-].
    pub tolerance: f64,
    /// Maximum Newton iterations.
    pub max_iterations: usize,
    /// Maximum wall time [s].
    pub max_wall_time: f64,
}

impl Default for StaticSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_iterations: 400,
            max_wall_time: 120.0,
        }
    }
}

/// Sweeps of the bounded SVD before it gives up.
const SVD_MAX_SWEEPS: usize = 1000;

/// Diagnostics of a static solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticInfo {
    /// Newton iterations used.
    pub iterations: usize,
    /// Largest residual force/moment component at the solution [N or N·m].
    pub residual: f64,
    /// Right-hand-side evaluations (the Jacobians' element-subset evaluations counted as
    /// whole right-hand sides of element work).
    pub rhs_evaluations: usize,
}

/// Residual evaluation: (coordinates, residual out, scratch, evaluation counter).
type ResidualFn<'a> = dyn FnMut(&[f64], &mut [f64], &mut Workspace, &mut usize) + 'a;

/// One pseudo-transient step: solve (D/δ − J)·Δq = r by pseudo-inverse.
fn ptc_step(
    jac: &DMatrix<f64>,
    diag: &[f64],
    delta: f64,
    r: &[f64],
) -> Result<DVector<f64>, String> {
    let n = r.len();
    let mut a = -jac.clone();
    if delta.is_finite() {
        for i in 0..n {
            a[(i, i)] += diag[i] / delta;
        }
    }
    if !a.iter().all(|v| v.is_finite()) {
        return Err(
            "the iteration matrix has a non-finite entry (a stiffness, mass or position out of any physical range?)"
                .into(),
        );
    }
    // scale to unit largest entry: the SVD of a matrix with entries near f64::MAX overflows
    let scale = a.amax();
    if scale == 0.0 {
        return Err("the iteration matrix is zero (no element restrains the bodies)".into());
    }
    a /= scale;
    let rhs = DVector::from_iterator(n, r.iter().map(|v| v / scale));
    let svd = a
        .try_svd(true, true, f64::EPSILON, SVD_MAX_SWEEPS)
        .ok_or_else(|| {
            format!("the SVD of the iteration matrix did not converge in {SVD_MAX_SWEEPS} sweeps")
        })?;
    let smax = svd.singular_values.max();
    svd.solve(&rhs, 1e-13 * smax)
        .map_err(|e| format!("singular iteration matrix ({e})"))
}

/// Central-difference Jacobian ∂r/∂x of the residual at `y` into `jac`, x the unknowns
/// (state indices `unknowns`): those columns of the shared Jacobian of the right-hand side,
/// its u̇ rows scaled by mass and inertia as in [`residual`].
fn jacobian(
    system: &System,
    t: f64,
    jf: &mut Jacobian<'_>,
    unknowns: &[usize],
    y: &[f64],
    jac: &mut DMatrix<f64>,
) {
    jf.evaluate(t, y, None, Differences::Central);
    let nb = system.n_bodies();
    let nq = 6 * nb;
    for (k, b) in system.bodies.iter().enumerate() {
        let ui = nq + 6 * k;
        for (col, &x) in unknowns.iter().enumerate() {
            for a in 0..3 {
                jac[(6 * k + a, col)] = b.mass * jf.get(ui + a, x);
            }
            let w = nalgebra::Vector3::new(jf.get(ui + 3, x), jf.get(ui + 4, x), jf.get(ui + 5, x));
            let jw = b.inertia * w;
            for a in 0..3 {
                jac[(6 * k + 3 + a, col)] = jw[a];
            }
        }
    }
}

/// The shared Jacobian evaluator and the time of the residual.
struct JacobianAt<'j, 'a> {
    system: &'a System,
    t: f64,
    jf: &'j mut Jacobian<'a>,
    unknowns: &'j [usize],
}

/// Up to `steps` pure Newton steps from `y` (each with a fresh Jacobian); the end state.
fn newton_watchdog(
    eval: &mut ResidualFn<'_>,
    ja: &mut JacobianAt<'_, '_>,
    y: &[f64],
    ws: &mut Workspace,
    evals: &mut usize,
    nq: usize,
    steps: usize,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut yw = y.to_vec();
    let mut rw = vec![0.0; nq];
    let mut jac = DMatrix::<f64>::zeros(nq, nq);
    let diag = vec![0.0; nq];
    eval(&yw, &mut rw, ws, evals);
    for _ in 0..steps {
        jacobian(ja.system, ja.t, ja.jf, ja.unknowns, &yw, &mut jac);
        let step = ptc_step(&jac, &diag, f64::INFINITY, &rw).ok()?;
        for (j, &x) in ja.unknowns.iter().enumerate() {
            yw[x] += step[j];
        }
        eval(&yw, &mut rw, ws, evals);
        if !rw.iter().all(|v| v.is_finite()) {
            return None;
        }
    }
    Some((yw, rw))
}

/// Residual r(q) = generalised forces at zero velocity, into `r` (length 6·n_bodies).
pub fn residual(
    system: &System,
    t: f64,
    y: &[f64],
    ws: &mut Workspace,
    dy: &mut [f64],
    r: &mut [f64],
) {
    system.rhs_into(t, y, ws, dy);
    let nb = system.n_bodies();
    for k in 0..nb {
        let b = &system.bodies[k];
        let ui = 6 * nb + 6 * k;
        for a in 0..3 {
            r[6 * k + a] = b.mass * dy[ui + a];
        }
        let jw = b.inertia * nalgebra::Vector3::new(dy[ui + 3], dy[ui + 4], dy[ui + 5]);
        for a in 0..3 {
            r[6 * k + 3 + a] = jw[a];
        }
    }
}

/// Solve for static equilibrium at time `t`, starting from the coordinates in `guess`
/// (its velocities are ignored and set to zero). Returns the full state.
pub fn solve_static(
    system: &System,
    guess: &[f64],
    t: f64,
    settings: &StaticSettings,
) -> Result<(Vec<f64>, StaticInfo), SolveError> {
    let coordinates: Vec<usize> = (0..6 * system.n_bodies()).collect();
    solve_equilibrium(system, guess, t, settings, &coordinates)
}

/// Solve for a steady state at time `t` in which some bodies keep a constant rate about a
/// cyclic coordinate (a wheelset's spin perturbation on track, its pitch angle irrelevant):
/// each pair (coordinate, velocity) of `rates` swaps that coordinate's unknown for that
/// velocity, started from `guess`; the other velocities are zero. The residual is the same
/// (every body unaccelerated). Returns the full state.
pub fn solve_steady(
    system: &System,
    guess: &[f64],
    t: f64,
    settings: &StaticSettings,
    rates: &[(usize, usize)],
) -> Result<(Vec<f64>, StaticInfo), SolveError> {
    let nq = 6 * system.n_bodies();
    let n = system.n_states();
    let mut unknowns: Vec<usize> = (0..nq).collect();
    for &(q, u) in rates {
        if q >= nq || !(nq..2 * nq).contains(&u) {
            return Err(SolveError {
                t,
                element: None,
                reason: format!("steady state: ({q}, {u}) is not a (coordinate, velocity) pair of the {n}-state system"),
            });
        }
        unknowns[q] = u;
    }
    solve_equilibrium(system, guess, t, settings, &unknowns)
}

/// The equilibrium solver on the unknowns `unknowns` (state indices, one per residual row:
/// 6 per body); velocities that are not unknowns are zero.
fn solve_equilibrium(
    system: &System,
    guess: &[f64],
    t: f64,
    settings: &StaticSettings,
    unknowns: &[usize],
) -> Result<(Vec<f64>, StaticInfo), SolveError> {
    let clock = Instant::now();
    let nq = 6 * system.n_bodies();
    let n = system.n_states();
    let mut jf = Jacobian::for_columns(system, unknowns);
    let mut y = guess.to_vec();
    for (i, v) in y.iter_mut().enumerate().skip(nq) {
        if !unknowns.contains(&i) {
            *v = 0.0;
        }
    }
    let mut ws = Workspace::new(system);
    let mut dy = vec![0.0; n];
    let mut r = vec![0.0; nq];
    let mut r_trial = vec![0.0; nq];
    let mut evals = 0usize;
    let weight = system.total_mass() * system.gravity.norm();
    let mut eval = |y: &[f64], r: &mut [f64], ws: &mut Workspace, evals: &mut usize| {
        *evals += 1;
        residual(system, t, y, ws, &mut dy, r);
    };
    eval(&y, &mut r, &mut ws, &mut evals);
    let max_abs = |r: &[f64]| r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scale = if weight > 0.0 {
        weight
    } else {
        max_abs(&r).max(1.0)
    };
    let tol = settings.tolerance * scale;
    let fail = |reason: String, ws: &Workspace| SolveError {
        t,
        element: ws
            .first_fault
            .map(|(e, _)| system.element_name(e).to_string()),
        reason: format!("static equilibrium: {reason}"),
    };
    let mut jac = DMatrix::<f64>::zeros(nq, nq);
    let mut y_pert = y.clone();
    // pseudo-time step relative to the diagonal scaling; grows as the residual falls
    let mut delta: f64 = 1e2;
    let (delta_min, delta_max) = (1e-8, 1e14);
    let info = |iterations: usize, residual: f64, evals: usize, jf: &Jacobian<'_>| StaticInfo {
        iterations,
        residual,
        rhs_evaluations: evals + jf.rhs_equivalents().round() as usize,
    };
    let time_up = |clock: &Instant| clock.elapsed().as_secs_f64() > settings.max_wall_time;
    let time_error = |iter: usize, r: &[f64]| {
        format!(
            "wall-time bound hit: {:.0} s after {iter} iterations (residual {:.3e}, tolerance {tol:.3e})",
            settings.max_wall_time,
            max_abs(r)
        )
    };
    for iter in 0..settings.max_iterations {
        if !r.iter().all(|v| v.is_finite()) {
            return Err(fail("the residual became non-finite".into(), &ws));
        }
        let res = max_abs(&r);
        if res <= tol {
            return Ok((y, info(iter, res, evals, &jf)));
        }
        if time_up(&clock) {
            return Err(fail(time_error(iter, &r), &ws));
        }
        // central-difference Jacobian ∂r/∂q: at a contact or link exactly at its kink a
        // one-sided difference sees only one side and misleads the step
        jacobian(system, t, &mut jf, unknowns, &y, &mut jac);
        if !jac.iter().all(|v| v.is_finite()) {
            return Err(fail(
                format!("the Jacobian became non-finite at iteration {iter} (a stiffness, mass or position out of any physical range?)"),
                &ws,
            ));
        }
        let dmax = (0..nq)
            .map(|i| jac[(i, i)].abs())
            .fold(0.0, f64::max)
            .max(1e-300);
        let diag: Vec<f64> = (0..nq)
            .map(|i| jac[(i, i)].abs().max(1e-9 * dmax))
            .collect();
        // merit: Σ r²/D (an energy). For the symmetric, negative definite J of a stable
        // conservative system the small-δ step D⁻¹r·δ always decreases it; the plain
        // 2-norm mixes N and N·m and is no merit for steps scaled by D⁻¹.
        let wnorm = |r: &[f64]| {
            r.iter()
                .zip(&diag)
                .map(|(v, d)| v * v / d)
                .sum::<f64>()
                .sqrt()
        };
        let norm0 = wnorm(&r);
        let mut accepted = false;
        let mut first_try = true;
        while delta >= delta_min {
            if time_up(&clock) {
                return Err(fail(time_error(iter, &r), &ws));
            }
            let step = match ptc_step(&jac, &diag, delta, &r) {
                Ok(s) => s,
                Err(e) => return Err(fail(e, &ws)),
            };
            for (j, &x) in unknowns.iter().enumerate() {
                y_pert[x] = y[x] + step[j];
            }
            eval(&y_pert, &mut r_trial, &mut ws, &mut evals);
            let norm1 = wnorm(&r_trial);
            if norm1.is_finite() && norm1 < norm0 {
                // switched evolution relaxation, at least doubling after a success: δ grows
                // with the residual reduction and quarters after a failure
                delta = (delta * (2.0 * norm0 / norm1).min(1e3)).min(delta_max);
                accepted = true;
                break;
            }
            if first_try {
                first_try = false;
                // watchdog: a few pure Newton steps may cross a contact kink (raising the
                // merit on the way) and land on the solution; keep them only if they end
                // below the starting merit
                let mut ja = JacobianAt {
                    system,
                    t,
                    jf: &mut jf,
                    unknowns,
                };
                if let Some((yw, rw)) =
                    newton_watchdog(&mut eval, &mut ja, &y, &mut ws, &mut evals, nq, 4)
                {
                    let nw = wnorm(&rw);
                    if nw.is_finite() && nw < norm0 {
                        y_pert.copy_from_slice(&yw);
                        r_trial.copy_from_slice(&rw);
                        delta = delta_max;
                        accepted = true;
                        break;
                    }
                }
            }
            delta *= 0.25;
        }
        if !accepted {
            if res <= 1e3 * tol {
                // converged as far as the finite-difference Jacobian allows
                return Ok((y, info(iter, res, evals, &jf)));
            }
            return Err(fail(
                format!("no descent even with pseudo-time step {delta_min:.0e} at iteration {iter} (residual {res:.3e})"),
                &ws,
            ));
        }
        y.copy_from_slice(&y_pert);
        r.copy_from_slice(&r_trial);
    }
    Err(fail(
        format!(
            "iteration bound hit: not converged in {} iterations (residual {:.3e}, tolerance {:.3e})",
            settings.max_iterations,
            max_abs(&r),
            tol
        ),
        &ws,
    ))
}
