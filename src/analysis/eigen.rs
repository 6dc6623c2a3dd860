//! Linear stability: eigenvalues and modes of the system linearised about a steady state.
//! The Jacobian is the central-difference Jacobian of the same right-hand side the time
//! integration uses (no second model); the regularised friction laws are smooth, so at
//! rest they linearise to viscous dampers of their initial slope χ.
//! Eigenvalues and eigenvectors of the general real matrix come from faer.

use nalgebra::DMatrix;
use serde::Serialize;

use crate::solver::jacobian::{Differences, Jacobian};
use crate::system::System;

/// One eigenvalue with its mode description.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Real part [1/s].
    pub real: f64,
    /// Imaginary part [rad/s] (≥ 0: one of each conjugate pair is kept).
    pub imag: f64,
    /// Damped frequency |Im λ|/2π [Hz].
    pub frequency_hz: f64,
    /// Damping ratio −Re λ/|λ| [-] (1 for a real negative eigenvalue).
    pub damping_ratio: f64,
    /// The coordinates that dominate the mode's eigenvector (largest share first; shares
    /// ≥ 5 %).
    pub dominant: Vec<Share>,
    /// Share of the wheelsets' lateral and yaw coordinates in the position part of |v|² [-].
    pub wheelset_share: f64,
}

/// One coordinate's part in a mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Share {
    /// Coordinate (`body.axis`: `car_body.roll`, `wheelset_1.y`, …).
    pub coordinate: String,
    /// Its share of the position part of |v|² [-].
    pub share: f64,
}

/// The wheelsets of a system: the bodies a wheel–rail contact element acts on (one per
/// `[[wheelset]]` entry of a run, or a vehicle's own `[[wheel_rail]]`), whatever their names.
pub fn wheelset_bodies(system: &System) -> Vec<usize> {
    use crate::elements::Element;
    let mut out: Vec<usize> = system
        .elements
        .iter()
        .filter(|e| matches!(e.element, Element::WheelRail(_)))
        .filter_map(|e| system.markers.get(e.i.0).and_then(|m| m.body).map(|b| b.0))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Names of the body coordinates, in state order (`body.x`, `body.y`, … `body.yaw`).
pub fn coordinate_names(system: &System) -> Vec<String> {
    const AXES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
    system
        .bodies
        .iter()
        .flat_map(|b| AXES.iter().map(move |a| format!("{}.{a}", b.name)))
        .collect()
}

/// The Jacobian ∂f/∂y at (t, y): the shared sparse evaluator
/// ([`crate::solver::jacobian::Jacobian`], the integrator's and the static solver's), with
/// central differences, so that at a kink of a contact table the slope is the mean of both
/// sides. States outside the structural pattern (the energy accumulator's row, a
/// diagnostic nothing reads) are zero.
pub fn linearise(system: &System, t: f64, y: &[f64]) -> DMatrix<f64> {
    let mut jac = Jacobian::new(system);
    jac.evaluate(t, y, None, Differences::Central);
    jac.to_dense()
}

/// Why the eigen analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenError {
    /// The Jacobian has non-finite entries (a blown-up element at the steady state).
    #[error("the linearised system has non-finite entries (check the steady state)")]
    NonFinite,
    /// The eigen solver did not converge.
    #[error("the eigenvalue solver did not converge")]
    NoConvergence,
}

/// Eigenvalues and modes of `a` (states ordered as `system`), the conjugate pair with
/// Im λ ≥ 0 kept once, sorted by decreasing real part (least damped first).
pub fn modes(system: &System, a: &DMatrix<f64>) -> Result<Vec<Mode>, EigenError> {
    let n = a.nrows();
    if a.iter().any(|v| !v.is_finite()) {
        return Err(EigenError::NonFinite);
    }
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let evd = m.eigen().map_err(|_| EigenError::NoConvergence)?;
    let (s, u) = (evd.S(), evd.U());
    let names = coordinate_names(system);
    let nq = names.len().min(n);
    // lateral (y) and yaw coordinates of the wheelsets, by state index
    let wheelset_coordinates: Vec<usize> = wheelset_bodies(system)
        .into_iter()
        .flat_map(|b| [6 * b + 1, 6 * b + 5])
        .filter(|&i| i < nq)
        .collect();
    let mut out = Vec::new();
    for k in 0..n {
        let l = s.column_vector()[k];
        if !(l.re.is_finite() && l.im.is_finite()) {
            return Err(EigenError::NoConvergence);
        }
        if l.im < 0.0 {
            continue;
        }
        let mut shares: Vec<(String, f64)> = (0..nq)
            .map(|i| {
                let v = u[(i, k)];
                (names[i].clone(), v.re * v.re + v.im * v.im)
            })
            .collect();
        let total: f64 = shares.iter().map(|s| s.1).sum();
        if total > 0.0 {
            for s in &mut shares {
                s.1 /= total;
            }
        }
        let wheelset_share = wheelset_coordinates.iter().map(|&i| shares[i].1).sum();
        shares.retain(|s| s.1 >= 0.05);
        shares.sort_by(|a, b| b.1.total_cmp(&a.1));
        let dominant = shares
            .into_iter()
            .map(|(coordinate, share)| Share { coordinate, share })
            .collect();
        let mag = l.re.hypot(l.im);
        out.push(Mode {
            real: l.re,
            imag: l.im,
            frequency_hz: l.im / (2.0 * std::f64::consts::PI),
            damping_ratio: if mag > 0.0 { -l.re / mag } else { 0.0 },
            dominant,
            wheelset_share,
        });
    }
    out.sort_by(|a, b| b.real.total_cmp(&a.real));
    Ok(out)
}

