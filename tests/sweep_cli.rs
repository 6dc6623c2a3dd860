//! `raildyn sweep` and the sweep side of `raildyn merge`, through the built binary: a
//! user-written 3 × 3 grid of sidebearer μ and speed gives the same figures sharded in
//! three and merged as unsharded, a shard killed halfway and resumed computes only its
//! missing points, merge refuses a missing, an incomplete and a foreign shard, and a bad
//! sweep file is an input error naming the file and the field.

use std::path::Path;

#[path = "common/cli.rs"]
mod cli;
use cli::{raildyn, stderr, temp_dir};

/// The user's sweep: 3 × 3, short runs on the conicity level.
const GRID: &str = r#"
[sweep]
name = "mu_speed"
description = "sidebearer friction against speed"
scenario = "y25_tare_straight"

[set]
duration = 0.3
contact.level = "conicity"

[[parameter]]
name = "sidebearer_mu"
path = "sidebearer_friction_*.mu"
values = [0.05, 0.2, 0.4]

[[parameter]]
path = "speed"
range = [20.0, 40.0]
count = 3

[analysis]
kind = "run"
"#;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn sweep(args: &[&str]) -> std::process::Output {
    raildyn().arg("sweep").args(args).output().unwrap()
}

fn ok(o: std::process::Output, what: &str) -> String {
    assert!(o.status.success(), "{what}: {}", stderr(&o));
    stderr(&o)
}

fn results(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The figures of every point: (values, status, result).
fn figures(
    r: &serde_json::Value,
) -> Vec<(serde_json::Value, serde_json::Value, serde_json::Value)> {
    r["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["values"].clone(),
                p["status"].clone(),
                p["result"].clone(),
            )
        })
        .collect()
}

fn merge(dirs: &[&Path], out: Option<&Path>) -> std::process::Output {
    let mut c = raildyn();
    c.arg("merge").args(dirs);
    if let Some(o) = out {
        c.arg("--out").arg(o);
    }
    c.output().unwrap()
}

