//! Track files (TOML): schema, validation into a [`TrackGeometry`], and the embedded tracks.
//!
//! ```toml
//! name = "curve_r200"
//! gauge_mm = 1435.0            # nominal gauge (default 1435)
//! rail_inclination = 0.025     # tan of the rail inclination (1:40, default)
//! cant_base_mm = 1500.0        # rail-head centre distance for cant angles (default 1500)
//!
//! [[section]]
//! kind = "straight"            # straight | curve | transition
//! length = 50.0                # m
//!
//! [[section]]
//! kind = "transition"          # curvature and cant linear between the neighbours
//! length = 30.0
//!
//! [[section]]
//! kind = "curve"
//! length = 150.0
//! radius = 200.0               # m, > 0
//! direction = "left"           # left | right
//! cant_mm = 0.0                # superelevation of the outer rail (default 0)
//! ```
//!
//! Rules (each broken rule is an [`InputError`] naming the file, `section[i].field` and
//! the reason; every problem is collected before failing): lengths finite and > 0 (a
//! transition of zero length between different curvatures is named as such); a curve has a
//! finite radius > 0 and a direction; a straight or a transition takes no radius, direction
//! or cant; 0 ≤ cant < cant base; no two transitions in a row; at most 1000 km in all; the
//! cant may change only through a transition. A transition at either end of the track runs
//! from or to a straight without cant.

use std::path::Path;

use serde::Deserialize;

use super::geometry::{Section, SectionKind, TrackGeometry};
use crate::error::{InputError, InputErrors};

/// Default gauge [mm].
pub const DEFAULT_GAUGE_MM: f64 = 1435.0;
/// Default rail inclination 1:40.
pub const DEFAULT_RAIL_INCLINATION: f64 = 0.025;
/// Default distance of the rail-head centres for standard gauge [mm].
pub const DEFAULT_CANT_BASE_MM: f64 = 1500.0;

/// Longest track accepted [m] (the centre-line knots take 40 bytes per 5 m).
pub const MAX_TRACK_LENGTH: f64 = 1.0e6;

/// Built-in track files: (name, TOML text). The study's curves (seed §4.3) are left curves;
/// [`TrackGeometry::mirrored`] gives the right-hand ones.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("straight", include_str!("../../tracks/straight.toml")),
    ("curve_r60", include_str!("../../tracks/curve_r60.toml")),
    ("curve_r100", include_str!("../../tracks/curve_r100.toml")),
    ("curve_r200", include_str!("../../tracks/curve_r200.toml")),
    ("curve_r400", include_str!("../../tracks/curve_r400.toml")),
    ("curve_r1000", include_str!("../../tracks/curve_r1000.toml")),
    ("curve_r150", include_str!("../../tracks/curve_r150.toml")),
    ("twist_r150", include_str!("../../tracks/twist_r150.toml")),
];

fn default_gauge() -> f64 {
    DEFAULT_GAUGE_MM
}
fn default_inclination() -> f64 {
    DEFAULT_RAIL_INCLINATION
}
fn default_cant_base() -> f64 {
    DEFAULT_CANT_BASE_MM
}

/// A track file as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackFile {
    /// Optional name.
    pub name: Option<String>,
    /// Optional free text.
    pub description: Option<String>,
    /// Nominal gauge [mm].
    #[serde(default = "default_gauge")]
    pub gauge_mm: f64,
    /// Rail inclination, tan of the angle (1:40 = 0.025).
    #[serde(default = "default_inclination")]
    pub rail_inclination: f64,
    /// Rail-head centre distance used to turn cant heights into angles [mm].
    #[serde(default = "default_cant_base")]
    pub cant_base_mm: f64,
    /// Distance at the start of the first section [m].
    #[serde(default)]
    pub s_start: f64,
    /// The sections in running order.
    pub section: Vec<SectionSpec>,
}

/// Section kind as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SectionKindSpec {
    /// Straight track.
    Straight,
    /// Circular curve.
    Curve,
    /// Clothoid transition.
    Transition,
}

/// Curve direction as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Centre of curvature at +y.
    Left,
    /// Centre of curvature at −y.
    Right,
}

/// One section as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// straight | curve | transition.
    pub kind: SectionKindSpec,
    /// Length along s [m].
    pub length: f64,
    /// Radius of a curve [m].
    pub radius: Option<f64>,
    /// Direction of a curve.
    pub direction: Option<Direction>,
    /// Superelevation of a curve's outer rail [mm].
    pub cant_mm: Option<f64>,
}

/// Parse and validate a track from TOML text; `source` names it in errors.
pub fn parse(text: &str, source: &str) -> Result<TrackGeometry, InputErrors> {
    let spec: TrackFile = crate::error::parse_toml(text, source)?;
    build(&spec, source)
}

