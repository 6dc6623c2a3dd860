//! Command-line front end: parses flags, wires the stages together, prints results.
//!
//! Exit codes: 0 success (and broken pipe), 2 bad input (any [`crate::error::InputError`]
//! in the error chain; clap usage errors also exit 2), 1 a valid run that failed.

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod axlebox;
mod cache;
mod conicity;
mod contact_table;
mod creep;
mod curving;
mod eigen;
mod output;
mod progress;
mod report;
mod run;
mod slant;
mod stability;
mod statics;
mod sweep;
mod twist_derailment;
mod wagon;

pub(crate) use crate::output::explain_nulls;

/// True when an error chain contains bad user input (exit code 2): an input error itself
/// or a library error that wraps one.
pub fn is_input_error(err: &anyhow::Error) -> bool {
    use crate::error::{InputError, InputErrors};
    err.chain().any(|e| {
        e.is::<InputError>()
            || e.is::<InputErrors>()
            || e.downcast_ref::<crate::Error>()
                .is_some_and(crate::Error::is_input)
    })
}

/// raildyn: railway vehicle dynamics, from friction dampers to wheel-rail contact.
#[derive(Debug, Parser)]
#[command(name = "raildyn", version, about, long_about = None)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The studies and tools raildyn offers.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run every study on the embedded Y25 data and write report/index.html.
    #[command(after_help = "Examples:
  raildyn report                               every study, into report/
  raildyn report --out r --stability study/    with a stability study's tables")]
    Report(report::Args),
    /// Axle-box free-response tests: detailed vs equivalent Lenoir-link model (seed Tables 3.1/3.2).
    #[command(after_help = "Examples:
  raildyn axlebox                              both models, tare
  raildyn axlebox --load laden --json --out ax/
  raildyn axlebox --study studies/axlebox_detailed.toml")]
    Axlebox(axlebox::Args),
    /// Static equilibrium of the wagon on the level rig: wheel loads Q0.
    #[command(after_help = "Examples:
  raildyn static --load laden
  raildyn static --model my_wagon.toml --json")]
    Static(statics::Args),
    /// Slant (twist) tests on the rig: Tables 4.1/4.2 and Fig. 4.2.
    #[command(after_help = "Examples:
  raildyn slant --load laden --out slant/      tables, histories and charts
  raildyn slant --rig-speed 0.5 --side left --json")]
    Slant(slant::Args),
    /// Run a vehicle on track from a scenario: histories, Q, Y, Y/Q, derailment stop.
    #[command(after_help = "Examples:
  raildyn run                                  the embedded tare scenario, 2 s
  raildyn run --load laden --speed 30 --duration 5 --out run/
  raildyn run --scenario my.toml --contact profile --json")]
    Run(run::Args),
    /// Critical speed by transient runs after the lateral impulse (bracket and bisect).
    #[command(after_help = stability::EXAMPLES)]
    Stability(stability::Args),
    /// Run a sweep file: its points (or one shard of them), each written as it finishes.
    #[command(after_help = sweep::EXAMPLES)]
    Sweep(sweep::Args),
    /// Combine the shards of a sweep (`sweep FILE --shard K/N`) or of a stability study
    /// (`stability --study --shard K/N`), refusing incomplete or mixed sets.
    #[command(after_help = stability::MERGE_EXAMPLES)]
    Merge(stability::MergeArgs),
    /// Curving through the study's curves at anc: Y/Q, ΣY against Prud'homme, wheelset yaw.
    #[command(after_help = curving::EXAMPLES)]
    Curving(curving::Args),
    /// Derailment on twisted track: a tight curve with a cant ramp, Y/Q against Nadal.
    #[command(after_help = twist_derailment::EXAMPLES)]
    TwistDerailment(twist_derailment::Args),
    /// Eigenvalues of the vehicle on straight track at a speed; the linear critical speed.
    #[command(after_help = eigen::EXAMPLES)]
    Eigen(eigen::Args),
    /// Equivalent conicity (EN 15302) of a wheel/rail profile pair, with Δr(y) tables.
    #[command(after_help = "Examples:
  raildyn conicity                             S1002 on UIC60 1:40
  raildyn conicity --wheel worn.prw --rail UIC60 --json
  raildyn conicity --wheel w.dat --inclination none --no-roll --out conicity/")]
    Conicity(conicity::Args),
    /// Contact table of a profile pair written as a file (raildyn's format or RSGEO), or an RSGEO table converted.
    ContactTable(contact_table::Args),
    /// Creep forces of one contact ellipse (Kalker linear, FASTSIM, saturation laws).
    #[command(after_help = "Examples:
  raildyn creep --a 6 --b 4 --n 80000 --xi 0.001 --eta 0 --phi 0
  raildyn creep --a 6 --b 4 --n 80000 --xi 0 --eta 0.002 --phi 0.5 --method polach --json")]
    Creep(creep::Args),
    /// The disk cache of built contact and FASTSIM tables: its directory, entries, clearing.
    #[command(after_help = "Examples:
  raildyn cache                                where the cache is
  raildyn cache list                           its entries
  raildyn cache clear                          remove them (rebuilt when next needed)