/// Smallest share of the wheelsets' lateral and yaw motion in a hunting mode [-].
pub const HUNTING_SHARE: f64 = 0.2;

/// True for an oscillatory mode (Im λ > `min_imag`) in which the lateral and yaw motion of
/// the wheelsets ([`wheelset_bodies`]) carries at least [`HUNTING_SHARE`] (a hunting mode:
/// of the wheelsets alone, or of a bogie with its wheelsets).
pub fn is_hunting(mode: &Mode, min_imag: f64) -> bool {
    mode.imag > min_imag && mode.wheelset_share >= HUNTING_SHARE
}

/// The least-damped hunting mode (largest real part), if any.
pub fn least_damped_hunting(modes: &[Mode]) -> Option<&Mode> {
    modes
        .iter()
        .filter(|m| is_hunting(m, 0.1))
        .max_by(|a, b| a.real.total_cmp(&b.real))
}

/// How the friction elements enter the linearisation (the study's "Linear" column has
/// them removed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum FrictionTreatment {
    /// Linearised as they are: the regularised law at rest is a viscous damper of slope χ.
    Viscous,
    /// Removed: every friction coefficient set to zero (friction surfaces, friction
    /// springs, the Lenoir axle boxes' faces).
    Removed,
}

impl FrictionTreatment {
    /// Lower-case name (as the flag's value).
    pub fn name(self) -> &'static str {
        match self {
            FrictionTreatment::Viscous => "viscous",
            FrictionTreatment::Removed => "removed",
        }
    }
}

/// Set every friction coefficient of `system` to zero (friction surfaces and springs, the
/// Lenoir axle boxes' faces, the centre plates' faces, a coupling's buffers, heads and draw
/// gear).
pub fn remove_friction(system: &mut System) {
    use crate::elements::Element;
    for e in &mut system.elements {
        match &mut e.element {
            Element::FrictionSurface(f) => f.law.mu = 0.0,
            Element::FrictionSpring(f) => f.law.mu = 0.0,
            Element::AxleboxLenoir(a) => a.friction.mu = 0.0,
            Element::CentreBowl(b) => b.friction.mu = 0.0,
            Element::Coupling(c) => {
                c.buffer_friction = 0.0;
                c.head_friction = 0.0;
                c.draw_friction = 0.0;
            }
            _ => {}
        }
    }
}

/// Settling time of the fallback run when the steady state cannot be solved from the
/// equilibrium at rest: the run without impulse, after which the steady solve is tried
/// again [s].
pub const SETTLE_TIME: f64 = 1.0;

/// Modes of a scenario's vehicle on straight track at its speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EigenResult {
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Friction treatment.
    pub friction: FrictionTreatment,
    /// Number of states.
    pub states: usize,
    /// Modes, least damped first.
    pub modes: Vec<Mode>,
    /// The least-damped hunting mode, if one was identified.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hunting: Option<Mode>,
}

/// Eigen analysis of a scenario at its (constant) speed, linearised about the steady state:
/// the equilibrium at rest, then the steady state at speed
/// ([`crate::analysis::track_statics::steady_state_on_track`]: every body unaccelerated in
/// the track frame, each wheelset's spin perturbation balancing its creep). A snapshot of a
/// settling run is no linearisation point: with the friction removed the primary suspension
/// is undamped and its vertical modes keep ringing (80 µm of wheelset bounce after 1 s laden
/// at 45 m/s), so the wheel loads, and with them the creep coefficients, depend on the phase
/// the run ends at. When the steady solve fails from rest it is tried again after a settling
/// run of [`SETTLE_TIME`].
pub fn scenario_modes(
    s: &crate::scenario::Scenario,
    friction: FrictionTreatment,
) -> crate::Result<EigenResult> {
    let mut s = s.clone();
    s.impulse = None;
    let rs = crate::analysis::running::build(&s)?;
    let mut sys = rs.system;
    if friction == FrictionTreatment::Removed {
        remove_friction(&mut sys);
    }
    let (t, y) = steady_point(&sys, &s.ode)?;
    let a = linearise(&sys, t, &y);
    let modes = modes(&sys, &a)?;
    let hunting = least_damped_hunting(&modes).cloned();
    Ok(EigenResult {
        speed_m_s: s.initial_speed(),
        friction,
        states: a.nrows(),
        modes,
        hunting,
    })
}

