//! The shared sparse Jacobian against the dense finite-difference one, on the detailed
//! axle box and the wagon on the rig, and the static solver on absurd input.

use raildyn::analysis::statics::{static_loads, RigSystem};
use raildyn::motion::TimeFunction;
use raildyn::solver::jacobian::dense_difference;
use raildyn::solver::{Differences, Jacobian};
use raildyn::system::System;
use raildyn::track::RigSettings;

fn axlebox() -> System {
    let m = raildyn::model::embedded_study("axlebox_detailed").unwrap();
    let (spec, _) = raildyn::analysis::axlebox::case_spec(&m, "tare").unwrap();
    raildyn::model::validate::assemble(&spec, "axlebox_detailed").unwrap()
}

fn wagon() -> System {
    let m = raildyn::model::embedded("y25_tare").unwrap();
    RigSystem::new(&m, &RigSettings::default(), &|_| TimeFunction::Constant {
        value: 0.0,
    })
    .unwrap()
    .system
}

/// A loaded, moving state near the design one: contacts and friction in several branches.
fn state(sys: &System) -> Vec<f64> {
    let mut y = sys.initial_state();
    let nb = sys.n_bodies();
    for (k, v) in y.iter_mut().enumerate().take(12 * nb) {
        let a = if k < 6 * nb { 1e-4 } else { 1e-2 };
        *v += a * ((k as f64) * 0.7).sin();
    }
    y
}

/// Rows compared: all but the energy accumulator's (left out of the pattern by design).
fn rows(sys: &System) -> Vec<usize> {
    (0..sys.n_states())
        .filter(|&i| Some(i) != sys.energy_index())
        .collect()
}

/// Catches a missed coupling in the structural pattern (a non-zero of the dense
/// Jacobian outside it) and a wrong value from the load channels (a wrong objectivity
/// transfer, a wrong own-body block, a wrong sign): the sparse Jacobian, by forward and
/// by central differences, against the dense central-difference one. Forward
/// differences carry a truncation error of order √ε relative, and the columns derived by
/// objectivity inherit the probed body's; central differences must agree far closer.
/// Returns the worst relative deviation of the forward scheme.
fn check(sys: &System) -> f64 {
    check_within(sys, false)
}

/// [`check`]; with `one_sided`, the forward scheme is compared with the dense forward
/// differences (same steps) instead: near the kinks of a tabulated contact law both
/// one-sided slopes differ from the central one by far more than √ε.
fn check_within(sys: &System, one_sided: bool) -> f64 {
    let y = state(sys);
    let t = 0.01;
    let structure = dense_difference(sys, t, &y, Differences::Forward);
    // the dense central-difference Jacobian: its truncation error is far below that of
    // either forward-difference scheme
    let reference = dense_difference(sys, t, &y, Differences::Central);
    let n = sys.n_states();
    let mut worst: f64 = 0.0;
    // forward: the truncation error h·f''/2 relative to f' is of order √ε times the
    // curvature of the loads; the centre bowl's tilt and rotation terms reach 1.1e-5
    // (the dense forward Jacobian shows the same deviation from the central one); central:
    // the grouped probes perturb several bodies at once, and the bowl's pressure field
    // couples a body's tilt to its neighbour's at second order (1.9e-7 measured)
    for (scheme, tol) in [(Differences::Forward, 3e-5), (Differences::Central, 5e-7)] {
        let reference = if one_sided && scheme == Differences::Forward {
            &structure
        } else {
            &reference
        };
        let mut jac = Jacobian::new(sys);
        jac.evaluate(t, &y, None, scheme);
        let sparse = jac.to_dense();
        for i in rows(sys) {
            let scale = (0..n).map(|j| reference[(i, j)].abs()).fold(0.0, f64::max);
            for j in 0..n {
                if structure[(i, j)] != 0.0 || reference[(i, j)] != 0.0 {
                    assert!(
                        jac.pattern().contains(i, j),
                        "{}: entry ({i}, {j}) = {} outside the pattern",
                        sys.name,
                        reference[(i, j)]
                    );
                }
                let err = (sparse[(i, j)] - reference[(i, j)]).abs();
                assert!(
                    err <= tol * scale + 1e-9,
                    "{}, {scheme:?}: ({i}, {j}) sparse {} reference {} (row scale {scale:e})",
                    sys.name,
                    sparse[(i, j)],
                    reference[(i, j)]
                );
                if scheme == Differences::Forward {
                    worst = worst.max(err / scale.max(1e-300));
                }
            }
        }
    }
    worst
}

#[test]
fn axlebox_sparse_jacobian_matches_dense() {
    let sys = axlebox();
    let worst = check(&sys);
    println!("{}: worst relative deviation {worst:e}", sys.name);
}