RAILDYN_CACHE_DIR sets the directory (default $XDG_CACHE_HOME/raildyn or ~/.cache/raildyn);
RAILDYN_CACHE=off builds every table in the process.")]
    Cache(cache::Args),
}

/// Run the program and map the outcome to an exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(err) => {
            if is_broken_pipe(&err) {
                return ExitCode::SUCCESS;
            }
            // every message, whatever built it, with long numbers in exponent form
            let text = crate::error::readable_numbers(&format!("{err:#}"));
            let _ = writeln!(std::io::stderr(), "raildyn: error: {text}");
            if is_input_error(&err) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

/// Dispatch a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Report(a) => report::run_cmd(a),
        Command::Axlebox(a) => axlebox::run_cmd(a),
        Command::Static(a) => statics::run_cmd(a),
        Command::Slant(a) => slant::run_cmd(a),
        Command::Run(a) => run::run_cmd(a),
        Command::Eigen(a) => eigen::run_cmd(a),
        Command::Curving(a) => curving::run_cmd(a),
        Command::TwistDerailment(a) => twist_derailment::run_cmd(a),
        Command::Stability(a) => stability::run_cmd(a),
        Command::Sweep(a) => sweep::run_cmd(a),
        Command::Merge(a) => stability::merge_cmd(a),
        Command::Conicity(a) => conicity::run(a),
        Command::ContactTable(a) => contact_table::run(a),
        Command::Creep(a) => creep::run(a),
        Command::Cache(a) => cache::run(a),
    }
}

fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Integration method flag (`--method`), the names of a scenario's `[solver] method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum MethodArg {
    /// Variable-order BDF (NDF).
    Bdf,
    /// Four-stage third-order L-stable ESDIRK.
    Esdirk34,
    /// TR-BDF2, second order.
    TrBdf2,
}

impl From<MethodArg> for crate::solver::Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Bdf => Self::Bdf,
            MethodArg::Esdirk34 => Self::Esdirk34,
            MethodArg::TrBdf2 => Self::TrBdf2,
        }
    }
}

pub(crate) use crate::error::fmt_num;

/// The study runners' scenario of a load case, from the scenarios prepared (and checked)
/// before the parallel runs.
pub(crate) fn scenario_lookup<'a>(
    bases: &'a [(&'static str, crate::scenario::Scenario)],
) -> impl Fn(&str) -> crate::Result<crate::scenario::Scenario> + Sync + 'a {
    move |load| {
        bases
            .iter()
            .find(|(l, _)| *l == load)
            .map(|(_, s)| s.clone())
            .ok_or_else(|| {
                crate::Error::analysis("scenario lookup", format!("no scenario for {load}"))
            })
    }
}

