//! `raildyn eigen`: eigenvalues of the vehicle linearised on straight track at a speed,
//! and optionally the linear critical speed (`docs/stability.md` §2).

use std::process::ExitCode;

use anyhow::{Context, Result};

use super::run::{scenario_for, Args as RunArgs, ContactArg};
use crate::analysis::eigen::{
    linear_critical_speed, scenario_modes, Critical, EigenResult, FrictionTreatment,
};
use crate::analysis::LoadCase;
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
    pub load: LoadCase,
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
    /// Directory of the root-locus files (with --locus).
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

/// Examples shown by `raildyn eigen --help`.
pub const EXAMPLES: &str = "Examples:
  raildyn eigen --speed 40                      modes of the tare wagon at 40 m/s
  raildyn eigen --load laden --critical 20 80   and the linear critical speed
  raildyn eigen --locus 20 80 5 --out locus/    root locus, damping chart and CSV";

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

/// Most speeds of a root locus.
const MAX_LOCUS_SPEEDS: f64 = 400.0;

/// A speed range flag `V_MIN V_MAX`: 0 < V_MIN < V_MAX ≤ the highest speed.
fn speed_range(flag: &str, lo: f64, hi: f64) -> Result<(f64, f64), InputError> {
    let max = crate::scenario::MAX_SPEED;
    if lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi && hi <= max {
        Ok((lo, hi))
    } else {
        Err(InputError::new(
            CLI,
            flag,
            format!(
                "need 0 < V_MIN < V_MAX ≤ {max} m/s, got {} {}",
                super::fmt_num(lo),
                super::fmt_num(hi)
            ),
        ))
    }
}

/// The speeds of `--locus V_MIN V_MAX STEP`.
fn locus_speeds(l: &[f64]) -> Result<Vec<f64>, InputError> {
    let (lo, hi, step) = (l[0], l[1], l[2]);
    let bad = || {
        InputError::new(
            CLI,
            "--locus",
            format!(
                "need 0 < V_MIN < V_MAX ≤ {} m/s and a STEP giving at most {MAX_LOCUS_SPEEDS} steps, got {} {} {}",
                crate::scenario::MAX_SPEED,
                super::fmt_num(lo),
                super::fmt_num(hi),
                super::fmt_num(step)
            ),
        )
    };
    speed_range("--locus", lo, hi).map_err(|_| bad())?;
    if !(step.is_finite() && step > 0.0 && (hi - lo) / step <= MAX_LOCUS_SPEEDS) {
        return Err(bad());
    }
    let n = ((hi - lo) / step).floor() as usize + 1;
    Ok((0..n).map(|k| lo + k as f64 * step).collect())
}

/// `--locus`: modes over a speed range, charts and a CSV (`docs/stability.md` §2).
fn locus(a: &Args, speeds: &[f64], dir: &std::path::Path) -> Result<()> {
    use crate::csvfile::Cell;
    use crate::report::plot::{Chart, Series};
    let bars = super::progress::Bars::new();
    let pb = bars.cases("root locus", speeds.len());
    let mut roots = Vec::new();
    let mut hunting = Vec::new();
    let mut rows: Vec<Vec<Cell>> = Vec::new();
    for &v in speeds {
        let r = scenario_modes(&scenario(a, Some(v))?, a.friction)
            .map_err(|e| anyhow::anyhow!("root locus at {} m/s: {e}", super::fmt_num(v)))?;
        for m in r
            .modes
            .iter()
            .filter(|m| m.imag > 0.1 && m.frequency_hz <= 15.0)
        {
            roots.push((m.real, m.frequency_hz));
            let is_h = r.hunting.as_ref().is_some_and(|h| h == m);
            rows.push(vec![
                v.into(),
                m.real.into(),
                m.frequency_hz.into(),
                m.damping_ratio.into(),
                is_h.into(),
                m.dominant
                    .first()
                    .map_or(String::new(), |d| d.coordinate.clone())
                    .into(),
            ]);
        }
        if let Some(h) = &r.hunting {
            hunting.push((v, h.damping_ratio));
        }
        pb.done(&format!("{} m/s", super::fmt_num(v)));
    }
    pb.finish();
    let csv = crate::csvfile::text(
        &[
            "speed_m_s",
            "real_1_s",
            "frequency_hz",
            "damping_ratio",
            "hunting",
            "dominant",
        ],
        rows,
    );
    let (lo, hi) = (speeds[0], speeds[speeds.len() - 1]);
    let root_locus = Chart::new(
        format!(
            "Root locus {}–{} m/s (friction {})",
            super::fmt_num(lo),
            super::fmt_num(hi),
            a.friction.name()
        ),
        "real part [1/s]",
        "frequency [Hz]",
    )
    .with(Series::points("modes up to 15 Hz", roots))
    .to_svg()?;
    let damping = Chart::new(
        "Damping ratio of the least-damped hunting mode",
        "speed [m/s]",
        "damping ratio [-]",
    )
    .with(Series::line("hunting mode", hunting))
    .to_svg()?;
    use crate::report::document::{write_artifacts, Artifact};
    write_artifacts(
        dir,
        &[
            Artifact::text("locus.csv", csv),
            Artifact::text("root_locus.svg", root_locus),
            Artifact::text("damping.svg", damping),
        ],
    )
    .with_context(|| format!("writing the root locus into {}", dir.display()))
}

