//! Running scenarios: a vehicle on a track at a speed, with a contact level,
//! irregularities, an optional lateral impulse on one wheelset and a steady lateral field
//! acceleration. A scenario is a TOML file (every table `deny_unknown_fields`; format in
//! `docs/running.md`), or one of the embedded ones in `scenarios/`.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::elements::wheel_rail::WheelRailType;
use crate::error::{fmt_num, InputError, InputErrors};
use crate::model::{self, compose::Source, Model};
use crate::solver::OdeSettings;
use crate::track::frame::SpeedProfile;
use crate::track::geometry::TrackGeometry;
use crate::track::geometry_file;
use crate::track::irregularity::IrregularityProfile;
use crate::track::synthesis::SynthesisSpec;

/// Built-in scenarios: (name, TOML text).
pub const EMBEDDED: &[(&str, &str)] = &[
    (
        "y25_tare_straight",
        include_str!("../scenarios/y25_tare_straight.toml"),
    ),
    (
        "y25_laden_straight",
        include_str!("../scenarios/y25_laden_straight.toml"),
    ),
    (
        "y25_tare_eq15_straight",
        include_str!("../scenarios/y25_tare_eq15_straight.toml"),
    ),
    (
        "y25_laden_eq15_straight",
        include_str!("../scenarios/y25_laden_eq15_straight.toml"),
    ),
    (
        "y25_tare_twist_r150",
        include_str!("../scenarios/y25_tare_twist_r150.toml"),
    ),
    (
        "y25_tare_curve_r150",
        include_str!("../scenarios/y25_tare_curve_r150.toml"),
    ),
    (
        "y25_tare_flex_twist_r150",
        include_str!("../scenarios/y25_tare_flex_twist_r150.toml"),
    ),
    (
        "y25_tare_flex_curve_r150",
        include_str!("../scenarios/y25_tare_flex_curve_r150.toml"),
    ),
    (
        "y25_laden_twist_r150",
        include_str!("../scenarios/y25_laden_twist_r150.toml"),
    ),
    (
        "y25_laden_curve_r150",
        include_str!("../scenarios/y25_laden_curve_r150.toml"),
    ),
    (
        "y25_laden_flex_twist_r150",
        include_str!("../scenarios/y25_laden_flex_twist_r150.toml"),
    ),
    (
        "y25_laden_flex_curve_r150",
        include_str!("../scenarios/y25_laden_flex_curve_r150.toml"),
    ),
    (
        "cooperrider_transient",
        include_str!("../scenarios/cooperrider_transient.toml"),
    ),
    (
        "cooperrider_bifurcation",
        include_str!("../scenarios/cooperrider_bifurcation.toml"),
    ),
];

/// Longest run accepted [s] (the histories are kept in memory).
pub const MAX_DURATION: f64 = 3600.0;

/// Shortest run accepted [s] (two samples at the default output interval; a shorter run
/// measures nothing and the integrator cannot step over a vanishing interval).
pub const MIN_DURATION: f64 = 0.01;

/// Most history samples one run may record, duration / `output.interval` (about 2 kB per
/// sample on the Y25 wagon: at most about 1 GB of histories; 2500 s at the default 5 ms).
pub const MAX_HISTORY_SAMPLES: f64 = 5.0e5;

/// Shortest wall-time bound `[solver] max_wall_time` accepted [s].
pub const MIN_WALL_TIME: f64 = 0.1;

/// Highest speed accepted [m/s] (300 m/s = 1080 km/h, well above any vehicle's: the
/// linear critical speed of a well-damped vehicle may lie far above its service speed).
pub const MAX_SPEED: f64 = 300.0;

/// Most speeds of a stepwise programme.
pub const MAX_PROGRAMME_STEPS: usize = 500;

