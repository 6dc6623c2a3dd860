//! A vehicle running on track: the scenario's contact composed onto the
//! vehicle (one `wheel_rail` element per `[[wheelset]]`), the impulse and the field
//! acceleration added, the system attached to the moving track frame, brought to
//! quasi-static equilibrium at t = 0, integrated under a monitor that stops at a
//! derailment; time histories and a summary (`docs/running.md`).

use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use crate::analysis::programme::{measure_programme, ProgrammeResult};
use crate::analysis::track_statics::{at_rest, equilibrium_on_track, steady_state_on_track};
use crate::bodies::BodyId;
use crate::elements::ElementId;
use crate::error::{InputError, InputErrors};
use crate::model::schema::{AppliedForceSpec, ModelFile};
use crate::model::validate;
use crate::motion::TimeFunction;
use crate::scenario::{ImpulseShape, InitialCondition, Scenario};
use crate::side::Side;
use crate::solver::{
    integrate_monitored, Outcome, SolveError, SolveInfo, StaticInfo, StaticSettings,
};
use crate::system::{System, Workspace};
use crate::track::frame::SpeedProfile;
use crate::track::run::TrackRun;

/// Name of the contact parameter set composed from the scenario's `[contact]`.
pub const CONTACT_SET: &str = "scenario_contact";

/// One wheelset of the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunWheelset {
    /// Wheelset index i.
    pub index: u32,
    /// Body name.
    pub body: String,
    /// Contact element name.
    pub contact: String,
    #[serde(skip)]
    element: ElementId,
}

/// The assembled system of a run and where to read its signals.
#[derive(Debug, Clone)]
pub struct RunningSystem {
    /// The system on track (field acceleration and track run set).
    pub system: System,
    /// Wheelsets, by increasing index.
    pub wheelsets: Vec<RunWheelset>,
    /// Friction elements (sidebearers, friction springs): name and id.
    pub friction: Vec<(String, ElementId)>,
    /// Lenoir axle boxes: name and id (their face friction is written beside the sidebearers').
    pub axleboxes: Vec<(String, ElementId)>,
    /// The car body (the heaviest body that is not a wheelset), if any.
    pub car_body: Option<(String, BodyId)>,
}

/// Longitudinal frequency of the drawbar that holds the vehicle at the frame's speed [Hz].
pub const DRAWBAR_FREQUENCY_HZ: f64 = 0.5;

