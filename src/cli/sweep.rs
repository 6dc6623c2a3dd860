//! `raildyn sweep`: the points of a sweep file (or one shard of them) computed in
//! parallel, each written as it finishes; `--resume` finishes a stopped shard.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use rayon::prelude::*;

use crate::analysis::sweep::{self, results};
use crate::error::InputError;

/// Flags of `raildyn sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The sweep file (TOML; `docs/sweeps.md`).
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Compute shard K of N only: every N-th distinct point from the K-th (then `raildyn merge`).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Output directory: sweep.json and points.jsonl (one line per finished point), and
    /// for an unsharded sweep also results.json, points.csv, tables.md and chart.svg.
    #[arg(long, value_name = "DIR", required_unless_present = "dry_run")]
    pub out: Option<PathBuf>,
    /// Finish the shard already in --out: compute only the points it has no result for.
    #[arg(long)]
    pub resume: bool,
    /// Check the sweep file and list its points (hash, values, shard), computing nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Print the merged results as one JSON object (unsharded sweeps).
    #[arg(long)]
    pub json: bool,
}

/// Examples shown by `raildyn sweep --help`.
pub const EXAMPLES: &str = "Examples:
  raildyn sweep sweeps/sidebearer_mu_speed.toml --out mu_speed/
  raildyn sweep my_sweep.toml --shard 2/4 --out shard2/     one quarter (then `raildyn merge`)
  raildyn sweep my_sweep.toml --shard 2/4 --out shard2/ --resume   finish a stopped shard";

/// Run `raildyn sweep`.
pub fn run_cmd(a: Args) -> Result<ExitCode> {
    if let Some(dir) = &a.out {
        super::output::check_out(dir, "--out")?;
    }
    let (k, n) = match &a.shard {
        Some(s) => super::stability::parse_shard(s)?,
        None => (1, 1),
    };
    let sw = sweep::load(&a.file)?;
    if a.dry_run {
        return dry_run(&sw, k, n);
    }
    let shard = results::ShardId { k, n };
    let Some(dir) = &a.out else {
        return Err(InputError::new("<command line>", "--out", "is needed to run a sweep").into());
    };
    let out_name = dir.display().to_string();
    let existing = dir.join(results::MANIFEST).is_file();
    let (manifest, done, keep) = if existing {
        let m = results::read_manifest(dir)?;
        if !a.resume {
            return Err(InputError::new(
                &out_name,
                "--out",
                format!(
                    "holds shard {}/{} of sweep `{}` already: add --resume to finish it, or give another --out",
                    m.shard.k, m.shard.n, m.sweep
                ),
            )
            .into());
        }
        let now = results::manifest(&sw, shard);
        let why = if m.sweep_hash != sw.hash {
            Some(format!(
                "holds sweep `{}` (hash {}), not `{}` (hash {}) of {}",
                m.sweep,
                crate::error::short_id(&m.sweep_hash),
                sw.name,
                crate::error::short_id(&sw.hash),
                a.file.display()
            ))
        } else if m.shard != shard {
            Some(format!(
                "holds shard {}/{}, not {k}/{n}",
                m.shard.k, m.shard.n
            ))
        } else if m.raildyn != now.raildyn || m.commit != now.commit {
            Some(format!(
                "was run by raildyn {} (commit {}): resume it with that build, or start again in another --out",
                m.raildyn,
                m.commit.as_deref().unwrap_or("unknown")
            ))
        } else {
            None
        };
        if let Some(why) = why {
            return Err(InputError::new(&out_name, "--resume", why).into());
        }
        let (recs, keep) = results::read_records(dir)?;
        (m, recs, keep)
    } else {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("creating {}: {e}", dir.display()))?;
        let m = results::manifest(&sw, shard);
        results::write_manifest(dir, &m).map_err(|e| {
            anyhow::anyhow!("writing {}: {e}", dir.join(results::MANIFEST).display())
        })?;
        (m, Default::default(), 0)
    };
    let writer = results::RecordWriter::open(dir, keep)
        .map_err(|e| anyhow::anyhow!("opening {}: {e}", dir.join(results::POINTS).display()))?;
    let mine = sw.shard(k, n);
    let todo: Vec<&sweep::Point> = mine
        .iter()
        .copied()
        .filter(|p| !done.contains_key(&p.hash))
        .collect();
    let earlier = mine.len() - todo.len();
    eprintln!(
        "raildyn: sweep `{}`: {} points ({} distinct), shard {k}/{n}: {} points, {} to compute{}",
        sw.name,
        sw.points.len(),
        sw.unique_hashes().len(),
        mine.len(),
        todo.len(),
        if earlier > 0 {
            format!(", {earlier} done by an earlier run")
        } else {
            String::new()
        }
    );
    let bars = super::progress::Bars::new();
    let pb = bars.cases(&format!("sweep {}", sw.name), todo.len());
    let failures: Vec<String> = todo
        .par_iter()
        .map(|p| -> Result<Option<String>> {
            let clock = std::time::Instant::now();
            let outcome = match sw.scenario(p) {
                Ok(s) => sweep::run::run_point(&s, &sw.analysis),
                Err(e) => sweep::run::Outcome {
                    status: "failed".into(),
                    result: serde_json::json!({ "error": e.to_string() }),
                },
            };
            let rec = results::Record {
                hash: p.hash.clone(),
                status: outcome.status.clone(),
                result: outcome.result,
                wall_s: clock.elapsed().as_secs_f64(),
                finished_utc: results::now_utc(),
            };
            writer.append(&rec).map_err(|e| {
                anyhow::anyhow!("writing {}: {e}", dir.join(results::POINTS).display())
            })?;
            let values: Vec<String> = p.values.iter().map(|(c, v)| format!("{c} = {v}")).collect();
            pb.done(&format!(
                "point {} ({}): {}",
                p.index,
                values.join(", "),
                rec.status
            ));
            Ok((rec.status != "ok").then(|| {
                format!(
                    "point {}: {}",
                    p.index,
                    rec.result
                        .get("error")
                        .map_or(String::new(), |e| e.to_string())
                )
            }))
        })
        .collect::<Result<Vec<_>>>()?
        .into_iter()
        .flatten()
        .collect();
    pb.finish();
    let mut m = manifest;
    m.finished_utc = Some(results::now_utc());
    results::write_manifest(dir, &m)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", dir.join(results::MANIFEST).display()))?;
    eprintln!(
        "raildyn: sweep `{}` shard {k}/{n}: {} points computed now, {earlier} by an earlier run, into {}",
        sw.name,
        todo.len(),
        dir.display()
    );
    for f in &failures {
        eprintln!("raildyn: note: {f}");
    }
    if n == 1 {
        let merged = results::merge(std::slice::from_ref(dir))?;
        results::write_merged(dir, &merged)?;
        print_merged(&merged, a.json)?;
    } else {
        eprintln!("raildyn: merge the {n} shards with `raildyn merge DIR1 … DIR{n} --out DIR`");
    }
    Ok(ExitCode::SUCCESS)
}