/// A scenario file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name of the scenario (default: the file name).
    #[serde(default)]
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Vehicle model: a file relative to the scenario, or an embedded model name.
    pub vehicle: String,
    /// Track geometry: a file relative to the scenario, or an embedded track name.
    pub track: String,
    /// Distance of the vehicle's track frame at t = 0 [m] (default 0).
    #[serde(default)]
    pub start: f64,
    /// Speed at t = 0 [m/s] (required unless `[programme]` sets the speeds).
    #[serde(default)]
    pub speed: Option<f64>,
    /// Constant acceleration along the track [m/s²] (default 0: constant speed).
    #[serde(default)]
    pub acceleration: f64,
    /// Simulated time [s] (required unless `[programme]` sets it).
    #[serde(default)]
    pub duration: Option<f64>,
    /// A stepwise speed programme instead of `speed`, `acceleration` and `duration`.
    #[serde(default)]
    pub programme: Option<ProgrammeSpec>,
    /// Initial conditions: offsets and velocities of bodies added to the equilibrium.
    #[serde(default)]
    pub initial: Vec<InitialSpec>,
    /// Wheel–rail contact parameters (the `[[wheel_rail]]` parameters).
    pub contact: WheelRailType,
    /// Track irregularities (default: perfect track).
    #[serde(default)]
    pub irregularities: Option<IrregularitiesSpec>,
    /// A lateral force pulse on one wheelset (default: none).
    #[serde(default)]
    pub impulse: Option<ImpulseSpec>,
    /// A steady field acceleration added to gravity.
    #[serde(default)]
    pub field: FieldSpec,
    /// Integrator settings.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Output sampling.
    #[serde(default)]
    pub output: OutputSpec,
    /// A train of copies of the vehicle joined by couplings (default: the vehicle alone).
    #[serde(default)]
    pub train: Option<crate::model::train::TrainSpec>,
}

/// `[programme]`: dwells at a list of speeds (`speeds`, or `start`, `end`, `step`), each
/// for `dwell` seconds, the speed changing linearly over `transition` seconds between
/// them; the limit cycle of the wheelsets (or of `wheelset`) is measured over the last
/// `measure` fraction of each dwell (`crate::analysis::programme`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgrammeSpec {
    /// The speeds in order [m/s].
    #[serde(default)]
    pub speeds: Option<Vec<f64>>,
    /// First speed [m/s] (with `end` and `step`).
    #[serde(default)]
    pub start: Option<f64>,
    /// Last speed [m/s] (reached or passed by less than a step).
    #[serde(default)]
    pub end: Option<f64>,
    /// Size of a speed step [m/s] (positive; the direction is from `start` to `end`).
    #[serde(default)]
    pub step: Option<f64>,
    /// Time at each speed [s].
    pub dwell: f64,
    /// Time of the linear change between two speeds [s] (default 1).
    #[serde(default)]
    pub transition: Option<f64>,
    /// Fraction of each dwell, at its end, over which the cycle is measured (default 0.5).
    #[serde(default)]
    pub measure: Option<f64>,
    /// Wheelset whose lateral displacement is measured (default: in each dwell the one
    /// of largest amplitude).
    #[serde(default)]
    pub wheelset: Option<u32>,
    /// Smallest amplitude of a limit cycle [m] (default 1e-3).
    #[serde(default)]
    pub amplitude: Option<f64>,
}

/// How a programme's dwells are measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ProgrammeSettings {
    /// Fraction of each dwell, at its end, over which the cycle is measured.
    pub measure: f64,
    /// Wheelset measured (None: the one of largest amplitude in each dwell).
    pub wheelset: Option<u32>,
    /// Smallest amplitude of a limit cycle [m].
    pub amplitude: f64,
}

