//! Curving runs: the vehicle through a curve (with or without cant, with the
//! base scenario's irregularities if it has any) at the speed of a given uncompensated
//! lateral acceleration, with the EN 14363 quantities evaluated from the run's histories
//! (`docs/curving.md`).

use serde::Serialize;

pub use super::post::sliding_mean_max;
use super::running::{run, RunResult};
use super::stability::prudhomme_limit;
use crate::scenario::Scenario;
use crate::track::frame::SpeedProfile;
use crate::track::geometry::TrackGeometry;

/// The circular part of a track: (start, end) of the longest constant-curvature section
/// with non-zero curvature, and its curvature.
pub fn circular_part(g: &TrackGeometry) -> Option<(f64, f64, f64)> {
    g.sections()
        .iter()
        .filter(|s| s.curvature_start != 0.0 && s.curvature_start == s.curvature_end)
        .max_by(|a, b| a.length.total_cmp(&b.length))
        .map(|s| (s.s_start, s.s_start + s.length, s.curvature_start))
}

/// Curving figures of one wheel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelCurving {
    /// Label "ij" (wheelset i, side 1 right / 2 left).
    pub name: String,
    /// Largest Y/Q with Y toward the wheel's field side (the flange-climbing direction).
    pub max_y_over_q: f64,
    /// Largest 2 m sliding mean of that Y/Q.
    pub max_y_over_q_2m: f64,
    /// Largest Q [N].
    pub max_q_n: f64,
    /// Largest outward Y [N].
    pub max_y_n: f64,
    /// Largest flange force [N] (conicity level: the flange stop; profile level: the normal
    /// load of the patches steeper than 30°).
    pub max_flange_n: f64,
    /// Distance s where flange contact first occurs [m] (`None`: no flange contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flange_contact_s_m: Option<f64>,
    /// Lateral position of the wheel's contact (load-weighted over its patches, relative
    /// to the track centre line, +y left) at the largest flange force [m] (`None`: no
    /// flange contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flange_contact_y_m: Option<f64>,
    /// Y at the middle of the circular part (20 m mean), positive toward the track's
    /// left (+y) [N].
    pub y_mid_n: f64,
    /// Q at the middle of the circular part (20 m mean) [N].
    pub q_mid_n: f64,
}

/// A value per wheel of a wheelset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LeftRight {
    /// Left wheel (+y side; wheel "i2").
    pub left: f64,
    /// Right wheel (wheel "i1").
    pub right: f64,
}

/// Curving figures of one wheelset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelsetCurving {
    /// Wheelset number.
    pub index: u32,
    /// Static axle load P [N].
    pub axle_load_n: f64,
    /// Largest Y/Q of each wheel (Y toward its field side, [`WheelCurving::max_y_over_q`]).
    pub y_over_q_max: LeftRight,
    /// Largest |ΣY| [N].
    #[serde(rename = "sum_y_max_n")]
    pub max_sum_y_n: f64,
    /// Largest 2 m sliding mean of |ΣY| [N].
    pub max_sum_y_2m_n: f64,
    /// Prud'homme limit 0.85·(10 kN + P/3) [N].
    pub prudhomme_n: f64,
    /// Yaw relative to the track in the middle of the circular part (20 m mean) [rad].
    #[serde(rename = "yaw_steady_rad")]
    pub yaw_mid_rad: f64,
    /// Largest |yaw| over the run [rad].
    pub yaw_peak_rad: f64,
    /// Ψ0 = a/R, the yaw of a wheelset held rigidly in its bogie [rad].
    pub psi0_rad: f64,
    /// Y of the left wheel at mid-arc (20 m mean, +y) [N].
    pub y_left_n: f64,
    /// Y of the right wheel at mid-arc (20 m mean, +y) [N].
    pub y_right_n: f64,
    /// Lateral displacement relative to the track in the middle of the circle [m].
    pub y_mid_m: f64,
    /// ΣY at the middle of the circular part (20 m mean), positive toward +y [N].
    pub sum_y_mid_n: f64,
    /// Quasi-static (frictionless steady) state at the end of the run
    /// ([`crate::analysis::track_statics::steady_state_on_track`]), if it was found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quasi_static: Option<QuasiStatic>,
}

/// A wheelset in the quasi-static steady state of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QuasiStatic {
    /// Lateral displacement relative to the track [m].
    pub y_m: f64,
    /// Yaw relative to the track [rad].
    pub yaw_rad: f64,
    /// ΣY, positive toward +y [N].
    pub sum_y_n: f64,
}

