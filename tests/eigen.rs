//! Eigenvalue analysis on track against the closed form of the 2-DOF
//! sprung wheelset (Routh–Hurwitz, docs/wheel-rail.md §3).

mod common;

use std::sync::Arc;

use raildyn::analysis::eigen::{least_damped_hunting, linearise, modes};
use raildyn::solver::{solve_static, StaticSettings};
use raildyn::track::closed_forms::critical_speed_2dof;
use raildyn::track::frame::SpeedProfile;
use raildyn::track::geometry_file;
use raildyn::track::run::TrackRun;

/// Real part of the least-damped hunting mode of the sprung wheelset at `speed`.
fn hunting_real_part(speed: f64) -> (f64, f64) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/running/sprung_wheelset.toml");
    let mut sys = raildyn::model::load(&path)
        .unwrap_or_else(|e| panic!("{e}"))
        .system;
    let track = geometry_file::embedded("straight").unwrap();
    sys.track = Some(Arc::new(TrackRun::new(
        track,
        0.0,
        SpeedProfile::Constant { speed },
    )));
    let (y0, _) =
        solve_static(&sys, &sys.initial_state(), 0.0, &StaticSettings::default()).unwrap();
    let a = linearise(&sys, 0.0, &y0);
    let m = modes(&sys, &a).unwrap();
    let h = least_damped_hunting(&m).expect("a hunting mode");
    (h.real, h.frequency_hz)
}