/// `[[initial]]`: offsets (added to the static equilibrium) and velocities of one body, in
/// the track frame's axes (angular rates about the body's axes, the same for small angles).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Body name.
    pub body: String,
    /// Longitudinal offset [m].
    #[serde(default)]
    pub x: f64,
    /// Lateral offset [m].
    #[serde(default)]
    pub y: f64,
    /// Vertical offset [m].
    #[serde(default)]
    pub z: f64,
    /// Roll offset [rad].
    #[serde(default)]
    pub roll: f64,
    /// Pitch offset [rad].
    #[serde(default)]
    pub pitch: f64,
    /// Yaw offset [rad].
    #[serde(default)]
    pub yaw: f64,
    /// Longitudinal velocity [m/s].
    #[serde(default)]
    pub vx: f64,
    /// Lateral velocity [m/s].
    #[serde(default)]
    pub vy: f64,
    /// Vertical velocity [m/s].
    #[serde(default)]
    pub vz: f64,
    /// Roll rate [rad/s].
    #[serde(default)]
    pub roll_rate: f64,
    /// Pitch rate [rad/s].
    #[serde(default)]
    pub pitch_rate: f64,
    /// Yaw rate [rad/s].
    #[serde(default)]
    pub yaw_rate: f64,
    /// A wheelset on the rails stays seated: its height and roll follow its contact's rigid
    /// rise and roll at the new lateral position (default true).
    #[serde(default)]
    pub seat: Option<bool>,
}

/// An initial condition, resolved.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct InitialCondition {
    /// Body name.
    pub body: String,
    /// Offsets [x, y, z, roll, pitch, yaw] [m, rad].
    pub offset: [f64; 6],
    /// Velocities [vx, vy, vz, roll rate, pitch rate, yaw rate] [m/s, rad/s].
    pub velocity: [f64; 6],
    /// Keep a wheelset seated on the rails.
    pub seat: bool,
}

/// `[irregularities]`: a measured CSV file or a PSD synthesis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IrregularitiesSpec {
    /// Measured-geometry CSV, relative to the scenario.
    #[serde(default)]
    pub file: Option<String>,
    /// `[irregularities.synthesis]`: a PSD synthesis with a seed.
    #[serde(default)]
    pub synthesis: Option<SynthesisSpec>,
}

/// Shape of the impulse.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ImpulseShape {
    /// peak·sin(π(t − start)/duration).
    #[default]
    HalfSine,
    /// peak over the whole duration.
    Rectangle,
}

/// `[impulse]`: a lateral force pulse at the centre of one wheelset.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ImpulseSpec {
    /// Wheelset index i (default 1).
    #[serde(default = "one")]
    pub wheelset: u32,
    /// Peak force toward +y (left) [N].
    pub peak: f64,
    /// Duration [s] (default 0.05).
    #[serde(default = "default_impulse_duration")]
    pub duration: f64,
    /// Start time [s] (default 0.1).
    #[serde(default = "default_impulse_start")]
    pub start: f64,
    /// `half_sine` (default) or `rectangle`.
    #[serde(default)]
    pub shape: ImpulseShape,
}

fn one() -> u32 {
    1
}
fn default_impulse_duration() -> f64 {
    0.05
}
fn default_impulse_start() -> f64 {
    0.1
}

/// `[field]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    /// Steady lateral acceleration toward +y added to gravity [m/s²] (default 0).
    #[serde(default)]
    pub lateral_acceleration: f64,
}

/// `[solver]`: every key optional (defaults of [`OdeSettings`]).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Relative tolerance [-] (default 1e-6).
    pub rtol: Option<f64>,
    /// Absolute tolerance of positions and angles [m, rad] (default 1e-8).
    pub atol_position: Option<f64>,
    /// Absolute tolerance of velocities [m/s, rad/s] (default 1e-6).
    pub atol_velocity: Option<f64>,
    /// Wall-time bound of the run [s] (default 600).
    pub max_wall_time: Option<f64>,
    /// Integration method: `bdf` (default), `esdirk34` or `tr_bdf2`.
    pub method: Option<crate::solver::Method>,
    /// Linear solver of the Newton iteration: `blocked` (default: one wagon), `dense` or
    /// `sparse` (trains: its cost grows linearly with the wagons, `docs/train.md`).
    pub linear_solver: Option<crate::solver::ode::LinearSolver>,
}

/// `[output]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Sample interval of the histories [s] (default 0.005).
    #[serde(default = "default_interval")]
    pub interval: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            interval: default_interval(),
        }
    }
}

