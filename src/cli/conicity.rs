//! `raildyn conicity`: equivalent conicity (EN 15302) of a wheel/rail profile pair, with
//! Δr(y), contact-angle and rolling-radius tables (CSV) and plots (SVG).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;

use crate::contact::conicity::{conicity_study, ConicityStudy, DeltaR};
use crate::contact::geometry::{GeometryOptions, Side, WheelRailPair};
use crate::contact::geometry_table::ContactGeometryTable;
use crate::contact::profile::{Profile, ProfileKind, Smoothing};
use crate::contact::profile_io::load_profile;
use crate::contact::rail_60e1::rail_60e1;
use crate::contact::s1002::s1002;
use crate::contact::track_setup::{RailInclination, TrackSetup};
use crate::error::InputError;

const CMD: &str = "<command line>";

/// Flags of `raildyn conicity`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Wheel profile: `S1002` (built-in) or a file (`.prw` SIMPACK, else two columns y z in mm).
    #[arg(long, default_value = "S1002")]
    pub wheel: String,
    /// Right wheel profile when it differs from the left one.
    #[arg(long)]
    pub wheel_right: Option<String>,
    /// Rail profile: `UIC60` / `60E1` (built-in) or a file (`.prr` SIMPACK, else two columns).
    #[arg(long, default_value = "UIC60")]
    pub rail: String,
    /// Rail inclination toward the track centre applied to the rail profile: 1:40, 1:20, 1:N
    /// or none (use none for files already given in the track frame).
    #[arg(long, default_value = "1:40")]
    pub inclination: String,
    /// Track gauge [mm], measured 14 mm below the top of rail.
    #[arg(long, default_value_t = 1435.0)]
    pub gauge: f64,
    /// Distance between the flange backs [mm].
    #[arg(long = "flange-back", default_value_t = 1360.0)]
    pub flange_back: f64,
    /// Nominal (tape-circle) rolling radius of the left wheel [mm].
    #[arg(long, default_value_t = 460.0)]
    pub radius: f64,
    /// Nominal rolling radius of the right wheel [mm] (default: same as --radius).
    #[arg(long)]
    pub radius_right: Option<f64>,
    /// Half-width of the smoothing window for profile files [mm].
    #[arg(long, default_value_t = 1.0)]
    pub smoothing: f64,
    /// Keep the wheelset level (no roll), each wheel lowered onto its rail: the convention
    /// of the EN 15302:2008 Annex E reference Δr functions (default: rigid wheelset with roll).
    #[arg(long)]
    pub no_roll: bool,
    /// Largest lateral displacement tabulated [mm].
    #[arg(long, default_value_t = 12.5)]
    pub y_max: f64,
    /// Print the result as JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also write the CSV tables and SVG plots into this directory (nothing is written
    /// without it).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

fn positive_mm(field: &str, v: f64, lo: f64, hi: f64) -> Result<f64, InputError> {
    if v.is_finite() && v > lo && v < hi {
        Ok(v * 1e-3)
    } else {
        Err(InputError::new(
            CMD,
            field,
            format!("{} mm is outside {lo}…{hi} mm", super::fmt_num(v)),
        ))
    }
}

/// The profile named by a `--wheel`/`--rail` value: a built-in name or a file.
fn profile_spec<'a>(flag: &str, spec: &'a str) -> Result<&'a str, InputError> {
    let t = spec.trim();
    if t.is_empty() {
        return Err(InputError::new(
            CMD,
            flag,
            "empty value: give a built-in profile (S1002 for wheels, UIC60/60E1 for rails) or a profile file",
        ));
    }
    Ok(spec)
}

fn wheel_profile(flag: &str, spec: &str, smoothing: Smoothing) -> Result<Profile, InputError> {
    let spec = profile_spec(flag, spec)?;
    if spec.eq_ignore_ascii_case("s1002") {
        Ok(s1002())
    } else {
        load_profile(Path::new(spec), ProfileKind::Wheel, smoothing).map_err(|e| flagged(e, flag))
    }
}

fn rail_profile(spec: &str, smoothing: Smoothing) -> Result<Profile, InputError> {
    let spec = profile_spec("--rail", spec)?;
    if spec.eq_ignore_ascii_case("uic60") || spec.eq_ignore_ascii_case("60e1") {
        Ok(rail_60e1())
    } else {
        load_profile(Path::new(spec), ProfileKind::Rail, smoothing)
            .map_err(|e| flagged(e, "--rail"))
    }
}

/// Prefix the reason of a profile error with the flag that named the file.
fn flagged(mut e: InputError, flag: &str) -> InputError {
    e.reason = format!("{} (profile given by {flag})", e.reason);
    e
}

