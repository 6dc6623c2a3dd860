//! `raildyn curving`: the vehicle through the study's curves at a given uncompensated
//! lateral acceleration, with the EN 14363 quantities (`docs/curving.md`).

use std::process::ExitCode;

use anyhow::{Context, Result};

use super::run::ContactArg;
use crate::analysis::curving::{curving_setup, run_setup, CurvingResult};
use crate::error::InputError;

/// Irregularity spectra of `raildyn curving --irregularities`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SpectrumArg {
    /// ERRI B176 low level (good track).
    ErriB176Low,
    /// ERRI B176 high level (poor track).
    ErriB176High,
}

/// Load cases of `raildyn curving`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LoadCases {
    /// Empty wagon.
    Tare,
    /// Loaded wagon.
    Laden,
    /// Both.
    Both,
}

/// Flags of `raildyn curving`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Load case(s) of the embedded Y25 scenarios.
    #[arg(long, value_enum, default_value = "both")]
    pub load: LoadCases,
    /// Vehicle model file instead of the embedded Y25.
    #[arg(long, value_name = "FILE")]
    pub model: Option<std::path::PathBuf>,
    /// Curve radius [m]; one of the embedded curves (60, 100, 200, 400, 1000). Repeatable;
    /// default: all five.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub radius: Vec<f64>,
    /// Uncompensated lateral acceleration [m/s²].
    #[arg(
        long,
        value_name = "M_S2",
        default_value_t = 0.6,
        allow_negative_numbers = true
    )]
    pub anc: f64,
    /// Contact level instead of the scenario's (conicity).
    #[arg(long, value_enum)]
    pub contact: Option<ContactArg>,
    /// Cant of the circular parts [mm] (ramped over the transitions); the speed then gives
    /// `--anc` as cant deficiency.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub cant: f64,
    /// Track irregularities synthesised from this spectrum over the whole curve (default:
    /// perfect track).
    #[arg(long, value_enum, value_name = "SPECTRUM")]
    pub irregularities: Option<SpectrumArg>,
    /// Random seed of the irregularities.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 1,
        requires = "irregularities"
    )]
    pub seed: u64,
    /// Half wheelbase a of the bogies for Ψ0 = a/R [m].
    #[arg(long, value_name = "M", default_value_t = 0.9)]
    pub half_wheelbase: f64,
    /// Run the study's Tables 4.8–4.11 (Level I and Level III cases) beside the seed's values.
    #[arg(long, conflicts_with_all = ["radius", "contact", "load", "cant", "irregularities"])]
    pub tables: bool,
    /// Write the results here: with --tables curving_tables.json and tables.md; otherwise
    /// one directory per run (`<load>_r<R>`) with its CSV histories and SVG charts.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// The embedded Y25 scenario of `load`, with the vehicle of `--model` if given.
fn base_scenario(load: &str, a: &Args) -> Result<crate::scenario::Scenario> {
    let mut b = crate::scenario::embedded(&format!("y25_{load}_straight"))?;
    if let Some(m) = &a.model {
        b.vehicle = crate::model::load(m)?;
    }
    Ok(b)
}

/// `--tables`: the study's curving tables.
fn run_tables(a: &Args) -> Result<ExitCode> {
    use crate::analysis::curving_study as cs;
    let mut bases = Vec::new();
    for load in ["tare", "laden"] {
        bases.push((load, base_scenario(load, a)?));
    }
    let base = super::scenario_lookup(&bases);
    let bars = super::progress::Bars::new();
    let pb = bars.cases("curving tables", cs::runs().len());
    let out = cs::run_all(&base, a.half_wheelbase, &|| pb.done("curve run"));
    pb.finish();
    let rows = cs::tables(&out);
    let runs: Vec<serde_json::Value> = out
        .iter()
        .map(|(r, res)| match res {
            Ok(c) => serde_json::json!({"run": r, "result": c}),
            Err(e) => serde_json::json!({"run": r, "error": e.to_string()}),
        })
        .collect();
    let j = serde_json::json!({"tables": rows, "runs": runs});
    let md = cs::markdown(&rows, &out);
    if let Some(dir) = &a.out {
        use crate::report::document::{write_artifacts, Artifact};
        write_artifacts(
            dir,
            &[
                Artifact::text(
                    "curving_tables.json",
                    serde_json::to_string_pretty(&j)? + "\n",
                ),
                Artifact::text("tables.md", md.clone()),
            ],
        )
        .with_context(|| format!("writing the tables into {}", dir.display()))?;
    }
    if a.json {
        super::print_out(&(serde_json::to_string_pretty(&j)? + "\n"))?;
    } else {
        super::print_out(&md)?;
    }
    let failed: Vec<String> = out
        .iter()
        .filter_map(|(r, res)| {
            res.as_ref()
                .err()
                .map(|e| format!("{} R = {} m ({:?}): {e}", r.load, r.radius_m, r.level))
        })
        .collect();
    if failed.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        for f in &failed {
            eprintln!("raildyn: error: curving run failed: {f}");
        }
        Ok(ExitCode::from(1))
    }
}

