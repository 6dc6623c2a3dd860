//! Fuzz suite: malformed inputs of every kind run through the built binary under a wall
//! and a memory bound. A case fails on a panic, a signal (e.g. an allocation abort under
//! the memory limit), a timeout, an exit code other than 0/1/2, an exit 1/2 without an
//! error on stderr, a number of 40 digits or more in a message, an error message longer
//! than 16 KiB (a list of errors that grows with the input), exit other than 2 for an
//! input outside its documented range (a numeric flag given NaN, ±inf, ±1e300 or text),
//! or a successful run whose output holds a non-finite number (`NaN`, `inf`, a JSON
//! `null` without its reason in a `missing` entry).
//!
//! Input kinds (`fuzz/cases.rs`): mutated embedded models (`models/*.toml`: deleted,
//! renamed and duplicated keys, type swaps, NaN/inf/±0/tiny/huge numbers, dangling
//! references, keys that do not apply, truncation, random bytes), axle-box study files,
//! scenarios, track files, irregularity synthesis tables and measured-irregularity CSV
//! files, profile files, `study.json` results files for `merge` (and `report
//! --stability` in the long run), sweep files for `sweep` and sweep shards
//! (`sweep.json`, `points.jsonl`) for `merge`, and odd values for the flags of every
//! command.
//! Deterministic: a fixed seed (`RAILDYN_FUZZ_SEED` to change it).
//!
//! - Short run (part of `cargo test --release`): 500 cases, under a minute on 2 cores.
//! - Long run: `RAILDYN_FUZZ_CASES=20000 cargo test --release --test fuzz -- --nocapture`
//!   (also the axle-box, slant and study flags, and scenarios through `eigen` and
//!   `stability`; 20 000 cases in about 20 min on 2 cores).
//! - `RAILDYN_FUZZ_MODELS=0` skips the model-file mutations in the short run. Failing
//!   inputs are written to `target/fuzz-failures/` with the command.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

#[path = "fuzz/cases.rs"]
mod cases;
#[path = "fuzz/check.rs"]
mod check;
#[path = "fuzz/mutate.rs"]
mod mutate;

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn fuzz_the_binary() {
    let cases_n = env_usize("RAILDYN_FUZZ_CASES", 500);
    let long = cases_n > 1000;
    let seed = env_usize("RAILDYN_FUZZ_SEED", 12) as u64;
    let with_models = long || !matches!(std::env::var("RAILDYN_FUZZ_MODELS").as_deref(), Ok("0"));
    let timeout = Duration::from_secs(if long { 120 } else { 30 });
    let base = std::env::temp_dir().join(format!("raildyn-fuzz-{}", std::process::id()));
    let fail_dir = manifest().join("target/fuzz-failures");
    let study = cases::study_json();
    let next = AtomicUsize::new(0);
    let failures: Mutex<Vec<(usize, String, String, bool)>> = Mutex::new(Vec::new());
    let counts: Mutex<std::collections::BTreeMap<&str, (usize, f64)>> = Mutex::default();
    let exits: Mutex<[usize; 3]> = Mutex::default();
    let skipped = AtomicUsize::new(0);
    let t0 = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= cases_n {
                    break;
                }
                let case = cases::make_case(seed, k, long, &study);
                if case.model && !with_models {
                    skipped.fetch_add(1, Ordering::Relaxed);
                    continue;
                }
                let dir = base.join(format!("case{k}"));
                let bound = if case.slow { 4 * timeout } else { timeout };
                let started = Instant::now();
                let result = check::run_case(&case, &dir, bound);
                {
                    let mut c = counts.lock().unwrap();
                    let e = c.entry(case.kind).or_default();
                    e.0 += 1;
                    e.1 += started.elapsed().as_secs_f64();
                }
                if let Ok(code) = &result {
                    if let Some(n) = exits.lock().unwrap().get_mut(*code as usize) {
                        *n += 1;
                    }
                }
                if let Err(why) = result {
                    let keep = fail_dir.join(format!("case{k}"));
                    let _ = std::fs::create_dir_all(&keep);
                    for (name, bytes) in &case.files {
                        let p = keep.join(name);
                        if let Some(parent) = p.parent() {
                            let _ = std::fs::create_dir_all(parent);
                        }
                        let _ = std::fs::write(p, bytes);
                    }
                    let shown: Vec<String> = case
                        .args
                        .iter()
                        .map(|a| match a.strip_prefix('@') {
                            Some(f) => format!("target/fuzz-failures/case{k}/{f}"),
                            None => format!("'{a}'"),
                        })
                        .collect();
                    let cmd = format!("raildyn {}", shown.join(" "));
                    let _ = std::fs::write(keep.join("command.txt"), format!("{cmd}\n{why}\n"));
                    failures.lock().unwrap().push((k, cmd, why, case.model));
                }
                let _ = std::fs::remove_dir_all(&dir);
            });
        }
    });
    let _ = std::fs::remove_dir_all(&base);
    let mut failures = failures.into_inner().unwrap();
    failures.sort();
    let counts = counts.into_inner().unwrap();
    let exits = exits.into_inner().unwrap();
    eprintln!(
        "fuzz: {cases_n} cases (seed {seed}) in {:.1} s, exits 0/1/2: {exits:?}, {} model cases skipped (RAILDYN_FUZZ_MODELS=0 skips them)",
        t0.elapsed().as_secs_f64(),
        skipped.load(Ordering::Relaxed),
    );
    for (kind, (n, secs)) in &counts {
        eprintln!("  {kind:<20} {n:>6} cases, {secs:>8.1} s");
    }
    for (k, cmd, why, model) in &failures {
        eprintln!(
            "FAIL case {k}{}: {cmd}\n    {why}\n    inputs kept in target/fuzz-failures/case{k}",
            if *model { " (model file)" } else { "" }
        );
    }
    assert!(
        failures.is_empty(),
        "{} fuzz cases failed (listed above)",
        failures.len()
    );
}
