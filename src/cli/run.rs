//! `raildyn run`: a vehicle running on track from a scenario (`docs/running.md`).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use super::progress::Bars;
use crate::analysis::running::{run, RunError, RunResult};
use crate::analysis::LoadCase;
use crate::error::InputError;
use crate::report::document::{write_artifacts, Artifact};
use crate::report::plot::{Chart, Series};
use crate::scenario::{self, Scenario, MAX_DURATION, MAX_SPEED, MIN_DURATION};
use crate::track::frame::SpeedProfile;

/// Contact level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ContactArg {
    /// Linear conical geometry, Kalker's linear creep.
    Linear,
    /// Equivalent conicity, saturated creep, flange stop.
    Conicity,
    /// Tabulated wheel/rail profiles.
    Profile,
}

impl ContactArg {
    /// The level's name in a scenario file.
    pub(crate) fn name(self) -> &'static str {
        match self {
            ContactArg::Linear => "linear",
            ContactArg::Conicity => "conicity",
            ContactArg::Profile => "profile",
        }
    }
}

/// Flags of `raildyn run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (default: the embedded `y25_<load>_straight`).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Load case of the embedded default scenario (ignored with --scenario).
    #[arg(long, value_enum, default_value = "tare")]
    pub load: LoadCase,
    /// Vehicle model file instead of the scenario's.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Constant speed instead of the scenario's [m/s].
    #[arg(long, value_name = "M_S", allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Contact level instead of the scenario's.
    #[arg(long, value_enum)]
    pub contact: Option<ContactArg>,
    /// Simulated time instead of the scenario's [s].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Also write CSV time histories and SVG charts into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

const CLI: &str = "<command line>";

/// The scenario the flags name, with their overrides applied, checked completely: its
/// fields, and the vehicle with the scenario's contact composed and assembled as a run
/// assembles it (so that a bad contact, a vehicle without wheelsets or a missing profile
/// is bad input before any run, for every command that runs the scenario).
pub fn scenario_for(args: &Args) -> Result<Scenario> {
    scenario_named(args, &format!("y25_{}_straight", args.load.name()))
}

/// [`scenario_for`] with `embedded` as the scenario when `--scenario` is not given.
pub fn scenario_named(args: &Args, embedded: &str) -> Result<Scenario> {
    if let Some(v) = args.speed {
        if !(v.is_finite() && v > 0.0 && v <= MAX_SPEED) {
            return Err(InputError::new(
                CLI,
                "--speed",
                format!(
                    "must be a speed within (0, {MAX_SPEED}] m/s, got {}",
                    super::fmt_num(v)
                ),
            )
            .into());
        }
    }
    if let Some(d) = args.duration {
        if !(d.is_finite() && (MIN_DURATION..=MAX_DURATION).contains(&d)) {
            return Err(InputError::new(
                CLI,
                "--duration",
                format!(
                    "must be a time within [{MIN_DURATION}, {MAX_DURATION}] s, got {}",
                    super::fmt_num(d)
                ),
            )
            .into());
        }
    }
    let mut s = match &args.scenario {
        Some(p) => scenario::load(p)?,
        None => scenario::embedded(embedded)?,
    };
    if let Some(m) = &args.model {
        s.vehicle = crate::model::load(m)?;
    }
    if let Some(v) = args.speed {
        // a constant speed replaces a stepwise programme, whose measurement goes with it
        s.speed = SpeedProfile::Constant { speed: v };
        s.programme = None;
    }
    if let Some(d) = args.duration {
        s.duration = d;
    }
    if let Some(c) = args.contact {
        s.contact.set_level(c.name());
    }
    s.validate()?;
    crate::analysis::running::build(&s)?;
    Ok(s)
}