const CLI: &str = "<command line>";

/// Irregularities of `level` with `seed` from 20 m into `track` (ahead of the vehicle's
/// leading wheelset at the start, so that the static equilibrium is on perfect track) to its
/// end, faded in over 10 m.
fn irregularities(
    level: SpectrumArg,
    seed: u64,
    track: &crate::track::geometry::TrackGeometry,
) -> Result<crate::track::irregularity::IrregularityProfile> {
    use crate::track::psd::SpectrumLevel;
    let spectrum = match level {
        SpectrumArg::ErriB176Low => SpectrumLevel::ErriB176Low,
        SpectrumArg::ErriB176High => SpectrumLevel::ErriB176High,
    };
    let spec = crate::track::synthesis::SynthesisSpec {
        spectrum: Some(spectrum),
        psd: None,
        seed,
        s_start: track.s_start() + 20.0,
        length: track.s_end() - track.s_start() - 20.0,
        step: crate::track::synthesis::DEFAULT_STEP,
        wavelength_min: crate::track::synthesis::DEFAULT_WAVELENGTH_MIN,
        wavelength_max: crate::track::synthesis::DEFAULT_WAVELENGTH_MAX,
        harmonics: None,
        channels: None,
        fade_in: 10.0,
    };
    Ok(spec.synthesize("--irregularities")?)
}
const RADII: [f64; 5] = [60.0, 100.0, 200.0, 400.0, 1000.0];

/// Plausible range of `--anc` [m/s²]: below 0.05 m/s² the speed √(anc·R) is so low that
/// a run to mid-curve takes hours (0.6 m/s² is the European limit for freight, EN 14363).
pub const ANC_RANGE: (f64, f64) = (0.05, 3.0);

/// Examples shown by `raildyn curving --help`.
pub const EXAMPLES: &str = "Examples:
  raildyn curving --load laden --radius 400          one curve at anc = 0.6 m/s²
  raildyn curving --radius 200 --cant 100 --json     canted curve, JSON
  raildyn curving --tables --out curving/            the study's Tables 4.8–4.11";