fn default_interval() -> f64 {
    0.005
}

/// A lateral impulse, resolved.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Impulse {
    /// Wheelset index i.
    pub wheelset: u32,
    /// Peak force toward +y [N].
    pub peak: f64,
    /// Duration [s].
    pub duration: f64,
    /// Start [s].
    pub start: f64,
    /// Shape.
    pub shape: ImpulseShape,
}

/// A scenario ready to run: the vehicle loaded, the track and irregularities built.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Where it came from (file path or `<embedded:NAME>`).
    pub source: String,
    /// Name.
    pub name: String,
    /// The vehicle.
    pub vehicle: Model,
    /// Track name as given.
    pub track_name: String,
    /// Track geometry.
    pub geometry: TrackGeometry,
    /// Irregularities (`None`: perfect track).
    pub irregularities: Option<IrregularityProfile>,
    /// s of the track frame at t = 0 [m].
    pub start: f64,
    /// Speed profile.
    pub speed: SpeedProfile,
    /// Simulated time [s].
    pub duration: f64,
    /// Contact parameters.
    pub contact: WheelRailType,
    /// Impulse.
    pub impulse: Option<Impulse>,
    /// Steady lateral field acceleration [m/s²].
    pub lateral_acceleration: f64,
    /// Integrator settings.
    pub ode: OdeSettings,
    /// Sample interval [s].
    pub sample_interval: f64,
    /// Initial conditions added to the equilibrium.
    pub initial: Vec<InitialCondition>,
    /// How the dwells of a speed programme are measured (with `speed` a programme).
    pub programme: Option<ProgrammeSettings>,
}

fn err(source: &str, field: &str, reason: impl Into<String>) -> InputErrors {
    InputErrors(vec![InputError::new(source, field, reason)])
}

/// Resolve a reference to a vehicle or a track: a file next to the scenario, or an embedded name.
fn resolve(scenario: &Source, reference: &str, embedded: &[&str]) -> Source {
    let stem = reference.strip_suffix(".toml").unwrap_or(reference);
    let is_embedded = embedded.contains(&stem);
    match scenario {
        Source::Embedded(_) => Source::Embedded(stem.to_string()),
        Source::File(p) => {
            let candidate = p.parent().unwrap_or(Path::new(".")).join(reference);
            if candidate.exists() || !is_embedded {
                Source::File(candidate)
            } else {
                Source::Embedded(stem.to_string())
            }
        }
    }
}

/// The vehicle a reference names (relative to the scenario `source`, or embedded).
pub fn load_vehicle(scenario: &Source, reference: &str, field: &str) -> Result<Model, InputErrors> {
    let names: Vec<&str> = model::EMBEDDED.iter().map(|(n, _)| *n).collect();
    let name = scenario.display();
    match resolve(scenario, reference, &names) {
        Source::Embedded(n) => {
            if !names.contains(&n.as_str()) {
                return Err(err(
                    &name,
                    field,
                    format!(
                        "no such built-in vehicle `{n}` (known: {})",
                        names.join(", ")
                    ),
                ));
            }
            model::embedded(&n)
        }
        Source::File(p) => {
            if !p.exists() {
                return Err(err(
                    &name,
                    field,
                    format!(
                        "`{}` is neither a file nor a built-in vehicle ({})",
                        p.display(),
                        names.join(", ")
                    ),
                ));
            }
            model::load(&p)
        }
    }
}

fn load_track(scenario: &Source, reference: &str) -> Result<TrackGeometry, InputErrors> {
    let names: Vec<&str> = geometry_file::EMBEDDED.iter().map(|(n, _)| *n).collect();
    let name = scenario.display();
    match resolve(scenario, reference, &names) {
        Source::Embedded(n) => {
            if !names.contains(&n.as_str()) {
                return Err(err(
                    &name,
                    "track",
                    format!("no such built-in track `{n}` (known: {})", names.join(", ")),
                ));
            }
            geometry_file::embedded(&n)
        }
        Source::File(p) => {
            if !p.exists() {
                return Err(err(
                    &name,
                    "track",
                    format!(
                        "`{}` is neither a file nor a built-in track ({})",
                        p.display(),
                        names.join(", ")
                    ),
                ));
            }
            geometry_file::load(&p)
        }
    }
}