/// One curving run.
#[derive(Debug, Clone, Serialize)]
pub struct CurvingResult {
    /// Radius [m] (positive; the direction is the track's).
    pub radius_m: f64,
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Uncompensated lateral acceleration in the track plane, V²cos φ/R − g sin φ [m/s²].
    pub anc_m_s2: f64,
    /// Cant of the circular part (height of the outer rail over the cant base) [m].
    pub cant_m: f64,
    /// Cant deficiency: the extra cant that would balance `anc_m_s2`, anc·b/g [m].
    pub cant_deficiency_m: f64,
    /// Ψ0 = a/R, a the half wheelbase: the yaw of a wheelset held rigidly in its bogie [rad].
    pub psi0_rad: f64,
    /// Wheels.
    pub wheels: Vec<WheelCurving>,
    /// Wheelsets.
    pub wheelsets: Vec<WheelsetCurving>,
    /// Why the quasi-static state is missing, when it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quasi_static_note: Option<String>,
    /// Contact level of the run (`linear`, `conicity`, `profile`; empty: the vehicle's own).
    pub contact: String,
    /// Flange angle: the largest contact angle of the contact's wheel on its rail
    /// ([`flange_angle`]) [rad].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flange_angle_rad: Option<f64>,
    /// Wheel–rail friction coefficient of the run's contact [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Nadal's limit of Y/Q at that flange angle and friction ([`nadal_limit`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nadal_limit: Option<f64>,
    /// The smallest Prud'homme limit of the wheelsets (the binding one) [N].
    pub prudhomme_limit_n: f64,
    /// Yaw half range of the profile contact table [rad]: 0 for a table in y only (or
    /// another contact level); see [`yawed_table_range`].
    pub contact_table_yaw_range: f64,
    /// The run itself (histories, solver counters).
    #[serde(skip)]
    pub run: RunResult,
}

/// Nadal's limit of Y/Q against flange climbing, (tan γ − μ)/(1 + μ·tan γ), for flange
/// angle γ [rad] and friction μ (Nadal 1896; EN 14363 takes its 2 m mean Y/Q limit 0.8
/// from it with γ = 70° and a safety margin).
pub fn nadal_limit(flange_angle: f64, mu: f64) -> f64 {
    let t = flange_angle.tan();
    (t - mu) / (1.0 + mu * t)
}