/// The linearisation point of [`scenario_modes`]: time and steady state.
fn steady_point(sys: &System, ode: &crate::solver::OdeSettings) -> crate::Result<(f64, Vec<f64>)> {
    use crate::analysis::track_statics::{equilibrium_on_track, steady_state_on_track};
    let settings = crate::solver::StaticSettings::default();
    let (y0, _) = equilibrium_on_track(sys, &settings)
        .map_err(|e| crate::Error::analysis("eigen analysis: equilibrium on the track", e))?;
    if let Ok((y, _)) = steady_state_on_track(sys, &y0, 0.0, &settings) {
        return Ok((0.0, y));
    }
    let run = crate::solver::integrate(sys, &y0, 0.0, SETTLE_TIME, SETTLE_TIME, ode, &mut |_| {});
    let settled = match (&run.outcome, run.trajectory.last()) {
        (crate::solver::Outcome::Completed, Some(y)) => y.to_vec(),
        (crate::solver::Outcome::Failed { t, element, reason }, _) => {
            return Err(crate::solver::SolveError {
                t: *t,
                element: element.clone(),
                reason: format!("the settling run before the steady solve: {reason}"),
            }
            .into())
        }
        _ => {
            return Err(crate::Error::analysis(
                "eigen analysis",
                "the settling run recorded no state",
            ))
        }
    };
    let (y, _) = steady_state_on_track(sys, &settled, SETTLE_TIME, &settings)
        .map_err(|e| crate::Error::analysis("eigen analysis: the steady state at speed", e))?;
    Ok((SETTLE_TIME, y))
}

/// The linear critical speed, or why there is none in the range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Critical {
    /// Critical speed [m/s] (None: no crossing in the range).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_m_s: Option<f64>,
    /// Hunting frequency at the critical speed [Hz].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// What was found.
    pub note: String,
}

/// Real part and frequency of the least-damped hunting mode of `s` at speed `v`.
fn hunting_real(
    s: &crate::scenario::Scenario,
    friction: FrictionTreatment,
    v: f64,
) -> crate::Result<Option<(f64, f64)>> {
    let mut s = s.clone();
    s.speed = crate::track::frame::SpeedProfile::Constant { speed: v };
    let r = scenario_modes(&s, friction)
        .map_err(|e| crate::Error::analysis(format!("eigen analysis at {v} m/s"), e))?;
    Ok(r.hunting.map(|m| (m.real, m.frequency_hz)))
}

/// Linear critical speed of a scenario's vehicle in [lo, hi]: bisection to 0.1 m/s of
/// the speed where the least-damped hunting mode's real part crosses zero.
pub fn linear_critical_speed(
    s: &crate::scenario::Scenario,
    friction: FrictionTreatment,
    lo: f64,
    hi: f64,
) -> crate::Result<Critical> {
    let none = |note: String| Critical {
        speed_m_s: None,
        frequency_hz: None,
        note,
    };
    let (Some((r_lo, _)), Some((r_hi, f_hi))) = (
        hunting_real(s, friction, lo)?,
        hunting_real(s, friction, hi)?,
    ) else {
        return Ok(none(
            "no hunting mode identified at an end of the range".into(),
        ));
    };
    if r_lo >= 0.0 {
        return Ok(none(format!(
            "already unstable at {lo} m/s (Re = {r_lo:.4} 1/s)"
        )));
    }
    if r_hi < 0.0 {
        return Ok(none(format!(
            "still stable at {hi} m/s (Re = {r_hi:.4} 1/s)"
        )));
    }
    let (mut lo, mut hi) = (lo, hi);
    let mut f = f_hi;
    while hi - lo > 0.1 {
        let mid = 0.5 * (lo + hi);
        match hunting_real(s, friction, mid)? {
            Some((re, fr)) => {
                if re < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
                f = fr;
            }
            None => return Ok(none(format!("hunting mode lost at {mid:.2} m/s"))),
        }
    }
    Ok(Critical {
        speed_m_s: Some(0.5 * (lo + hi)),
        frequency_hz: Some(f),
        note: "least-damped hunting mode's real part crosses zero".into(),
    })
}

/// Modes of a vehicle standing on the level rig, friction removed: the suspension modes of
/// its car body and bogies with no speed and no creep (the wheelsets held at rail level
/// laterally and in pitch and standing on their pads, as in the twist tests), linearised at
/// the static equilibrium. The regularised friction laws would linearise to stiff viscous
/// dampers that lock the suspension; removing them gives the modes a hand estimate from the
/// springs and masses predicts (`docs/wagon.md` §1b).
pub fn rig_modes(
    model: &crate::model::Model,
    rig: &crate::track::RigSettings,
) -> Result<Vec<Mode>, String> {
    use crate::analysis::statics::{field, RigSystem};
    use crate::motion::TimeFunction;
    let rs = RigSystem::new(model, rig, &|_| TimeFunction::Constant { value: 0.0 })
        .map_err(|e| e.to_string())?;
    let (y, _, _) = rs
        .equilibrium(0.0, field(0.0), None)
        .map_err(|e| e.to_string())?;
    let mut sys = rs.system.with_gravity(field(0.0));
    remove_friction(&mut sys);
    let a = linearise(&sys, 0.0, &y);
    modes(&sys, &a).map_err(|e| e.to_string())
}