#[test]
fn wagon_sparse_jacobian_matches_dense() {
    let sys = wagon();
    let worst = check(&sys);
    println!("{}: worst relative deviation {worst:e}", sys.name);
}

/// Catches a regression of the load channels (a pair no longer derived by objectivity, a
/// class split, an element evaluated in a probe that does not need it): a Jacobian must
/// cost at most 15 right-hand sides of element work (the budget the Jacobian is designed
/// to; counted, not timed: 13 = 12 probes per element plus the base point, on both
/// systems).
#[test]
fn jacobian_cost_in_rhs_equivalents() {
    for sys in [wagon(), axlebox()] {
        let limit = 15.0;
        let y = state(&sys);
        let mut jac = Jacobian::new(&sys);
        jac.evaluate(0.0, &y, None, Differences::Forward);
        let cost = jac.rhs_equivalents();
        println!(
            "{}: {} states, {} probes, {} evaluations, {cost:.2} rhs-equivalents, nnz {} of {}",
            sys.name,
            sys.n_states(),
            jac.probes(),
            jac.evaluations(),
            jac.pattern().nnz(),
            sys.n_states() * sys.n_states()
        );
        assert!(cost <= limit, "{}: {cost} > {limit}", sys.name);
    }
}

/// Catches the central-difference scheme drifting from the forward one (static solver).
#[test]
fn central_and_forward_differences_agree() {
    let sys = axlebox();
    let y = state(&sys);
    let mut f = Jacobian::new(&sys);
    let mut c = Jacobian::new(&sys);
    f.evaluate(0.0, &y, None, Differences::Forward);
    c.evaluate(0.0, &y, None, Differences::Central);
    let (df, dc) = (f.to_dense(), c.to_dense());
    let scale = df.amax();
    assert!((df - dc).amax() <= 1e-4 * scale);
}

/// Catches the static solver hanging (an SVD that never returns) on absurd
/// input: each must give a clear error, quickly.
#[test]
fn static_solver_rejects_absurd_input() {
    for (from, to) in [
        ("type = \"y25\"\n", "type = \"y25\"\nkz = 1e300\n"),
        ("mass = 12597.6", "mass = 5e-324"),
        (
            "position = [0.0, 0.0, 1.2756]",
            "position = [-1e300, 0.0, 1.2756]",
        ),
    ] {
        let text = include_str!("../models/y25_tare.toml").replacen(from, to, 1);
        assert!(text.contains(to), "mutation `{to}` not applied");
        let started = std::time::Instant::now();
        let result = raildyn::model::parse(&text, "y25_tare_mutated.toml")
            .map_err(|e| e.to_string())
            .and_then(|m| static_loads(&m, &RigSettings::default()).map_err(|e| e.to_string()));
        let msg = result.expect_err("absurd input must not give wheel loads");
        println!("{to}: {msg}");
        assert!(!msg.is_empty());
        assert!(
            started.elapsed().as_secs_f64() < 60.0,
            "{to}: took too long"
        );
    }
}

/// Catches a Jacobian probe system (`System::restricted`) that drops a marker or a body
/// its elements need: for each body of the wagon, the system of the elements reading it
/// gives, on every body it computes, exactly (bit for bit) the rates of the plain element
/// subset, while keeping fewer markers and bodies.
#[test]
fn restricted_probe_systems_match_the_subset() {
    use raildyn::solver::jacobian::element_bodies;
    use raildyn::system::Workspace;
    let sys = wagon();
    let y = state(&sys);
    let (inputs, outputs) = element_bodies(&sys);
    let nb = sys.n_bodies();
    let mut smaller = 0;
    for b in 0..nb {
        let keep: Vec<bool> = inputs.iter().map(|i| i.contains(&b)).collect();
        let sub = sys.subset(&keep).unwrap();
        let res = sys.restricted(&keep, &[b]).unwrap();
        assert_eq!(res.n_states(), sys.n_states());
        assert!(res.markers.len() <= sub.markers.len());
        smaller += usize::from(res.markers.len() < sub.markers.len());
        let (mut f_sub, mut f_res) = (vec![0.0; sys.n_states()], vec![0.0; sys.n_states()]);
        sub.rhs_into(0.0, &y, &mut Workspace::new(&sub), &mut f_sub);
        res.rhs_into(0.0, &y, &mut Workspace::new(&res), &mut f_res);
        // the bodies the probe reads: b itself and every body its elements load
        let mut bodies: Vec<usize> = vec![b];
        for (k, &kept) in keep.iter().enumerate() {
            if kept {
                bodies.extend(outputs[k].iter().copied());
            }
        }
        for &a in &bodies {
            for i in (6 * a..6 * a + 6).chain(6 * nb + 6 * a..6 * nb + 6 * a + 6) {
                assert_eq!(f_res[i].to_bits(), f_sub[i].to_bits(), "body {b}: row {i}");
            }
        }
    }
    assert!(smaller > 0, "no probe system was smaller than the subset");
}