/// Write text to stdout, turning a closed pipe into an error the caller maps to exit 0.
pub(crate) fn print_out(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

/// Markdown reference of every flag of every command, generated from the clap definition
/// (README.md embeds it between `<!-- flags:begin -->` and `<!-- flags:end -->`; a test
/// checks that it is current).
pub fn flags_markdown() -> String {
    use clap::CommandFactory;
    let mut cli = Cli::command();
    cli.build();
    let mut md = String::new();
    for sub in cli.get_subcommands() {
        md += &format!("### `raildyn {}`\n\n", sub.get_name());
        if let Some(about) = sub.get_about() {
            md += &format!("{about}\n\n");
        }
        md += "| flag | default | meaning |\n|---|---|---|\n";
        for arg in sub.get_arguments() {
            let id = arg.get_id().as_str();
            if id == "help" || id == "version" {
                continue;
            }
            let name = match arg.get_long() {
                Some(l) => format!("--{l}"),
                None => id.to_owned(),
            };
            let takes_value = arg.get_num_args().is_some_and(|n| n.takes_values())
                && !matches!(arg.get_action(), clap::ArgAction::SetTrue);
            let value = if takes_value {
                let possible: Vec<String> = arg
                    .get_possible_values()
                    .iter()
                    .map(|p| p.get_name().to_owned())
                    .collect();
                if !possible.is_empty() {
                    format!(" {}", possible.join("\\|"))
                } else {
                    let names = arg
                        .get_value_names()
                        .map(|v| {
                            v.iter()
                                .map(|s| s.to_string())
                                .collect::<Vec<_>>()
                                .join(" ")
                        })
                        .unwrap_or_else(|| id.to_uppercase());
                    format!(" {names}")
                }
            } else {
                String::new()
            };
            let required = if arg.is_required_set() {
                " (required)"
            } else {
                ""
            };
            let repeat = if matches!(arg.get_action(), clap::ArgAction::Append) {
                " (repeatable)"
            } else {
                ""
            };
            let default: Vec<String> = arg
                .get_default_values()
                .iter()
                .map(|v| v.to_string_lossy().into_owned())
                .collect();
            let flag_only = matches!(arg.get_action(), clap::ArgAction::SetTrue);
            let default = if default.is_empty() || flag_only {
                "—".to_owned()
            } else {
                format!("`{}`", default.join(" "))
            };
            let help = arg
                .get_long_help()
                .or_else(|| arg.get_help())
                .map(|h| h.to_string().replace('\n', " ").replace('|', "\\|"))
                .unwrap_or_default();
            md += &format!("| `{name}{value}`{required}{repeat} | {default} | {help} |\n");
        }
        md += "\n";
    }
    md
}

#[cfg(test)]
mod tests {
    use super::is_input_error;
    use crate::analysis::running::RunError;
    use crate::error::{InputError, InputErrors};

    /// Catches bad input that would exit with 1 instead of 2 once it travels inside the
    /// library's error (directly, wrapped by a run error, or under added context), and a
    /// solver failure that would count as bad input.
    #[test]
    fn wrapped_input_errors_exit_as_bad_input() {
        let input = InputError::new("m.toml", "body[2].mass", "must be positive, got -3");
        let plain: anyhow::Error = input.clone().into();
        assert!(is_input_error(&plain.context("loading model")));
        let lib: anyhow::Error = crate::Error::from(input.clone()).into();
        assert!(is_input_error(&lib.context("running")));
        let run: anyhow::Error =
            crate::Error::from(RunError::Input(InputErrors(vec![input]))).into();
        assert!(is_input_error(&run));
        let solve: anyhow::Error = crate::Error::from(crate::solver::SolveError {
            t: 0.5,
            element: None,
            reason: "step size too small".into(),
        })
        .into();
        assert!(!is_input_error(&solve));
        assert!(!is_input_error(&anyhow::anyhow!("solver diverged")));
    }
}
