//! `raildyn slant`: twist tests on the rig (Tables 4.1/4.2, Fig. 4.2).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};

use super::progress::Bars;
use super::wagon::WagonArgs;
use crate::analysis::slant::{run, SlantError, SlantResult, SlantSettings, RIG_SPEED_RANGE};
use crate::analysis::sweep::run::SlantSide;
use crate::error::InputError;
use crate::model::Model;
use crate::report::document::write_artifacts;
use crate::report::slant::SlantComparison;
use crate::track::Side;

/// Slanted side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SideArg {
    /// Right side (wheels i1), as the seed.
    Right,
    /// Left side (wheels i2): mirrors the results.
    Left,
}

/// Flags of `raildyn slant`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which wagon.
    #[command(flatten)]
    pub wagon: WagonArgs,
    /// Actuator speed of the dynamic runs [m/s] (0.001 to 10).
    #[arg(
        long = "rig-speed",
        value_name = "M_S",
        default_value_t = 0.1,
        allow_negative_numbers = true
    )]
    pub rig_speed: f64,
    /// Bogie twist: height difference between the first and the second wheel of the
    /// slanted side over the wheelbase [m] (ORE B 55 / EN 14363: g+·2a+ = 0.0144).
    #[arg(
        long = "bogie-twist",
        value_name = "M",
        default_value_t = 0.0144,
        allow_negative_numbers = true
    )]
    pub bogie_twist: f64,
    /// Share of the bogie twist taken by raising the first wheel; the second wheel is
    /// lowered by the rest (0.5: ±Dz+/2; 0: only the second wheel lowered).
    #[arg(
        long = "bogie-raise-share",
        value_name = "FRACTION",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    pub bogie_raise_share: f64,
    /// Steady lateral acceleration of the Q_anc case [m/s²] (seed tables: 1.0; the
    /// European limit for freight in curves: 0.6).
    #[arg(
        long = "lateral-acceleration",
        value_name = "M_S2",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub lateral_acceleration: f64,
    /// Side of the slants.
    #[arg(long, value_enum, default_value = "right")]
    pub side: SideArg,
    /// Run the slant tests with the rigid frame and the flexible frame at 2, 1 and 0.5
    /// times the estimated twist stiffness, and report wheel 41 against the stiffness
    /// (docs/wagon.md §8).
    #[arg(long = "frame-sweep", conflicts_with_all = ["frame", "frame_torsion", "model"])]
    pub frame_sweep: bool,
    /// The reduced test: dynamic runs at the rig speed only (no Fig. 4.2 speeds), no
    /// doubled reading, no EN 14363 twist, 6 quasi-static steps (a sweep's
    /// `reduced = true`).
    #[arg(long, conflicts_with = "frame_sweep")]
    pub reduced: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write CSV tables and histories and SVG charts into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Run the slant study with progress bars.
pub fn run_study(m: &Model, settings: &SlantSettings) -> Result<SlantResult, SlantError> {
    let bars = Bars::new();
    let pb = bars.bar(&format!("slant {}", m.spec.model.name));
    let mut stage = String::new();
    let r = run(m, settings, &mut |s, f| {
        if s != stage {
            if !stage.is_empty() {
                pb.note(&format!("{stage} finished"));
            }
            stage = s.to_string();
        }
        pb.set(f, s);
    });
    pb.finish();
    r
}