/// Parse a scenario from TOML text read from `source`.
pub fn parse(text: &str, source: &Source) -> Result<Scenario, InputErrors> {
    let name = source.display();
    let file: ScenarioFile = crate::error::parse_toml(text, &name)?;
    resolve_file(file, source, None)
}

/// Parse a scenario from TOML text read from `source`, running `vehicle` instead of the
/// model its `vehicle` key names (a sweep point's edited vehicle).
pub fn parse_with_vehicle(
    text: &str,
    source: &Source,
    vehicle: Model,
) -> Result<Scenario, InputErrors> {
    let name = source.display();
    let file: ScenarioFile = crate::error::parse_toml(text, &name)?;
    resolve_file(file, source, Some(vehicle))
}

/// Where a scenario's `vehicle` reference points: a model file next to the scenario, or an
/// embedded model (an error names the scenario and the key when it is neither).
pub fn vehicle_source(scenario: &Source, reference: &str) -> Result<Source, InputErrors> {
    let names: Vec<&str> = model::EMBEDDED.iter().map(|(n, _)| *n).collect();
    let name = scenario.display();
    match resolve(scenario, reference, &names) {
        Source::Embedded(n) if !names.contains(&n.as_str()) => Err(err(
            &name,
            "vehicle",
            format!(
                "no such built-in vehicle `{n}` (known: {})",
                names.join(", ")
            ),
        )),
        Source::File(p) if !p.exists() => Err(err(
            &name,
            "vehicle",
            format!(
                "`{}` is neither a file nor a built-in vehicle ({})",
                p.display(),
                names.join(", ")
            ),
        )),
        s => Ok(s),
    }
}

/// Load a scenario file.
pub fn load(path: &Path) -> Result<Scenario, InputErrors> {
    let source = Source::File(path.to_path_buf());
    let text =
        crate::error::read_text_file(path, &source.display()).map_err(|e| InputErrors(vec![e]))?;
    parse(&text, &source)
}

/// A built-in scenario by name.
pub fn embedded(name: &str) -> Result<Scenario, InputErrors> {
    let (_, text) = EMBEDDED.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        err(
            &format!("<embedded:scenarios/{name}>"),
            "",
            "no such built-in scenario",
        )
    })?;
    parse(text, &Source::Embedded(name.to_string()))
}