/// Run `raildyn eigen`.
pub fn run_cmd(a: Args) -> Result<ExitCode> {
    // every flag and the output folder first, then the scenario, then the work
    let critical = a
        .critical
        .as_ref()
        .map(|v| speed_range("--critical", v[0], v[1]))
        .transpose()?;
    let locus_at = a.locus.as_deref().map(locus_speeds).transpose()?;
    if let Some(dir) = &a.out {
        if a.locus.is_none() {
            return Err(InputError::new(
                CLI,
                "--out",
                "holds the root-locus files: give --locus V_MIN V_MAX STEP with it",
            )
            .into());
        }
        super::output::check_out(dir, "--out")?;
    }
    let s = scenario(&a, a.speed)?;
    if !matches!(s.speed, SpeedProfile::Constant { .. }) {
        return Err(
            InputError::new(CLI, "--speed", "the eigen analysis needs a constant speed").into(),
        );
    }
    let r = scenario_modes(&s, a.friction)
        .map_err(|e| anyhow::anyhow!("eigen analysis failed: {e}"))?;
    if let (Some(speeds), Some(dir)) = (&locus_at, &a.out) {
        locus(&a, speeds, dir)?;
    }
    let critical = match critical {
        None => None,
        Some((lo, hi)) => Some(
            linear_critical_speed(&s, a.friction, lo, hi)
                .map_err(|e| anyhow::anyhow!("linear critical speed: {e}"))?,
        ),
    };
    if a.json {
        let mut j = serde_json::to_value(&r)?;
        if let Some(c) = &critical {
            j["critical_speed"] = serde_json::to_value(c)?;
        }
        if r.hunting.is_none() {
            j["hunting_note"] = NO_HUNTING.into();
        }
        super::print_out(&(serde_json::to_string_pretty(&j)? + "\n"))?;
    } else {
        super::print_out(&text(&r, a.all, critical.as_ref()))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Why no hunting mode is shown.
const NO_HUNTING: &str =
    "no oscillatory mode in which the wheelsets' lateral and yaw motion carries 20 % of the mode";

fn text(r: &EigenResult, all: bool, c: Option<&Critical>) -> String {
    let mut s = format!(
        "eigenvalues at {:.2} m/s ({} states, friction {}); least damped first\n",
        r.speed_m_s,
        r.states,
        r.friction.name()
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
            .map(|d| format!("{} {:.0} %", d.coordinate, 100.0 * d.share))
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
        None => s += &format!("no hunting mode identified: {NO_HUNTING}\n"),
    }
    if let Some(c) = c {
        match (c.speed_m_s, c.frequency_hz) {
            (Some(v), Some(f)) => s += &format!("linear critical speed {v:.2} m/s ({f:.3} Hz)\n"),
            (Some(v), None) => s += &format!("linear critical speed {v:.2} m/s\n"),
            (None, _) => s += &format!("no linear critical speed: {}\n", c.note),
        }
    }
    s
}
