//! The generated cases: a command line and the files it reads, by input kind.

use std::path::{Path, PathBuf};

use super::mutate::{mutate, mutate_json, Rng};

/// One generated case: a command line, the files it reads (written into its scratch
/// folder; an argument `@name` is that file's path) and what it must give.
pub struct Case {
    pub kind: &'static str,
    pub args: Vec<String>,
    pub files: Vec<(String, Vec<u8>)>,
    /// Model-file mutation (gated in the short run, see the module docs).
    pub model: bool,
    /// The input is outside its documented range: exit 2 is required.
    pub must_reject: bool,
    /// Wall-time bound of the case [s] (long runs of valid input are allowed this long).
    pub slow: bool,
}

impl Case {
    fn new(kind: &'static str, args: &[&str]) -> Self {
        Self {
            kind,
            args: args.iter().map(|a| a.to_string()).collect(),
            files: Vec::new(),
            model: false,
            must_reject: false,
            slow: false,
        }
    }
}

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(manifest().join(rel)).unwrap()
}

fn embedded_model(name: &str) -> &'static str {
    raildyn::model::EMBEDDED
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
}

/// Values a numeric flag can never accept: each must give exit 2.
const NEVER_NUMBERS: &[&str] = &["nan", "inf", "-inf", "1e300", "-1e300", "abc", "", " "];

/// Other odd values: some are valid for some flags.
const ODD_FLAGS: &[&str] = &[
    "0",
    "-0",
    "5e-324",
    "1e-300",
    "1e-7",
    "-1",
    "-1e9",
    "1e-3",
    "0.5",
    "12.5",
    "40",
    "1:0",
    "1:-40",
    "1:1e300",
    "none",
    "laden",
    "tare",
    "both",
    "overloaded",
    "/nonexistent/x",
    "/proc/self/mem",
    "/dev/null",
    "/proc/x",
];

/// A flag of a command: its name, its valid values (one per value it takes), and whether
/// it takes numbers.
struct Flag {
    name: &'static str,
    values: &'static [&'static str],
    numeric: bool,
}