/// Load a track file.
pub fn load(path: &Path) -> Result<TrackGeometry, InputErrors> {
    let source = path.display().to_string();
    let text = crate::error::read_text_file(path, &source).map_err(|e| InputErrors(vec![e]))?;
    parse(&text, &source)
}

/// Load a built-in track by name (see [`EMBEDDED`]).
pub fn embedded(name: &str) -> Result<TrackGeometry, InputErrors> {
    let source = format!("<embedded:{name}>");
    let (_, text) = EMBEDDED.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
        InputErrors(vec![InputError::new(
            &source,
            "",
            format!("no such built-in track (known: {})", names.join(", ")),
        )])
    })?;
    parse(text, &source)
}

/// A built-in track with `cant_mm` of cant on every circular section (the transitions then
/// ramp it linearly from and to the straights), e.g. a study curve with a cant deficiency.
pub fn embedded_with_cant(name: &str, cant_mm: f64) -> Result<TrackGeometry, InputErrors> {
    let source = format!("<embedded:{name}, cant {cant_mm} mm>");
    let (_, text) = EMBEDDED
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| InputErrors(vec![InputError::new(&source, "", "no such built-in track")]))?;
    let mut doc: toml::Table = toml::from_str(text)
        .map_err(|e| InputErrors(vec![InputError::new(&source, "", e.to_string())]))?;
    if let Some(toml::Value::Array(sections)) = doc.get_mut("section") {
        for sec in sections.iter_mut().filter_map(|v| v.as_table_mut()) {
            if sec.get("kind").and_then(|k| k.as_str()) == Some("curve") {
                sec.insert("cant_mm".into(), cant_mm.into());
            }
        }
    }
    let text = toml::to_string(&doc)
        .map_err(|e| InputErrors(vec![InputError::new(&source, "", e.to_string())]))?;
    parse(&text, &source)
}

/// Signed curvature and cant height of a non-transition section (None for a transition).
fn end_values(spec: &SectionSpec) -> Option<(f64, f64)> {
    match spec.kind {
        SectionKindSpec::Straight => Some((0.0, 0.0)),
        SectionKindSpec::Transition => None,
        SectionKindSpec::Curve => {
            let r = spec.radius.unwrap_or(f64::INFINITY);
            let h = spec.cant_mm.unwrap_or(0.0) * 1e-3;
            Some(match spec.direction.unwrap_or(Direction::Left) {
                // Left curve: outer rail is the right one, h = z_left − z_right < 0.
                Direction::Left => (1.0 / r, -h),
                Direction::Right => (-1.0 / r, h),
            })
        }
    }
}

fn check_positive(errs: &mut Vec<InputError>, source: &str, field: &str, v: f64, what: &str) {
    if !v.is_finite() || v <= 0.0 {
        errs.push(InputError::new(
            source,
            field,
            format!("{what} must be finite and > 0, got {v}"),
        ));
    }
}