/// Flange angle of the contact's wheel on its rail: the largest contact angle of the rigid
/// contact over y = 0…15 mm toward one flange (0.25 mm steps, refined to 0.01 mm) [rad] (the wheel and rail
/// profiles, rail inclination and gauge of `c`, S1002 on UIC60 1:40 and 1435 mm by default;
/// 70° for S1002, the straight flank). `None` when the pair cannot be built.
pub fn flange_angle(c: &crate::elements::wheel_rail::WheelRailType, file: &str) -> Option<f64> {
    use crate::contact::geometry::WheelRailPair;
    use crate::contact::profile::ProfileKind;
    use crate::contact::track_setup::{RailInclination, TrackSetup};
    use crate::elements::wheel_rail::profile::profile;
    let wheel = profile(
        file,
        c.wheel_profile.as_deref().unwrap_or("S1002"),
        ProfileKind::Wheel,
    )
    .ok()?;
    let rail = profile(
        file,
        c.rail_profile.as_deref().unwrap_or("UIC60"),
        ProfileKind::Rail,
    )
    .ok()?;
    let setup = TrackSetup {
        gauge: c.gauge.unwrap_or(1.435),
        inclination: RailInclination::parse(c.rail_inclination.as_deref().unwrap_or("1:40"))
            .ok()?,
        flange_back_distance: c.flange_back_distance.unwrap_or(1.360),
        ..TrackSetup::default()
    };
    let pair = WheelRailPair::symmetric(&wheel, &rail, setup).ok()?;
    let angle = |y: f64| {
        pair.solve(y, 0.0)
            .ok()
            .map(|w| w.left.primary.contact_angle.abs())
    };
    // coarse, then 0.01 mm about the steepest node: the straight flank is touched over a
    // few tenths of a millimetre only (S1002/UIC60: 6.27…6.39 mm)
    let (y_best, _) = (0..=60)
        .map(|k| k as f64 * 0.25e-3)
        .map_while(|y| angle(y).map(|a| (y, a)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    (-50..=50)
        .filter_map(|k| angle(y_best + k as f64 * 0.01e-3))
        .reduce(f64::max)
}

/// Radius up to which a curving run on profile contact tabulates the contact geometry in
/// wheelset yaw as well as in y [m] (the yaw's contact-point lead matters in
/// tight curves; above it the 1-D table is kept).
pub const YAWED_TABLE_RADIUS: f64 = 200.0;

/// Yaw half range of the profile table for a curve of `radius` [m] with bogie half
/// wheelbase `half_wheelbase` [m]: twice Ψ0 = a/R rounded up to whole mrad, at least 10
/// and at most 30 mrad, for R ≤ [`YAWED_TABLE_RADIUS`]; 0 (table in y only) above it.
pub fn yawed_table_range(radius: f64, half_wheelbase: f64) -> f64 {
    if !(radius > 0.0 && radius <= YAWED_TABLE_RADIUS) {
        return 0.0;
    }
    let mrad = (2e3 * half_wheelbase.abs() / radius)
        .ceil()
        .clamp(10.0, 30.0);
    mrad * 1e-3
}

/// A curving run set up: the scenario to run and what its evaluation needs.
#[derive(Debug, Clone)]
pub struct CurvingSetup {
    /// The scenario: the base's vehicle, contact and irregularities on the curve, at the
    /// speed of the uncompensated lateral acceleration, until mid-curve.
    pub scenario: Scenario,
    /// Radius [m].
    pub radius: f64,
    /// Cant angle toward the curve's centre [rad].
    pub cant_angle: f64,
    /// Cant base of the track [m].
    pub cant_base: f64,
    /// Field acceleration [m/s²].
    pub gravity: f64,
    /// The uncompensated lateral acceleration asked for [m/s²].
    pub anc: f64,
    /// Half wheelbase a for Ψ0 = a/R [m].
    pub half_wheelbase: f64,
}

/// Set up a curving run of `base` (vehicle, contact, irregularities; its track and speed
/// replaced) through `track` at the speed V whose uncompensated lateral acceleration in the
/// middle of the circular part is `anc` (V = √(anc·R) without cant; with cant angle φ,
/// V²cos φ/R − g sin φ = anc), from s = 0 until the vehicle's reference point is in the
/// middle of the circular part. The scenario is checked ([`Scenario::validate`]: the
/// duration, the history size), so that no run is started that cannot end.
pub fn curving_setup(
    base: &Scenario,
    track: TrackGeometry,
    track_name: &str,
    anc: f64,
    half_wheelbase: f64,
) -> Result<CurvingSetup, crate::error::InputErrors> {
    use crate::error::{fmt_num, InputError, InputErrors};
    let bad = |field: &str, reason: String| {
        InputErrors(vec![InputError::new(
            format!("curving run on {track_name}"),
            field,
            reason,
        )])
    };
    let (c0, c1, kappa) = circular_part(&track)
        .ok_or_else(|| bad("track", "the track has no circular part".into()))?;
    let radius = 1.0 / kappa.abs();
    let s_mid = 0.5 * (c0 + c1);
    // cant angle toward the curve's centre: positive when the outer rail is higher (the
    // track's cant angle is positive with the left rail higher; a left curve has κ > 0)
    let phi = -track.cant_angle(s_mid) * kappa.signum();
    let g = base.vehicle.system.gravity.norm();
    let speed = (radius * (anc + g * phi.sin()) / phi.cos()).sqrt();
    if !(speed.is_finite() && speed > 0.0) {
        return Err(bad(
            "anc",
            format!(
                "no speed gives anc = {} m/s² with {:.1} mm of cant on R = {radius} m",
                fmt_num(anc),
                phi.sin() * track.cant_base * 1e3
            ),
        ));
    }
    let cant_base = track.cant_base;
    let mut s = base.clone();
    if s.contact.level.as_deref() == Some("profile") && s.contact.table_yaw_range.is_none() {
        let range = yawed_table_range(radius, half_wheelbase);
        if range > 0.0 {
            s.contact.table_yaw_range = Some(range);
        }
    }
    s.geometry = track;
    s.track_name = track_name.to_string();
    s.impulse = None;
    s.start = 0.0;
    s.speed = SpeedProfile::Constant { speed };
    s.duration = s_mid / speed;
    s.validate().map_err(|e| {
        InputErrors(
            e.0.into_iter()
                .map(|e| {
                    InputError::new(
                        e.file,
                        e.field,
                        format!(
                            "{} (the run at {:.3} m/s from the start of {track_name} to mid-curve, s = {s_mid:.0} m)",
                            e.reason, speed
                        ),
                    )
                })
                .collect(),
        )
    })?;
    Ok(CurvingSetup {
        scenario: s,
        radius,
        cant_angle: phi,
        cant_base,
        gravity: g,
        anc,
        half_wheelbase,
    })
}

/// Set up ([`curving_setup`]) and run a curving run; `half_wheelbase` gives Ψ0 = a/R.
pub fn curving_run(
    base: &Scenario,
    track: TrackGeometry,
    track_name: &str,
    anc: f64,
    half_wheelbase: f64,
) -> crate::Result<CurvingResult> {
    let setup = curving_setup(base, track, track_name, anc, half_wheelbase)?;
    run_setup(&setup, &mut |_| {})
}

/// Run a curving run that was set up; `progress` gets the simulated time. A failed run is
/// an error with the time, place and reason.
pub fn run_setup(
    setup: &CurvingSetup,
    progress: &mut dyn FnMut(f64),
) -> crate::Result<CurvingResult> {
    let s = &setup.scenario;
    let (radius, phi, g, cant_base, anc, half_wheelbase) = (
        setup.radius,
        setup.cant_angle,
        setup.gravity,
        setup.cant_base,
        setup.anc,
        setup.half_wheelbase,
    );
    let speed = s.initial_speed();
    let contact_table_yaw_range = s.contact.table_yaw_range.unwrap_or(0.0);
    let r = run(s, progress)?;
    if let Some(f) = &r.failure {
        return Err(crate::Error::analysis(
            format!("curving run {}", s.name),
            format!(
                "the run failed at t = {:.3} s, s = {:.1} m: {}",
                f.t, f.s, f.reason
            ),
        ));
    }
    let (quasi, quasi_static_note) = match quasi_static(s, &r) {
        Ok(q) => (q, None),
        Err(e) => (Vec::new(), Some(e)),
    };
    let missing = |h: &str| crate::Error::analysis("curving run", format!("no {h} history"));
    let hw = r.history("wheels").ok_or_else(|| missing("wheel"))?;
    let hs = r.history("wheelsets").ok_or_else(|| missing("wheelset"))?;
    let s_col = hw.column(1);
    let col = |h: &super::running::History, name: &str| h.index(name).map(|k| h.column(k));
    // static axle loads: the t = 0 wheel loads scaled to the static sum
    let mut p0 = Vec::new();
    for w in &r.wheelsets {
        let q = |j: u32| {
            col(hw, &format!("q{}{j}_n", w.index))
                .and_then(|c| c.first().copied())
                .unwrap_or(0.0)
        };
        p0.push(q(1) + q(2));
    }
    let total: f64 = p0.iter().sum();
    let scale = if total > 0.0 {
        r.static_sum_q_n / total
    } else {
        1.0
    };
    let mut wheels = Vec::new();
    let mut wheelsets = Vec::new();
    for (k, w) in r.wheelsets.iter().enumerate() {
        let i = w.index;
        for (j, sign) in [(1u32, -1.0), (2u32, 1.0)] {
            let q = col(hw, &format!("q{i}{j}_n")).unwrap_or_default();
            let y = col(hw, &format!("y{i}{j}_n")).unwrap_or_default();
            let fl = col(hw, &format!("flange{i}{j}_n")).unwrap_or_default();
            let cy = col(hw, &format!("contact_y{i}{j}_m")).unwrap_or_default();
            let first = fl.iter().position(|f| *f > 0.0);
            let peak = fl
                .iter()
                .enumerate()
                .filter(|(_, f)| **f > 0.0)
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(k, _)| k);
            let y_out: Vec<f64> = y.iter().map(|v| sign * v).collect();
            let ratio: Vec<f64> = y_out
                .iter()
                .zip(&q)
                .map(|(y, q)| if *q > 0.0 { y / q } else { 0.0 })
                .collect();
            wheels.push(WheelCurving {
                name: format!("{i}{j}"),
                max_y_over_q: ratio.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                max_y_over_q_2m: sliding_mean_max(&s_col, &ratio, 2.0),
                max_q_n: q.iter().copied().fold(0.0, f64::max),
                max_y_n: y_out.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                max_flange_n: fl.iter().copied().fold(0.0, f64::max),
                flange_contact_s_m: first.and_then(|k| s_col.get(k).copied()),
                flange_contact_y_m: peak.and_then(|k| cy.get(k).copied()),
                y_mid_n: tail_mean(&s_col, &y, STEADY_WINDOW),
                q_mid_n: tail_mean(&s_col, &q, STEADY_WINDOW),
            });
        }
        let sum_y_signed = col(hs, &format!("sum_y{i}_n")).unwrap_or_default();
        let sum_y: Vec<f64> = sum_y_signed.iter().map(|v| v.abs()).collect();
        let yaw = col(hs, &format!("yaw{i}_rad")).unwrap_or_default();
        let yl = col(hs, &format!("y{i}_m")).unwrap_or_default();
        let p = p0[k] * scale;
        // this wheelset's two wheels, pushed just above: right ("i1"), then left ("i2")
        let (right, left) = (&wheels[wheels.len() - 2], &wheels[wheels.len() - 1]);
        wheelsets.push(WheelsetCurving {
            index: i,
            axle_load_n: p,
            y_over_q_max: LeftRight {
                left: left.max_y_over_q,
                right: right.max_y_over_q,
            },
            psi0_rad: half_wheelbase / radius,
            y_left_n: left.y_mid_n,
            y_right_n: right.y_mid_n,
            max_sum_y_n: sum_y.iter().copied().fold(0.0, f64::max),
            max_sum_y_2m_n: sliding_mean_max(&s_col, &sum_y, 2.0),
            prudhomme_n: prudhomme_limit(p, 0.85),
            yaw_mid_rad: tail_mean(&s_col, &yaw, STEADY_WINDOW),
            yaw_peak_rad: yaw.iter().fold(0.0f64, |a, v| a.max(v.abs())),
            y_mid_m: tail_mean(&s_col, &yl, STEADY_WINDOW),
            sum_y_mid_n: tail_mean(&s_col, &sum_y_signed, STEADY_WINDOW),
            quasi_static: quasi.iter().find(|(j, _)| *j == i).map(|(_, q)| *q),
        });
    }
    let flange_angle_rad = flange_angle(&s.contact, &s.source);
    let friction = s.contact.friction;
    Ok(CurvingResult {
        contact: s.contact.level.clone().unwrap_or_default(),
        flange_angle_rad,
        friction,
        nadal_limit: flange_angle_rad
            .zip(friction)
            .map(|(g, mu)| nadal_limit(g, mu)),
        prudhomme_limit_n: wheelsets
            .iter()
            .map(|w| w.prudhomme_n)
            .fold(f64::INFINITY, f64::min),
        contact_table_yaw_range,
        radius_m: radius,
        speed_m_s: speed,
        anc_m_s2: speed * speed * phi.cos() / radius - g * phi.sin(),
        cant_m: phi.sin() * cant_base,
        cant_deficiency_m: anc * cant_base / g,
        psi0_rad: half_wheelbase / radius,
        wheels,
        wheelsets,
        quasi_static_note,
        run: r,
    })
}

/// The quasi-static state of scenario `s`'s system at the end of run `r`, per wheelset
/// (index, state) read from its track contact element (`track_contact_<index>`).
fn quasi_static(s: &Scenario, r: &RunResult) -> Result<Vec<(u32, QuasiStatic)>, String> {
    use crate::analysis::track_statics::steady_state_on_track;
    if r.final_state.is_empty() {
        return Err("the run has no final state".into());
    }
    let rs = super::running::build(s).map_err(|e| e.to_string())?;
    let sys = &rs.system;
    let (y, _) = steady_state_on_track(sys, &r.final_state, r.duration_s, &Default::default())
        .map_err(|e| e.to_string())?;
    let mut ws = crate::system::Workspace::new(sys);
    let mut dy = vec![0.0; sys.n_states()];
    sys.rhs_into(r.duration_s, &y, &mut ws, &mut dy);
    Ok(r.wheelsets
        .iter()
        .filter_map(|w| {
            let e = sys.element_id(&format!("track_contact_{}", w.index))?;
            let sig = |n: &str| sys.signal_by_name(&ws, e, n);
            Some((
                w.index,
                QuasiStatic {
                    y_m: sig("y")?,
                    yaw_rad: sig("yaw")?,
                    sum_y_n: sig("sum_y")?,
                },
            ))
        })
        .collect())
}

/// Distance over which the steady values at the middle of the circular part are averaged
/// (the end of the run): a residual oscillation of the wheelsets is averaged out [m].
pub const STEADY_WINDOW: f64 = 20.0;

/// Mean of `v` over the last `window` metres of `s` (NaN: no samples).
fn tail_mean(s: &[f64], v: &[f64], window: f64) -> f64 {
    let n = s.len().min(v.len());
    if n == 0 {
        return f64::NAN;
    }
    let k0 = s[..n].partition_point(|x| *x < s[n - 1] - window);
    let seg = &v[k0..n];
    seg.iter().sum::<f64>() / seg.len() as f64
}