/// Catches a linearisation that is not the time integration's right-hand side, or modes
/// misidentified: the speed where the hunting mode's real part crosses zero equals the
/// Routh–Hurwitz critical speed within 0.1 %, and its frequency the closed form's.
#[test]
fn eigen_critical_speed_matches_routh_hurwitz() {
    let w = common::sprung_wheelset();
    let vc = critical_speed_2dof(&w);
    let (mut lo, mut hi) = (0.8 * vc, 1.2 * vc);
    assert!(hunting_real_part(lo).0 < 0.0 && hunting_real_part(hi).0 > 0.0);
    while hi - lo > 1e-4 * vc {
        let mid = 0.5 * (lo + hi);
        if hunting_real_part(mid).0 < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let v_eig = 0.5 * (lo + hi);
    let (_, f) = hunting_real_part(v_eig);
    // closed-form frequency at V_c: ω² = a1/a3 of the characteristic polynomial
    let p = w.characteristic_polynomial(vc);
    let f_cf = (p[3] / p[1]).sqrt() / (2.0 * std::f64::consts::PI);
    eprintln!("eigen V_c = {v_eig:.4} m/s (Routh–Hurwitz {vc:.4}); f = {f:.4} Hz (closed form {f_cf:.4} Hz)");
    assert!((v_eig / vc - 1.0).abs() < 1e-3, "{v_eig} vs {vc}");
    assert!((f / f_cf - 1.0).abs() < 1e-2, "{f} vs {f_cf}");
}

/// Catches an eigenvalue analysis whose shared sparse Jacobian misses a coupling the
/// dense one has: the tare wagon on straight track at 30 m/s (conicity contact, friction
/// as χ dampers, at its equilibrium) has the same ten least-damped non-zero eigenvalues from the
/// shared central-difference Jacobian as from dense central differences of the whole
/// right-hand side, to 1e-6 of |λ| + 1e-3.
#[test]
fn wagon_modes_from_the_shared_jacobian_match_dense_differences() {
    use raildyn::solver::jacobian::{dense_difference, Differences};
    let mut s = raildyn::scenario::embedded("y25_tare_straight").unwrap();
    s.impulse = None;
    s.speed = SpeedProfile::Constant { speed: 30.0 };
    let sys = raildyn::analysis::running::build(&s).unwrap().system;
    let (y, _) =
        raildyn::analysis::track_statics::equilibrium_on_track(&sys, &StaticSettings::default())
            .unwrap();
    // the wheelsets' pitch (cyclic at rest) and the energy accumulator give zero
    // eigenvalues whose rounding (a tiny complex pair or not) is arbitrary: compare the rest
    let moving = |m: &Vec<raildyn::analysis::eigen::Mode>| -> Vec<raildyn::analysis::eigen::Mode> {
        m.iter()
            .filter(|m| m.real.hypot(m.imag) > 1e-6)
            .cloned()
            .collect()
    };
    let shared = moving(&modes(&sys, &linearise(&sys, 0.0, &y)).unwrap());
    let dense =
        moving(&modes(&sys, &dense_difference(&sys, 0.0, &y, Differences::Central)).unwrap());
    assert!(shared.len() >= 10);
    for (a, b) in shared.iter().zip(&dense).take(10) {
        let size = a.real.hypot(a.imag);
        let d = (a.real - b.real).hypot(a.imag - b.imag);
        assert!(
            d <= 1e-6 * size + 1e-3,
            "shared {} {:+}i vs dense {} {:+}i",
            a.real,
            a.imag,
            b.real,
            b.imag
        );
    }
    let h = least_damped_hunting(&shared).expect("a hunting mode");
    eprintln!(
        "tare wagon, 30 m/s: hunting λ = {:.4} {:+.4}i, {} modes",
        h.real,
        h.imag,
        shared.len()
    );
}

/// The eigen analysis linearises about the steady state at speed, not about a snapshot of a
/// settling run: laden at 45 m/s with the friction removed, the undamped primary suspension
/// still rings after a 1 s run, and that snapshot's hunting mode lies far from the steady
/// one. `scenario_modes` must give the hunting mode of the steady state, which is the same
/// whether its solve starts from rest or from the end of the settling run (1e-6), and the
/// steady state must be unaccelerated (every body's rates below 1e-6 of gravity).
#[test]
fn eigen_linearises_about_the_steady_state() {
    use raildyn::analysis::eigen::{remove_friction, scenario_modes, FrictionTreatment};
    use raildyn::analysis::track_statics::{equilibrium_on_track, steady_state_on_track};
    let mut s = raildyn::scenario::embedded("y25_laden_straight").unwrap();
    s.impulse = None;
    s.speed = SpeedProfile::Constant { speed: 45.0 };
    let mut sys = raildyn::analysis::running::build(&s).unwrap().system;
    remove_friction(&mut sys);
    let settings = StaticSettings::default();
    let (rest, _) = equilibrium_on_track(&sys, &settings).unwrap();
    let run = raildyn::solver::integrate(&sys, &rest, 0.0, 1.0, 1.0, &s.ode, &mut |_| {});
    let snapshot = run.trajectory.last().unwrap().to_vec();
    let (steady, _) = steady_state_on_track(&sys, &snapshot, 1.0, &settings).unwrap();
    let hunting = |t: f64, y: &[f64]| {
        let m = modes(&sys, &linearise(&sys, t, y)).unwrap();
        let h = least_damped_hunting(&m).expect("a hunting mode").clone();
        (h.real, h.frequency_hz)
    };
    let at_snapshot = hunting(1.0, &snapshot);
    let at_steady = hunting(1.0, &steady);
    let r = scenario_modes(&s, FrictionTreatment::Removed).unwrap();
    let h = r.hunting.expect("a hunting mode");
    eprintln!(
        "laden, 45 m/s, friction removed: hunting Re {:.5} at {:.4} Hz (steady from the \
         settled run {:.5} at {:.4} Hz; the snapshot {:.5} at {:.4} Hz)",
        h.real, h.frequency_hz, at_steady.0, at_steady.1, at_snapshot.0, at_snapshot.1
    );
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * (1.0 + b.abs());
    assert!(close(h.real, at_steady.0) && close(h.frequency_hz, at_steady.1));
    // the rates at the steady state: no body accelerates, no coordinate drifts (the
    // wheelsets' spin angles aside, whose rates are the spin perturbations)
    let mut dy = vec![0.0; sys.n_states()];
    let mut ws = raildyn::system::Workspace::new(&sys);
    sys.rhs_into(1.0, &steady, &mut ws, &mut dy);
    let nb = sys.n_bodies();
    for b in 0..nb {
        let u = sys.u_index(raildyn::bodies::BodyId(b));
        for k in 0..6 {
            assert!(dy[u + k].abs() < 1e-5, "body {b} rate {k}: {}", dy[u + k]);
        }
    }
    // the test means something only if the snapshot is not the steady state
    assert!(
        (at_snapshot.0 - at_steady.0).abs() > 1e-3,
        "the settling run has reached the steady state: the case no longer tells them apart"
    );
}

/// Catches a friction element the "friction removed" treatment misses: on a two-wagon
/// train (Lenoir faces, sidebearers, centre plates given μ = 0.2, buffers and draw gear)
/// every friction coefficient is zero afterwards, and each kind was there to be zeroed.
#[test]
fn friction_removal_zeroes_every_friction_coefficient() {
    use raildyn::analysis::eigen::remove_friction;
    use raildyn::elements::Element;
    let text = "name = \"train\"\nvehicle = \"y25_tare\"\ntrack = \"straight\"\nspeed = 20.0\n\
         duration = 0.02\n[contact]\nlevel = \"conicity\"\nconicity = 0.2\nfriction = 0.3\n\
         creep_law = \"polach\"\n[train]\nwagons = 2\nlength_over_buffers = 14.0\n";
    let s = raildyn::scenario::parse(
        text,
        &raildyn::model::compose::Source::Embedded("friction removal test".into()),
    )
    .unwrap();
    let mut sys = raildyn::analysis::running::build(&s).unwrap().system;
    for e in &mut sys.elements {
        if let Element::CentreBowl(b) = &mut e.element {
            b.friction.mu = 0.2;
        }
    }
    let before = |sys: &raildyn::system::System| -> Vec<(&'static str, f64)> {
        sys.elements
            .iter()
            .filter_map(|e| match &e.element {
                Element::FrictionSurface(f) => Some(("friction surface", f.law.mu)),
                Element::FrictionSpring(f) => Some(("friction spring", f.law.mu)),
                Element::AxleboxLenoir(a) => Some(("Lenoir face", a.friction.mu)),
                Element::CentreBowl(b) => Some(("centre plate", b.friction.mu)),
                Element::Coupling(c) => Some((
                    "coupling",
                    c.buffer_friction + c.head_friction + c.draw_friction,
                )),
                _ => None,
            })
            .collect()
    };
    let kinds: std::collections::BTreeSet<&str> = before(&sys)
        .iter()
        .filter(|(_, mu)| *mu > 0.0)
        .map(|(k, _)| *k)
        .collect();
    assert!(
        kinds.contains("centre plate") && kinds.contains("coupling") && kinds.len() >= 4,
        "kinds with friction before: {kinds:?}"
    );
    remove_friction(&mut sys);
    for (kind, mu) in before(&sys) {
        assert_eq!(mu, 0.0, "{kind} keeps its friction");
    }
}