/// Compose the scenario's contact, the drawbar and the impulse onto the vehicle's model data.
pub fn compose(s: &Scenario) -> Result<ModelFile, InputErrors> {
    let spec = &s.vehicle.spec;
    let src = &s.vehicle.source;
    if spec.wheelset.is_empty() {
        return Err(InputErrors(vec![InputError::new(
            src,
            "wheelset",
            "the model has no [[wheelset]] entries: nothing runs on the rails",
        )]));
    }
    let mut out = spec.clone();
    out.wheel_rail_type
        .insert(CONTACT_SET.to_string(), s.contact.clone());
    for (k, w) in spec.wheelset.iter().enumerate() {
        if spec.wheel_rail.iter().any(|e| e.i == w.body) {
            continue; // the vehicle brings its own contact on this body
        }
        let body = spec.body.iter().find(|b| b.name == w.body).ok_or_else(|| {
            InputErrors(vec![InputError::new(
                src,
                format!("wheelset[{k}].body"),
                format!("`{}` is not a body", w.body),
            )])
        })?;
        let spin = body
            .inertia
            .map(|i| i[1])
            .unwrap_or_else(|| body.inertia_tensor.map(|t| t[1][1]).unwrap_or(0.0));
        let mut t = toml::Table::new();
        t.insert("name".into(), format!("track_contact_{}", w.index).into());
        t.insert("i".into(), w.body.clone().into());
        t.insert("j".into(), "ground".into());
        t.insert(
            "point".into(),
            toml::Value::Array(body.position.iter().map(|&v| v.into()).collect()),
        );
        t.insert("type".into(), CONTACT_SET.into());
        if s.contact.rolling_radius.is_none() {
            t.insert("rolling_radius".into(), w.rolling_radius.into());
        }
        if s.contact.contact_half_spacing.is_none() {
            t.insert("contact_half_spacing".into(), w.contact_half_spacing.into());
        }
        if s.contact.spin_inertia.is_none() {
            t.insert("spin_inertia".into(), spin.into());
        }
        let e = toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| {
                InputErrors(vec![InputError::new(&s.source, "contact", e.to_string())])
            })?;
        out.wheel_rail.push(e);
    }
    if let Some(b) = spec.body.iter().max_by(|a, b| a.mass.total_cmp(&b.mass)) {
        // The train's drawbar: a soft longitudinal spring from the heaviest body to the
        // track frame (0.5 Hz, 70 % of critical damping for that body alone), so that the
        // vehicle keeps the frame's speed (docs/running.md §2).
        let m = b.mass;
        let w0 = 2.0 * std::f64::consts::PI * DRAWBAR_FREQUENCY_HZ;
        let mut t = toml::Table::new();
        t.insert("name".into(), "drawbar".into());
        t.insert("i".into(), b.name.clone().into());
        t.insert("j".into(), "ground".into());
        t.insert(
            "point".into(),
            toml::Value::Array(b.position.iter().map(|&v| v.into()).collect()),
        );
        t.insert(
            "stiffness".into(),
            toml::Value::Array(vec![(m * w0 * w0).into(), 0.0.into(), 0.0.into()]),
        );
        t.insert(
            "damping".into(),
            toml::Value::Array(vec![(2.0 * 0.7 * m * w0).into(), 0.0.into(), 0.0.into()]),
        );
        let e = toml::Value::Table(t)
            .try_into()
            .map_err(|e: toml::de::Error| {
                InputErrors(vec![InputError::new(&s.source, "drawbar", e.to_string())])
            })?;
        if !spec.bushing.iter().any(|x| x.name == "drawbar") {
            out.bushing.push(e);
        }
    }
    if let Some(i) = &s.impulse {
        let Some(w) = spec.wheelset.iter().find(|w| w.index == i.wheelset) else {
            return Err(InputErrors(vec![InputError::new(
                &s.source,
                "impulse.wheelset",
                format!(
                    "the vehicle has no wheelset {} (it has {})",
                    i.wheelset,
                    spec.wheelset
                        .iter()
                        .map(|w| w.index.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )]));
        };
        let point = spec
            .body
            .iter()
            .find(|b| b.name == w.body)
            .map(|b| b.position)
            .unwrap_or([0.0; 3]);
        let magnitude = match i.shape {
            ImpulseShape::HalfSine => TimeFunction::HalfSine {
                start: i.start,
                duration: i.duration,
                peak: i.peak,
            },
            ImpulseShape::Rectangle => TimeFunction::Pulse {
                start: i.start,
                duration: i.duration,
                value: i.peak,
            },
        };
        out.applied_force.push(AppliedForceSpec {
            name: format!("impulse_{}", i.wheelset),
            i: w.body.clone(),
            j: "ground".into(),
            point,
            point_j: None,
            axis: None,
            x_axis: None,
            type_name: None,
            role: None,
            direction: Some([0.0, 1.0, 0.0]),
            magnitude: Some(magnitude),
        });
    }
    Ok(out)
}

/// Errors of the composed contact set and elements (index `own` on: the vehicle's own
/// `wheel_rail` elements come first), moved to the scenario's `[contact]` table, once each.
fn relocate(mut errs: InputErrors, scenario: &str, own: usize) -> InputErrors {
    let prefix = format!("wheel_rail_type.{CONTACT_SET}.");
    for e in &mut errs.0 {
        let composed = e
            .field
            .strip_prefix("wheel_rail[")
            .and_then(|r| r.split_once("]."))
            .and_then(|(k, rest)| (k.parse::<usize>().ok()? >= own).then_some(rest));
        if let Some(rest) = e.field.strip_prefix(&prefix).or(composed) {
            e.field = format!("contact.{rest}");
            e.file = scenario.to_string();
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    errs.0
        .retain(|e| seen.insert((e.file.clone(), e.field.clone(), e.reason.clone())));
    errs
}

/// Assemble the scenario's system on track.
pub fn build(s: &Scenario) -> Result<RunningSystem, InputErrors> {
    let spec = compose(s)?;
    let mut system = validate::assemble(&spec, &s.vehicle.source)
        .map_err(|e| relocate(e, &s.source, s.vehicle.spec.wheel_rail.len()))?;
    system.gravity.y += s.lateral_acceleration;
    let half = spec
        .wheelset
        .first()
        .map(|w| {
            s.contact
                .contact_half_spacing
                .unwrap_or(w.contact_half_spacing)
        })
        .unwrap_or(0.75);
    system.track = Some(Arc::new(TrackRun {
        geometry: s.geometry.clone(),
        irregularities: s.irregularities.clone(),
        s0: s.start,
        speed: s.speed.clone(),
        rail_half_spacing: half,
    }));
    let mut wheelsets = Vec::new();
    for w in &spec.wheelset {
        let Some(e) = spec.wheel_rail.iter().find(|e| e.i == w.body) else {
            continue;
        };
        let element = system.element_id(&e.name).ok_or_else(|| {
            InputErrors(vec![InputError::new(
                &s.vehicle.source,
                "",
                format!("contact `{}` missing after assembly", e.name),
            )])
        })?;
        wheelsets.push(RunWheelset {
            index: w.index,
            body: w.body.clone(),
            contact: e.name.clone(),
            element,
        });
    }
    wheelsets.sort_by_key(|w| w.index);
    let friction = spec
        .friction_surface
        .iter()
        .map(|e| e.name.clone())
        .chain(spec.friction_spring.iter().map(|e| e.name.clone()))
        .filter_map(|n| system.element_id(&n).map(|id| (n, id)))
        .collect();
    let axleboxes = spec
        .axlebox_lenoir
        .iter()
        .filter_map(|e| system.element_id(&e.name).map(|id| (e.name.clone(), id)))
        .collect();
    let car_body = spec
        .car_body()
        .and_then(|b| system.body_id(&b.name).map(|id| (b.name.clone(), id)));
    Ok(RunningSystem {
        system,
        wheelsets,
        friction,
        axleboxes,
        car_body,
    })
}

/// One group of time histories (one CSV file): column headers with units, rows per sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct History {
    /// Group name (file stem).
    pub name: String,
    /// Column headers, `quantity_unit` (the first two `t_s`, `s_m`).
    pub columns: Vec<String>,
    /// One row per sample.
    pub rows: Vec<Vec<f64>>,
}

impl History {
    fn new(name: &str, columns: Vec<String>) -> Self {
        let mut c = vec!["t_s".to_string(), "s_m".to_string()];
        c.extend(columns);
        Self {
            name: name.into(),
            columns: c,
            rows: Vec::new(),
        }
    }

    /// Column `k` as a vector.
    pub fn column(&self, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[k]).collect()
    }

    /// Index of the column with this header.
    pub fn index(&self, header: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == header)
    }

    /// CSV text (`crate::csvfile`: one number format, empty where a value does not exist).
    pub fn csv(&self) -> String {
        let header: Vec<&str> = self.columns.iter().map(String::as_str).collect();
        crate::csvfile::numbers(&header, self.rows.iter().map(Vec::as_slice))
    }
}

