//! `raildyn stability`: the critical speed of the vehicle by transient runs after the
//! scenario's lateral impulse (`docs/stability.md` §1).

use std::process::ExitCode;

use anyhow::Result;

use super::run::{scenario_for, Args as RunArgs, ContactArg};
use super::wagon::Load;
use crate::analysis::stability::{scenario_critical_speed, DecayCriterion, SearchSettings};
use crate::error::InputError;

/// Flags of `raildyn stability`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (default: the embedded `y25_<load>_straight`, with its impulse).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<std::path::PathBuf>,
    /// Load case of the embedded default scenario.
    #[arg(long, value_enum, default_value = "tare")]
    pub load: Load,
    /// Vehicle model file instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    pub model: Option<std::path::PathBuf>,
    /// Contact level instead of the scenario's.
    #[arg(long, value_enum)]
    pub contact: Option<ContactArg>,
    /// Simulated time of each run [s].
    #[arg(
        long,
        value_name = "S",
        default_value_t = 6.0,
        allow_negative_numbers = true
    )]
    pub duration: f64,
    /// Speed range of the search [m/s].
    #[arg(long, num_args = 2, value_names = ["V_MIN", "V_MAX"], default_values_t = [5.0, 60.0], allow_negative_numbers = true)]
    pub range: Vec<f64>,
    /// First speed and bracketing step [m/s].
    #[arg(long, num_args = 2, value_names = ["V_START", "STEP"], default_values_t = [20.0, 5.0], allow_negative_numbers = true)]
    pub start: Vec<f64>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

const CLI: &str = "<command line>";

/// Run `raildyn stability`.
pub fn run_cmd(a: Args) -> Result<ExitCode> {
    let (lo, hi) = (a.range[0], a.range[1]);
    if !(lo.is_finite()
        && hi.is_finite()
        && 0.0 < lo
        && lo < hi
        && hi <= crate::scenario::MAX_SPEED)
    {
        return Err(InputError::new(
            CLI,
            "--range",
            format!(
                "need 0 < V_MIN < V_MAX ≤ {} m/s, got {lo} {hi}",
                crate::scenario::MAX_SPEED
            ),
        )
        .into());
    }
    let (v0, step) = (a.start[0], a.start[1]);
    if !(v0.is_finite() && step.is_finite() && step > 0.0 && (lo..=hi).contains(&v0)) {
        return Err(InputError::new(
            CLI,
            "--start",
            format!("need V_MIN ≤ V_START ≤ V_MAX and STEP > 0, got {v0} {step}"),
        )
        .into());
    }
    if !(a.duration.is_finite() && a.duration > 0.5 && a.duration <= 600.0) {
        return Err(InputError::new(
            CLI,
            "--duration",
            format!("must be in (0.5, 600] s, got {}", a.duration),
        )
        .into());
    }
    let ra = RunArgs {
        scenario: a.scenario.clone(),
        load: a.load,
        model: a.model.clone(),
        speed: None,
        contact: a.contact,
        duration: Some(a.duration),
        json: false,
        out: None,
    };
    let s = scenario_for(&ra)?;
    let st = SearchSettings {
        wheelset: s.impulse.as_ref().map(|i| i.wheelset).unwrap_or(1),
        duration: a.duration,
        range: (lo, hi),
        start: v0,
        step,
        tolerance: 0.25,
        criterion: DecayCriterion::default(),
    };
    let bars = super::progress::Bars::new();
    let pb = bars.bar("critical speed");
    let mut runs = 0u64;
    let found = scenario_critical_speed(&s, &st, &mut |_, _| {
        runs += 1;
        pb.set_position((runs * 60).min(1000));
    });
    pb.finish_and_clear();
    let found = found.map_err(|e| anyhow::anyhow!("critical-speed search failed: {e}"))?;
    if a.json {
        let j = serde_json::json!({ "scenario": s.name, "settings": st, "search": found });
        super::print_out(&(serde_json::to_string_pretty(&j)? + "\n"))?;
    } else {
        let mut t = format!(
            "{}: critical speed {:.2} m/s (stable at {:.2}, unstable at {:.2})\n",
            s.name, found.critical_speed, found.bracket.0, found.bracket.1
        );
        t += "  V [m/s]  verdict   decay [1/km]  peak mm  final mm  f [Hz]  wavelength m\n";
        for (v, m) in &found.runs {
            t += &format!(
                "{v:>9.3}  {:<8} {:>12.3} {:>8.3} {:>9.3} {:>7.3} {:>13.2}\n",
                if m.stable { "stable" } else { "unstable" },
                m.decay_rate_per_m * 1e3,
                m.peak_amplitude_m * 1e3,
                m.final_amplitude_m * 1e3,
                m.frequency_hz,
                m.wavelength_m
            );
        }
        super::print_out(&t)?;
    }
    Ok(ExitCode::SUCCESS)
}