/// The wagon on track, in a transition curve at speed, with equivalent-conicity and with
/// profile contact (S1002/UIC60, FASTSIM): the track frame turns and its turn rate
/// changes, so the own-body blocks' frame terms (transport, Coriolis, frame rotation seen
/// by each body) are checked with the rest.
#[test]
fn wagon_on_track_sparse_jacobian_matches_dense() {
    use raildyn::track::frame::SpeedProfile;
    for (level, one_sided) in [("conicity", false), ("profile", true)] {
        let mut s = raildyn::scenario::embedded("y25_tare_straight").unwrap();
        if level == "profile" {
            let text = "name = \"p\"\nvehicle = \"y25_tare\"\ntrack = \"straight\"\n\
                        speed = 20.0\nduration = 1.0\n[contact]\nlevel = \"profile\"\n\
                        friction = 0.3\ncreep_law = \"fastsim\"\n";
            let source = raildyn::model::compose::Source::Embedded("profile".into());
            s = raildyn::scenario::parse(text, &source).unwrap();
        }
        s.geometry = raildyn::track::geometry_file::embedded("curve_r400").unwrap();
        s.start = 60.0; // in the entry transition (50 to 90 m)
        s.speed = SpeedProfile::Constant { speed: 20.0 };
        let run = raildyn::analysis::running::build(&s).unwrap();
        let worst = check_within(&run.system, one_sided);
        println!(
            "{} ({level}): worst relative deviation {worst:e}",
            run.system.name
        );
    }
}

/// A free spinning body in a sharp transition curve at speed (no elements): the Jacobian
/// is then the own-body block alone, whose frame terms (transport, Coriolis, the frame's
/// turn rate and its change seen in body axes) and gyroscopic terms are of the order of
/// the rows themselves, so a wrong one cannot hide behind a stiff element's entries.
#[test]
fn free_body_in_a_turning_frame_matches_dense() {
    use raildyn::bodies::RigidBody;
    use raildyn::math::Vec3;
    use raildyn::track::frame::SpeedProfile;
    use raildyn::track::run::TrackRun;
    let mut b = raildyn::system::SystemBuilder::new("spinning body in a curve");
    let mut body = RigidBody::new(
        "body",
        1200.0,
        [700.0, 150.0, 650.0],
        Vec3::new(0.3, -0.1, 0.5),
    );
    body.angles = Vec3::new(0.05, -0.4, 0.3);
    body.velocity = Vec3::new(1.0, 0.5, -0.2);
    body.angular_velocity = Vec3::new(0.3, -40.0, 2.0);
    b.add_body(body);
    let mut sys = b.build().unwrap();
    sys.track = Some(std::sync::Arc::new(TrackRun {
        geometry: raildyn::track::geometry_file::embedded("curve_r60").unwrap(),
        irregularities: None,
        s0: 55.0, // in the 20 m entry transition to R = 60 m
        speed: SpeedProfile::Constant { speed: 25.0 },
        rail_half_spacing: 0.75,
    }));
    let worst = check(&sys);
    println!("{}: worst relative deviation {worst:e}", sys.name);
}