/// Where a profile came from, for messages: the file path as given or `built-in NAME`.
fn origin(spec: &str, p: &Profile) -> String {
    if Path::new(spec).exists() {
        spec.to_owned()
    } else {
        format!("built-in {}", p.name())
    }
}

/// Rewrite an error of the profile-pair set-up so that it names the profile file (full
/// path, the flag that gave it) and says what was measured, not an internal field name.
fn explain_pair_error(
    e: InputError,
    a: &Args,
    wheels: &[Profile; 2],
    rail: &Profile,
) -> InputError {
    let right_spec = a.wheel_right.as_deref().unwrap_or(&a.wheel);
    if e.file == rail.name() {
        let field = match e.field.as_str() {
            "gauge_depth" => "gauge point".to_owned(),
            f => f.to_owned(),
        };
        return InputError::new(
            origin(&a.rail, rail),
            field,
            format!("rail profile (--rail): {}", e.reason),
        );
    }
    for (w, spec, flag) in [
        (&wheels[0], a.wheel.as_str(), "--wheel"),
        (&wheels[1], right_spec, "--wheel-right"),
    ] {
        if e.file == w.name() {
            return InputError::new(origin(spec, w), e.field, format!("{flag}: {}", e.reason));
        }
    }
    if e.reason.contains("no contact") {
        return InputError::new(
            CMD,
            "--wheel/--rail",
            format!(
                "wheels {} (left) / {} (right) on rail {}, gauge {} mm, flange-back {} mm, inclination {}: {}",
                origin(&a.wheel, &wheels[0]),
                origin(right_spec, &wheels[1]),
                origin(&a.rail, rail),
                a.gauge,
                a.flange_back,
                a.inclination,
                e.reason
            ),
        );
    }
    e
}

/// Build the profile pair and track set-up from the flags.
pub fn pair_from_args(a: &Args) -> Result<WheelRailPair, InputError> {
    let smoothing = Smoothing {
        half_width: positive_mm("--smoothing", a.smoothing, -1e-9, 20.0)?,
    };
    let inclination = RailInclination::parse(&a.inclination)
        .map_err(|r| InputError::new(CMD, "--inclination", r))?;
    let setup = TrackSetup {
        gauge: positive_mm("--gauge", a.gauge, 500.0, 2500.0)?,
        gauge_depth: 0.014,
        inclination,
        flange_back_distance: positive_mm("--flange-back", a.flange_back, 400.0, 2400.0)?,
        wheel_radius_left: positive_mm("--radius", a.radius, 100.0, 1000.0)?,
        wheel_radius_right: positive_mm(
            "--radius-right",
            a.radius_right.unwrap_or(a.radius),
            100.0,
            1000.0,
        )?,
    };
    setup.validate(CMD)?;
    let left = wheel_profile("--wheel", &a.wheel, smoothing)?;
    let right = match &a.wheel_right {
        Some(w) => wheel_profile("--wheel-right", w, smoothing)?,
        None => left.clone(),
    };
    let rail = rail_profile(&a.rail, smoothing)?;
    let wheels = [left, right];
    let pair = WheelRailPair::new(wheels.clone(), [&rail, &rail], setup)
        .map_err(|e| explain_pair_error(e, a, &wheels, &rail))?;
    if a.no_roll {
        let options = GeometryOptions {
            neglect_roll: true,
            ..GeometryOptions::default()
        };
        return pair.with_options(options).map_err(|e| {
            explain_pair_error(
                InputError::new(
                    CMD,
                    "--no-roll",
                    format!("centred wheelset has no contact: {e}"),
                ),
                a,
                &wheels,
                &rail,
            )
        });
    }
    Ok(pair)
}

/// The methods of the three conicity columns, as named in JSON and text.
const METHODS: [(&str, &str); 3] = [
    (
        "conicity",
        "EN 15302 Annex B: wavelength of the non-linear kinematic oscillation (Klingel)",
    ),
    (
        "conicity_harmonic",
        "harmonic linearisation (describing function) of Δr",
    ),
    (
        "conicity_regression",
        "EN 15302 Annex C: linear regression of Δr over ±ŷ",
    ),
];

/// Largest |Δr| [m] below which a tread counts as cylindrical (no conicity).
const FLAT_DELTA_R: f64 = 1e-6;

/// Why no tan γe was found at amplitude `amp_mm` (the value is `None`).
fn missing_reason(dr: &DeltaR, amp_mm: f64, y_max_mm: f64) -> String {
    let peak = dr.values().iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if peak < FLAT_DELTA_R {
        format!(
            "Δr(y) stays below {:.0} µm over |y| ≤ {y_max_mm} mm (a cylindrical or flat tread): \
             there is no kinematic oscillation, so no equivalent conicity",
            FLAT_DELTA_R * 1e6
        )
    } else if dr.orbit(amp_mm * 1e-3).is_none() {
        format!(
            "the kinematic oscillation of amplitude {amp_mm} mm does not stay inside the Δr table \
             (|y| ≤ {y_max_mm} mm), or Δr does not restore it; a larger --y-max (≤ 40 mm) may help"
        )
    } else {
        format!("the method has no value at ŷ = {amp_mm} mm (Δr does not restore the motion)")
    }
}

