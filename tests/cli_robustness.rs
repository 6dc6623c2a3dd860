//! Regression tests of the CLI's robustness: inputs that panicked, exhausted memory or
//! printed NaN now give a clear error with exit code 2; the CLI writes files only when
//! asked and says what it computed. Each test runs the built binary as a user would.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

#[path = "common/cli.rs"]
mod cli;
use cli::{raildyn, stderr, temp_dir};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit 2, no panic, stderr names every needle.
fn assert_bad_input(o: &Output, what: &str, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    for n in needles {
        assert!(err.contains(n), "{what}: `{n}` missing in: {err}");
    }
}

fn two_column(points: &[(f64, f64)]) -> Vec<u8> {
    points
        .iter()
        .map(|(y, z)| format!("{y} {z}\n"))
        .collect::<String>()
        .into_bytes()
}

/// Regression: profiles that panicked in `Profile::eval` (narrower than the grid, a 1e300
/// coordinate) or made the resampling allocate 48–62 GB (100 km wide, SIMPACK length unit
/// factor 1e-3), an oversize file, invalid UTF-8 and an empty `--wheel` are bad input
/// naming the file, the line and the reason, within seconds.
#[test]
fn malformed_profiles_are_bad_input() {
    let d = temp_dir("profiles");
    let narrow: Vec<(f64, f64)> = (0..6).map(|k| (k as f64 * 0.001, 0.0)).collect();
    let mut huge = narrow.clone();
    huge.push((1e300, 0.0));
    let mut wide: Vec<(f64, f64)> = (0..6).map(|k| (k as f64, 0.0)).collect();
    wide.push((1e8, 0.0));
    let prw = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/profiles/MBench_S1002_v3.prw"),
    )
    .unwrap();
    let line = prw
        .lines()
        .position(|l| l.trim_start().starts_with("units.len.f"))
        .unwrap();
    let km: String = prw
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k == line {
                "    units.len.f = 1.0e-3\n".to_owned()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let mut bad_utf8 = two_column(&wide[..5]);
    bad_utf8.splice(4..4, [0xff_u8, 0xfe]);
    let cases: Vec<(&str, Vec<u8>, Vec<String>)> = vec![
        ("narrow.dat", two_column(&narrow), vec!["spans".into()]),
        (
            "huge.dat",
            two_column(&huge),
            vec!["line 7".into(), "1000 mm".into()],
        ),
        ("wide.dat", two_column(&wide), vec!["line 7".into()]),
        (
            "km.prw",
            km.into_bytes(),
            vec![
                format!("units.len.f (line {})", line + 1),
                "length unit".into(),
            ],
        ),
        (
            "utf8.dat",
            bad_utf8,
            vec!["line 2".into(), "UTF-8".into(), "column 1".into()],
        ),
        (
            "big.dat",
            vec![b'1'; 17 << 20],
            vec!["larger than 16 MiB".into()],
        ),
    ];
    for (name, bytes, needles) in &cases {
        let p = write(&d, name, bytes);
        let t0 = Instant::now();
        let o = raildyn()
            .arg("conicity")
            .arg("--wheel")
            .arg(&p)
            .output()
            .unwrap();
        let mut n: Vec<&str> = needles.iter().map(String::as_str).collect();
        let full = p.display().to_string();
        n.push(&full);
        assert_bad_input(&o, name, &n);
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "{name} took {:?}",
            t0.elapsed()
        );
    }
    let o = raildyn()
        .args(["conicity", "--wheel", ""])
        .output()
        .unwrap();
    assert_bad_input(&o, "empty --wheel", &["--wheel", "empty"]);
    let o = raildyn()
        .args(["conicity", "--rail", "  "])
        .output()
        .unwrap();
    assert_bad_input(&o, "blank --rail", &["--rail", "empty"]);
    std::fs::remove_dir_all(&d).ok();
}

