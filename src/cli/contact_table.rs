//! `raildyn contact-table`: the profile level's contact table of a wheel/rail pair written
//! as a file (raildyn's own format, or DYTSI's RSGEO layout), or an RSGEO table converted
//! into raildyn's format (`docs/contact-tables.md`).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use serde::Serialize;

use crate::contact::geometry::GeometryOptions;
use crate::contact::patch_table::{ProfileContactTable, MAX_NODES};
use crate::contact::tangential::Material;
use crate::contact::{rsgeo, table_file};
use crate::error::InputError;

const CMD: &str = "<command line>";

/// Output format of `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// raildyn's own (`# raildyn contact table v1`): every patch, read back bit-identically.
    Raildyn,
    /// DYTSI's RSGEO layout: the left wheel's rigid contact point with N, semi-axes,
    /// Kalker's coefficients and penetration at `--load`.
    Rsgeo,
}

/// Flags of `raildyn contact-table`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Wheel profile: `S1002` (built-in) or a file (`.prw` SIMPACK, else two columns y z in mm).
    #[arg(long, default_value = "S1002")]
    pub wheel: String,
    /// Rail profile: `UIC60` / `60E1` (built-in) or a file (`.prr` SIMPACK, else two columns).
    #[arg(long, default_value = "UIC60")]
    pub rail: String,
    /// Rail inclination toward the track centre: 1:40, 1:20, 1:N or none.
    #[arg(long, default_value = "1:40")]
    pub inclination: String,
    /// Track gauge [mm], measured 14 mm below the top of rail.
    #[arg(long, default_value_t = 1435.0)]
    pub gauge: f64,
    /// Distance between the flange backs [mm].
    #[arg(long = "flange-back", default_value_t = 1360.0)]
    pub flange_back: f64,
    /// Nominal (tape-circle) rolling radius [mm].
    #[arg(long, default_value_t = 460.0)]
    pub radius: f64,
    /// Half-width of the smoothing window for profile files [mm].
    #[arg(long, default_value_t = 1.0)]
    pub smoothing: f64,
    /// Largest lateral displacement tabulated [mm].
    #[arg(long = "y-max", default_value_t = 15.0)]
    pub y_max: f64,
    /// Step of the table in y [mm].
    #[arg(long, default_value_t = 0.05)]
    pub step: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Raildyn)]
    pub format: Format,
    /// Reference normal load of the RSGEO columns (N, semi-axes, penetration) [N]
    /// (required with `--format rsgeo`).
    #[arg(long)]
    pub load: Option<f64>,
    /// Shear modulus of the Hertz columns (RSGEO export) or of the imported ellipse [Pa].
    #[arg(long = "shear-modulus", default_value_t = 8.2e10)]
    pub shear_modulus: f64,
    /// Poisson's ratio of the Kalker and Hertz columns [-].
    #[arg(long, default_value_t = 0.28)]
    pub poisson: f64,
    /// Convert this RSGEO table into raildyn's format instead of tabulating profiles.
    #[arg(long, value_name = "FILE")]
    pub import: Option<PathBuf>,
    /// The file to write.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Print a JSON summary instead of the text one.
    #[arg(long)]
    pub json: bool,
}

/// What was written.
#[derive(Debug, Serialize)]
struct Summary {
    file: String,
    format: &'static str,
    rows: usize,
    y_step_m: f64,
    y_max_m: f64,
    /// Rolling radius of the centred wheelset's left wheel [m].
    centred_rolling_radius_m: f64,
    /// (y [m], Δr = r_left − r_right [m], left contact angle [rad]) at 1 mm steps, from
    /// the wheels' rigid primary patches.
    delta_r: Vec<(f64, f64, f64)>,
}

fn summary(t: &ProfileContactTable, file: &str, format: &'static str) -> Summary {
    let (_, hi) = t.y_range();
    let primary = |y: f64| {
        let e = t.lookup(y)?;
        let (l, r) = (e.left.primary()?, e.right.primary()?);
        Some((
            l.rolling_radius - r.rolling_radius,
            l.contact_angle,
            l.rolling_radius,
        ))
    };
    let delta_r = (1..)
        .map(|k| k as f64 * 1e-3)
        .take_while(|y| *y <= hi + 1e-12)
        .filter_map(|y| primary(y).map(|(d, a, _)| (y, d, a)))
        .collect();
    Summary {
        file: file.to_string(),
        format,
        rows: t.shape().0,
        y_step_m: t.step(),
        y_max_m: hi,
        centred_rolling_radius_m: primary(0.0).map_or(f64::NAN, |p| p.2),
        delta_r,
    }
}

