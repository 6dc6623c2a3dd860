//! `raildyn eigen`: eigenvalues of the vehicle linearised on straight track at a speed,
//! and optionally the linear critical speed (`docs/stability.md` §2).

use std::process::ExitCode;

use anyhow::Result;

use super::run::{scenario_for, Args as RunArgs, ContactArg};
use super::wagon::Load;
use crate::analysis::eigen::{
    linear_critical_speed, scenario_modes, Critical, EigenResult, FrictionTreatment,
};
use crate::error::InputError;
use crate::track::frame::SpeedProfile;

/// Flags of `raildyn eigen`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (default: the embedded `y25_<load>_straight`).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<std::path::PathBuf>,
    /// Load case of the embedded default scenario.
    #[arg(long, value_enum, default_value = "tare")]
    pub load: Load,
    /// Vehicle model file instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    pub model: Option<std::path::PathBuf>,
    /// Speed [m/s] (default: the scenario's).
    #[arg(long, value_name = "M_S", allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Contact level instead of the scenario's.
    #[arg(long, value_enum)]
    pub contact: Option<ContactArg>,
    /// Friction elements linearised as viscous dampers (slope χ) or removed (μ = 0).
    #[arg(long, value_enum, default_value = "viscous")]
    pub friction: FrictionTreatment,
    /// Also find the linear critical speed (least-damped hunting mode's real part = 0) to
    /// 0.1 m/s between these speeds [m/s].
    #[arg(long, num_args = 2, value_names = ["V_MIN", "V_MAX"], allow_negative_numbers = true)]
    pub critical: Option<Vec<f64>>,
    /// Root locus: the modes at speeds from V_MIN to V_MAX in steps of STEP [m/s], written
    /// as root_locus.svg, damping.svg and locus.csv into --out.
    #[arg(long, num_args = 3, value_names = ["V_MIN", "V_MAX", "STEP"], allow_negative_numbers = true, requires = "out")]
    pub locus: Option<Vec<f64>>,
    /// Directory of the root-locus files.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Print every mode (default: oscillatory modes up to 30 Hz).
    #[arg(long)]
    pub all: bool,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

const CLI: &str = "<command line>";

fn scenario(a: &Args, speed: Option<f64>) -> Result<crate::scenario::Scenario> {
    let ra = RunArgs {
        scenario: a.scenario.clone(),
        load: a.load,
        model: a.model.clone(),
        speed,
        contact: a.contact,
        duration: None,
        json: false,
        out: None,
    };
    scenario_for(&ra)
}

/// The linear critical speed of the command's scenario in [lo, hi].
fn critical_speed(a: &Args, lo: f64, hi: f64) -> Result<Critical> {
    let s = scenario(a, None)?;
    linear_critical_speed(&s, a.friction, lo, hi).map_err(|e| anyhow::anyhow!(e))
}

/// Most speeds of a root locus.
const MAX_LOCUS_SPEEDS: f64 = 400.0;

/// `--locus`: modes over a speed range, charts and a CSV (`docs/stability.md` §2).
fn locus(a: &Args, (lo, hi, step): (f64, f64, f64), dir: &std::path::Path) -> Result<()> {
    use crate::report::plot::{Chart, Series};
    if !(lo.is_finite()
        && hi.is_finite()
        && step.is_finite()
        && 0.0 < lo
        && lo < hi
        && hi <= crate::scenario::MAX_SPEED
        && step > 0.0
        && (hi - lo) / step <= MAX_LOCUS_SPEEDS)
    {
        return Err(InputError::new(
            CLI,
            "--locus",
            format!(
                "need 0 < V_MIN < V_MAX ≤ {} m/s and at most {MAX_LOCUS_SPEEDS} steps, got {lo} {hi} {step}",
                crate::scenario::MAX_SPEED
            ),
        )
        .into());
    }
    let n = ((hi - lo) / step).floor() as usize + 1;
    let mut roots = Vec::new();
    let mut hunting = Vec::new();
    let mut csv = String::from("speed_m_s,real_1_s,frequency_hz,damping_ratio,hunting,dominant\n");
    for k in 0..n {
        let v = lo + k as f64 * step;
        let r = scenario_modes(&scenario(a, Some(v))?, a.friction)
            .map_err(|e| anyhow::anyhow!("root locus at {v} m/s: {e}"))?;
        for m in r
            .modes
            .iter()
            .filter(|m| m.imag > 0.1 && m.frequency_hz <= 15.0)
        {
            roots.push((m.real, m.frequency_hz));
            let is_h = r.hunting.as_ref().is_some_and(|h| h == m);
            csv += &format!(
                "{v},{},{},{},{},{}\n",
                m.real,
                m.frequency_hz,
                m.damping_ratio,
                is_h,
                m.dominant.first().map_or("", |d| d.0.as_str())
            );
        }
        if let Some(h) = &r.hunting {
            hunting.push((v, h.damping_ratio));
        }
    }
    std::fs::create_dir_all(dir)?;
    std::fs::write(dir.join("locus.csv"), csv)?;
    Chart::new(
        format!("Root locus {lo}–{hi} m/s (friction {:?})", a.friction),
        "real part [1/s]",
        "frequency [Hz]",
    )
    .with(Series::points("modes up to 15 Hz", roots))
    .write_svg(&dir.join("root_locus.svg"))?;
    Chart::new(
        "Damping ratio of the least-damped hunting mode",
        "speed [m/s]",
        "damping ratio [-]",
    )
    .with(Series::line("hunting mode", hunting))
    .write_svg(&dir.join("damping.svg"))?;
    Ok(())
}

