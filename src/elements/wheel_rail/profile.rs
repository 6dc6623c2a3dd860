//! The profile level's geometry: a wheel and rail profile pair on a track set-up,
//! tabulated once per distinct pair ([`ProfileContactTable`]) and shared by every
//! wheelset using it (a process-wide cache, so a wagon's four wheelsets build one table).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::cache::{disk, SharedCache};
use crate::contact::geometry::{GeometryOptions, WheelRailPair};
use crate::contact::patch_table::ProfileContactTable;
use crate::contact::profile::{Profile, ProfileKind, Smoothing};
use crate::contact::profile_io::load_profile;
use crate::contact::rail_60e1::rail_60e1;
use crate::contact::s1002::s1002;
use crate::contact::table_file;
use crate::contact::track_setup::{RailInclination, TrackSetup};
use crate::error::InputError;

/// What identifies a profile table (the cache key).
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileSpec {
    /// Wheel profile: `S1002` (built-in) or a file.
    pub wheel: String,
    /// Rail profile: `UIC60` / `60E1` (built-in) or a file.
    pub rail: String,
    /// Rail inclination as written (`1:40`, `none`, …).
    pub inclination: String,
    /// Gauge [m].
    pub gauge: f64,
    /// Flange-back distance [m].
    pub flange_back: f64,
    /// Nominal rolling radius [m].
    pub radius: f64,
    /// Table half range [m].
    pub y_max: f64,
    /// Table step [m].
    pub step: f64,
    /// Table half range in yaw [rad] (0: 1-D).
    pub yaw_max: f64,
    /// Table yaw step [rad].
    pub yaw_step: f64,
}

/// Resolve a profile file named in `file` relative to that file's directory.
pub fn resolve(file: &str, name: &str) -> PathBuf {
    let p = Path::new(name);
    if p.is_absolute() {
        return p.to_path_buf();
    }
    match Path::new(file).parent() {
        Some(dir) if !file.starts_with('<') => dir.join(p),
        _ => p.to_path_buf(),
    }
}

/// The profile named `name` (built-in `S1002`, `UIC60`/`60E1`, or a file relative to
/// `file`'s directory); the error says why it could not be read and names the file by
/// its path.
pub fn profile(file: &str, name: &str, kind: ProfileKind) -> Result<Profile, InputError> {
    let builtin = match kind {
        ProfileKind::Wheel => name.eq_ignore_ascii_case("s1002").then(s1002),
        ProfileKind::Rail => (name.eq_ignore_ascii_case("uic60")
            || name.eq_ignore_ascii_case("60e1"))
        .then(rail_60e1),
    };
    match builtin {
        Some(p) => Ok(p),
        None => load_profile(&resolve(file, name), kind, Smoothing::default()),
    }
}

/// Why a profile table could not be built: the `[contact]` key at fault (`wheel_profile`,
/// `rail_profile`, `rail_inclination`, `gauge`) and the reason, naming profile files by
/// their path and quantities in words.
#[derive(Debug, Clone, PartialEq)]
pub struct TableError {
    /// The key at fault.
    pub field: &'static str,
    /// What is wrong.
    pub reason: String,
}

/// The table for `spec` (built on first use, then shared).
pub fn table(file: &str, spec: &ProfileSpec) -> Result<Arc<ProfileContactTable>, TableError> {
    // keyed by the directory the profile paths are relative to, and the spec
    static CACHE: SharedCache<(String, ProfileSpec), ProfileContactTable> = SharedCache::new();
    let dir = Path::new(file)
        .parent()
        .map(|d| d.display().to_string())
        .unwrap_or_default();
    CACHE.get_or_try_build((dir, spec.clone()), || build_table(file, spec))
}

/// Where a profile came from, for messages: the path it resolves to, or `built-in NAME`.
fn origin(file: &str, name: &str, p: &Profile) -> String {
    let path = resolve(file, name);
    if path.exists() {
        path.display().to_string()
    } else {
        format!("built-in {}", p.name())
    }
}

/// Build the table for `spec` (profiles relative to `file`).
fn build_table(file: &str, spec: &ProfileSpec) -> Result<ProfileContactTable, TableError> {
    let fail = |field: &'static str| move |reason: String| TableError { field, reason };
    let read =
        |name: &str, kind, field| profile(file, name, kind).map_err(|e| fail(field)(e.to_string()));
    let wheel = read(&spec.wheel, ProfileKind::Wheel, "wheel_profile")?;
    let rail = read(&spec.rail, ProfileKind::Rail, "rail_profile")?;
    let inclination =
        RailInclination::parse(&spec.inclination).map_err(fail("rail_inclination"))?;
    let setup = TrackSetup {
        gauge: spec.gauge,
        inclination,
        flange_back_distance: spec.flange_back,
        wheel_radius_left: spec.radius,
        wheel_radius_right: spec.radius,
        ..TrackSetup::default()
    };
    let pair = WheelRailPair::symmetric(&wheel, &rail, setup).map_err(|e| {
        // the set-up's internal keys in words (`gauge_depth`: where the gauge is measured)
        let what = match e.field.as_str() {
            "gauge_depth" => "gauge point".to_string(),
            "" => String::new(),
            f => format!("{} ", f.replace('_', " ")),
        };
        let reason = if what.is_empty() {
            e.reason.clone()
        } else {
            format!("{what}: {}", e.reason)
        };
        if e.file == rail.name() {
            TableError {
                field: "rail_profile",
                reason: format!("rail profile {}: {reason}", origin(file, &spec.rail, &rail)),
            }
        } else if e.file == wheel.name() {
            TableError {
                field: "wheel_profile",
                reason: format!(
                    "wheel profile {}: {reason}",
                    origin(file, &spec.wheel, &wheel)
                ),
            }
        } else {
            TableError {
                field: "gauge",
                reason: format!(
                    "wheel {} on rail {}, gauge {} m, flange-back distance {} m: {reason}",
                    origin(file, &spec.wheel, &wheel),
                    origin(file, &spec.rail, &rail),
                    spec.gauge,
                    spec.flange_back
                ),
            }
        }
    })?;
    // the disk cache's key: the spec and both profiles' samples (their Debug text is every
    // sample in the shortest form that reads back to the same bits)
    let key = format!(
        "{spec:?}\nwheel {:016x}\nrail {:016x}",
        disk::fnv1a(format!("{wheel:?}").as_bytes()),
        disk::fnv1a(format!("{rail:?}").as_bytes())
    );
    disk::get_or_build(
        "profile-table",
        &key,
        |payload| {
            let text = std::str::from_utf8(payload).ok()?;
            table_file::read(text, "<disk cache>").ok()
        },
        // a table in yaw has no file form: built in every process
        |t| table_file::write(t, &key).ok().map(String::into_bytes),
        || {
            ProfileContactTable::build_yawed(
                &pair,
                GeometryOptions::default(),
                spec.y_max,
                spec.step,
                spec.yaw_max,
                spec.yaw_step,
            )
            .map_err(|e| TableError {
                field: "wheel_profile",
                reason: format!(
                    "wheel {} on rail {}: the contact cannot be tabulated: {e}",
                    origin(file, &spec.wheel, &wheel),
                    origin(file, &spec.rail, &rail)
                ),
            })
        },
    )
}