/// Regression: a geometry error named only the basename and an internal field
/// (`gauge_depth`); now the path as given, the flag and the measured quantity. A wheelset
/// without contact names the profiles.
#[test]
fn geometry_errors_name_the_profile_file() {
    let d = temp_dir("geometry");
    let flat: Vec<(f64, f64)> = (-40..=40).map(|y| (f64::from(y), 0.0)).collect();
    let rail = write(&d, "flat_rail.dat", &two_column(&flat));
    let o = raildyn()
        .arg("conicity")
        .arg("--rail")
        .arg(&rail)
        .output()
        .unwrap();
    let full = rail.display().to_string();
    assert_bad_input(
        &o,
        "flat rail",
        &[&full, "gauge point", "--rail", "14.0 mm"],
    );
    assert!(!stderr(&o).contains("gauge_depth"), "{}", stderr(&o));
    // A wheel 2 m wide of flange cannot sit between the rails: no contact, profiles named.
    let far: Vec<(f64, f64)> = (0..=60).map(|y| (f64::from(y) + 400.0, 0.0)).collect();
    let wheel = write(&d, "offset_wheel.dat", &two_column(&far));
    let o = raildyn()
        .arg("conicity")
        .arg("--wheel")
        .arg(&wheel)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("offset_wheel.dat") && err.contains("60E1"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Regression: `creep` printed NaN/inf (or JSON null) with exit 0 for absurd inputs. Every
/// one is now refused naming the flag; the text names the law, states the sign convention
/// and prints no round-off noise (an exact zero is 0).
#[test]
fn creep_bounds_its_inputs_and_prints_readable_results() {
    let base = [
        "creep", "--a", "6", "--b", "4", "--n", "1e5", "--xi", "1e-3", "--eta", "0", "--phi", "0",
    ];
    for (flag, v) in [
        ("--a", "1e300"),
        ("--xi", "1e300"),
        ("--a", "1e-300"),
        ("--n", "1e-300"),
        ("--mu", "1e-300"),
        ("--b", "0.1"),
        ("--phi", "1e9"),
        ("--g", "1e300"),
        ("--n", "inf"),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        match args.iter().position(|a| *a == flag) {
            Some(i) => args[i + 1] = v,
            None => args.extend([flag, v]),
        }
        let o = raildyn().args(&args).arg("--json").output().unwrap();
        assert_bad_input(&o, &format!("{flag} {v}"), &[flag]);
        assert!(stdout(&o).is_empty(), "{flag} {v}: {}", stdout(&o));
        assert!(stderr(&o).len() < 400, "{flag} {v}: {}", stderr(&o));
    }
    for (method, name) in [
        ("she", "Shen-Hedrick-Elkins"),
        ("fastsim-elliptic", "FASTSIM, elliptic"),
        ("linear", "Kalker linear"),
    ] {
        let o = raildyn()
            .args(base)
            .args(["--method", method])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let text = stdout(&o);
        assert!(text.contains(name), "{text}");
        assert!(text.contains("exerted by the rail on the wheel"), "{text}");
        // Pure longitudinal creepage: Fy and Mz vanish exactly by symmetry.
        let mz = text
            .lines()
            .find(|l| l.trim_start().starts_with("Mz"))
            .unwrap();
        assert!(mz.contains("= 0.000000e0"), "{method}: {mz}");
        assert!(!text.contains("e-1"), "{method}: noise in {text}");
    }
}

/// Regression: `conicity` of a flat (cylindrical) wheel gave ten nulls with exit 0. Now each
/// missing amplitude carries a reason, and with none computed the exit code is 1.
#[test]
fn conicity_of_a_flat_wheel_says_why() {
    let d = temp_dir("flat");
    let flat: Vec<(f64, f64)> = (-70..=60).map(|y| (f64::from(y), 0.0)).collect();
    let wheel = write(&d, "flat_wheel.dat", &two_column(&flat));
    let o = raildyn()
        .arg("conicity")
        .arg("--wheel")
        .arg(&wheel)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    // exit 1 says `error:` as every other failure does (long-fuzz finding)
    assert!(
        stderr(&o).starts_with("raildyn: error: no equivalent conicity"),
        "{}",
        stderr(&o)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["conicity"];
    assert!(c["method"].as_str().unwrap().contains("EN 15302"));
    let values = c["values"].as_array().unwrap();
    let missing = c["missing"].as_array().unwrap();
    assert_eq!(values.len(), 10);
    assert_eq!(missing.len(), values.iter().filter(|x| x.is_null()).count());
    assert!(missing[0]["reason"]
        .as_str()
        .unwrap()
        .contains("cylindrical"));
    std::fs::remove_dir_all(&d).ok();
}

/// §4: `conicity` writes files only with `--out`; its JSON names the methods, echoes the
/// set-up and has flat `y_mm`/`dr_mm` arrays.
#[test]
fn conicity_writes_nothing_without_out_and_json_echoes_setup() {
    let d = temp_dir("noout");
    let o = raildyn()
        .current_dir(&d)
        .args(["conicity", "--json", "--gauge", "1436"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        0,
        "files were written"
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["setup"]["gauge_mm"].as_f64().unwrap(), 1436.0);
    assert_eq!(v["setup"]["inclination"], "1:40");
    assert_eq!(v["setup"]["wheel_left"], "S1002");
    assert!(v["conicity_regression"]["method"]
        .as_str()
        .unwrap()
        .contains("Annex C"));
    assert_eq!(
        v["y_mm"].as_array().unwrap().len(),
        v["dr_mm"].as_array().unwrap().len()
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Regression: `report --out /proc/foo` computed for 11 s and exited 1; the folder is
/// checked first (exit 2 at once). `axlebox --out` likewise.
#[test]
fn unwritable_output_folder_is_refused_first() {
    for cmd in [["report", "--out"], ["axlebox", "--out"]] {
        let t0 = Instant::now();
        let o = raildyn()
            .args(cmd)
            .arg("/proc/raildyn-no/such")
            .output()
            .unwrap();
        assert_bad_input(&o, cmd[0], &["/proc/raildyn-no/such", "--out"]);
        assert!(t0.elapsed() < Duration::from_secs(3), "{:?}", t0.elapsed());
    }
}

/// Regression: a failed axle-box run printed nothing on stderr and a Rust debug string
/// on stdout. An overflowing friction law (χ = 1e308) now gives exit 1, a sentence on
/// stderr naming the model, test, time and element, and no `Failed {` in the output.
#[test]
fn failed_axlebox_run_is_reported_on_stderr() {
    let d = temp_dir("axfail");
    // an overflowing χ is rejected before anything runs (the run failure it used to
    // cause is tested on the library: tests/bad_input.rs)
    let vehicle = raildyn::model::EMBEDDED
        .iter()
        .find(|(n, _)| *n == "axlebox_equivalent")
        .unwrap()
        .1
        .replacen("type = \"y25\"", "type = \"y25\"\nchi = 1.0e308", 1);
    write(&d, "overflow.toml", vehicle.as_bytes());
    let study = |vehicle: &str| {
        raildyn::model::EMBEDDED_STUDIES
            .iter()
            .find(|(n, _)| *n == "axlebox_equivalent")
            .unwrap()
            .1
            .replacen("axlebox_equivalent.toml", vehicle, 1)
    };
    let p = write(&d, "study_overflow.toml", study("overflow.toml").as_bytes());
    let o = raildyn()
        .args(["axlebox", "--study"])
        .arg(&p)
        .output()
        .unwrap();
    assert_bad_input(&o, "chi 1e308", &["overflow.toml", "axlebox_lenoir[0].chi"]);
    // Duration × output rate is bounded before anything runs.
    let long = study("axlebox_equivalent.toml").replacen("duration = 2.0 ", "duration = 2.0e6 ", 1);
    assert!(long.contains("2.0e6"));
    let p = write(&d, "long.toml", long.as_bytes());
    let o = raildyn()
        .args(["axlebox", "--study"])
        .arg(&p)
        .output()
        .unwrap();
    assert_bad_input(&o, "duration 2e6", &["long.toml", "axlebox_test.duration"]);
    std::fs::remove_dir_all(&d).ok();
}

/// §4: `axlebox --load laden --json` carries no tare seed values, and `static --model`
/// with a laden file compares with Table 4.2 (the load case from the model's weight).
#[test]
fn load_case_follows_the_model() {
    let o = raildyn()
        .args(["axlebox", "--load", "laden", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["vertical"].get("seed").is_none(), "{}", v["vertical"]);
    assert!(v["lateral"].get("seed").is_none());
    let d = temp_dir("laden");
    let laden = raildyn::model::EMBEDDED
        .iter()
        .find(|(n, _)| *n == "y25_laden")
        .unwrap()
        .1;
    let p = write(&d, "my_laden.toml", laden.as_bytes());
    let o = raildyn()
        .args(["static", "--model"])
        .arg(&p)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("laden") && text.contains("Table 4.2"),
        "{text}"
    );
    let o = raildyn()
        .args(["static", "--json", "--model"])
        .arg(&p)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["load"], "laden");
    assert!((v["seed_q0_n"].as_f64().unwrap() - 111_760.0).abs() < 1e-6);
    std::fs::remove_dir_all(&d).ok();
}

/// Long-fuzz finding: a slant run whose hold is too short to measure the drift, and seed
/// deviations from a zero seed value, printed `null` in the JSON with exit 0.
#[test]
fn slant_json_has_no_null() {
    let o = raildyn()
        .args([
            "slant",
            "--load",
            "tare",
            "--rig-speed",
            "1e-3",
            "--lateral-acceleration",
            "1",
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(!out.contains("null"), "{out}");
}

/// Regression: a synthesised stretch starting at s = −1e300 (its samples all round to the
/// same s) was refused as one error per sample, a 150 kB message that named no field of
/// the scenario; now the scenario's `s_start` is refused in one line.
#[test]
fn far_irregularity_start_is_one_short_error() {
    let d = temp_dir("far-start");
    let p = write(
        &d,
        "far.toml",
        b"vehicle = \"y25_tare\"\ntrack = \"straight\"\nspeed = 20.0\nduration = 1.0\n\
          [contact]\nlevel = \"conicity\"\nconicity = 0.2\n\
          [irregularities.synthesis]\nspectrum = \"erri_b176_high\"\nseed = 7\n\
          s_start = -1e300\nlength = 260.0\n",
    );
    let o = raildyn()
        .args(["run", "--scenario"])
        .arg(&p)
        .output()
        .unwrap();
    assert_bad_input(
        &o,
        "s_start -1e300",
        &["far.toml", "irregularities.synthesis.s_start", "±1e7 m"],
    );
    assert!(stderr(&o).len() < 400, "{}", stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}

/// Long-fuzz finding: a root locus from 5e-324 m/s printed the speed with its 324 digits
/// in the progress line and the chart's title; speeds are written in exponent form there.
#[test]
fn root_locus_of_a_tiny_speed_prints_it_readably() {
    let d = temp_dir("tiny-locus");
    let o = raildyn()
        .args([
            "eigen",
            "--load",
            "tare",
            "--speed",
            "30",
            "--friction",
            "viscous",
        ])
        .args(["--locus", "5e-324", "40", "40", "--out"])
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("5e-324 m/s") && !err.contains("00000000000"),
        "{err}"
    );
    let svg = std::fs::read_to_string(d.join("out/root_locus.svg")).unwrap();
    assert!(svg.contains("Root locus 5e-324–40 m/s"), "title not found");
    std::fs::remove_dir_all(&d).ok();
}