/// Run `raildyn run`.
pub fn run_cmd(args: Args) -> Result<ExitCode> {
    if let Some(dir) = &args.out {
        super::output::check_out(dir, "--out")?;
    }
    let s = scenario_for(&args)?;
    let bars = Bars::new();
    let pb = bars.bar(&format!("run {}", s.name));
    let d = s.duration;
    let r = run(&s, &mut |t| pb.set_fraction(t / d));
    pb.finish();
    let r = match r {
        Ok(r) => r,
        Err(RunError::Input(e)) => return Err(e.into()),
        Err(e) => return Err(anyhow::anyhow!(e)),
    };
    if let Some(dir) = &args.out {
        write_artifacts(dir, &artifacts(&r)?)
            .with_context(|| format!("writing results into {}", dir.display()))?;
    }
    if args.json {
        super::print_out(&(serde_json::to_string_pretty(&r)? + "\n"))?;
    } else {
        super::print_out(&text(&r))?;
    }
    if let Some(f) = &r.failure {
        let _ = writeln_err(&format!(
            "raildyn: error: the run failed at t = {:.4} s, s = {:.2} m: {}{}",
            f.t,
            f.s,
            f.reason,
            if args.out.is_some() {
                " (histories up to there written)"
            } else {
                ""
            }
        ));
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// The real-time factor (simulated time over wall time) in words.
pub fn real_time_text(factor: f64) -> String {
    if factor >= 1.0 {
        format!("{factor:.2}× faster than real time")
    } else if factor > 0.0 {
        format!("{:.2}× slower than real time", 1.0 / factor)
    } else {
        "no simulated time".to_string()
    }
}

fn writeln_err(s: &str) -> std::io::Result<()> {
    use std::io::Write;
    writeln!(std::io::stderr(), "{s}")
}

/// The human summary.
pub fn text(r: &RunResult) -> String {
    let mut s = format!(
        "{} — {} on {} at {:.2} m/s, contact {}\n",
        r.scenario, r.vehicle, r.track, r.speed_m_s, r.contact_level
    );
    s += &format!(
        "simulated {:.3} of {:.3} s: {}; {} steps, wall {:.2} s ({})\n",
        r.duration_s,
        r.requested_duration_s,
        r.outcome,
        r.steps,
        r.wall_s,
        real_time_text(r.real_time_factor)
    );
    s += &format!(
        "static ΣQ {:.1} kN, weight {:.1} kN\n",
        r.static_sum_q_n / 1e3,
        r.weight_n / 1e3
    );
    s += "wheelset  max|y| mm  max|yaw| mrad  final |y| mm  max|ΣY| kN\n";
    for w in &r.wheelsets {
        s += &format!(
            "{:>8}  {:>9.3}  {:>13.3}  {:>12.3}  {:>10.2}\n",
            w.index,
            w.max_abs_y_m * 1e3,
            w.max_abs_yaw_rad * 1e3,
            w.final_amplitude_m * 1e3,
            w.max_abs_sum_y_n / 1e3
        );
    }
    s += "wheel  max Q kN  max|Y| kN  max|Y/Q|\n";
    for w in &r.wheels {
        s += &format!(
            "{:>5}  {:>8.2}  {:>9.2}  {:>8.3}\n",
            w.name,
            w.max_q_n / 1e3,
            w.max_y_n / 1e3,
            w.max_y_over_q
        );
    }
    if let Some(p) = &r.programme {
        s += &format!(
            "speed programme over the end of each dwell, {} (cycle: amplitude ≥ {:.2} mm, not decaying)\n",
            match p.wheelset {
                Some(w) => format!("wheelset {w}"),
                None => "the wheelset of largest amplitude".to_string(),
            },
            p.amplitude_threshold_m * 1e3
        );
        s += "  V m/s  wheelset  amplitude mm  offset mm  f Hz  growth  cycle\n";
        for d in &p.dwells {
            s += &format!(
                "{:>7.2}  {:>8}  {:>12.3}  {:>9.3}  {:>4.2}  {:>6.2}  {}\n",
                d.speed_m_s,
                d.wheelset,
                d.amplitude_m * 1e3,
                d.offset_m * 1e3,
                d.frequency_hz,
                d.growth,
                if d.cycle { "yes" } else { "no" }
            );
        }
        s += &format!("{}\n", p.note);
    }
    if let Some(f) = &r.failure {
        s += &format!(
            "stopped at t = {:.4} s, s = {:.2} m: {}\n",
            f.t, f.s, f.reason
        );
    }
    s
}

/// The bifurcation diagram of a speed programme: `programme.csv` and its chart.
fn programme_artifacts(r: &RunResult) -> Result<Vec<Artifact>> {
    let Some(p) = &r.programme else {
        return Ok(Vec::new());
    };
    let mut csv = String::from(
        "speed_m_s,wheelset,window_start_s,window_end_s,amplitude_m,offset_m,frequency_hz,growth,cycle\n",
    );
    for d in &p.dwells {
        csv += &format!(
            "{},{},{},{},{:.9e},{:.9e},{:.6e},{:.6e},{}\n",
            d.speed_m_s,
            d.wheelset,
            d.window_s.0,
            d.window_s.1,
            d.amplitude_m,
            d.offset_m,
            d.frequency_hz,
            d.growth,
            u8::from(d.cycle)
        );
    }
    let pts = |cycle: bool| -> Vec<(f64, f64)> {
        p.dwells
            .iter()
            .filter(|d| d.cycle == cycle && d.amplitude_m.is_finite())
            .map(|d| (d.speed_m_s, d.amplitude_m * 1e3))
            .collect()
    };
    let c = Chart::new(
        "bifurcation diagram",
        "speed V [m/s]",
        "limit-cycle amplitude [mm]",
    )
    .with(Series::points("limit cycle", pts(true)))
    .with(Series::points("no cycle", pts(false)));
    Ok(vec![
        Artifact::text("programme.csv".to_string(), csv),
        Artifact::text("bifurcation_diagram.svg".to_string(), c.to_svg()?),
    ])
}

/// CSV histories and SVG charts against distance.
pub fn artifacts(r: &RunResult) -> Result<Vec<Artifact>> {
    let mut out: Vec<Artifact> = r
        .histories
        .iter()
        .map(|h| Artifact::text(format!("{}.csv", h.name), h.csv()))
        .collect();
    let chart = |title: &str,
                 y_label: &str,
                 group: &str,
                 pick: &dyn Fn(&str) -> Option<String>,
                 scale: f64|
     -> Result<Option<Artifact>> {
        let Some(h) = r.history(group) else {
            return Ok(None);
        };
        let s = h.column(1);
        let mut c = Chart::new(title, "distance s [m]", y_label);
        for (k, name) in h.columns.iter().enumerate().skip(2) {
            if let Some(label) = pick(name) {
                let pts = s
                    .iter()
                    .zip(h.column(k))
                    .map(|(&x, v)| (x, v * scale))
                    .collect();
                c = c.with(Series::line(label, pts));
            }
        }
        Ok(Some(Artifact::text(
            format!("{}.svg", title_file(title)),
            c.to_svg()?,
        )))
    };
    let between = |name: &str, pre: &str, post: &str| -> Option<String> {
        name.strip_prefix(pre)?
            .strip_suffix(post)
            .map(str::to_string)
    };
    let charts = [
        chart(
            "wheelset lateral displacement",
            "y [mm]",
            "wheelsets",
            &|n| between(n, "y", "_m").map(|i| format!("wheelset {i}")),
            1e3,
        )?,
        chart(
            "wheelset yaw",
            "ψ [mrad]",
            "wheelsets",
            &|n| between(n, "yaw", "_rad").map(|i| format!("wheelset {i}")),
            1e3,
        )?,
        chart(
            "track-shifting force",
            "ΣY [kN]",
            "wheelsets",
            &|n| between(n, "sum_y", "_n").map(|i| format!("wheelset {i}")),
            1e-3,
        )?,
        chart(
            "derailment quotient",
            "Y/Q [-]",
            "wheels",
            &|n| between(n, "y_over_q", "").map(|i| format!("wheel {i}")),
            1.0,
        )?,
    ];
    out.extend(charts.into_iter().flatten());
    out.extend(programme_artifacts(r)?);
    Ok(out)
}

fn title_file(title: &str) -> String {
    title.replace(' ', "_").replace(['[', ']'], "")
}