/// Catches shards that compute other figures than the whole sweep, a merge that drops
/// a run's measures or a point, results without their provenance, and a merge that
/// accepts a missing shard or a shard of another sweep. Regression (fuzz): a point list
/// edited apart from the shards' hashes panicked in the merge, a value edited to null was
/// merged and printed as null, and a multibyte hash was cut inside a character.
#[test]
fn sharded_sweep_merges_to_the_unsharded_figures() {
    let d = temp_dir("sweep-shards");
    let file = write(&d, "mu_speed.toml", GRID);
    let whole = d.join("whole");
    ok(
        sweep(&[&file, "--out", whole.to_str().unwrap()]),
        "unsharded",
    );
    let shards: Vec<_> = (1..=3).map(|k| d.join(format!("s{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        let shard = format!("{}/3", k + 1);
        ok(
            sweep(&[&file, "--shard", &shard, "--out", s.to_str().unwrap()]),
            &shard,
        );
        // a shard alone is not merged: no tables until `merge`
        assert!(!s.join("results.json").exists());
    }
    let merged = d.join("merged");
    let refs: Vec<&Path> = shards.iter().map(|p| p.as_path()).collect();
    ok(merge(&refs, Some(&merged)), "merge");
    let (a, b) = (results(&whole), results(&merged));
    let (fa, fb) = (figures(&a), figures(&b));
    assert_eq!(fa.len(), 9);
    assert_eq!(fa, fb, "the merged figures differ from the unsharded ones");
    // every run's measures are there, and μ reaches the sidebearers
    for (_, status, r) in &fb {
        assert_eq!(status, "ok");
        assert_eq!(r["wheelsets"].as_array().map(Vec::len), Some(4), "{r}");
        assert!(r["wheels"].as_array().is_some_and(|w| w.len() == 8));
    }
    let y = |k: usize| fb[k].2["wheelsets"][0]["max_abs_y_m"].as_f64().unwrap();
    assert_ne!(y(0), y(6), "μ = 0.05 and 0.4 give the same run at 20 m/s");
    assert_ne!(y(0), y(2), "20 and 40 m/s give the same run");
    // provenance: version, sweep name and hash, every shard K/N with its times
    assert_eq!(b["raildyn"], env!("CARGO_PKG_VERSION"));
    assert_eq!(b["sweep"], "mu_speed");
    assert_eq!(b["sweep_hash"], a["sweep_hash"]);
    let ks: Vec<(u64, u64)> = b["shards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["shard"]["k"].as_u64().unwrap(),
                s["shard"]["n"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(ks, [(1, 3), (2, 3), (3, 3)]);
    assert!(b["started_utc"].as_str().is_some_and(|t| t.ends_with('Z')));
    assert!(b["finished_utc"].as_str().is_some_and(|t| t.ends_with('Z')));
    // the CSV has a row per point with the varied values and the figures
    let csv = std::fs::read_to_string(merged.join("points.csv")).unwrap();
    assert_eq!(csv.lines().count(), 10);
    assert!(csv.lines().next().unwrap().contains("sidebearer_mu,speed"));
    assert!(csv.contains("wheelsets.1.max_abs_y_m"));
    assert_eq!(
        csv,
        std::fs::read_to_string(whole.join("points.csv")).unwrap()
    );
    assert!(merged.join("tables.md").is_file() && merged.join("chart.svg").is_file());

    // a missing shard
    let o = merge(&[refs[0], refs[2]], None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("shard 2/3 missing"), "{}", stderr(&o));
    // a shard of another sweep (another speed range)
    let other = write(
        &d,
        "other.toml",
        &GRID.replace("range = [20.0, 40.0]", "range = [20.0, 50.0]"),
    );
    let foreign = d.join("foreign2");
    ok(
        sweep(&[&other, "--shard", "2/3", "--out", foreign.to_str().unwrap()]),
        "foreign",
    );
    let o = merge(&[refs[0], &foreign, refs[2]], None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("different sweeps"), "{}", stderr(&o));
    assert!(stderr(&o).contains("foreign2"), "{}", stderr(&o));
    // the same shard twice
    let o = merge(&[refs[0], refs[1], refs[1], refs[2]], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("given twice"), "{}", stderr(&o));
    // an edited point list (a point's hash no shard ran) and a sweep hash of multibyte
    // characters: bad input naming the file and field, not a panic
    let edited = |name: &str, from: &Path, edit: &dyn Fn(&mut serde_json::Value)| {
        let to = d.join(name);
        std::fs::create_dir_all(&to).unwrap();
        std::fs::copy(from.join("points.jsonl"), to.join("points.jsonl")).unwrap();
        let mut m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(from.join("sweep.json")).unwrap())
                .unwrap();
        edit(&mut m);
        std::fs::write(to.join("sweep.json"), m.to_string()).unwrap();
        to
    };
    let renamed = edited("renamed", refs[0], &|m| {
        m["points"][4]["hash"] = "xyz".into()
    });
    let o = merge(&[&renamed, refs[1], refs[2]], None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("points[4].hash") && stderr(&o).contains("no result in any shard"),
        "{}",
        stderr(&o)
    );
    let nulled = edited("nulled", refs[0], &|m| {
        m["points"][3]["values"]["speed"] = serde_json::Value::Null
    });
    let o = merge(&[&nulled, refs[1], refs[2]], None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("points[3].values.speed") && stderr(&o).contains("null"),
        "{}",
        stderr(&o)
    );
    let accents = edited("accents", refs[2], &|m| {
        m["sweep_hash"] = "aéééééééééééé".into()
    });
    let o = merge(&[refs[0], refs[1], &accents], None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("different sweeps"), "{}", stderr(&o));
    // an incomplete shard: a line lost
    let lines = std::fs::read_to_string(refs[1].join("points.jsonl")).unwrap();
    let short: Vec<&str> = lines.lines().skip(1).collect();
    std::fs::write(refs[1].join("points.jsonl"), short.join("\n") + "\n").unwrap();
    let o = merge(&refs, None);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("incomplete") && stderr(&o).contains("--resume"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Catches a resumed shard that recomputes finished points or loses one, a partial last
/// line that breaks the resume, and a second run into the same folder without --resume.
#[test]
fn killed_shard_resumes_with_only_the_missing_points() {
    let d = temp_dir("sweep-resume");
    // one core, longer runs: the kill lands while points remain
    let file = write(
        &d,
        "mu_speed.toml",
        &GRID.replace("duration = 0.3", "duration = 1.0"),
    );
    let full = d.join("full");
    ok(sweep(&[&file, "--out", full.to_str().unwrap()]), "full");
    let out = d.join("killed");
    let mut child = raildyn()
        .args(["sweep", &file, "--out", out.to_str().unwrap()])
        .env("RAYON_NUM_THREADS", "1")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let jsonl = out.join("points.jsonl");
    let lines = |p: &Path| std::fs::read_to_string(p).map_or(0, |t| t.lines().count());
    let t0 = std::time::Instant::now();
    while lines(&jsonl) < 3 && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = lines(&jsonl);
    assert!((3..9).contains(&before), "{before} points before the kill");
    // a kill while writing leaves a partial line
    let mut text = std::fs::read_to_string(&jsonl).unwrap();
    text += "{\"hash\":\"0123";
    std::fs::write(&jsonl, text).unwrap();
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert!(
        m["finished_utc"].is_null(),
        "a killed shard is not finished"
    );
    // the folder is not overwritten without --resume
    let o = sweep(&[&file, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    let err = ok(
        sweep(&[&file, "--out", out.to_str().unwrap(), "--resume"]),
        "resume",
    );
    let want = format!(
        "{} points computed now, {before} by an earlier run",
        9 - before
    );
    assert!(err.contains(&want), "want `{want}` in: {err}");
    assert_eq!(lines(&jsonl), 9);
    assert_eq!(figures(&results(&out)), figures(&results(&full)));
    // resuming a finished shard computes nothing
    let err = ok(
        sweep(&[&file, "--out", out.to_str().unwrap(), "--resume"]),
        "again",
    );
    assert!(
        err.contains("0 points computed now, 9 by an earlier run"),
        "{err}"
    );
    // resuming with another sweep file is refused
    let other = write(&d, "other.toml", &GRID.replace("0.05", "0.06"));
    let o = sweep(&[&other, "--out", out.to_str().unwrap(), "--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds sweep"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
}

/// Catches a sweep run that gives other figures than `raildyn run` for the same scenario,
/// and identical points computed twice.
#[test]
fn a_point_is_the_run_of_its_scenario_and_computed_once() {
    let d = temp_dir("sweep-run");
    let text = r#"
[sweep]
name = "two_speeds"
scenario = "y25_tare_straight"
design = "list"
[set]
duration = 0.3
contact.level = "conicity"
[[point]]
speed = 25.0
[[point]]
speed = 35.0
[[point]]
speed = 25.0
[analysis]
kind = "run"
"#;
    let file = write(&d, "two.toml", text);
    let out = d.join("out");
    let err = ok(sweep(&[&file, "--out", out.to_str().unwrap()]), "sweep");
    assert!(err.contains("3 points (2 distinct)"), "{err}");
    assert!(err.contains("2 points computed now"), "{err}");
    let r = results(&out);
    for (k, speed) in [(0, "25"), (1, "35")] {
        let o = raildyn()
            .args([
                "run",
                "--load",
                "tare",
                "--speed",
                speed,
                "--duration",
                "0.3",
                "--contact",
                "conicity",
                "--json",
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let run: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(
            r["points"][k]["result"]["wheelsets"], run["wheelsets"],
            "point {k} against raildyn run at {speed} m/s"
        );
    }
    assert_eq!(r["points"][0]["result"], r["points"][2]["result"]);
    assert_eq!(r["points"][2]["wall_s"], 0.0);
    let _ = std::fs::remove_dir_all(&d);
}

/// Catches a bad sweep file that runs, panics or gives a message without the file and
/// the field.
#[test]
fn bad_sweep_files_name_the_file_and_field() {
    let d = temp_dir("sweep-bad");
    let cases = [
        (
            "sidebearer_friction_*.mu",
            "no_such_pad.mu",
            "parameter[0].values",
        ),
        (
            "values = [0.05, 0.2, 0.4]",
            "values = [\"high\"]",
            "parameter[0].values[0]",
        ),
        (
            "range = [20.0, 40.0]",
            "range = [20.0, 4000.0]",
            "parameter[1].values[1]",
        ),
        ("kind = \"run\"", "kind = \"run\"\nfoo = 1", "analysis"),
        (
            "kind = \"run\"",
            "kind = \"critical_speed\"\nrange_m_s = [50.0, 10.0]",
            "analysis.range_m_s",
        ),
        (
            "scenario = \"y25_tare_straight\"",
            "scenario = \"nowhere.toml\"",
            "sweep.scenario",
        ),
        ("count = 3", "count = 0", "parameter[1].range"),
        ("path = \"speed\"", "path = \"speed.x\"", "parameter[1]"),
        (
            "contact.level = \"conicity\"",
            "contact.level = 3",
            "set.contact.level",
        ),
    ];
    for (from, to, field) in cases {
        assert!(GRID.contains(from), "{from}");
        let file = write(&d, "bad.toml", &GRID.replace(from, to));
        let o = sweep(&[&file, "--out", d.join("out").to_str().unwrap()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{to}: {e}");
        assert!(
            e.contains("bad.toml") && e.contains(field),
            "{to}: want {field} in {e}"
        );
        assert!(!d.join("out").join("points.jsonl").exists(), "{to}: ran");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Catches a curving analysis that runs another curve or speed than `raildyn curving`.
#[test]
fn a_curving_point_is_the_curving_run_of_its_track() {
    let d = temp_dir("sweep-curving");
    let text = r#"
[sweep]
name = "curves"
scenario = "y25_tare_straight"
[set]
contact.level = "conicity"
[[parameter]]
path = "track"
values = ["curve_r400", "curve_r1000"]
[analysis]
kind = "curving"
anc_m_s2 = 0.6
"#;
    let file = write(&d, "curves.toml", text);
    let out = d.join("out");
    ok(sweep(&[&file, "--out", out.to_str().unwrap()]), "sweep");
    let r = results(&out);
    for (k, radius) in [(0, "400"), (1, "1000")] {
        let o = raildyn()
            .args([
                "curving",
                "--load",
                "tare",
                "--radius",
                radius,
                "--contact",
                "conicity",
                "--json",
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let c: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let point = &r["points"][k]["result"];
        assert_eq!(point["radius_m"], c["runs"][0]["radius_m"]);
        assert_eq!(point["wheels"], c["runs"][0]["wheels"], "R = {radius} m");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The figures of a slant result that a sweep point and `raildyn slant` must share (the
/// model's source, the seed's comparison and the null explanations aside).
const SLANT_FIGURES: &[&str] = &[
    "wheels",
    "q0_n",
    "q_anc_n",
    "q1_n",
    "q2_n",
    "q1_quasi_static_n",
    "q2_quasi_static_n",
    "dq_ratio",
    "dq_total_ratio",
    "runs",
    "completed",
    "settled",
    "frame",
];

/// Catches a slant point that tests another model or other settings than `raildyn slant`
/// on the same edited model (its figures must be identical), slant figures missing from
/// the merged CSV, and a slant that does not respond to the primary springs as the physics
/// says: under the bogie twist a stiffer primary spring unloads the lowered wheel more
/// (ΔQ ≈ k_z·Δz for a rigid frame), every ΔQ/Q0 stays a fraction of Q0 in (−1, 1), and the
/// most unloaded wheel is unloaded (ΔQ/Q0 > 0).
#[test]
fn a_slant_point_is_the_slant_test_of_its_edited_model() {
    let d = temp_dir("sweep-slant");
    let kz = [450e3, 655e3];
    let file = write(
        &d,
        "slant.toml",
        &format!(
            r#"
[sweep]
name = "slant_primary_kz"
scenario = "y25_tare_straight"

[[parameter]]
name = "primary_kz"
path = "axlebox_lenoir_type.y25.kz"
values = [{:.1}, {:.1}]

[analysis]
kind = "slant"
reduced = true
"#,
            kz[0], kz[1]
        ),
    );
    let out = d.join("out");
    ok(
        sweep(&[&file, "--out", out.to_str().unwrap()]),
        "slant sweep",
    );
    let r = results(&out);
    let points = figures(&r);
    assert_eq!(points.len(), 2);
    let mut worst = Vec::new();
    for ((values, status, result), k) in points.iter().zip(kz) {
        assert_eq!(status, "ok", "{values}: {result}");
        let model = write(
            &d,
            &format!("y25_kz_{k}.toml"),
            &format!("extends = \"y25_tare\"\n\n[axlebox_lenoir_type.y25]\nkz = {k:.1}\n"),
        );
        let o = raildyn()
            .args(["slant", "--reduced", "--json", "--model", &model])
            .output()
            .unwrap();
        assert!(o.status.success(), "raildyn slant: {}", stderr(&o));
        let cli: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for key in SLANT_FIGURES {
            assert_eq!(result[key], cli[key], "{key} at kz = {k}");
        }
        let q1: Vec<f64> = result["dq_ratio"]["q1"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(q1.len(), 8);
        assert!(q1.iter().all(|x| x.abs() < 1.0), "{q1:?}");
        let max = q1.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(max > 0.0, "{q1:?}");
        worst.push(max);
    }
    assert!(
        worst[1] > worst[0],
        "a stiffer primary spring must unload more under the bogie twist: {worst:?}"
    );
    let csv = std::fs::read_to_string(out.join("points.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in ["primary_kz", "dq_ratio.q1.1", "dq_total_ratio.8", "q0_n.1"] {
        assert!(header.split(',').any(|c| c == col), "{col}: {header}");
    }
}

/// A one-case study file of the user's: the sidebearer pads' shear stiffness on the tare
/// wagon, as a named variant.
const USER_STUDY: &str = r#"
[study]
name = "my_ky"
reading = "eq15"

[variant]
pads_in_shear = { sidebearer_shear_stiffness_n_per_m = 380e3 }

[[group]]
study = "ky"
table = "ky"
load = "tare"
case = [{ variant = "pads_in_shear" }]
"#;

/// Catches a user's study file that runs another computation than the built-in study's
/// same case (a named variant applied otherwise or not at all: the pads' shear stiffness
/// in series lowers the critical speed of these short runs far below the baseline's,
/// another reading or method), a study.json that forgets which file its cases came from,
/// a bad study file that is not an input error naming the file and the field, and a study
/// file taken for a sweep.
#[test]
fn a_user_study_file_runs_as_the_built_in_case() {
    let d = temp_dir("study-file");
    let file = write(&d, "my_study.toml", USER_STUDY);
    // short runs, a coarse bisection and a 3 mm hunting amplitude: about 3 s per case
    let search = [
        "--duration",
        "2",
        "--range",
        "5",
        "100",
        "--start",
        "20",
        "20",
        "--resolution",
        "5",
        "--hunting-amplitude",
        "3",
        "--method",
        "transient",
        "--load",
        "tare",
        "--json",
    ];
    let run = |extra: &[&str]| -> serde_json::Value {
        let o = raildyn()
            .arg("stability")
            .args(extra)
            .args(search)
            .output()
            .unwrap();
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let mine = run(&["--study-file", &file]);
    let built_in = run(&["--study", "ky"]);
    let ours = &mine["cases"][0];
    let theirs = &built_in["cases"][1];
    assert_eq!(ours["case"]["variant"], theirs["case"]["variant"]);
    assert_eq!(ours["case"]["reading"], theirs["case"]["reading"]);
    assert!(!ours["runs"].as_array().unwrap().is_empty(), "{ours}");
    assert_eq!(ours["runs"], theirs["runs"]);
    assert_eq!(ours["critical_speed_m_s"], theirs["critical_speed_m_s"]);
    // and the variant is applied: the pads in shear are not the baseline's search
    assert!(ours["critical_speed_m_s"].is_number(), "{ours}");
    assert_ne!(
        ours["critical_speed_m_s"],
        built_in["cases"][0]["critical_speed_m_s"]
    );
    assert_eq!(mine["settings"]["study_file"], file.as_str());
    assert!(built_in["settings"].get("study_file").is_none());
    // a variant the file does not define: exit 2, the file and the field named
    let bad = write(
        &d,
        "bad.toml",
        &USER_STUDY.replace("variant = \"pads_in_shear\"", "variant = \"pads\""),
    );
    let o = raildyn()
        .args(["stability", "--study-file", &bad])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("bad.toml")
            && e.contains("group[0].case[0].variant")
            && e.contains("pads_in_shear"),
        "{e}"
    );
    // a study file is not a sweep: `raildyn sweep` says how to run it
    let o = sweep(&[&file, "--dry-run"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--study-file"), "{}", stderr(&o));
}