/// Validate a parsed track file and build the geometry (collects every problem).
pub fn build(spec: &TrackFile, source: &str) -> Result<TrackGeometry, InputErrors> {
    let mut errs = Vec::new();
    check_positive(&mut errs, source, "gauge_mm", spec.gauge_mm, "the gauge");
    check_positive(
        &mut errs,
        source,
        "cant_base_mm",
        spec.cant_base_mm,
        "the cant base",
    );
    if !spec.rail_inclination.is_finite() || spec.rail_inclination < 0.0 {
        errs.push(InputError::new(
            source,
            "rail_inclination",
            format!(
                "must be finite and >= 0 (tan of the angle, 1:40 = 0.025), got {}",
                spec.rail_inclination
            ),
        ));
    }
    if !spec.s_start.is_finite() {
        errs.push(InputError::new(source, "s_start", "must be finite"));
    }
    if spec.section.is_empty() {
        errs.push(InputError::new(
            source,
            "section",
            "a track needs at least one [[section]]",
        ));
    }
    let cant_base = spec.cant_base_mm * 1e-3;
    for (i, sec) in spec.section.iter().enumerate() {
        let f = |name: &str| format!("section[{i}].{name}");
        let is_transition = sec.kind == SectionKindSpec::Transition;
        if !sec.length.is_finite() || sec.length <= 0.0 {
            let reason = if is_transition && sec.length == 0.0 {
                let prev = i.checked_sub(1).and_then(|j| spec.section.get(j));
                let next = spec.section.get(i + 1);
                let k0 = prev.and_then(end_values).unwrap_or((0.0, 0.0));
                let k1 = next.and_then(end_values).unwrap_or((0.0, 0.0));
                if k0 != k1 {
                    format!(
                        "a transition of zero length between curvatures {:.6} and {:.6} 1/m (cant {:.1} and {:.1} mm): the curvature would jump; give it a length > 0",
                        k0.0,
                        k1.0,
                        k0.1 * 1e3,
                        k1.1 * 1e3
                    )
                } else {
                    "must be > 0 (a zero-length transition joins nothing: remove it)".to_string()
                }
            } else {
                format!("must be finite and > 0, got {}", sec.length)
            };
            errs.push(InputError::new(source, f("length"), reason));
        }
        match sec.kind {
            SectionKindSpec::Curve => {
                match sec.radius {
                    None => errs.push(InputError::new(
                        source,
                        f("radius"),
                        "a curve needs a radius",
                    )),
                    Some(r) => check_positive(&mut errs, source, &f("radius"), r, "the radius"),
                }
                if sec.direction.is_none() {
                    errs.push(InputError::new(
                        source,
                        f("direction"),
                        "a curve needs a direction: \"left\" or \"right\"",
                    ));
                }
                if let Some(c) = sec.cant_mm {
                    if !c.is_finite() || c < 0.0 || c * 1e-3 >= cant_base {
                        errs.push(InputError::new(
                            source,
                            f("cant_mm"),
                            format!(
                                "must be finite, >= 0 and below the cant base {} mm, got {c}",
                                spec.cant_base_mm
                            ),
                        ));
                    }
                }
            }
            SectionKindSpec::Straight | SectionKindSpec::Transition => {
                let what = if is_transition {
                    "a transition takes its curvature and cant from its neighbours"
                } else {
                    "a straight has no radius, direction or cant"
                };
                for (name, given) in [
                    ("radius", sec.radius.is_some()),
                    ("direction", sec.direction.is_some()),
                    ("cant_mm", sec.cant_mm.is_some()),
                ] {
                    if given {
                        errs.push(InputError::new(
                            source,
                            f(name),
                            format!("not allowed here: {what}"),
                        ));
                    }
                }
            }
        }
        if is_transition && i > 0 {
            if let Some(prev) = spec.section.get(i - 1) {
                if prev.kind == SectionKindSpec::Transition {
                    errs.push(InputError::new(
                        source,
                        f("kind"),
                        "two transitions in a row: the curvature between them is undefined",
                    ));
                }
            }
        }
        // Cant may only change through a transition.
        if !is_transition && i > 0 {
            if let (Some(prev), Some((_, h1))) = (spec.section.get(i - 1), end_values(sec)) {
                if let Some((_, h0)) = end_values(prev) {
                    if (h1 - h0).abs() > 1e-12 {
                        errs.push(InputError::new(
                            source,
                            f("cant_mm"),
                            format!(
                                "the cant jumps from {:.1} mm to {:.1} mm at the start of this section: join them with a transition",
                                h0.abs() * 1e3,
                                h1.abs() * 1e3
                            ),
                        ));
                    }
                }
            }
        }
    }
    let total: f64 = spec.section.iter().map(|s| s.length).sum();
    if total.is_finite() && total > MAX_TRACK_LENGTH {
        errs.push(InputError::new(
            source,
            "section",
            format!(
                "the track is {} m long; at most {MAX_TRACK_LENGTH} m are accepted (memory bound)",
                crate::error::fmt_num(total)
            ),
        ));
    }
    if !errs.is_empty() {
        return Err(InputErrors(errs));
    }

    let mut sections = Vec::with_capacity(spec.section.len());
    let mut s = spec.s_start;
    for (i, sec) in spec.section.iter().enumerate() {
        let (k0, h0, k1, h1) = match end_values(sec) {
            Some((k, h)) => (k, h, k, h),
            None => {
                let prev = i.checked_sub(1).and_then(|j| spec.section.get(j));
                let next = spec.section.get(i + 1);
                let (k0, h0) = prev.and_then(end_values).unwrap_or((0.0, 0.0));
                let (k1, h1) = next.and_then(end_values).unwrap_or((0.0, 0.0));
                (k0, h0, k1, h1)
            }
        };
        let kind = match sec.kind {
            SectionKindSpec::Straight => SectionKind::Straight,
            SectionKindSpec::Curve => SectionKind::Curve,
            SectionKindSpec::Transition => SectionKind::Transition,
        };
        sections.push(Section {
            kind,
            s_start: s,
            length: sec.length,
            curvature_start: k0,
            curvature_end: k1,
            cant_start: h0,
            cant_end: h1,
            heading_start: 0.0,
        });
        s += sec.length;
    }
    let name = spec.name.clone().unwrap_or_else(|| source.to_string());
    Ok(TrackGeometry::from_sections(
        name,
        sections,
        spec.gauge_mm * 1e-3,
        spec.rail_inclination,
        cant_base,
    ))
}