const fn num(name: &'static str, values: &'static [&'static str]) -> Flag {
    Flag {
        name,
        values,
        numeric: true,
    }
}

const fn word(name: &'static str, values: &'static [&'static str]) -> Flag {
    Flag {
        name,
        values,
        numeric: false,
    }
}

/// The flags of each command with valid, quick values (odd values replace one or two).
fn command_flags(cmd: &str) -> Vec<Flag> {
    match cmd {
        "creep" => vec![
            num("--a", &["6"]),
            num("--b", &["4"]),
            num("--n", &["80000"]),
            num("--xi", &["0.001"]),
            num("--eta", &["0.0005"]),
            num("--phi", &["0.1"]),
            num("--mu", &["0.3"]),
            num("--g", &["8.2e10"]),
            num("--nu", &["0.28"]),
            num("--nx", &["25"]),
            num("--ny", &["25"]),
            num("--ka", &["1"]),
            num("--ks", &["1"]),
            word("--method", &["fastsim"]),
        ],
        "conicity" => vec![
            word("--wheel", &["S1002"]),
            word("--rail", &["UIC60"]),
            word("--inclination", &["1:40"]),
            num("--gauge", &["1435"]),
            num("--flange-back", &["1360"]),
            num("--radius", &["460"]),
            num("--radius-right", &["460"]),
            num("--smoothing", &["1"]),
            num("--y-max", &["12.5"]),
        ],
        "static" => vec![word("--load", &["tare"]), word("--model", &["@none"])],
        "axlebox" => vec![
            word("--load", &["tare"]),
            num("--rtol", &["1e-6"]),
            word("--method", &["esdirk34"]),
            word("--out", &["out"]),
        ],
        "slant" => vec![
            word("--load", &["tare"]),
            num("--rig-speed", &["0.1"]),
            num("--bogie-twist", &["0.0144"]),
            num("--bogie-raise-share", &["0.5"]),
            num("--lateral-acceleration", &["1"]),
            word("--side", &["right"]),
            word("--out", &["out"]),
        ],
        "run" => vec![
            word("--load", &["tare"]),
            num("--speed", &["25"]),
            num("--duration", &["0.3"]),
            word("--contact", &["conicity"]),
            word("--out", &["out"]),
        ],
        "eigen" => vec![
            word("--load", &["tare"]),
            num("--speed", &["30"]),
            word("--friction", &["viscous"]),
            num("--critical", &["20", "40"]),
            num("--locus", &["20", "40", "10"]),
            word("--out", &["out"]),
        ],
        "stability" => vec![
            word("--load", &["tare"]),
            num("--duration", &["1"]),
            num("--range", &["50", "60"]),
            num("--start", &["50", "5"]),
            num("--resolution", &["5"]),
            num("--ensemble", &["1"]),
            num("--tighten", &["1"]),
            word("--criterion", &["hunting"]),
            num("--hunting-amplitude", &["4"]),
            word("--method", &["transient"]),
        ],
        "curving" => vec![
            word("--load", &["tare"]),
            num("--radius", &["400"]),
            num("--anc", &["0.6"]),
            num("--cant", &["0"]),
            num("--half-wheelbase", &["0.9"]),
            word("--contact", &["conicity"]),
            word("--out", &["out"]),
        ],
        _ => Vec::new(),
    }
}

/// Command-line arguments of `cmd` with one or two flags given odd values; whether one of
/// them is a numeric flag given a value it can never take.
fn odd_flags(rng: &mut Rng, cmd: &str) -> (Vec<String>, bool) {
    let flags = command_flags(cmd);
    let n_odd = 1 + rng.below(2);
    let odd: Vec<usize> = (0..n_odd).map(|_| rng.below(flags.len())).collect();
    let mut args = vec![cmd.to_string()];
    let mut must_reject = false;
    for (i, f) in flags.iter().enumerate() {
        if f.values == ["@none"] && !odd.contains(&i) {
            continue;
        }
        args.push(f.name.to_string());
        for v in f.values {
            let value = if odd.contains(&i) {
                if f.numeric && rng.one_in(3) {
                    must_reject = true;
                    rng.pick(NEVER_NUMBERS).to_string()
                } else if f.name == "--method" && cmd == "creep" {
                    rng.pick(&[
                        "linear",
                        "fastsim",
                        "fastsim-elliptic",
                        "she",
                        "polach",
                        "nope",
                        "",
                    ])
                    .to_string()
                } else {
                    rng.pick(ODD_FLAGS).to_string()
                }
            } else {
                v.to_string()
            };
            args.push(value);
        }
    }
    (args, must_reject)
}

/// A scenario text from the embedded tare scenario with `extra` appended.
fn scenario_text(extra: &str) -> String {
    read("scenarios/y25_tare_straight.toml") + extra
}

/// A study.json of the friction study on the tare wagon, as `stability --study` writes it,
/// with runs (some of them with quantities not measured).
pub fn study_json() -> serde_json::Value {
    use raildyn::analysis::stability::{DecayCriterion, DecayMeasure, SearchSettings};
    use raildyn::analysis::stability_study::{cases, CaseResult, Study, StudySettings};
    use raildyn::analysis::study_file::{to_json, FileSettings};
    let settings = FileSettings::new(
        Study::Friction,
        &[raildyn::analysis::LoadCase::Tare],
        StudySettings {
            search: SearchSettings {
                wheelset: 1,
                duration: 8.0,
                range: (5.0, 100.0),
                start: 40.0,
                step: 10.0,
                tolerance: 0.25,
                criterion: DecayCriterion::hunting(4e-3),
                tolerance_check: None,
                scan: None,
                ensemble: 1,
                tighten: 1.0,
            },
            eigen_range: (5.0, 100.0),
        },
    );
    let measure = |stable: bool, a: f64| DecayMeasure {
        peak_amplitude_m: 4e-3,
        final_amplitude_m: a,
        final_growth: 0.9,
        offset_m: 0.0,
        decay_rate_per_m: if stable { -1e-3 } else { f64::NAN },
        frequency_hz: if stable { f64::NAN } else { 6.5 },
        wavelength_m: if stable { f64::NAN } else { 9.6 },
        stable,
        duration_s: 8.0,
        sum_y_rms_n: 5e3,
        sum_y_rms_limit_n: 2.6e4,
        impulse_scale: 1.0,
    };
    let results: Vec<CaseResult> = cases(Study::Friction, &[raildyn::analysis::LoadCase::Tare])
        .unwrap()
        .into_iter()
        .enumerate()
        .map(|(k, case)| {
            let v = 30.0 + k as f64;
            let transient = !case.method.is_eigen();
            CaseResult {
                deviation: case.seed_m_s.map(|s| (v - s) / s),
                critical_speed_m_s: Some(v),
                frequency_hz: Some(6.5),
                wavelength_m: transient.then_some(9.6),
                limit_cycle_amplitude_m: transient.then_some(5e-3),
                en14363_stable_up_to_m_s: transient.then_some(v - 0.2),
                en14363_unstable_from_m_s: None,
                runs: if transient {
                    vec![
                        (v - 10.0, measure(true, 1e-3)),
                        (v - 0.1, measure(true, 3e-3)),
                        (v + 0.1, measure(false, 6e-3)),
                    ]
                } else {
                    Vec::new()
                },
                note: format!("stable at {:.2}, unstable at {:.2} m/s", v - 0.1, v + 0.1),
                wall_s: 2.0,
                case,
            }
        })
        .collect();
    to_json(&settings, &results)
}

/// The sweep file of the sweep cases: 4 points of 0.1 s runs on the conicity level.
const SWEEP: &str = r#"[sweep]
name = "fuzz"
description = "the fuzz suite's sweep"
scenario = "y25_tare_straight"
design = "grid"

[set]
duration = 0.1
contact.level = "conicity"

[[parameter]]
name = "mu"
path = "sidebearer_friction_*.mu"
values = [0.1, 0.3]

[[parameter]]
path = "speed"
range = [20.0, 30.0]
count = 2

[analysis]
kind = "run"
"#;

/// A finished one-shard sweep of [`SWEEP`], run once by the binary: its `sweep.json`
/// and its `points.jsonl` lines (as a JSON array).
fn sweep_shard() -> &'static (serde_json::Value, serde_json::Value) {
    static SHARD: std::sync::OnceLock<(serde_json::Value, serde_json::Value)> =
        std::sync::OnceLock::new();
    SHARD.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("raildyn-fuzz-sweep-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("w.toml"), SWEEP).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_raildyn"))
            .args(["sweep", "w.toml", "--out", "o"])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("o/sweep.json")).unwrap())
                .unwrap();
        let points: Vec<serde_json::Value> = std::fs::read_to_string(dir.join("o/points.jsonl"))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let _ = std::fs::remove_dir_all(&dir);
        (manifest, serde_json::Value::Array(points))
    })
}