/// The per-method values with the reason of each missing one.
fn method_json(
    method: &str,
    values: &[Option<f64>],
    amps: &[f64],
    dr: &DeltaR,
    y_max_mm: f64,
) -> serde_json::Value {
    let missing: Vec<serde_json::Value> = values
        .iter()
        .zip(amps)
        .filter(|(v, _)| v.is_none())
        .map(|(_, &a)| {
            serde_json::json!({"amplitude_mm": a, "reason": missing_reason(dr, a, y_max_mm)})
        })
        .collect();
    serde_json::json!({"method": method, "values": values, "missing": missing})
}

/// Run `raildyn conicity`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let y_max = positive_mm("--y-max", a.y_max, 1.0, 40.0)?;
    if let Some(out) = &a.out {
        super::output::check_out(out, "--out")?;
    }
    let pair = pair_from_args(&a)?;
    let table = ContactGeometryTable::build(&pair, y_max, 0.05e-3).with_context(|| {
        format!(
            "contact geometry of {} on {} beyond the profiles; reduce --y-max",
            a.wheel, a.rail
        )
    })?;
    let amplitudes: Vec<f64> = (1..=10).map(f64::from).collect();
    let study = conicity_study(&pair, &table, &amplitudes);
    let dr = DeltaR::from_table(&table);
    if let Some(out) = &a.out {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        write_tables(out, &table, &study)?;
        write_plots(out, &pair, &table)?;
    }
    let columns = [
        &study.conicity,
        &study.conicity_harmonic,
        &study.conicity_regression,
    ];
    if a.json {
        let st = pair.setup();
        let mut json = serde_json::json!({
            "method": METHODS[0].1,
            "setup": {
                "wheel_left": pair.wheel(Side::Left).name(),
                "wheel_right": pair.wheel(Side::Right).name(),
                "rail": pair.rail(Side::Left).surface.name(),
                "inclination": st.inclination.label(),
                "gauge_mm": st.gauge * 1e3,
                "gauge_depth_mm": st.gauge_depth * 1e3,
                "flange_back_mm": st.flange_back_distance * 1e3,
                "radius_left_mm": st.wheel_radius_left * 1e3,
                "radius_right_mm": st.wheel_radius_right * 1e3,
                "roll": !a.no_roll,
                "smoothing_mm": a.smoothing,
                "y_max_mm": a.y_max,
            },
            "amplitude_mm": study.amplitude_mm,
            "y_mm": study.dr_mm.y_mm,
            "dr_mm": study.dr_mm.dr_mm,
        });
        for ((key, method), values) in METHODS.iter().zip(columns) {
            json[*key] = method_json(method, values, &amplitudes, &dr, a.y_max);
        }
        super::print_out(&format!("{json}\n"))?;
    } else {
        super::print_out(&text_report(&pair, &study, &dr, a.y_max, a.out.as_deref()))?;
    }
    if study.conicity.iter().all(Option::is_none) {
        let _ = writeln!(
            std::io::stderr(),
            "raildyn: error: no equivalent conicity at any amplitude: {}",
            missing_reason(&dr, amplitudes[0], a.y_max)
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "   —  ".to_owned(), |x| format!("{x:6.3}"))
}