/// Run `raildyn eigen`.
pub fn run_cmd(a: Args) -> Result<ExitCode> {
    let s = scenario(&a, a.speed)?;
    if !matches!(s.speed, SpeedProfile::Constant { .. }) {
        return Err(
            InputError::new(CLI, "--speed", "the eigen analysis needs a constant speed").into(),
        );
    }
    let r = scenario_modes(&s, a.friction)
        .map_err(|e| anyhow::anyhow!("eigen analysis failed: {e}"))?;
    if let (Some(l), Some(dir)) = (&a.locus, &a.out) {
        locus(&a, (l[0], l[1], l[2]), dir)?;
    }
    let critical = match &a.critical {
        None => None,
        Some(v) => {
            let (lo, hi) = (v[0], v[1]);
            if !(lo.is_finite()
                && hi.is_finite()
                && 0.0 < lo
                && lo < hi
                && hi <= crate::scenario::MAX_SPEED)
            {
                return Err(InputError::new(
                    CLI,
                    "--critical",
                    format!(
                        "need 0 < V_MIN < V_MAX ≤ {} m/s, got {lo} {hi}",
                        crate::scenario::MAX_SPEED
                    ),
                )
                .into());
            }
            Some(critical_speed(&a, lo, hi)?)
        }
    };
    if a.json {
        let mut j = serde_json::to_value(&r)?;
        if let Some(c) = &critical {
            j["critical_speed"] = serde_json::to_value(c)?;
        }
        super::print_out(&(serde_json::to_string_pretty(&j)? + "\n"))?;
    } else {
        super::print_out(&text(&r, a.all, critical.as_ref()))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn text(r: &EigenResult, all: bool, c: Option<&Critical>) -> String {
    let mut s = format!(
        "eigenvalues at {:.2} m/s ({} states, friction {:?}); least damped first\n",
        r.speed_m_s, r.states, r.friction
    );
    s += "   Re [1/s]   f [Hz]   damping  dominant coordinates\n";
    for m in r
        .modes
        .iter()
        .filter(|m| all || (m.imag > 0.1 && m.frequency_hz <= 30.0))
    {
        let dom: Vec<String> = m
            .dominant
            .iter()
            .take(3)
            .map(|(n, w)| format!("{n} {:.0} %", 100.0 * w))
            .collect();
        s += &format!(
            "{:>10.4} {:>8.3} {:>9.4}  {}\n",
            m.real,
            m.frequency_hz,
            m.damping_ratio,
            dom.join(", ")
        );
    }
    match &r.hunting {
        Some(h) => {
            s += &format!(
                "least-damped hunting mode: Re {:.4} 1/s, {:.3} Hz, damping {:.4}\n",
                h.real, h.frequency_hz, h.damping_ratio
            )
        }
        None => s += "no hunting mode identified\n",
    }
    if let Some(c) = c {
        match c.speed_m_s {
            Some(v) => {
                s += &format!(
                    "linear critical speed {v:.2} m/s ({:.3} Hz)\n",
                    c.frequency_hz.unwrap_or(f64::NAN)
                )
            }
            None => s += &format!("no linear critical speed: {}\n", c.note),
        }
    }
    s
}