/// The kinds of the short and the long run, with their weights.
fn kinds(long: bool) -> Vec<(&'static str, usize)> {
    let mut k = vec![
        ("creep", 3),
        ("conicity_flags", 2),
        ("profile", 4),
        ("static_model", 3),
        ("axlebox_model", 1),
        ("static_flags", 1),
        ("scenario", 6),
        ("track", 3),
        ("irregularities", 3),
        ("study_file", 2),
        ("results", 5),
        ("run_flags", 3),
        ("eigen_flags", 1),
        ("stability_flags", 1),
        ("curving_flags", 1),
        ("merge_flags", 1),
        ("sweep_file", 3),
        ("sweep_shard", 2),
    ];
    if long {
        k.extend([
            ("axlebox_flags", 1),
            ("slant_flags", 1),
            ("stability_study", 1),
            ("eigen_scenario", 1),
            ("stability_scenario", 1),
        ]);
        // the report runs every study (about a minute) when its input is valid: rarely
        k.push(("report_results", 0));
    }
    k
}

/// Build case number `k` (deterministic in the seed and `k`).
pub fn make_case(seed: u64, k: usize, long: bool, study: &serde_json::Value) -> Case {
    let mut rng = Rng(seed ^ (k as u64).wrapping_mul(0x2545_f491_4f6c_dd1d));
    rng.next();
    let table = kinds(long);
    let total: usize = table.iter().map(|(_, w)| w).sum();
    let mut pick = rng.below(total);
    let mut kind = table[0].0;
    for (name, w) in &table {
        if pick < *w {
            kind = name;
            break;
        }
        pick -= w;
    }
    if long && rng.one_in(400) {
        kind = "report_results";
    }
    build(kind, &mut rng, study)
}