fn resolve_file(
    f: ScenarioFile,
    source: &Source,
    vehicle: Option<Model>,
) -> Result<Scenario, InputErrors> {
    let name = source.display();
    let mut errors = Vec::new();
    let mut e = |field: &str, reason: String| errors.push(InputError::new(&name, field, reason));
    if !(f.start.is_finite() && f.start.abs() <= 1e7) {
        e(
            "start",
            format!("must be a distance within ±1e7 m, got {}", fmt_num(f.start)),
        );
    }
    if !f.acceleration.is_finite() || f.acceleration.abs() > 10.0 {
        e(
            "acceleration",
            format!("must be within ±10 m/s², got {}", fmt_num(f.acceleration)),
        );
    }
    let fa = f.field.lateral_acceleration;
    if !(fa.is_finite() && fa.abs() < 10.0) {
        e(
            "field.lateral_acceleration",
            format!(
                "must be a finite acceleration below 10 m/s², got {}",
                fmt_num(fa)
            ),
        );
    }
    let mut ode = OdeSettings::default();
    if let Some(m) = f.solver.method {
        ode.method = m;
    }
    if let Some(l) = f.solver.linear_solver {
        ode.linear_solver = l;
    }
    for (field, v, lo, hi, slot) in [
        ("solver.rtol", f.solver.rtol, 1e-12, 0.1, &mut ode.rtol),
        (
            "solver.atol_position",
            f.solver.atol_position,
            1e-15,
            1e-2,
            &mut ode.atol_position,
        ),
        (
            "solver.atol_velocity",
            f.solver.atol_velocity,
            1e-15,
            1.0,
            &mut ode.atol_velocity,
        ),
        (
            "solver.max_wall_time",
            f.solver.max_wall_time,
            MIN_WALL_TIME,
            1e6,
            &mut ode.max_wall_time,
        ),
    ] {
        if let Some(v) = v {
            if v.is_finite() && v >= lo && v <= hi {
                *slot = v;
            } else {
                e(
                    field,
                    format!("must be within [{lo:e}, {hi:e}], got {}", fmt_num(v)),
                );
            }
        }
    }
    let iv = f.output.interval;
    if !(iv.is_finite() && (1e-5..=1.0).contains(&iv)) {
        e(
            "output.interval",
            format!(
                "must be a sample interval within [1e-5, 1] s, got {}",
                fmt_num(iv)
            ),
        );
    }
    let impulse = f.impulse.as_ref().map(|i| Impulse {
        wheelset: i.wheelset,
        peak: i.peak,
        duration: i.duration,
        start: i.start,
        shape: i.shape,
    });
    if let Some(i) = &impulse {
        if !(i.peak.is_finite() && i.peak.abs() <= 1e7) {
            e(
                "impulse.peak",
                format!("must be a force within ±1e7 N, got {}", fmt_num(i.peak)),
            );
        }
        if !(i.duration.is_finite() && i.duration > 0.0 && i.duration <= 100.0) {
            e(
                "impulse.duration",
                format!("must be within (0, 100] s, got {}", fmt_num(i.duration)),
            );
        }
        if !(i.start.is_finite() && (0.0..=MAX_DURATION).contains(&i.start)) {
            e(
                "impulse.start",
                format!(
                    "must be within [0, {MAX_DURATION}] s, got {}",
                    fmt_num(i.start)
                ),
            );
        }
    }
    let vehicle = match vehicle {
        Some(v) => Ok(v),
        None => load_vehicle(source, &f.vehicle, "vehicle"),
    }
    .and_then(|v| match &f.train {
        Some(t) if t.wagons != 1 => crate::model::train::compose(&v, t, &name),
        _ => Ok(v),
    });
    let geometry = load_track(source, &f.track);
    let irregularities = match &f.irregularities {
        None => Ok(None),
        Some(spec) => match (&spec.file, &spec.synthesis) {
            (Some(file), None) => {
                let path = match source {
                    Source::File(p) => p.parent().unwrap_or(Path::new(".")).join(file),
                    Source::Embedded(_) => PathBuf::from(file),
                };
                IrregularityProfile::from_csv(&path).map(Some)
            }
            (None, Some(syn)) => syn.synthesize(&name).map(Some),
            _ => Err(err(
                &name,
                "irregularities",
                "give either `file` (a measured CSV) or `[irregularities.synthesis]`, exactly one",
            )),
        },
    };
    let mut all = errors;
    let (vehicle, geometry, irregularities) = match (vehicle, geometry, irregularities) {
        (Ok(v), Ok(g), Ok(i)) if all.is_empty() => (v, g, i),
        (v, g, i) => {
            for r in [v.err(), g.err(), i.err()].into_iter().flatten() {
                all.extend(r.0);
            }
            return Err(InputErrors(all));
        }
    };
    let (speed, duration, programme) = match speed_of(&f, &name) {
        Ok(v) => v,
        Err(e) => return Err(InputErrors(vec![e])),
    };
    let initial = initial_conditions(&f.initial, &name)?;
    let mut contact = f.contact;
    if let (Some(t), Source::File(p)) = (&contact.table, source) {
        // a table file relative to the scenario (an embedded table's name stays a name)
        let candidate = p.parent().unwrap_or(Path::new(".")).join(t);
        if let Ok(abs) = std::fs::canonicalize(&candidate) {
            contact.table = Some(abs.display().to_string());
        }
    }
    let scenario_name = f.name.clone().unwrap_or_else(|| match source {
        Source::File(p) => p
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        Source::Embedded(n) => n.clone(),
    });
    let s = Scenario {
        source: name,
        name: scenario_name,
        vehicle,
        track_name: f.track,
        geometry,
        irregularities,
        start: f.start,
        speed,
        duration,
        contact,
        impulse,
        lateral_acceleration: fa,
        ode,
        sample_interval: iv,
        initial,
        programme,
    };
    s.validate()?;
    Ok(s)
}