/// Summary of one wheelset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelsetSummary {
    /// Wheelset index i.
    pub index: u32,
    /// Largest |y| relative to the track centre line [m].
    pub max_abs_y_m: f64,
    /// Largest |yaw| relative to the track [rad].
    pub max_abs_yaw_rad: f64,
    /// Largest |y| over the last 10 % of the run [m] (whether the motion decays).
    pub final_amplitude_m: f64,
    /// Largest |ΣY| (track-shifting force) [N].
    pub max_abs_sum_y_n: f64,
}

/// Summary of one wheel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelSummary {
    /// Label "ij": wheelset i, side j (1 right, 2 left).
    pub name: String,
    /// Largest wheel load Q [N].
    pub max_q_n: f64,
    /// Largest |Y| (lateral wheel force on the rail) [N].
    pub max_y_n: f64,
    /// Largest |Y|/Q over the samples with Q > 0 [-].
    pub max_y_over_q: f64,
}

/// How a run ended. Serialised as the word the command line prints: `completed`, or
/// `failed` for every early stop (the details are in [`RunResult::failure`]).
#[derive(Debug, Clone, PartialEq)]
pub enum RunOutcome {
    /// The run reached its end time.
    Completed,
    /// The integrator could not go on at `t` [s]: a step that does not converge, a
    /// non-finite load (`element` names its force element) or the wall-time bound.
    Failed {
        /// Time of the failure [s].
        t: f64,
        /// The force element that produced a non-finite load, when one did.
        element: Option<String>,
        /// What went wrong.
        reason: String,
    },
    /// The derailment monitor stopped the run at `t` [s]: a wheel climbed past its flange.
    Derailed {
        /// Time of the stop [s].
        t: f64,
        /// Index of the wheelset that derailed.
        wheelset: u32,
        /// Which wheel of it climbed.
        side: Side,
    },
    /// The run stopped at `t` [s] because a wheelset left the lateral range of the profile
    /// level's contact table (`contact.table_range`), where no contact is known.
    LeftContactTable {
        /// Time of the stop [s].
        t: f64,
        /// Index of the wheelset.
        wheelset: u32,
    },
}