/// Run `raildyn slant`.
pub fn run_cmd(args: Args) -> Result<ExitCode> {
    let (lo, hi) = RIG_SPEED_RANGE;
    if !(args.rig_speed.is_finite() && (lo..=hi).contains(&args.rig_speed)) {
        return Err(InputError::new(
            "<command line>",
            "--rig-speed",
            format!(
                "must be an actuator speed between {lo} and {hi} m/s (the study uses 0.01 to 2), got {}",
                args.rig_speed
            ),
        )
        .into());
    }
    if !(args.bogie_twist.is_finite() && (0.0..=0.1).contains(&args.bogie_twist)) {
        return Err(InputError::new(
            "<command line>",
            "--bogie-twist",
            format!(
                "must be a height difference between 0 and 0.1 m, got {}",
                args.bogie_twist
            ),
        )
        .into());
    }
    if !(args.bogie_raise_share.is_finite() && (0.0..=1.0).contains(&args.bogie_raise_share)) {
        return Err(InputError::new(
            "<command line>",
            "--bogie-raise-share",
            format!("must lie between 0 and 1, got {}", args.bogie_raise_share),
        )
        .into());
    }
    if !(args.lateral_acceleration.is_finite() && args.lateral_acceleration.abs() < 10.0) {
        return Err(InputError::new(
            "<command line>",
            "--lateral-acceleration",
            format!(
                "must be a finite acceleration below 10 m/s², got {}",
                args.lateral_acceleration
            ),
        )
        .into());
    }
    if let Some(dir) = &args.out {
        super::output::check_out(dir, "--out")?;
    }
    // the settings a sweep's `kind = "slant"` point with the same values runs
    let settings = crate::analysis::sweep::run::SlantAnalysis {
        rig_speed_m_s: args.rig_speed,
        lateral_acceleration_m_s2: args.lateral_acceleration,
        bogie_twist_m: args.bogie_twist,
        bogie_raise_share: args.bogie_raise_share,
        side: match args.side {
            SideArg::Right => SlantSide::Right,
            SideArg::Left => SlantSide::Left,
        },
        load: args.wagon.load,
        reduced: args.reduced,
    }
    .settings();
    if args.frame_sweep {
        return run_frame_sweep(&args, &settings);
    }
    let m = args.wagon.load_model()?;
    let r = run_study(&m, &settings)?;
    let cmp = SlantComparison {
        load: args.wagon.load,
        result: &r,
        // the seed's tables hold for the right side, 1 m/s² and the default twist only
        seed: if settings.side == Side::Right
            && (settings.lateral_acceleration - 1.0).abs() < 1e-12
            && (settings.bogie_twist - SlantSettings::default().bogie_twist).abs() < 1e-12
            && (settings.bogie_raise_share - 0.5).abs() < 1e-12
        {
            Some(super::wagon::seed_table(args.wagon.load))
        } else {
            None
        },
    };
    if let Some(dir) = &args.out {
        write_artifacts(dir, &cmp.artifacts())
            .with_context(|| format!("writing results into {}", dir.display()))?;
    }
    if args.json {
        let mut v = cmp.json();
        v["frame"] = match crate::model::flexible_frame::twist_stiffness_of(&m) {
            Some(k) => serde_json::json!({"kind": "flexible", "twist_stiffness_n_m_rad": k}),
            None => serde_json::json!({"kind": "rigid"}),
        };
        super::print_out(&(serde_json::to_string_pretty(&v)? + "\n"))?;
    } else {
        super::print_out(&cmp.text())?;
    }
    // a run that failed or has not settled gives no equilibrium loads: exit 1, said on
    // stderr in every output mode
    for run in &r.runs {
        if let crate::solver::Outcome::Failed { t, element, reason } = &run.outcome {
            eprintln!(
                "raildyn: error: the {} run at {} m/s failed at t = {t:.4} s: {reason}{}",
                run.kind.name(),
                run.speed,
                element
                    .as_ref()
                    .map(|e| format!(" (element `{e}`)"))
                    .unwrap_or_default()
            );
        }
    }
    for run in r.table_runs() {
        if matches!(run.outcome, crate::solver::Outcome::Completed) && !run.settling.settled {
            eprintln!(
                "raildyn: error: the {} run at {} m/s did not settle in its hold (ΣQ off the weight by {:.2e}, drift {}): its loads are not an equilibrium",
                run.kind.name(),
                run.speed,
                run.settling.load_sum_error,
                if run.settling.drift.is_finite() {
                    format!("{:.2e} of Q0", run.settling.drift)
                } else {
                    "not measured".into()
                }
            );
        }
    }
    Ok(if r.completed() && r.settled() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `raildyn slant --frame-sweep`: the slant tests over the frame's twist stiffness.
fn run_frame_sweep(args: &Args, settings: &SlantSettings) -> Result<ExitCode> {
    use crate::analysis::frame_sweep::run_sweep;
    use crate::report::frame_sweep::FrameSweepReport;
    let bars = Bars::new();
    let load = args.wagon.load.name();
    let pb = bars.bar(&format!("frame sweep {load}"));
    let sweep = run_sweep(load, settings, &mut |s, f| pb.set(f, s))?;
    pb.finish();
    let rep = FrameSweepReport { sweep: &sweep };
    if let Some(dir) = &args.out {
        write_artifacts(dir, &rep.artifacts())
            .with_context(|| format!("writing results into {}", dir.display()))?;
    }
    if args.json {
        super::print_out(&(serde_json::to_string_pretty(&rep.json())? + "\n"))?;
    } else {
        super::print_out(&rep.text())?;
    }
    let ok = sweep
        .points
        .iter()
        .all(|p| p.result.completed() && p.result.settled());
    if !ok {
        eprintln!("raildyn: error: a slant run of the sweep failed or did not settle: its loads are not an equilibrium (see --json)");
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
