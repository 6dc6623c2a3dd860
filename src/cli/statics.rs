//! `raildyn static`: static equilibrium on the level rig, wheel loads Q0.

use std::process::ExitCode;

use anyhow::Result;
use serde_json::json;

use super::wagon::WagonArgs;
use crate::analysis::statics::static_loads;
use crate::analysis::LoadCase;
use crate::report::document::{sig, Table};
use crate::track::RigSettings;

/// Flags of `raildyn static`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which wagon.
    #[command(flatten)]
    pub wagon: WagonArgs,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Relative tolerance within which a model's weight identifies a seed load case.
pub const LOAD_CASE_MATCH: f64 = 0.05;

/// The seed load case whose eight wheel loads Q0 sum to `weight` [N] within
/// [`LOAD_CASE_MATCH`], if any: a model file carries its load case in its masses.
pub fn load_case_of_weight(weight: f64) -> Option<LoadCase> {
    LoadCase::ALL.into_iter().find(|l| {
        let total: f64 = super::wagon::seed_table(*l).q0_kn.iter().sum::<f64>() * 1000.0;
        ((weight - total) / total).abs() <= LOAD_CASE_MATCH
    })
}

/// Run `raildyn static`.
pub fn run_cmd(args: Args) -> Result<ExitCode> {
    let m = args.wagon.load_model()?;
    let s = static_loads(&m, &RigSettings::default())?;
    // The embedded wagon is the --load case; a model file is compared with the seed table
    // its weight belongs to (or with none).
    let case = if args.wagon.model.is_some() {
        load_case_of_weight(s.weight)
    } else {
        Some(args.wagon.load)
    };
    let case_name = case.map_or(
        "model file (weight matches no seed load case)",
        LoadCase::name,
    );
    let seed_q0 = case.map(|c| super::wagon::seed_table(c).q0_kn[0] * 1000.0);
    if args.json {
        let mut v = json!({
            "load": case_name, "model": s.model, "source": s.source,
            "wheels": s.wheels, "q0_n": s.q0,
            "sum_n": s.sum, "weight_n": s.weight, "relative_error": s.relative_error,
            "solver": s.info,
        });
        if let Some(q) = seed_q0 {
            v["seed_q0_n"] = json!(q);
        }
        super::print_out(&(serde_json::to_string_pretty(&v)? + "\n"))?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut header = vec!["quantity".to_string()];
    header.extend(s.wheels.iter().cloned());
    let hdr: Vec<&str> = header.iter().map(|x| x.as_str()).collect();
    let mut t = Table::new(&hdr);
    let mut row = vec!["Q0 [kN]".to_string()];
    row.extend(s.q0.iter().map(|q| sig(q / 1000.0, 6)));
    t.row(row);
    if let Some(seed_q0) = seed_q0 {
        let mut row = vec!["vs seed Q0".to_string()];
        row.extend(
            s.q0.iter()
                .map(|q| format!("{:+.3} %", 100.0 * (q - seed_q0) / seed_q0)),
        );
        t.row(row);
    }
    let seed_line = match (case, seed_q0) {
        (Some(c), Some(q)) => format!(
            "seed Q0 = {:.3} kN (Table {})\n",
            q / 1000.0,
            if c == LoadCase::Tare { "4.1" } else { "4.2" }
        ),
        _ => "no seed comparison: the model's weight matches neither the tare nor the laden case of Tables 4.1/4.2\n".into(),
    };
    let text = format!(
        "Static wheel loads on the level rig, {} ({})\n\n{}\nΣQ = {:.3} kN, weight m·g = {:.3} kN, relative difference {:.2e}\n{seed_line}",
        case_name,
        s.model,
        t.text(),
        s.sum / 1000.0,
        s.weight / 1000.0,
        s.relative_error,
    );
    super::print_out(&text)?;
    Ok(ExitCode::SUCCESS)
}