impl RunOutcome {
    /// `completed` or `failed`, as in `raildyn run --json`.
    pub fn as_str(&self) -> &'static str {
        match self {
            RunOutcome::Completed => "completed",
            _ => "failed",
        }
    }

    /// Whether the run reached its end time.
    pub fn is_completed(&self) -> bool {
        matches!(self, RunOutcome::Completed)
    }

    /// Time of an early stop [s] (`None`: the run completed).
    pub fn stop_time(&self) -> Option<f64> {
        match self {
            RunOutcome::Completed => None,
            RunOutcome::Failed { t, .. }
            | RunOutcome::Derailed { t, .. }
            | RunOutcome::LeftContactTable { t, .. } => Some(*t),
        }
    }
}

impl std::fmt::Display for RunOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for RunOutcome {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

/// Where and why a run stopped early.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// Time [s].
    pub t: f64,
    /// Distance of the track frame [m].
    pub s: f64,
    /// Reason.
    pub reason: String,
}

/// The result of a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    /// Scenario name.
    pub scenario: String,
    /// Vehicle model name.
    pub vehicle: String,
    /// Track name.
    pub track: String,
    /// Contact level.
    pub contact_level: String,
    /// Speed at t = 0 [m/s].
    pub speed_m_s: f64,
    /// Simulated time reached [s].
    pub duration_s: f64,
    /// Requested simulated time [s].
    pub requested_duration_s: f64,
    /// Per wheelset.
    pub wheelsets: Vec<WheelsetSummary>,
    /// Per wheel (wheelset order, right before left).
    pub wheels: Vec<WheelSummary>,
    /// Sum of the wheel loads at the equilibrium [N].
    pub static_sum_q_n: f64,
    /// Vehicle weight (mass × vertical field acceleration) [N].
    pub weight_n: f64,
    /// Accepted integrator steps.
    pub steps: usize,
    /// Integrator counters.
    pub solver: SolveInfo,
    /// Equilibrium counters.
    pub equilibrium: StaticInfo,
    /// How the equilibrium was reached, when not in one Newton solve.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equilibrium_note: Option<String>,
    /// Wall time of the integration [s].
    pub wall_s: f64,
    /// Real-time factor: simulated time over wall time (above 1: faster than real time;
    /// the wall time taken as at least 1 µs) [-].
    pub real_time_factor: f64,
    /// How the run ended (serialised `completed` or `failed`).
    pub outcome: RunOutcome,
    /// Why the run stopped early.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<Failure>,
    /// Time histories.
    #[serde(skip)]
    pub histories: Vec<History>,
    /// State at the last sample (empty if there is none).
    #[serde(skip)]
    pub final_state: Vec<f64>,
    /// The bifurcation diagram of a stepwise speed programme (absent: no programme).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub programme: Option<ProgrammeResult>,
}

impl RunResult {
    /// Whether the run reached its end time.
    pub fn completed(&self) -> bool {
        self.outcome.is_completed()
    }

    /// A history group by name.
    pub fn history(&self, name: &str) -> Option<&History> {
        self.histories.iter().find(|h| h.name == name)
    }
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] InputErrors),
    /// No equilibrium at the start.
    #[error("no quasi-static equilibrium on the track at t = 0: {0}")]
    Equilibrium(SolveError),
}

fn wheel_signals(rs: &RunningSystem, ws: &Workspace, w: &RunWheelset) -> [f64; 13] {
    let sys = &rs.system;
    let g = |n: &str| sys.signal_by_name(ws, w.element, n).unwrap_or(f64::NAN);
    [
        g("y"),
        g("yaw"),
        g("sum_y"),
        g("q_right"),
        g("y_right"),
        g("q_left"),
        g("y_left"),
        g("derailed"),
        g("flange_right"),
        g("flange_left"),
        g("roll"),
        g("contact_y_right"),
        g("contact_y_left"),
    ]
}

/// The lateral range of a profile-level contact element's table [m] (`None`: another level).
fn profile_table_range(sys: &System, e: ElementId) -> Option<(f64, f64)> {
    use crate::elements::wheel_rail::Geometry;
    use crate::elements::Element;
    match &sys.elements.get(e.0)?.element {
        Element::WheelRail(w) => match &w.geometry {
            Geometry::Profile(t) => Some(t.0.y_range()),
            Geometry::Conical(_) => None,
        },
        _ => None,
    }
}

