//! Running on track against closed forms (issue 8 §4): Klingel's wavelength, the 2-DOF
//! critical speed, the pure-rolling offset in a steady curve.

use std::sync::Arc;

use raildyn::solver::{integrate, solve_static, OdeSettings, StaticSettings};
use raildyn::track::closed_forms::klingel_wavelength;
use raildyn::track::frame::SpeedProfile;
use raildyn::track::geometry_file;
use raildyn::track::run::TrackRun;

fn model(name: &str) -> raildyn::model::Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/running")
        .join(name);
    raildyn::model::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn free_wheelset_has_klingel_wavelength() {
    let m = model("free_wheelset.toml");
    let mut sys = m.system.clone();
    let speed: f64 = std::env::var("V")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5.0);
    let track = geometry_file::embedded("straight").unwrap();
    sys.track = Some(Arc::new(TrackRun::new(
        track,
        0.0,
        SpeedProfile::Constant { speed },
    )));
    let (mut y0, info) =
        solve_static(&sys, &sys.initial_state(), 0.0, &StaticSettings::default()).unwrap();
    eprintln!("static {info:?} z = {}", y0[2]);
    y0[1] = 0.002;
    let settings = OdeSettings {
        rtol: 1e-7,
        ..OdeSettings::default()
    };
    let t_end = 4.0 * 8.25 / speed;
    let run = integrate(&sys, &y0, 0.0, t_end, 0.005, &settings, &mut |_| {});
    eprintln!("{:?} {:?}", run.outcome, run.info);
    let y: Vec<f64> = run.trajectory.y.iter().map(|s| s[1]).collect();
    let half = run.trajectory.y.len() / 2;
    let mx = |k: usize| {
        run.trajectory.y[half..]
            .iter()
            .map(|s| s[k].abs())
            .fold(0.0f64, f64::max)
    };
    eprintln!(
        "late maxima: y {:.4e} yaw {:.4e} vy {:.4e} yawrate {:.4e} roll {:.4e}",
        mx(1),
        mx(5),
        mx(7),
        mx(11),
        mx(3)
    );
    for s in run.trajectory.y.iter().step_by(200) {
        eprintln!(
            "y {:.3e} roll {:.3e} ratio {:.4} yaw {:.3e} pitchrate {:.3e} vx {:.3e}",
            s[1],
            s[3],
            s[3] / s[1],
            s[5],
            s[10],
            s[6]
        );
    }
    let t = &run.trajectory.t;
    // upward zero crossings
    let mut cross = Vec::new();
    for k in 1..y.len() {
        if t[k] > 1.0 && y[k - 1] < 0.0 && y[k] >= 0.0 {
            cross.push(t[k - 1] + (t[k] - t[k - 1]) * (-y[k - 1]) / (y[k] - y[k - 1]));
        }
    }
    eprintln!("crossings {cross:?}");
    let period = (cross[cross.len() - 1] - cross[0]) / (cross.len() - 1) as f64;
    let wl = period * speed;
    let expect = klingel_wavelength(0.46, 0.75, 0.2);
    eprintln!(
        "wavelength {wl} expect {expect} crossings {} amp {:?}",
        cross.len(),
        y.iter().cloned().fold(0.0f64, |a, b| a.max(b.abs()))
    );
    assert!((wl / expect - 1.0).abs() < 0.01);
}
