//! `raildyn run`: the default scenario's JSON, a centred wagon that stays
//! centred with ΣQ equal to its weight, bad input (exit 2 naming the field), and runs that
//! stop early (exit 1, partial histories kept). Each run is short (release build).

use std::path::{Path, PathBuf};

#[path = "common/cli.rs"]
mod cli;
use cli::{json_ok, raildyn, rejects, stderr, temp_dir};

const BASE: &str = r#"
vehicle = "y25_tare"
track = "straight"
speed = 20.0
duration = 1.0

[contact]
level = "conicity"
conicity = 0.2
friction = 0.3
"#;

fn scenario(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Rows of a CSV history: header and values.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The tare wagon on the eq. (15) reading of its axle-box guidance: the reading whose
/// baseline hunts near the study's 65 m/s (docs/stability.md), used where a test needs a
/// search that finds a critical speed.
const EQ15_TARE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/y25_tare_eq15_straight.toml"
);
/// The laden wagon on the eq. (15) reading: its baseline's verdicts are robust to the
/// impulse and the tolerances.
const EQ15_LADEN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/y25_laden_eq15_straight.toml"
);

/// Catches a default run that fails, or whose JSON lacks the summary keys or holds
/// non-finite values.
#[test]
fn default_run_gives_the_summary() {
    let o = raildyn()
        .args(["run", "--duration", "0.5", "--json"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "speed_m_s",
        "duration_s",
        "steps",
        "wall_s",
        "real_time_factor",
        "static_sum_q_n",
        "weight_n",
    ] {
        assert!(v[key].as_f64().unwrap().is_finite(), "{key}: {}", v[key]);
    }
    assert_eq!(v["outcome"], "completed");
    assert_eq!(v["speed_m_s"], 20.0);
    assert!((v["duration_s"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    let ws = v["wheelsets"].as_array().unwrap();
    assert_eq!(ws.len(), 4);
    for w in ws {
        for key in ["max_abs_y_m", "max_abs_yaw_rad", "final_amplitude_m"] {
            assert!(w[key].as_f64().unwrap().is_finite(), "{key}");
        }
    }
    // the 25 kN impulse on wheelset 1 moves it laterally
    assert!(ws[0]["max_abs_y_m"].as_f64().unwrap() > 1e-4);
    let names: Vec<&str> = v["wheels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["11", "12", "21", "22", "31", "32", "41", "42"]);
    for w in v["wheels"].as_array().unwrap() {
        for key in ["max_q_n", "max_y_n", "max_y_over_q"] {
            assert!(w[key].as_f64().unwrap().is_finite(), "{key}");
        }
    }
}

/// Catches an integrator that steps over the 50 ms impulse: at the linear level the
/// equilibrium is exact, the error estimate zero and the steps would grow past the pulse.
#[test]
fn impulse_is_not_stepped_over() {
    let o = raildyn()
        .args(["run", "--contact", "linear", "--duration", "0.5", "--json"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let y1 = v["wheelsets"][0]["max_abs_y_m"].as_f64().unwrap();
    assert!(y1 > 1e-4, "wheelset 1 max |y| {y1}");
    assert!(v["steps"].as_u64().unwrap() > 20);
}

/// Catches a lateral asymmetry in the composed contact, the frame or the equilibrium (a
/// centred wagon on perfect straight track drifting), and wheel loads that do not carry
/// the weight; also that --out writes the histories and the charts.
#[test]
fn centred_wagon_stays_centred() {
    let d = temp_dir("centred");
    let sc = scenario(&d, "centred.toml", BASE);
    let out = d.join("out");
    let o = raildyn()
        .args(["run", "--json", "--scenario"])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sum = v["static_sum_q_n"].as_f64().unwrap();
    let weight = v["weight_n"].as_f64().unwrap();
    assert!(
        (sum / weight - 1.0).abs() < 1e-3,
        "ΣQ {sum} vs weight {weight}"
    );
    let (header, rows) = csv(&out.join("wheelsets.csv"));
    assert_eq!(rows.len(), 201);
    for (k, h) in header.iter().enumerate() {
        if h.starts_with('y') && h.ends_with("_m") {
            let m = rows.iter().map(|r| r[k].abs()).fold(0.0, f64::max);
            assert!(m < 1e-6, "{h}: {m}");
        }
    }
    // the Lenoir faces of a centred wagon: pressed by their links, no lateral friction
    let (header, rows) = csv(&out.join("axleboxes.csv"));
    assert_eq!(header.len(), 2 + 8 * 3, "{header:?}");
    for (k, h) in header.iter().enumerate().skip(2) {
        let col = rows.iter().map(|r| r[k]);
        if h.ends_with("_friction_y_n") {
            let m = col.map(f64::abs).fold(0.0, f64::max);
            assert!(m < 1.0, "{h}: {m} N");
        } else if h.ends_with("_normal_load_n") {
            let m = col.fold(f64::INFINITY, f64::min);
            assert!(m > 1e3, "{h}: {m} N");
        }
    }
    for f in [
        "wheels.csv",
        "friction.csv",
        "axleboxes.csv",
        "car_body.csv",
        "wheelset_lateral_displacement.svg",
        "wheelset_yaw.svg",
        "track-shifting_force.svg",
        "derailment_quotient.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

fn bad(args: &[&str], scenario_text: Option<&str>, needles: &[&str]) {
    let d = temp_dir("bad");
    let mut cmd = raildyn();
    cmd.arg("run").args(args);
    if let Some(t) = scenario_text {
        cmd.arg("--scenario").arg(scenario(&d, "bad.toml", t));
    }
    let o = cmd.output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing in: {err}");
    }
}

/// Catches bad input that runs, panics or exits 1 instead of 2 with file, field and reason.
#[test]
fn bad_input_names_the_field() {
    bad(&["--speed", "0"], None, &["--speed"]);
    bad(&["--speed", "-5"], None, &["--speed"]);
    bad(&["--duration", "0"], None, &["--duration"]);
    bad(&["--duration", "1e6"], None, &["--duration"]);
    bad(
        &[],
        Some(&BASE.replace("\"conicity\"", "\"bogus\"")),
        &["bad.toml", "contact.level", "bogus"],
    );
    bad(
        &[],
        Some(&BASE.replace("friction = 0.3", "")),
        &["bad.toml", "contact.friction", "missing"],
    );
    bad(
        &[],
        Some(&BASE.replace("conicity = 0.2", "")),
        &["contact.conicity"],
    );
    bad(
        &[],
        Some(&BASE.replace("speed = 20.0", "speed = -1.0")),
        &["bad.toml", "speed"],
    );
    bad(
        &[],
        Some(&BASE.replace("duration = 1.0", "duration = 1e9")),
        &["bad.toml", "duration"],
    );
    bad(
        &[],
        Some(&format!("{BASE}\nwarp = 9\n")),
        &["bad.toml", "warp"],
    );
    bad(
        &[],
        Some(&BASE.replace("y25_tare", "no_such_wagon")),
        &["vehicle", "no_such_wagon"],
    );
    bad(
        &[],
        Some(&format!("{BASE}\n[impulse]\nwheelset = 7\npeak = 1000.0\n")),
        &["impulse.wheelset"],
    );
    // a track file with an unknown section
    let d = temp_dir("badtrack");
    std::fs::write(d.join("t.toml"), "[nonsense]\nx = 1\n").unwrap();
    let sc = scenario(&d, "s.toml", &BASE.replace("\"straight\"", "\"t.toml\""));
    let o = raildyn()
        .arg("run")
        .arg("--scenario")
        .arg(&sc)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("t.toml"), "{}", stderr(&o));
}

/// Catches a run that stops early but exits 0, says nothing of where, or loses the
/// histories computed before the stop: a wall-time bound and a derailment.
#[test]
fn failed_runs_exit_1_and_keep_histories() {
    let d = temp_dir("fail");
    let sc = scenario(
        &d,
        "slow.toml",
        &BASE
            .replace("duration = 1.0", "duration = 600.0")
            .replace("[contact]", "[solver]\nmax_wall_time = 0.1\n\n[contact]"),
    );
    let out = d.join("out");
    let o = raildyn()
        .args(["run", "--scenario"])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("failed at t =") && err.contains("wall-time"),
        "{err}"
    );
    let (_, rows) = csv(&out.join("wheelsets.csv"));
    assert!(!rows.is_empty());
    // derailment: a 1 mm derailment shift (past a 0.5 mm flangeway with a soft flange)
    // passed by the 25 kN impulse
    let sc = scenario(
        &d,
        "derail.toml",
        &format!("{BASE}flange_clearance = 0.0005\nflange_stiffness = 1.0e3\nderailment_shift = 0.001\n\n[impulse]\nwheelset = 1\npeak = 25000.0\n"),
    );
    let out = d.join("out_derail");
    let o = raildyn()
        .args(["run", "--json", "--scenario"])
        .arg(&sc)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("derailment: wheelset 1"), "{err}");
    assert!(err.contains("s = "), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["outcome"], "failed");
    let t = v["failure"]["t"].as_f64().unwrap();
    let (_, rows) = csv(&out.join("wheels.csv"));
    assert!(rows.len() > 2);
    assert!((rows.last().unwrap()[0] - t).abs() < 1e-9);
}

/// Catches a lateral field or synthesised irregularities that are ignored (the wagon
/// stays centred) or that make the run fail.
#[test]
fn field_and_irregularities_move_the_wagon() {
    let d = temp_dir("field");
    let text = BASE.replace("duration = 1.0", "duration = 0.3");
    let run = |name: &str, extra: &str| -> serde_json::Value {
        let sc = scenario(&d, name, &format!("{text}{extra}"));
        let o = raildyn()
            .args(["run", "--json", "--scenario"])
            .arg(&sc)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let v = run("field.toml", "\n[field]\nlateral_acceleration = 1.0\n");
    let y = v["wheelsets"][0]["max_abs_y_m"].as_f64().unwrap();
    assert!(y > 1e-4, "lateral field: max |y| {y}");
    let w = v["weight_n"].as_f64().unwrap();
    assert!((v["static_sum_q_n"].as_f64().unwrap() / w - 1.0).abs() < 1e-3);
    // the irregularities start just ahead of wheelset 1 (x = 5.5 m) and fade in over 2 m
    let v = run(
        "irr.toml",
        "\n[irregularities.synthesis]\nspectrum = \"erri_b176_high\"\nseed = 7\ns_start = 5.6\nlength = 60.0\nfade_in = 2.0\n",
    );
    let y = v["wheelsets"][0]["max_abs_y_m"].as_f64().unwrap();
    assert!(y > 1e-5, "irregular track: max |y| {y}");
}

/// Catches an eigen command that does not linearise the running system or misreports:
/// the tare wagon without friction (conicity 0.2) has a linear critical speed inside
/// 2–20 m/s, its hunting mode is unstable above it and stable below it, and bad ranges
/// are input errors (exit 2).
#[test]
fn eigen_reports_modes_and_a_critical_speed() {
    let j = json_ok(&[
        "eigen",
        "--friction",
        "removed",
        "--critical",
        "2",
        "20",
        "--json",
    ]);
    let vc = j["critical_speed"]["speed_m_s"]
        .as_f64()
        .expect("a critical speed");
    assert!(vc > 2.0 && vc < 20.0, "{vc}");
    assert!(j["modes"].as_array().unwrap().len() > 10);
    for (v, unstable) in [(vc - 1.0, false), (vc + 1.0, true)] {
        let j = json_ok(&[
            "eigen",
            "--friction",
            "removed",
            "--speed",
            &v.to_string(),
            "--json",
        ]);
        let re = j["hunting"]["real"].as_f64().unwrap();
        assert_eq!(re > 0.0, unstable, "Re {re} at {v} m/s (V_c {vc})");
    }
    let bad = raildyn()
        .args(["eigen", "--critical", "20", "5"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--critical"));
}

/// Catches a curving command that ignores its flags: one radius and load give one run
/// with the asked anc and the JSON fields docs/curving.md documents (the wheels' mid-arc
/// Y summing to the wheelset's ΣY, Ψ0 = a/R, the binding Prud'homme limit); an unknown
/// radius is an input error naming `--radius`.
#[test]
fn curving_runs_one_curve_and_rejects_unknown_radii() {
    let j = json_ok(&["curving", "--load", "tare", "--radius", "1000", "--json"]);
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 1);
    assert!((runs[0]["anc_m_s2"].as_f64().unwrap() - 0.6).abs() < 1e-9);
    assert!((runs[0]["radius_m"].as_f64().unwrap() - 1000.0).abs() < 1e-6);
    // the documented JSON fields; the two wheels' mid-arc Y sum to the wheelset's ΣY
    assert!(runs[0]["contact"].is_string());
    // Nadal's limit at the S1002 flange angle (its 70° flank) and the run's μ = 0.3
    let gamma = runs[0]["flange_angle_rad"].as_f64().unwrap();
    assert!(
        (gamma.to_degrees() - 70.0).abs() < 0.5,
        "{}",
        gamma.to_degrees()
    );
    let mu = runs[0]["friction"].as_f64().unwrap();
    let nadal = runs[0]["nadal_limit"].as_f64().unwrap();
    assert!((nadal - (gamma.tan() - mu) / (1.0 + mu * gamma.tan())).abs() < 1e-12);
    let limit = runs[0]["prudhomme_limit_n"].as_f64().unwrap();
    for w in runs[0]["wheelsets"].as_array().unwrap() {
        let f = |k: &str| w[k].as_f64().unwrap_or_else(|| panic!("{k}: {w}"));
        for k in ["sum_y_max_n", "yaw_steady_rad", "yaw_peak_rad"] {
            assert!(f(k).is_finite(), "{k}");
        }
        assert!((f("psi0_rad") - 0.9 / 1000.0).abs() < 1e-12);
        assert!(w["y_over_q_max"]["left"].as_f64().unwrap().is_finite());
        assert!(w["y_over_q_max"]["right"].as_f64().unwrap().is_finite());
        let sum = f("y_left_n") + f("y_right_n");
        assert!((sum - f("sum_y_mid_n")).abs() < 1e-6 * f("sum_y_mid_n").abs() + 1e-6);
        assert!(f("prudhomme_n") >= limit);
    }
    let bad = raildyn()
        .args(["curving", "--radius", "300"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--radius"));
}

/// Catches curving runs on irregular track that ignore the irregularities, are not
/// reproducible or lose their histories: the laden wagon at R = 400 m on ERRI B176
/// low-level irregularities (seed 3) gives the same figures twice, a larger peak ΣY than
/// on perfect track, CSV histories and SVG charts per run; a cant outside [0, 200] mm is
/// an input error.
#[test]
fn curving_on_irregular_track_writes_histories() {
    let dir = temp_dir("curving_irregular");
    let out = dir.to_string_lossy().into_owned();
    let irregular = [
        "curving",
        "--load",
        "laden",
        "--radius",
        "400",
        "--irregularities",
        "erri-b176-low",
        "--seed",
        "3",
        "--json",
    ];
    let mut with_out = irregular.to_vec();
    with_out.extend(["--out", out.as_str()]);
    let a = json_ok(&with_out);
    let b = json_ok(&irregular);
    let perfect = json_ok(&["curving", "--load", "laden", "--radius", "400", "--json"]);
    let peak = |j: &serde_json::Value| {
        j["runs"][0]["wheelsets"][0]["sum_y_max_n"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(peak(&a), peak(&b), "same seed, same run");
    assert!(
        peak(&a) > peak(&perfect),
        "{} vs {}",
        peak(&a),
        peak(&perfect)
    );
    let run_dir = dir.join("laden_r400");
    let (header, rows) = csv(&run_dir.join("wheelsets.csv"));
    assert!(header.iter().any(|h| h.starts_with("sum_y1")), "{header:?}");
    assert!(rows.len() > 100);
    for chart in [
        "track-shifting_force.svg",
        "wheelset_yaw.svg",
        "derailment_quotient.svg",
    ] {
        assert!(run_dir.join(chart).exists(), "{chart}");
    }
    let bad = raildyn()
        .args(["curving", "--radius", "400", "--cant", "250"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--cant"));
}

/// Catches a stability command that does not search: the runs it reports bracket the
/// critical speed within 0.25 m/s (stable below, unstable above), each run says how long
/// the judged run was and how it ended, the tolerance check reruns the bracket (the tare
/// baseline's verdicts hold at 10× tighter tolerances), and bad ranges are input errors.
#[test]
fn stability_brackets_the_critical_speed() {
    let j = json_ok(&[
        "stability",
        "--scenario",
        EQ15_TARE,
        "--duration",
        "6",
        "--start",
        "55",
        "10",
        "--tolerance-check",
        "--json",
    ]);
    let lo = j["search"]["bracket_m_s"][0].as_f64().unwrap();
    let hi = j["search"]["bracket_m_s"][1].as_f64().unwrap();
    let check = &j["tolerance_check"];
    assert_eq!(check["factor"].as_f64(), Some(10.0));
    assert_eq!(check["stable_speed_m_s"].as_f64(), Some(lo));
    assert_eq!(check["unstable_speed_m_s"].as_f64(), Some(hi));
    assert_eq!(check["stable_holds"].as_bool(), Some(true), "{check}");
    assert_eq!(check["unstable_holds"].as_bool(), Some(true), "{check}");
    for r in j["search"]["runs"].as_array().unwrap() {
        let d = r["duration_s"].as_f64().unwrap();
        assert!([6.0, 12.0, 24.0].contains(&d), "{d}");
        assert!(r["final_growth"].as_f64().is_some_and(|g| g > 0.0));
    }
    assert!(hi > lo && hi - lo <= 0.25 + 1e-9, "{lo} {hi}");
    // the seed's tare critical speed is 65 m/s (Table 4.4)
    assert!(lo > 0.8 * 65.0 && hi < 1.2 * 65.0, "{lo} {hi}");
    for r in j["search"]["runs"].as_array().unwrap() {
        let (v, stable) = (
            r["speed_m_s"].as_f64().unwrap(),
            r["stable"].as_bool().unwrap(),
        );
        assert_eq!(
            stable,
            v <= lo,
            "run at {v} m/s: stable {stable}, bracket {lo}–{hi}"
        );
    }
    let bad = raildyn()
        .args(["stability", "--range", "30", "10"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--range"));
    rejects("stability", "--resolution", &["0", "-1", "NaN", "11"]);
}

/// Catches a scan that misreports its windows: the tare wagon (eq. (15) reading) under a
/// steady lateral acceleration of 1 m/s² starts hunting between 20 and 40 m/s; the
/// boundaries alternate from an onset, the critical speed is the first onset, every run's
/// verdict matches the window it lies in (the scan's search for windows where the verdict
/// is not monotone is checked on a synthetic verdict in `scan::tests`), and a bad step is an
/// input error naming `--scan`.
#[test]
fn stability_scan_finds_a_stable_window_above_hunting() {
    let d = temp_dir("scan");
    let text = include_str!("../scenarios/y25_tare_eq15_straight.toml").to_string()
        + "\n[field]\nlateral_acceleration = 1.0\n";
    let sc = scenario(&d, "tare_ay.toml", &text);
    let sc = sc.to_str().unwrap();
    let j = json_ok(&[
        "stability",
        "--scenario",
        sc,
        "--range",
        "20",
        "70",
        "--scan",
        "10",
        "--resolution",
        "2.5",
        "--json",
    ]);
    let scan = &j["scan"];
    let bounds = scan["boundaries"].as_array().unwrap();
    let onsets: Vec<bool> = bounds
        .iter()
        .map(|b| b["onset"].as_bool().unwrap())
        .collect();
    assert!(!onsets.is_empty(), "{scan}");
    for (k, onset) in onsets.iter().enumerate() {
        assert_eq!(*onset, k % 2 == 0, "{scan}");
    }
    let speed = |k: usize| bounds[k]["speed_m_s"].as_f64().unwrap();
    assert!(speed(0) > 20.0 && speed(0) < 40.0, "{scan}");
    assert_eq!(j["critical_speed_m_s"].as_f64(), Some(speed(0)));
    assert_eq!(j["search"]["critical_speed_m_s"].as_f64(), Some(speed(0)));
    for r in scan["runs"].as_array().unwrap() {
        let (v, stable) = (
            r["speed_m_s"].as_f64().unwrap(),
            r["stable"].as_bool().unwrap(),
        );
        // inside the k-th window after k boundaries below v: hunting when k is odd
        let below = (0..bounds.len()).filter(|&k| speed(k) < v).count();
        assert_eq!(stable, below % 2 == 0, "run at {v} m/s: {scan}");
    }
    rejects("stability", "--scan", &["0", "-1", "NaN", "1e-4"]);
}

/// Catches an ensemble or a tightening that changes a verdict it should not, or accepts a
/// bad value: the laden baseline's verdicts (eq. (15) reading) are robust, so an ensemble
/// of 2 (impulse ±2 %) and `--tighten 10` keep its critical speed
/// within 0.5 m/s, every run of the ensemble search is unstable only where a
/// member hunted, and out-of-range values are input errors naming the flag.
#[test]
fn stability_ensemble_and_tighten_keep_a_robust_critical_speed() {
    let search = |extra: &[&str]| {
        let mut args = vec![
            "stability",
            "--scenario",
            EQ15_LADEN,
            "--duration",
            "6",
            "--start",
            "55",
            "10",
            "--json",
        ];
        args.extend_from_slice(extra);
        let j = json_ok(&args);
        assert!(
            j["settings"]["ensemble_runs"].is_u64() && j["settings"]["tighten_factor"].is_f64(),
            "{j}"
        );
        j
    };
    let single = search(&[]);
    let v1 = single["search"]["critical_speed_m_s"].as_f64().unwrap();
    let ens = search(&["--ensemble", "2"]);
    let v2 = ens["search"]["critical_speed_m_s"].as_f64().unwrap();
    assert!(
        v2 <= v1 + 1e-9 && v1 - v2 <= 0.5,
        "single {v1}, ensemble {v2}"
    );
    for r in ens["search"]["runs"].as_array().unwrap() {
        let scale = r["impulse_scale"].as_f64().unwrap();
        assert!(scale == 1.0 || scale == 1.02, "{r}");
    }
    let tight = search(&["--tighten", "10"]);
    let v3 = tight["search"]["critical_speed_m_s"].as_f64().unwrap();
    assert!((v3 - v1).abs() <= 0.5, "default {v1}, 10× tighter {v3}");
    rejects("stability", "--ensemble", &["0", "10", "-1"]);
    rejects("stability", "--tighten", &["0.5", "NaN", "1e4", "-2"]);
}

/// Catches `--method` or `--load both` ignored or misreported: the eigenvalue method for
/// both loads gives one object per load with the two friction treatments and no transient
/// search, the tare one equal to `raildyn eigen --critical` over the same range; the
/// friction study restricted to eigenvalues has only the Linear cases, and a study without
/// eigenvalue cases is an input error naming `--method`.
#[test]
fn stability_method_and_both_loads() {
    let j = json_ok(&["stability", "--load", "both", "--method", "eigen", "--json"]);
    let loads = j["loads"].as_array().expect("one object per load");
    assert_eq!(loads.len(), 2);
    for (o, load) in loads.iter().zip(["tare", "laden"]) {
        assert_eq!(o["load"], load);
        assert!(
            o.get("search").is_none(),
            "no transient search with --method eigen"
        );
        for k in ["removed", "viscous"] {
            assert!(o["eigen"][k]["note"].is_string(), "{load} {k}: {o}");
        }
    }
    let direct = json_ok(&[
        "eigen",
        "--friction",
        "viscous",
        "--critical",
        "5",
        "100",
        "--json",
    ]);
    let a = loads[0]["eigen"]["viscous"]["speed_m_s"].as_f64().unwrap();
    let b = direct["critical_speed"]["speed_m_s"].as_f64().unwrap();
    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    // the study's tables run on the eq. (15) reading
    let direct = json_ok(&[
        "eigen",
        "--scenario",
        EQ15_TARE,
        "--friction",
        "viscous",
        "--critical",
        "5",
        "100",
        "--json",
    ]);
    let b = direct["critical_speed"]["speed_m_s"].as_f64().unwrap();
    let study = json_ok(&[
        "stability",
        "--study",
        "friction",
        "--load",
        "tare",
        "--method",
        "eigen",
        "--json",
    ]);
    let cases = study["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2, "the two Linear cases");
    assert!(cases
        .iter()
        .all(|c| c["case"]["method"].as_str().unwrap().starts_with("eigen")));
    let e = &study["eigen"]["tare"];
    assert!((e["viscous_critical_speed_m_s"].as_f64().unwrap() - b).abs() < 1e-9);
    let bad = raildyn()
        .args(["stability", "--study", "conicity", "--method", "eigen"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--method"), "{}", stderr(&bad));
}

/// Settings of a study.json of the friction study on the tare wagon.
fn study_settings(duration: f64) -> raildyn::analysis::study_file::FileSettings {
    use raildyn::analysis::stability::{DecayCriterion, SearchSettings};
    use raildyn::analysis::stability_study::{Study, StudySettings};
    raildyn::analysis::study_file::FileSettings::new(
        Study::Friction,
        &[raildyn::analysis::LoadCase::Tare],
        StudySettings {
            search: SearchSettings {
                wheelset: 1,
                duration,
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
    )
}

/// Case `index` of the friction study on the tare wagon with a critical speed.
fn study_case(index: usize, speed: f64) -> raildyn::analysis::stability_study::CaseResult {
    use raildyn::analysis::stability_study::{cases, CaseResult, Study};
    let case = cases(Study::Friction, &[raildyn::analysis::LoadCase::Tare]).unwrap()[index].clone();
    CaseResult {
        deviation: case.seed_m_s.map(|s| (speed - s) / s),
        case,
        critical_speed_m_s: Some(speed),
        frequency_hz: Some(6.5),
        wavelength_m: Some(9.6),
        limit_cycle_amplitude_m: Some(0.005),
        en14363_stable_up_to_m_s: Some(70.0),
        en14363_unstable_from_m_s: None,
        runs: Vec::new(),
        note: "stable at …".into(),
        wall_s: 1.0,
    }
}

/// Catches a merge that loses, duplicates or reorders shard cases, or mixes studies.
#[test]
fn merge_combines_shards_in_study_order() {
    use raildyn::analysis::study_file::to_json;
    let d = std::env::temp_dir().join(format!("raildyn_merge_{}", std::process::id()));
    let write = |name: &str, cases: Vec<_>, duration: f64| {
        let p = d.join(name);
        std::fs::create_dir_all(&p).unwrap();
        let j = to_json(&study_settings(duration), &cases);
        std::fs::write(p.join("study.json"), j.to_string()).unwrap();
        p
    };
    let a = write("a", vec![study_case(2, 30.0), study_case(0, 62.0)], 8.0);
    let b = write("b", vec![study_case(1, 50.0), study_case(0, 62.0)], 8.0);
    let j = json_ok(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--json"]);
    let speeds: Vec<f64> = j["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["critical_speed_m_s"].as_f64().unwrap())
        .collect();
    assert_eq!(speeds, vec![62.0, 50.0, 30.0]);
    assert_eq!(j["tables"][0]["rows"].as_array().unwrap().len(), 3);
    // a shard of another study, and a file that is not a study, are input errors
    let c = write("c", vec![study_case(3, 20.0)], 4.0);
    let bad = raildyn()
        .args(["merge", a.to_str().unwrap(), c.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("settings.search.duration_s"),
        "{}",
        stderr(&bad)
    );
    std::fs::write(c.join("study.json"), "{\"cases\": 3}").unwrap();
    let bad = raildyn()
        .args(["merge", c.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    std::fs::remove_dir_all(&d).ok();
}

/// Catches a report that computes for a minute before refusing a bad --stability input.
#[test]
fn report_refuses_a_missing_stability_study_first() {
    let d = std::env::temp_dir().join(format!("raildyn_report_{}", std::process::id()));
    let out = raildyn()
        .args([
            "report",
            "--out",
            d.join("r").to_str().unwrap(),
            "--stability",
            d.join("nothing").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("study.json"));
    std::fs::remove_dir_all(&d).ok();
}