/// Quasi-static equilibrium at t = 0, in two steps: solved first with the track frame at
/// rest, so that no creep acts ([`crate::analysis::track_statics`]: a static solve cannot
/// adjust the spin perturbation that balances the creep forces at speed), then as the
/// steady state at the run's speed from there (each wheelset's spin perturbation an
/// unknown that balances its longitudinal creep), so that the run starts with every body
/// unaccelerated and the wheel loads summing to the weight. When the steady solve fails
/// the run starts from the state at rest (named in the note) and the wheelsets' spin
/// settles in the first milliseconds.
type Equilibrium = (Vec<f64>, StaticInfo, Option<String>, System);

fn equilibrium(sys: &System) -> Result<Equilibrium, SolveError> {
    let settings = StaticSettings::default();
    let (y, info) = equilibrium_on_track(sys, &settings)?;
    match steady_state_on_track(sys, &y, 0.0, &settings) {
        Ok((steady, more)) => {
            let info = StaticInfo {
                iterations: info.iterations + more.iterations,
                rhs_evaluations: info.rhs_evaluations + more.rhs_evaluations,
                ..more
            };
            Ok((steady, info, None, sys.clone()))
        }
        Err(e) => Ok((
            y,
            info,
            Some(format!(
                "the steady state at speed was not found ({}): the run starts from the equilibrium at rest",
                e.reason
            )),
            at_rest(sys),
        )),
    }
}

/// Run the scenario; `progress` gets the simulated time after every step.
pub fn run(s: &Scenario, progress: &mut dyn FnMut(f64)) -> Result<RunResult, RunError> {
    let rs = build(s)?;
    let sys = &rs.system;
    let (mut y0, equilibrium, equilibrium_note, solved) = match equilibrium(sys) {
        Ok(e) => e,
        Err(e) if s.lateral_acceleration != 0.0 => {
            // the steady lateral force wants steady yaw angles (lateral creep) that the
            // static iteration may not find: start from the field-free equilibrium
            let mut free = sys.clone();
            free.gravity.y -= s.lateral_acceleration;
            let (y, info, note, solved) = equilibrium(&free).map_err(RunError::Equilibrium)?;
            let note = format!(
                "no equilibrium under the lateral field ({}): started from the field-free equilibrium{}; the integration takes the field up",
                e.reason,
                note.map(|n| format!(" ({n})")).unwrap_or_default()
            );
            (y, info, Some(note), solved)
        }
        Err(e) => return Err(RunError::Equilibrium(e)),
    };
    // the wheel loads of the system whose equilibrium was solved
    let mut ws = Workspace::new(&solved);
    let mut dy = vec![0.0; sys.n_states()];
    solved.rhs_into(0.0, &y0, &mut ws, &mut dy);
    let static_sum_q_n: f64 = rs
        .wheelsets
        .iter()
        .map(|w| {
            let v = wheel_signals(&rs, &ws, w);
            v[3] + v[5]
        })
        .sum();
    let weight_n = -sys.total_mass() * sys.gravity.z;
    apply_initial(sys, &s.initial, &s.source, &mut y0)?;
    let run_track = sys.track.clone().expect("track set by build");
    let s_at = |t: f64| run_track.frame(t).s;
    let clock = Instant::now();
    let mut mws = Workspace::new(sys);
    let mut mdy = vec![0.0; sys.n_states()];
    // what the monitor stopped the run for (a solver failure leaves it empty)
    let stop: std::cell::Cell<Option<RunOutcome>> = std::cell::Cell::new(None);
    let mut monitor = |t: f64, state: Option<&[f64]>| -> Option<String> {
        let Some(y) = state else {
            progress(t);
            return None;
        };
        sys.rhs_into(t, y, &mut mws, &mut mdy);
        for w in &rs.wheelsets {
            let v = wheel_signals(&rs, &mws, w);
            if v[7] >= 0.5 {
                let side = if v[0] > 0.0 { Side::Left } else { Side::Right };
                // the profile level stops where its contact table ends, not at a flange
                if let Some((lo, hi)) = profile_table_range(sys, w.element) {
                    stop.set(Some(RunOutcome::LeftContactTable {
                        t,
                        wheelset: w.index,
                    }));
                    return Some(format!(
                        "wheelset {} left the profile contact table's range (y = {:.1} mm, the table covers {:.1} … {:.1} mm: `contact.table_range`) at t = {t:.4} s, s = {:.2} m",
                        w.index,
                        v[0] * 1e3,
                        lo * 1e3,
                        hi * 1e3,
                        s_at(t)
                    ));
                }
                stop.set(Some(RunOutcome::Derailed {
                    t,
                    wheelset: w.index,
                    side,
                }));
                let side = match side {
                    Side::Left => "left",
                    Side::Right => "right",
                };
                return Some(format!(
                    "derailment: wheelset {} {side} wheel past the flange (|y| = {:.1} mm) at t = {t:.4} s, s = {:.2} m",
                    w.index,
                    v[0].abs() * 1e3,
                    s_at(t)
                ));
            }
        }
        None
    };
    let run = integrate_segments(
        sys,
        &y0,
        &segment_times(s),
        s.sample_interval,
        &s.ode,
        &mut monitor,
    );
    let wall_s = clock.elapsed().as_secs_f64();
    let histories = histories(&rs, &run.trajectory.t, &run.trajectory.y, &s_at);
    let reached = run.trajectory.t.last().copied().unwrap_or(0.0);
    let failure = match &run.outcome {
        Outcome::Completed => None,
        Outcome::Failed { t, element, reason } => Some(Failure {
            t: *t,
            s: s_at(*t),
            reason: match element {
                Some(e) => format!("{reason} (element `{e}` produced a non-finite load)"),
                None => reason.clone(),
            },
        }),
    };
    let outcome = match &run.outcome {
        Outcome::Completed => RunOutcome::Completed,
        Outcome::Failed { t, element, reason } => stop.take().unwrap_or(RunOutcome::Failed {
            t: *t,
            element: element.clone(),
            reason: reason.clone(),
        }),
    };
    let (wheelsets, wheels) = summaries(&rs, &histories);
    let info = run.info.clone();
    let programme = match (&s.speed, &s.programme, histories.first()) {
        (SpeedProfile::Programme(p), Some(set), Some(h)) => {
            if let Some(w) = set.wheelset {
                if !rs.wheelsets.iter().any(|x| x.index == w) {
                    return Err(RunError::Input(InputErrors(vec![InputError::new(
                        &s.source,
                        "programme.wheelset",
                        format!("the vehicle has no wheelset {w}"),
                    )])));
                }
            }
            let ys: Vec<(u32, Vec<f64>)> = rs
                .wheelsets
                .iter()
                .filter_map(|w| Some((w.index, h.column(h.index(&format!("y{}_m", w.index))?))))
                .collect();
            Some(measure_programme(p, set, &h.column(0), &ys))
        }
        _ => None,
    };
    Ok(RunResult {
        scenario: s.name.clone(),
        vehicle: s.vehicle.spec.model.name.clone(),
        track: s.track_name.clone(),
        contact_level: s.contact.level.clone().unwrap_or_default(),
        speed_m_s: s.initial_speed(),
        duration_s: reached,
        requested_duration_s: s.duration,
        wheelsets,
        wheels,
        static_sum_q_n,
        weight_n,
        steps: run.info.steps,
        solver: info,
        equilibrium,
        equilibrium_note,
        wall_s,
        real_time_factor: reached / wall_s.max(1e-6),
        outcome,
        failure,
        histories,
        final_state: run.trajectory.y.last().cloned().unwrap_or_default(),
        programme,
    })
}