fn build(kind: &'static str, rng: &mut Rng, study: &serde_json::Value) -> Case {
    match kind {
        "creep" | "conicity_flags" | "static_flags" | "axlebox_flags" | "slant_flags"
        | "run_flags" | "eigen_flags" | "stability_flags" | "curving_flags" => {
            let cmd = match kind {
                "conicity_flags" => "conicity",
                k => k.trim_end_matches("_flags"),
            };
            let (mut args, must_reject) = odd_flags(rng, cmd);
            if cmd == "conicity" && rng.one_in(2) {
                args.push("--no-roll".into());
            }
            if cmd == "curving" && rng.one_in(4) {
                args.extend(["--irregularities".into(), "erri-b176-low".into()]);
                args.extend([
                    "--seed".into(),
                    rng.pick(&["1", "7", "-1", "1e3", "x"]).to_string(),
                ]);
            }
            args.push("--json".into());
            let mut c = Case::new(kind, &[]);
            c.args = args;
            c.must_reject = must_reject;
            c
        }
        "profile" => {
            let files = [
                ("profiles/MBench_S1002_v3.prw", true),
                ("profiles/MBench_UIC60_v3.prr", false),
                ("profiles/uic519/RUIC519A.dat", true),
                ("profiles/uic519/RUIC519H.dat", true),
                ("profiles/uic519/SUIC519A.dat", false),
            ];
            let (rel, wheel) = *rng.pick(&files);
            let text = read(&format!("tests/data/{rel}"));
            let mut bytes = mutate(rng, &text, false);
            if rng.one_in(4) {
                let t = String::from_utf8_lossy(&bytes).into_owned();
                bytes = mutate(rng, &t, false);
            }
            let name = Path::new(rel)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            let mut c = Case::new(
                kind,
                &["conicity", if wheel { "--wheel" } else { "--rail" }],
            );
            c.args.push(format!("@{name}"));
            if rel.contains("uic519") {
                c.args
                    .extend(["--inclination".into(), "none".into(), "--no-roll".into()]);
            }
            c.args.push("--json".into());
            c.files.push((name, bytes));
            c
        }
        "static_model" | "axlebox_model" => {
            let (cmd, name) = if kind == "static_model" {
                ("static", *rng.pick(&["y25_tare", "y25_laden"]))
            } else {
                ("axlebox", "axlebox_equivalent")
            };
            let mut bytes = mutate(rng, embedded_model(name), true);
            if rng.one_in(3) {
                let t = String::from_utf8_lossy(&bytes).into_owned();
                bytes = mutate(rng, &t, true);
            }
            let file = format!("{name}.toml");
            let mut c = Case::new(kind, &[cmd, "--model"]);
            c.args.push(format!("@{file}"));
            c.args.push("--json".into());
            c.files.push((file, bytes));
            c.model = true;
            c
        }
        "study_file" => {
            // an axle-box study file, its vehicle embedded or a mutated copy beside it
            let name = *rng.pick(&["axlebox_equivalent", "axlebox_detailed"]);
            let text = read(&format!("studies/{name}.toml"));
            let mut c = Case::new(kind, &["axlebox", "--study", "@study.toml", "--json"]);
            if rng.one_in(3) {
                let vehicle = mutate(rng, embedded_model(name), true);
                c.files.push((format!("{name}.toml"), vehicle));
            }
            let bytes = mutate(rng, &text, true);
            c.files.push(("study.toml".into(), bytes));
            c
        }
        "scenario" | "eigen_scenario" | "stability_scenario" => {
            let text = scenario_text(if rng.one_in(3) {
                "\n[solver]\nrtol = 1e-6\nmax_wall_time = 60.0\n"
            } else {
                ""
            });
            let mut bytes = mutate(rng, &text, true);
            if rng.one_in(3) {
                let t = String::from_utf8_lossy(&bytes).into_owned();
                bytes = mutate(rng, &t, true);
            }
            let mut c = match kind {
                "scenario" => Case::new(kind, &["run", "--scenario", "@s.toml", "--json"]),
                "eigen_scenario" => Case::new(kind, &["eigen", "--scenario", "@s.toml", "--json"]),
                _ => Case::new(
                    kind,
                    &[
                        "stability",
                        "--scenario",
                        "@s.toml",
                        "--duration",
                        "1",
                        "--range",
                        "50",
                        "60",
                        "--resolution",
                        "5",
                        "--json",
                    ],
                ),
            };
            if kind == "scenario" && !rng.one_in(4) {
                c.args.extend(["--duration".into(), "0.3".into()]);
            }
            c.files.push(("s.toml".into(), bytes));
            c
        }
        "track" => {
            let name = *rng.pick(&["straight", "curve_r400", "curve_r60", "curve_r1000"]);
            let text = read(&format!("tracks/{name}.toml"));
            let bytes = mutate(rng, &text, true);
            let scenario = scenario_text("").replace("track = \"straight\"", "track = \"t.toml\"");
            let mut c = Case::new(
                kind,
                &[
                    "run",
                    "--scenario",
                    "@s.toml",
                    "--duration",
                    "0.3",
                    "--json",
                ],
            );
            c.files.push(("s.toml".into(), scenario.into_bytes()));
            c.files.push(("t.toml".into(), bytes));
            c
        }
        "irregularities" => {
            let mut c = Case::new(
                kind,
                &[
                    "run",
                    "--scenario",
                    "@s.toml",
                    "--duration",
                    "0.3",
                    "--json",
                ],
            );
            if rng.one_in(2) {
                let syn = "\n[irregularities.synthesis]\nspectrum = \"erri_b176_low\"\nseed = 7\ns_start = 5.6\nfade_in = 2.0\nlength = 200.0\nstep = 0.25\nwavelength_min = 3.0\nwavelength_max = 150.0\n";
                let bytes = mutate(rng, &scenario_text(syn), true);
                c.files.push(("s.toml".into(), bytes));
            } else {
                let csv = read("tests/data/track/irregularity_example.csv");
                let bytes = mutate(rng, &csv, false);
                let s = scenario_text("\n[irregularities]\nfile = \"irr.csv\"\n");
                c.files.push(("s.toml".into(), s.into_bytes()));
                c.files.push(("irr.csv".into(), bytes));
            }
            c
        }
        "results" | "report_results" => {
            let bytes = mutate_json(rng, study);
            let mut c = if kind == "results" {
                Case::new(kind, &["merge", "@a", "--json"])
            } else {
                let mut c = Case::new(kind, &["report", "--stability", "@a", "--out", "rep"]);
                c.slow = true;
                c
            };
            c.files.push(("a/study.json".into(), bytes));
            if kind == "results" && rng.one_in(3) {
                // a second shard: intact, or mutated too
                let second = if rng.one_in(2) {
                    serde_json::to_string(study).unwrap().into_bytes()
                } else {
                    mutate_json(rng, study)
                };
                c.files.push(("b/study.json".into(), second));
                c.args.insert(2, "@b".into());
            }
            if kind == "results" && rng.one_in(4) {
                c.args.extend([
                    "--out".into(),
                    rng.pick(&["m", "/proc/x", "a/study.json"]).to_string(),
                ]);
            }
            c
        }
        "sweep_file" => {
            let bytes = mutate(rng, SWEEP, true);
            let mut c = Case::new(kind, &["sweep", "@w.toml"]);
            if rng.one_in(3) {
                c.args.push("--dry-run".into());
            } else {
                c.args.extend(["--out".into(), "o".into(), "--json".into()]);
            }
            if rng.one_in(4) {
                c.args.extend([
                    "--shard".into(),
                    rng.pick(&["2/3", "0/3", "4/3", "1/1e9", "x"]).to_string(),
                ]);
            }
            // a duration mutated to a valid long one (up to an hour per point) is a long
            // valid sweep, not a hang: it gets the slow bound
            c.slow = String::from_utf8_lossy(&bytes).lines().any(|l| {
                l.trim()
                    .strip_prefix("duration")
                    .and_then(|r| r.trim().strip_prefix('='))
                    .and_then(|v| v.trim().replace('_', "").parse::<f64>().ok())
                    .is_some_and(|d| d > 1.0)
            });
            c.files.push(("w.toml".into(), bytes));
            c
        }
        "sweep_shard" => {
            let (manifest, points) = sweep_shard();
            let mut c = Case::new(kind, &["merge", "@a", "--json"]);
            let (m, p) = if rng.one_in(2) {
                let lines: Vec<String> = points
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|l| l.to_string())
                    .collect();
                (mutate_json(rng, manifest), lines.join("\n") + "\n")
            } else {
                let lines: Vec<String> = points
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|l| String::from_utf8_lossy(&mutate_json(rng, l)).into_owned())
                    .collect();
                (
                    serde_json::to_vec(manifest).unwrap(),
                    lines.join("\n") + "\n",
                )
            };
            c.files.push(("a/sweep.json".into(), m));
            c.files.push(("a/points.jsonl".into(), p.into_bytes()));
            c
        }
        "merge_flags" => {
            let mut c = Case::new(kind, &["merge"]);
            for _ in 0..1 + rng.below(2) {
                c.args.push(rng.pick(ODD_FLAGS).to_string());
            }
            if rng.one_in(2) {
                c.args
                    .extend(["--out".into(), rng.pick(ODD_FLAGS).to_string()]);
            }
            c
        }
        "stability_study" => {
            let study = *rng.pick(&[
                "all", "friction", "conicity", "failure", "anc", "impulse", "lenoir", "ky", "ramp",
                "nope",
            ]);
            let shard = *rng.pick(&[
                "67/67", "30/40", "1/100", "0/3", "3/2", "1/0", "x", "1/1e9", "5/10000",
            ]);
            let load = *rng.pick(&["tare", "laden", "both"]);
            let method = *rng.pick(&["transient", "eigen", "both"]);
            let mut c = Case::new(
                kind,
                &[
                    "stability",
                    "--study",
                    study,
                    "--load",
                    load,
                    "--method",
                    method,
                    "--duration",
                    "1",
                    "--range",
                    "50",
                    "60",
                    "--resolution",
                    "5",
                    "--shard",
                    shard,
                    "--json",
                ],
            );
            if rng.one_in(2) {
                c.args.extend([
                    "--out".into(),
                    rng.pick(&["st", "/proc/x", "/dev/null"]).to_string(),
                ]);
            }
            c
        }
        _ => unreachable!("{kind}"),
    }
}