/// The speed profile, the duration and a programme's settings, from `speed`,
/// `acceleration` and `duration` or from `[programme]` (never both).
fn speed_of(
    f: &ScenarioFile,
    name: &str,
) -> Result<(SpeedProfile, f64, Option<ProgrammeSettings>), InputError> {
    let e = |field: &str, reason: String| InputError::new(name, field, reason);
    let Some(p) = &f.programme else {
        let speed = f
            .speed
            .ok_or_else(|| e("speed", "missing (or give a [programme])".into()))?;
        let duration = f
            .duration
            .ok_or_else(|| e("duration", "missing (or give a [programme])".into()))?;
        let profile = if f.acceleration == 0.0 {
            SpeedProfile::Constant { speed }
        } else {
            SpeedProfile::Ramp {
                speed_start: speed,
                acceleration: f.acceleration,
            }
        };
        return Ok((profile, duration, None));
    };
    for (field, given) in [
        ("speed", f.speed.is_some()),
        ("duration", f.duration.is_some()),
        ("acceleration", f.acceleration != 0.0),
    ] {
        if given {
            return Err(e(field, "set by the [programme]: leave it out".into()));
        }
    }
    let speeds = match (&p.speeds, p.start, p.end, p.step) {
        (Some(v), None, None, None) => v.clone(),
        (None, Some(a), Some(b), Some(h)) => {
            if !(h.is_finite() && h > 0.0) {
                return Err(e("programme.step", format!("must be positive, got {h}")));
            }
            if !(a.is_finite() && b.is_finite()) {
                return Err(e("programme.start", "start and end must be finite".into()));
            }
            let n = ((b - a).abs() / h + 1e-9).floor() as usize + 1;
            if n > MAX_PROGRAMME_STEPS {
                return Err(e(
                    "programme.step",
                    format!("{n} speeds, more than {MAX_PROGRAMME_STEPS}"),
                ));
            }
            let dir = if b >= a { 1.0 } else { -1.0 };
            (0..n).map(|k| a + dir * h * k as f64).collect()
        }
        _ => {
            return Err(e(
                "programme",
                "give either `speeds` or `start`, `end` and `step`".into(),
            ))
        }
    };
    if speeds.is_empty() || speeds.len() > MAX_PROGRAMME_STEPS {
        return Err(e(
            "programme.speeds",
            format!("1 … {MAX_PROGRAMME_STEPS} speeds, got {}", speeds.len()),
        ));
    }
    if let Some(v) = speeds
        .iter()
        .find(|v| !(v.is_finite() && **v > 0.0 && **v <= MAX_SPEED))
    {
        return Err(e(
            "programme.speeds",
            format!("every speed must be within (0, {MAX_SPEED}] m/s, got {v}"),
        ));
    }
    let transition = p.transition.unwrap_or(1.0);
    for (field, v, lo, hi) in [
        ("programme.dwell", p.dwell, 1e-3, 600.0),
        ("programme.transition", transition, 0.0, 60.0),
    ] {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(e(field, format!("must be within [{lo}, {hi}] s, got {v}")));
        }
    }
    let measure = p.measure.unwrap_or(0.5);
    if !(measure.is_finite() && measure > 0.0 && measure <= 1.0) {
        return Err(e(
            "programme.measure",
            format!("a fraction of the dwell in (0, 1], got {measure}"),
        ));
    }
    let amplitude = p.amplitude.unwrap_or(1e-3);
    if !(amplitude.is_finite() && amplitude > 0.0 && amplitude <= 0.05) {
        return Err(e(
            "programme.amplitude",
            format!("must be within (0, 0.05] m, got {amplitude}"),
        ));
    }
    let programme = crate::track::programme::SpeedProgramme::new(speeds, p.dwell, transition);
    let duration = programme.duration();
    Ok((
        SpeedProfile::Programme(std::sync::Arc::new(programme)),
        duration,
        Some(ProgrammeSettings {
            measure,
            wheelset: p.wheelset,
            amplitude,
        }),
    ))
}