/// Add the scenario's initial conditions to the equilibrium state `y`: offsets to the
/// coordinates, velocities to the velocities (angular rates about the body axes); a
/// wheelset carrying a wheel–rail contact that is to stay seated also moves up and rolls by
/// the change of its contact's rigid rise and roll between its equilibrium lateral position
/// and the new one, so that it starts on the rails, not in them.
fn apply_initial(
    sys: &System,
    initial: &[InitialCondition],
    source: &str,
    y: &mut [f64],
) -> Result<(), InputErrors> {
    for (k, c) in initial.iter().enumerate() {
        let Some(b) = sys.body_id(&c.body) else {
            return Err(InputErrors(vec![InputError::new(
                source,
                format!("initial[{k}].body"),
                format!(
                    "`{}` is not a body of the vehicle ({})",
                    c.body,
                    sys.bodies
                        .iter()
                        .map(|b| b.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )]));
        };
        let (qi, ui) = (sys.q_index(b), sys.u_index(b));
        let y_before = y[qi + 1];
        for j in 0..6 {
            y[qi + j] += c.offset[j];
            y[ui + j] += c.velocity[j];
        }
        if !c.seat {
            continue;
        }
        let contact = sys.elements.iter().find_map(|e| match &e.element {
            crate::elements::Element::WheelRail(w) if sys.markers[e.i.0].body == Some(b) => Some(w),
            _ => None,
        });
        if let Some(w) = contact {
            let (Some(p0), Some(p1)) = (w.rigid_pose(y_before), w.rigid_pose(y[qi + 1])) else {
                return Err(InputErrors(vec![InputError::new(
                    source,
                    format!("initial[{k}].y"),
                    format!(
                        "{} m puts the wheelset outside its contact table",
                        y[qi + 1]
                    ),
                )]));
            };
            y[qi + 2] += p1.0 - p0.0;
            y[qi + 3] += p1.1 - p0.1;
        }
    }
    Ok(())
}

/// Segment boundaries of the integration: 0, the impulse's start and end inside the run,
/// the duration. A step-size controller at rest (an exact equilibrium gives a zero error
/// estimate) would otherwise step over a short pulse; the solver restarts at each (and
/// lands inside the pulse on the system's input stops, [`System::input_stops`]).
fn segment_times(s: &Scenario) -> Vec<f64> {
    let mut t = vec![0.0];
    if let Some(i) = &s.impulse {
        for b in [i.start, i.start + i.duration] {
            if b > *t.last().unwrap_or(&0.0) && b < s.duration {
                t.push(b);
            }
        }
    }
    t.push(s.duration);
    t
}

/// Integrate over consecutive segments (the solver restarted at each boundary, and landing
/// on the system's input stops inside each), samples concatenated (each boundary once),
/// counters summed, the wall-time bound shared.
fn integrate_segments(
    sys: &System,
    y0: &[f64],
    bounds: &[f64],
    dt_out: f64,
    settings: &crate::solver::OdeSettings,
    monitor: &mut crate::solver::Monitor<'_>,
) -> crate::solver::Run {
    let clock = Instant::now();
    let mut total: Option<crate::solver::Run> = None;
    let mut y = y0.to_vec();
    for w in bounds.windows(2) {
        let mut st = settings.clone();
        st.max_wall_time = (settings.max_wall_time - clock.elapsed().as_secs_f64()).max(0.0);
        let mut seg = integrate_monitored(sys, &y, w[0], w[1], dt_out, &st, monitor);
        if let Outcome::Failed { reason, .. } = &mut seg.outcome {
            if reason.starts_with("wall-time bound hit") {
                *reason = format!(
                    "wall-time bound hit: {} s without reaching the end time",
                    settings.max_wall_time
                );
            }
        }
        let failed = !matches!(seg.outcome, Outcome::Completed);
        if let Some(last) = seg.trajectory.y.last() {
            y = last.clone();
        }
        total = Some(match total {
            None => seg,
            Some(mut acc) => {
                // the segment's first sample is the previous segment's last
                acc.trajectory
                    .t
                    .extend(seg.trajectory.t.iter().skip(1).copied());
                acc.trajectory
                    .y
                    .extend(seg.trajectory.y.into_iter().skip(1));
                let (a, b) = (&mut acc.info, &seg.info);
                a.steps += b.steps;
                a.error_test_failures += b.error_test_failures;
                a.newton_iterations += b.newton_iterations;
                a.jacobian_setups += b.jacobian_setups;
                a.jacobian_evaluations += b.jacobian_evaluations;
                a.rhs_evaluations += b.rhs_evaluations;
                acc.outcome = seg.outcome;
                acc
            }
        });
        if failed {
            break;
        }
    }
    total.expect("at least one segment")
}

/// Signals of a Lenoir axle box written per sample, with their column suffixes: the face
/// friction (lateral, vertical) and the total normal load on the faces.
const AXLEBOX_SIGNALS: [(&str, &str); 3] = [
    ("friction_y", "friction_y_n"),
    ("friction_z", "friction_z_n"),
    ("normal_load", "normal_load_n"),
];

/// Histories at every sample: wheelsets, wheels, friction elements, axle boxes, car body.
fn histories(
    rs: &RunningSystem,
    t: &[f64],
    y: &[Vec<f64>],
    s_at: &dyn Fn(f64) -> f64,
) -> Vec<History> {
    let sys = &rs.system;
    let mut cols_ws = Vec::new();
    let mut cols_w = Vec::new();
    for w in &rs.wheelsets {
        let i = w.index;
        cols_ws.extend([
            format!("y{i}_m"),
            format!("yaw{i}_rad"),
            format!("roll{i}_rad"),
            format!("sum_y{i}_n"),
        ]);
        for j in [1, 2] {
            cols_w.extend([
                format!("q{i}{j}_n"),
                format!("y{i}{j}_n"),
                format!("y_over_q{i}{j}"),
                format!("flange{i}{j}_n"),
                format!("contact_y{i}{j}_m"),
            ]);
        }
    }
    let mut h_ws = History::new("wheelsets", cols_ws);
    let mut h_w = History::new("wheels", cols_w);
    let mut h_f = History::new(
        "friction",
        rs.friction
            .iter()
            .flat_map(|(n, _)| [format!("{n}_force_n"), format!("{n}_normal_load_n")])
            .collect(),
    );
    let mut h_a = History::new(
        "axleboxes",
        rs.axleboxes
            .iter()
            .flat_map(|(n, _)| AXLEBOX_SIGNALS.iter().map(move |(_, c)| format!("{n}_{c}")))
            .collect(),
    );
    let mut h_b = History::new(
        "car_body",
        [
            "ax_m_s2", "ay_m_s2", "az_m_s2", "roll_rad", "yaw_rad", "y_m",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
    );
    let mut ws = Workspace::new(sys);
    let mut dy = vec![0.0; sys.n_states()];
    for (&tk, yk) in t.iter().zip(y) {
        sys.rhs_into(tk, yk, &mut ws, &mut dy);
        let sk = s_at(tk);
        let mut r_ws = vec![tk, sk];
        let mut r_w = vec![tk, sk];
        for w in &rs.wheelsets {
            let v = wheel_signals(rs, &ws, w);
            r_ws.extend([v[0], v[1], v[10], v[2]]);
            let ratio = |y: f64, q: f64| if q > 0.0 { y / q } else { 0.0 };
            r_w.extend([v[3], v[4], ratio(v[4], v[3]), v[8], v[11]]);
            r_w.extend([v[5], v[6], ratio(v[6], v[5]), v[9], v[12]]);
        }
        h_ws.rows.push(r_ws);
        h_w.rows.push(r_w);
        let mut r_f = vec![tk, sk];
        for (_, id) in &rs.friction {
            r_f.push(sys.signal_by_name(&ws, *id, "force").unwrap_or(f64::NAN));
            r_f.push(
                sys.signal_by_name(&ws, *id, "normal_load")
                    .unwrap_or(f64::NAN),
            );
        }
        h_f.rows.push(r_f);
        let mut r_a = vec![tk, sk];
        for (_, id) in &rs.axleboxes {
            for (signal, _) in AXLEBOX_SIGNALS {
                r_a.push(sys.signal_by_name(&ws, *id, signal).unwrap_or(f64::NAN));
            }
        }
        h_a.rows.push(r_a);
        if let Some((_, b)) = &rs.car_body {
            let ui = sys.u_index(*b);
            let qi = sys.q_index(*b);
            h_b.rows.push(vec![
                tk,
                sk,
                dy[ui],
                dy[ui + 1],
                dy[ui + 2],
                yk[qi + 3],
                yk[qi + 5],
                yk[qi + 1],
            ]);
        }
    }
    let mut out = vec![h_ws, h_w];
    if !rs.friction.is_empty() {
        out.push(h_f);
    }
    if !rs.axleboxes.is_empty() {
        out.push(h_a);
    }
    if rs.car_body.is_some() {
        out.push(h_b);
    }
    out
}

fn summaries(rs: &RunningSystem, h: &[History]) -> (Vec<WheelsetSummary>, Vec<WheelSummary>) {
    let (hw, hq) = (&h[0], &h[1]);
    let n = hw.rows.len();
    let tail = n - (n / 10).max(1).min(n);
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let mut wheelsets = Vec::new();
    let mut wheels = Vec::new();
    for w in &rs.wheelsets {
        let i = w.index;
        let col = |hist: &History, name: &str| hist.index(name).map(|k| hist.column(k));
        let y = col(hw, &format!("y{i}_m")).unwrap_or_default();
        let yaw = col(hw, &format!("yaw{i}_rad")).unwrap_or_default();
        let sy = col(hw, &format!("sum_y{i}_n")).unwrap_or_default();
        wheelsets.push(WheelsetSummary {
            index: i,
            max_abs_y_m: max_abs(&y),
            max_abs_yaw_rad: max_abs(&yaw),
            final_amplitude_m: if y.is_empty() {
                0.0
            } else {
                max_abs(&y[tail..])
            },
            max_abs_sum_y_n: max_abs(&sy),
        });
        for j in [1, 2] {
            let q = col(hq, &format!("q{i}{j}_n")).unwrap_or_default();
            let yy = col(hq, &format!("y{i}{j}_n")).unwrap_or_default();
            let r = col(hq, &format!("y_over_q{i}{j}")).unwrap_or_default();
            wheels.push(WheelSummary {
                name: format!("{i}{j}"),
                max_q_n: q.iter().cloned().fold(0.0, f64::max),
                max_y_n: max_abs(&yy),
                max_y_over_q: max_abs(&r),
            });
        }
    }
    (wheelsets, wheels)
}