fn text_report(
    pair: &WheelRailPair,
    s: &ConicityStudy,
    dr: &DeltaR,
    y_max_mm: f64,
    out: Option<&Path>,
) -> String {
    let st = pair.setup();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "Equivalent conicity (EN 15302): wheels {} / {}, rail {}",
        pair.wheel(Side::Left).name(),
        pair.wheel(Side::Right).name(),
        pair.rail(Side::Left).surface.name()
    );
    let _ = writeln!(
        t,
        "gauge {:.2} mm at {:.0} mm below top, inclination {}, flange-back {:.2} mm, r0 {:.1}/{:.1} mm (left/right)",
        st.gauge * 1e3,
        st.gauge_depth * 1e3,
        st.inclination.label(),
        st.flange_back_distance * 1e3,
        st.wheel_radius_left * 1e3,
        st.wheel_radius_right * 1e3
    );
    let _ = writeln!(t, "\n  ŷ [mm]  tanγe Klingel  harmonic  regression");
    let mut notes = Vec::new();
    for k in 0..s.amplitude_mm.len() {
        let _ = writeln!(
            t,
            "  {:6.1}  {:>13}  {:>8}  {:>10}",
            s.amplitude_mm[k],
            fmt_opt(s.conicity[k]),
            fmt_opt(s.conicity_harmonic[k]),
            fmt_opt(s.conicity_regression[k])
        );
        if s.conicity[k].is_none() {
            let reason = missing_reason(dr, s.amplitude_mm[k], y_max_mm);
            let generic = reason.replace(&format!("{} mm", s.amplitude_mm[k]), "ŷ");
            match notes.last_mut() {
                Some((_, last, g)) if *g == generic => *last = s.amplitude_mm[k],
                _ => notes.push((s.amplitude_mm[k], s.amplitude_mm[k], generic)),
            }
        }
    }
    let notes: Vec<String> = notes
        .into_iter()
        .map(|(a, b, reason)| {
            if a == b {
                format!("  ŷ = {a} mm: {reason}")
            } else {
                format!("  ŷ = {a} … {b} mm: {reason}")
            }
        })
        .collect();
    let _ = writeln!(
        t,
        "\nKlingel: {}; harmonic: {}; regression: {}.",
        METHODS[0].1, METHODS[1].1, METHODS[2].1
    );
    if !notes.is_empty() {
        let _ = writeln!(t, "\n— = not computed:");
        for n in notes {
            let _ = writeln!(t, "{n}");
        }
    }
    if let Some(out) = out {
        let _ = writeln!(t, "\nTables and plots written to {}", out.display());
    }
    t
}

fn write_tables(
    out: &Path,
    table: &ContactGeometryTable,
    study: &ConicityStudy,
) -> anyhow::Result<()> {
    let csv_err = |p: &Path| format!("writing {}", p.display());
    let write = |name: &str,
                 header: &[&str],
                 rows: &mut dyn Iterator<Item = Vec<f64>>|
     -> anyhow::Result<()> {
        let path = out.join(name);
        let mut w = csv::Writer::from_path(&path).with_context(|| csv_err(&path))?;
        w.write_record(header)?;
        for r in rows {
            w.write_record(r.iter().map(|v| crate::csvfile::number(*v)))?;
        }
        w.flush().with_context(|| csv_err(&path))?;
        Ok(())
    };
    let e = table.entries();
    let sec_deg = |c: &crate::contact::geometry::SideContact| {
        c.secondary
            .map_or(f64::NAN, |s| s.contact_angle.to_degrees())
    };
    write(
        "delta_r.csv",
        &["y_mm", "dr_mm", "roll_mrad", "rise_mm"],
        &mut e
            .iter()
            .map(|c| vec![c.y * 1e3, c.delta_r() * 1e3, c.roll * 1e3, c.rise * 1e3]),
    )?;
    write(
        "contact_angle.csv",
        &[
            "y_mm",
            "left_deg",
            "right_deg",
            "left_secondary_deg",
            "right_secondary_deg",
        ],
        &mut e.iter().map(|c| {
            vec![
                c.y * 1e3,
                c.left.primary.contact_angle.to_degrees(),
                c.right.primary.contact_angle.to_degrees(),
                sec_deg(&c.left),
                sec_deg(&c.right),
            ]
        }),
    )?;
    write(
        "rolling_radius.csv",
        &[
            "y_mm",
            "left_mm",
            "right_mm",
            "s_wheel_left_mm",
            "s_wheel_right_mm",
            "s_rail_left_mm",
            "s_rail_right_mm",
        ],
        &mut e.iter().map(|c| {
            vec![
                c.y * 1e3,
                c.left.primary.rolling_radius * 1e3,
                c.right.primary.rolling_radius * 1e3,
                c.left.primary.s_wheel * 1e3,
                c.right.primary.s_wheel * 1e3,
                c.left.primary.s_rail * 1e3,
                c.right.primary.s_rail * 1e3,
            ]
        }),
    )?;
    write(
        "conicity.csv",
        &[
            "amplitude_mm",
            "tan_gamma_e_klingel",
            "tan_gamma_e_harmonic",
            "tan_gamma_e_regression",
        ],
        &mut (0..study.amplitude_mm.len()).map(|k| {
            let n = |v: Option<f64>| v.unwrap_or(f64::NAN);
            vec![
                study.amplitude_mm[k],
                n(study.conicity[k]),
                n(study.conicity_harmonic[k]),
                n(study.conicity_regression[k]),
            ]
        }),
    )?;
    Ok(())
}

fn write_plots(
    out: &Path,
    pair: &WheelRailPair,
    table: &ContactGeometryTable,
) -> anyhow::Result<()> {
    let arts: Vec<_> = crate::report::geometry::geometry_charts("", pair, table)?
        .into_iter()
        .map(|(a, _)| a)
        .collect();
    Ok(crate::report::document::write_artifacts(out, &arts)?)
}