/// `--dry-run`: the points, their hashes and which shard of `n` computes each.
fn dry_run(sw: &sweep::Sweep, k: usize, n: usize) -> Result<ExitCode> {
    let unique = sw.unique_hashes();
    let mut text = format!(
        "sweep `{}` ({}): {} points, {} distinct, analysis `{}`, hash {}\n",
        sw.name,
        sw.file,
        sw.points.len(),
        unique.len(),
        sw.analysis.kind(),
        sw.hash
    );
    for j in 1..=n {
        let here = sw.shard(j, n).len();
        text += &format!(
            "shard {j}/{n}: {here} points{}\n",
            if j == k && n > 1 { " (this one)" } else { "" }
        );
    }
    text += "point | shard | hash | values\n";
    for p in &sw.points {
        let shard = unique
            .iter()
            .position(|h| *h == p.hash)
            .map_or(0, |i| i % n + 1);
        let values: Vec<String> = p.values.iter().map(|(c, v)| format!("{c} = {v}")).collect();
        text += &format!(
            "{} | {shard}/{n} | {} | {}\n",
            p.index,
            &p.hash[..16],
            values.join(", ")
        );
    }
    super::print_out(&text)?;
    Ok(ExitCode::SUCCESS)
}

/// Print merged sweep results: the Markdown table, or the JSON.
pub fn print_merged(m: &results::Merged, json: bool) -> Result<()> {
    if json {
        super::print_out(&(serde_json::to_string_pretty(m)? + "\n"))
    } else {
        super::print_out(&results::markdown(m))
    }
}

/// `raildyn merge` of sweep shards.
pub fn merge_cmd(dirs: &[PathBuf], out: Option<&std::path::Path>, json: bool) -> Result<ExitCode> {
    let merged = results::merge(dirs)?;
    if let Some(dir) = out {
        results::write_merged(dir, &merged)?;
    }
    print_merged(&merged, json)?;
    Ok(ExitCode::SUCCESS)
}