fn material(a: &Args) -> Result<Material, InputError> {
    Material::new(a.shear_modulus, a.poisson, CMD).map_err(|e| {
        let flag = if e.field == "g" {
            "--shear-modulus"
        } else {
            "--poisson"
        };
        InputError::new(CMD, flag, e.reason)
    })
}

/// The table from the profiles of the flags (as the element builds its own).
fn from_profiles(a: &Args) -> Result<ProfileContactTable, anyhow::Error> {
    for (flag, v, lo, hi) in [
        ("--y-max", a.y_max, 2.0, 50.0),
        ("--step", a.step, 0.01, 1.0),
    ] {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(InputError::new(
                CMD,
                flag,
                format!("{} mm is outside {lo} … {hi} mm", super::fmt_num(v)),
            )
            .into());
        }
    }
    if 2.0 * (a.y_max / a.step).round() + 1.0 > MAX_NODES as f64 {
        return Err(InputError::new(CMD, "--step", "too many rows: use a larger step").into());
    }
    let c = super::conicity::Args {
        wheel: a.wheel.clone(),
        wheel_right: None,
        rail: a.rail.clone(),
        inclination: a.inclination.clone(),
        gauge: a.gauge,
        flange_back: a.flange_back,
        radius: a.radius,
        radius_right: None,
        smoothing: a.smoothing,
        no_roll: false,
        y_max: a.y_max,
        json: false,
        out: None,
    };
    let pair = super::conicity::pair_from_args(&c)?;
    Ok(ProfileContactTable::build_with_options(
        &pair,
        GeometryOptions::default(),
        a.y_max * 1e-3,
        a.step * 1e-3,
    )?)
}

/// Run `raildyn contact-table`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let m = material(&a)?;
    let (table, description) = match &a.import {
        Some(path) => {
            let src = path.display().to_string();
            let text = crate::error::read_text_file(path, &src)?;
            let f = rsgeo::parse(&text, &src)?;
            (
                rsgeo::import(&f, &m, &src)?,
                format!(
                    "imported from the RSGEO table {} (G = {} Pa, nu = {})",
                    src, a.shear_modulus, a.poisson
                ),
            )
        }
        None => (
            from_profiles(&a)?,
            format!(
                "{} on {} {}, gauge {} mm, flange-back {} mm, radius {} mm",
                a.wheel, a.rail, a.inclination, a.gauge, a.flange_back, a.radius
            ),
        ),
    };
    let (text, format) = match a.format {
        Format::Raildyn => (
            table_file::write(&table, &description)
                .map_err(|r| InputError::new(CMD, "--format", r.to_string()))?,
            "raildyn",
        ),
        Format::Rsgeo => {
            if a.import.is_some() {
                return Err(InputError::new(
                    CMD,
                    "--format",
                    "an imported RSGEO table is written in raildyn's format (use --format raildyn)",
                )
                .into());
            }
            let load = a.load.ok_or_else(|| {
                InputError::new(
                    CMD,
                    "--load",
                    "required with --format rsgeo: the reference normal load [N]",
                )
            })?;
            if !(load.is_finite() && (1.0..=1e7).contains(&load)) {
                return Err(InputError::new(
                    CMD,
                    "--load",
                    format!("must be within 1 … 1e7 N, got {load}"),
                )
                .into());
            }
            (
                rsgeo::export(
                    &table,
                    load,
                    &m,
                    &format!(
                        "written by raildyn contact-table: {description}; N0 = {load} N, G = {} Pa, nu = {}",
                        a.shear_modulus, a.poisson
                    ),
                )
                .map_err(|r| InputError::new(CMD, "--format", r.to_string()))?,
                "rsgeo",
            )
        }
    };
    std::fs::write(&a.out, text).with_context(|| format!("cannot write {}", a.out.display()))?;
    let s = summary(&table, &a.out.display().to_string(), format);
    if a.json {
        super::print_out(&(serde_json::to_string_pretty(&s)? + "\n"))?;
    } else {
        let mut o = String::new();
        writeln!(
            o,
            "{} ({} format): {} rows, y = ±{:.3} mm in {:.4} mm steps; centred rolling radius {:.4} mm",
            s.file,
            s.format,
            s.rows,
            s.y_max_m * 1e3,
            s.y_step_m * 1e3,
            s.centred_rolling_radius_m * 1e3
        )?;
        writeln!(o, "  y [mm]   Δr [mm]   left contact angle [rad]")?;
        for (y, d, ang) in &s.delta_r {
            writeln!(o, "  {:6.1} {:9.4} {:12.5}", y * 1e3, d * 1e3, ang)?;
        }
        super::print_out(&o)?;
    }
    Ok(ExitCode::SUCCESS)
}