/// Run `raildyn curving`.
pub fn run_cmd(a: Args) -> Result<ExitCode> {
    if !(a.half_wheelbase.is_finite() && a.half_wheelbase > 0.0 && a.half_wheelbase < 10.0) {
        return Err(InputError::new(
            CLI,
            "--half-wheelbase",
            format!(
                "must be in (0, 10) m, got {}",
                super::fmt_num(a.half_wheelbase)
            ),
        )
        .into());
    }
    if let Some(dir) = &a.out {
        super::output::check_out(dir, "--out")?;
    }
    if a.tables {
        return run_tables(&a);
    }
    let (anc_lo, anc_hi) = ANC_RANGE;
    if !(a.anc.is_finite() && (anc_lo..=anc_hi).contains(&a.anc)) {
        return Err(InputError::new(
            CLI,
            "--anc",
            format!(
                "must be in [{anc_lo}, {anc_hi}] m/s², got {}",
                super::fmt_num(a.anc)
            ),
        )
        .into());
    }
    if !(a.cant.is_finite() && (0.0..=200.0).contains(&a.cant)) {
        return Err(InputError::new(
            CLI,
            "--cant",
            format!("must be in [0, 200] mm, got {}", super::fmt_num(a.cant)),
        )
        .into());
    }
    let radii: Vec<f64> = if a.radius.is_empty() {
        RADII.to_vec()
    } else {
        a.radius.clone()
    };
    for r in &radii {
        if !RADII.contains(r) {
            return Err(InputError::new(
                CLI,
                "--radius",
                format!(
                    "{} m is not an embedded curve (60, 100, 200, 400, 1000)",
                    super::fmt_num(*r)
                ),
            )
            .into());
        }
    }
    let loads: &[&str] = match a.load {
        LoadCases::Tare => &["tare"],
        LoadCases::Laden => &["laden"],
        LoadCases::Both => &["tare", "laden"],
    };
    // every run set up and checked before the first one starts
    let mut setups = Vec::new();
    for load in loads {
        let mut base = base_scenario(load, &a)?;
        if let Some(c) = a.contact {
            base.contact.set_level(c.name());
        }
        for r in &radii {
            let name = format!("curve_r{r:.0}");
            let track = crate::track::geometry_file::embedded_with_cant(&name, a.cant)?;
            let mut base = base.clone();
            if let Some(level) = a.irregularities {
                base.irregularities = Some(irregularities(level, a.seed, &track)?);
            }
            let setup = curving_setup(&base, track, &name, a.anc, a.half_wheelbase)?;
            crate::analysis::running::build(&setup.scenario)?;
            setups.push((load.to_string(), *r, setup));
        }
    }
    let bars = super::progress::Bars::new();
    let pb = bars.cases("curving", setups.len());
    let mut results: Vec<(String, CurvingResult)> = Vec::new();
    let mut failure = None;
    for (load, r, setup) in &setups {
        match run_setup(setup, &mut |_| {}) {
            Ok(res) => {
                if let Some(dir) = &a.out {
                    let d = dir.join(format!("{load}_r{r:.0}"));
                    crate::report::document::write_artifacts(&d, &super::run::artifacts(&res.run)?)
                        .with_context(|| format!("writing results into {}", d.display()))?;
                }
                pb.done(&format!("{load}, R = {r} m"));
                results.push((load.clone(), res));
            }
            Err(e) => {
                failure = Some(format!("{load}, R = {r} m: {e}"));
                break;
            }
        }
    }
    pb.finish();
    let partial = failure.is_some();
    if a.json {
        let v: Vec<serde_json::Value> = results
            .iter()
            .map(|(l, r)| {
                let mut j = serde_json::to_value(r).unwrap_or_default();
                j["load"] = l.clone().into();
                j
            })
            .collect();
        let mut j = serde_json::json!({ "runs": v, "complete": !partial });
        if let Some(f) = &failure {
            j["failure"] = f.clone().into();
        }
        super::print_out(&(serde_json::to_string_pretty(&j)? + "\n"))?;
    } else {
        let mut s = String::from("load   R [m]  V [m/s]  max Y/Q  Y/Q 2 m  max ΣY1 kN  limit kN  Ψ1 mrad  Ψ0 mrad  Ψ1/Ψ0\n");
        for (l, r) in &results {
            let yq = r
                .wheels
                .iter()
                .map(|w| w.max_y_over_q)
                .fold(f64::MIN, f64::max);
            let yq2 = r
                .wheels
                .iter()
                .map(|w| w.max_y_over_q_2m)
                .fold(f64::MIN, f64::max);
            let w1 = &r.wheelsets[0];
            s +=
                &format!(
                "{l:<6} {:>6.0} {:>8.2} {:>8.3} {:>8.3} {:>11.2} {:>9.1} {:>8.3} {:>8.3} {:>6.2}\n",
                r.radius_m, r.speed_m_s, yq, yq2, w1.max_sum_y_n / 1e3, w1.prudhomme_n / 1e3,
                w1.yaw_mid_rad * 1e3, r.psi0_rad * 1e3, w1.yaw_mid_rad.abs() / r.psi0_rad
            );
        }
        if partial {
            s += &format!(
                "(partial: {} of {} runs completed)\n",
                results.len(),
                setups.len()
            );
        }
        super::print_out(&s)?;
    }
    if let Some(f) = failure {
        eprintln!("raildyn: error: the curving run failed, {f}");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
