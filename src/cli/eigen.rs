//! `raildyn eigen`: eigenvalues of the vehicle linearised on straight track at a speed,
//! and optionally the linear critical speed (`docs/stability.md` §2).

use std::process::ExitCode;

use anyhow::Result;

use super::run::{scenario_for, Args as RunArgs, ContactArg};
use super::wagon::Load;
use crate::analysis::eigen::{scenario_modes, EigenResult, FrictionTreatment};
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

/// Hunting real part at speed v (None: no hunting mode identified).
fn hunting_real(a: &Args, v: f64) -> Result<Option<(f64, f64)>> {
    let s = scenario(a, Some(v))?;
    let r = scenario_modes(&s, a.friction).map_err(|e| anyhow::anyhow!("at {v} m/s: {e}"))?;
    Ok(r.hunting.map(|m| (m.real, m.frequency_hz)))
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

/// The linear critical speed, or why there is none in the range.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Critical {
    /// Critical speed [m/s] (None: no crossing in the range).
    pub speed_m_s: Option<f64>,
    /// Hunting frequency at the critical speed [Hz].
    pub frequency_hz: Option<f64>,
    /// What was found.
    pub note: String,
}

fn critical_speed(a: &Args, lo: f64, hi: f64) -> Result<Critical> {
    let (Some((r_lo, _)), Some((r_hi, _))) = (hunting_real(a, lo)?, hunting_real(a, hi)?) else {
        return Ok(Critical {
            speed_m_s: None,
            frequency_hz: None,
            note: "no hunting mode identified at an end of the range".into(),
        });
    };
    if r_lo >= 0.0 || r_hi < 0.0 {
        let note = if r_lo >= 0.0 {
            format!("already unstable at {lo} m/s (Re = {r_lo:.4} 1/s)")
        } else {
            format!("still stable at {hi} m/s (Re = {r_hi:.4} 1/s)")
        };
        return Ok(Critical {
            speed_m_s: None,
            frequency_hz: None,
            note,
        });
    }
    let (mut lo, mut hi) = (lo, hi);
    let mut f = f64::NAN;
    while hi - lo > 0.1 {
        let mid = 0.5 * (lo + hi);
        match hunting_real(a, mid)? {
            Some((re, fr)) if re < 0.0 => {
                lo = mid;
                f = fr;
            }
            Some((_, fr)) => {
                hi = mid;
                f = fr;
            }
            None => {
                return Ok(Critical {
                    speed_m_s: None,
                    frequency_hz: None,
                    note: format!("hunting mode lost at {mid:.2} m/s"),
                })
            }
        }
    }
    Ok(Critical {
        speed_m_s: Some(0.5 * (lo + hi)),
        frequency_hz: Some(f),
        note: "least-damped hunting mode's real part crosses zero".into(),
    })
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