/// Catches an element declared frame-indifferent (`objective`) that is not: the Jacobian
/// would derive one body's columns wrongly from the other's. Every such element of the
/// embedded models, at the marker states of a loaded moving state, is evaluated again
/// after a finite rigid motion of both markers (rotation, translation, and a rigid
/// velocity field added): its force and couple must rotate with the motion, its moment
/// about a point moving with it too, and its signal must not change.
#[test]
fn objective_elements_move_with_a_rigid_motion() {
    use raildyn::bodies::MarkerState;
    use raildyn::elements::{Element, ElementInput, ForceElement};
    use raildyn::math::Vec3;
    use raildyn::system::Workspace;
    let q = nalgebra::Rotation3::from_scaled_axis(Vec3::new(0.3, -0.5, 0.8)).into_inner();
    let shift = Vec3::new(2.0, -1.0, 0.5);
    let (dv, dw) = (Vec3::new(0.7, -0.3, 0.2), Vec3::new(-0.4, 0.9, 0.6));
    let moved = |m: &MarkerState| {
        let p = q * m.position + shift;
        MarkerState {
            position: p,
            axes: q * m.axes,
            velocity: q * m.velocity + dv + dw.cross(&p),
            omega: q * m.omega + dw,
        }
    };
    let laden = raildyn::model::embedded("y25_laden").unwrap();
    let laden = RigSystem::new(&laden, &RigSettings::default(), &|_| {
        TimeFunction::Constant { value: 0.0 }
    })
    .unwrap()
    .system;
    // (where, name, element, marker i, marker j, signals)
    let mut cases: Vec<(String, String, Element, MarkerState, MarkerState, Vec<f64>)> = Vec::new();
    for sys in [axlebox(), wagon(), laden] {
        let y = state(&sys);
        let mut ws = Workspace::new(&sys);
        sys.evaluate_elements(0.01, &y, &mut ws);
        for e in &sys.elements {
            let (mi, mj) = (ws.markers[e.i.0], ws.markers[e.j.0]);
            let what = (sys.name.clone(), e.name.clone(), e.element.clone());
            cases.push((what.0, what.1, what.2, mi, mj, ws.signals.clone()));
        }
    }
    // kinds no embedded model uses, between two moving, turned markers
    let turned = |axis: Vec3, p: Vec3, v: Vec3, w: Vec3| MarkerState {
        position: p,
        axes: nalgebra::Rotation3::from_scaled_axis(axis).into_inner(),
        velocity: v,
        omega: w,
    };
    let mi = turned(
        Vec3::new(0.1, 0.05, -0.2),
        Vec3::new(0.3, 0.1, -0.012),
        Vec3::new(0.2, -0.1, -0.3),
        Vec3::new(0.5, 0.2, -0.1),
    );
    let mj = turned(
        Vec3::new(-0.05, 0.1, 0.15),
        Vec3::new(0.28, 0.12, 0.0),
        Vec3::new(-0.1, 0.3, 0.1),
        Vec3::new(-0.2, 0.1, 0.3),
    );
    let spring =
        raildyn::elements::TableSpring::new(&[[0.0, 0.0], [0.01, 100.0], [0.02, 400.0]], 5.0)
            .unwrap();
    cases.push((
        "standalone".into(),
        "table spring".into(),
        Element::TableSpring(spring),
        mi,
        mj,
        vec![],
    ));
    let mut checked = std::collections::BTreeSet::new();
    for (sys, name, element, mi, mj, signals) in &cases {
        if !element.objective() {
            continue;
        }
        let a = element.evaluate(&ElementInput::new(0.01, mi, mj, signals));
        let (mi2, mj2) = (moved(mi), moved(mj));
        let b = element.evaluate(&ElementInput::new(0.01, &mi2, &mj2, signals));
        let scale = a.force.norm() + a.torque.norm() + 1.0;
        let m_a = a.torque + a.point.cross(&a.force);
        let m_b = b.torque + (b.point - shift).cross(&b.force);
        for (what, got, want) in [
            ("force", b.force, q * a.force),
            ("couple", b.torque, q * a.torque),
            ("moment", m_b, q * m_a),
        ] {
            assert!(
                (got - want).norm() <= 1e-9 * scale * (1.0 + a.point.norm()),
                "{sys} `{name}` ({}): {what} {got:?}, expected {want:?}",
                element.kind()
            );
        }
        assert!((b.signal - a.signal).abs() <= 1e-9 * (a.signal.abs() + 1.0));
        checked.insert(element.kind());
    }
    println!("checked kinds: {checked:?}");
    for kind in [
        "joint",
        "bushing",
        "bump_stop",
        "table_spring",
        "friction_surface",
        "axlebox_lenoir",
    ] {
        assert!(checked.contains(kind), "no `{kind}` element checked");
    }
}

/// Catches a run's Jacobian count that is not counted or counts the wrong thing: on a
/// 0.2 s run of the detailed axle box, at least one Jacobian is evaluated, each evaluation
/// is followed by a Newton-matrix set-up (so there are no more of them than set-ups), and
/// the right-hand-side work includes what the Jacobians cost (at least one right-hand side
/// per Newton iteration, plus one per Jacobian for its base point).
#[test]
fn runs_count_their_jacobian_evaluations() {
    let sys = axlebox();
    let y0 = sys.initial_state();
    let settings = raildyn::solver::OdeSettings::default();
    let run = raildyn::solver::integrate(&sys, &y0, 0.0, 0.2, 0.01, &settings, &mut |_| {});
    assert!(matches!(run.outcome, raildyn::solver::Outcome::Completed));
    let i = &run.info;
    eprintln!("{i:?}");
    assert!(i.jacobian_evaluations >= 1);
    assert!(i.jacobian_evaluations <= i.jacobian_setups);
    assert!(i.rhs_evaluations >= i.newton_iterations + i.jacobian_evaluations);
}