/// The `[[initial]]` entries checked (finite, within plausible bounds).
fn initial_conditions(
    specs: &[InitialSpec],
    name: &str,
) -> Result<Vec<InitialCondition>, InputErrors> {
    let mut errors = Vec::new();
    let mut out = Vec::new();
    for (k, i) in specs.iter().enumerate() {
        let values = [
            ("x", i.x, 0.1),
            ("y", i.y, 0.1),
            ("z", i.z, 0.1),
            ("roll", i.roll, 0.1),
            ("pitch", i.pitch, 0.1),
            ("yaw", i.yaw, 0.1),
            ("vx", i.vx, 10.0),
            ("vy", i.vy, 10.0),
            ("vz", i.vz, 10.0),
            ("roll_rate", i.roll_rate, 10.0),
            ("pitch_rate", i.pitch_rate, 10.0),
            ("yaw_rate", i.yaw_rate, 10.0),
        ];
        for (field, v, bound) in values {
            if !(v.is_finite() && v.abs() <= bound) {
                errors.push(InputError::new(
                    name,
                    format!("initial[{k}].{field}"),
                    format!("must be within ±{bound} (SI units), got {v}"),
                ));
            }
        }
        let v: Vec<f64> = values.iter().map(|x| x.1).collect();
        out.push(InitialCondition {
            body: i.body.clone(),
            offset: [v[0], v[1], v[2], v[3], v[4], v[5]],
            velocity: [v[6], v[7], v[8], v[9], v[10], v[11]],
            seat: i.seat.unwrap_or(true),
        });
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(InputErrors(errors))
    }
}

impl Scenario {
    /// Check the speed, the duration and the history size (also after command-line
    /// overrides); errors name the scenario's fields. Every run is bounded: at most
    /// [`MAX_DURATION`] of simulated time at most [`MAX_SPEED`] (so at most 540 km), at
    /// most [`MAX_HISTORY_SAMPLES`] samples, at most `max_steps` integrator steps and
    /// `[solver] max_wall_time` of wall time.
    pub fn validate(&self) -> Result<(), InputErrors> {
        let d = self.duration;
        if !(d.is_finite() && (MIN_DURATION..=MAX_DURATION).contains(&d)) {
            return Err(err(
                &self.source,
                "duration",
                format!(
                    "must be within [{MIN_DURATION}, {MAX_DURATION}] s, got {}",
                    fmt_num(d)
                ),
            ));
        }
        let samples = d / self.sample_interval;
        if !(samples.is_finite() && samples <= MAX_HISTORY_SAMPLES) {
            return Err(err(
                &self.source,
                "output.interval",
                format!(
                    "{} s sampled every {} s is {} samples; at most {MAX_HISTORY_SAMPLES:e} are recorded (use a longer interval or a shorter run)",
                    fmt_num(d),
                    fmt_num(self.sample_interval),
                    fmt_num(samples.round())
                ),
            ));
        }
        self.speed
            .validate(d, &self.source, "speed")
            .map_err(|e| InputErrors(vec![e]))?;
        let (_, v0, _) = self.speed.at(0.0);
        let (_, v1, _) = self.speed.at(d);
        if v0.max(v1) > MAX_SPEED {
            return Err(err(
                &self.source,
                "speed",
                format!(
                    "must stay at most {MAX_SPEED} m/s, got {}",
                    fmt_num(v0.max(v1))
                ),
            ));
        }
        Ok(())
    }

    /// Speed at t = 0 [m/s].
    pub fn initial_speed(&self) -> f64 {
        self.speed.at(0.0).1
    }
}
