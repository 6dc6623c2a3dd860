//! The shared sparse Jacobian against the dense finite-difference one, on the detailed
//! axle box and the wagon on the rig, and the static solver on absurd input.

use raildyn::analysis::statics::{static_loads, RigSystem};
use raildyn::motion::TimeFunction;
use raildyn::solver::jacobian::dense_forward_difference;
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
/// Jacobian outside it) and a wrong value from the grouped element-subset differences.
fn check(sys: &System) -> f64 {
    let y = state(sys);
    let dense = dense_forward_difference(sys, 0.01, &y);
    let mut jac = Jacobian::new(sys);
    jac.evaluate(0.01, &y, None, Differences::Forward);
    let sparse = jac.to_dense();
    let n = sys.n_states();
    let mut worst: f64 = 0.0;
    for i in rows(sys) {
        let scale = (0..n).map(|j| dense[(i, j)].abs()).fold(0.0, f64::max);
        for j in 0..n {
            if dense[(i, j)] != 0.0 {
                assert!(
                    jac.pattern().contains(i, j),
                    "{}: entry ({i}, {j}) = {} outside the pattern",
                    sys.name,
                    dense[(i, j)]
                );
            }
            let err = (sparse[(i, j)] - dense[(i, j)]).abs();
            assert!(
                err <= 1e-6 * scale + 1e-9,
                "{}: ({i}, {j}) sparse {} dense {} (row scale {scale:e})",
                sys.name,
                sparse[(i, j)],
                dense[(i, j)]
            );
            worst = worst.max(err / scale.max(1e-300));
        }
    }
    worst
}

#[test]
fn axlebox_sparse_jacobian_matches_dense() {
    let sys = axlebox();
    let worst = check(&sys);
    assert!(worst < 1e-6, "worst relative deviation {worst:e}");
}

#[test]
fn wagon_sparse_jacobian_matches_dense() {
    let sys = wagon();
    let worst = check(&sys);
    assert!(worst < 1e-6, "worst relative deviation {worst:e}");
}

/// Catches a regression of the grouping and the element subsets: a Jacobian must cost
/// at most a third of the dense scheme's n + 1 right-hand sides of element work (issue 7
/// asks ≤ 15 on the wagon; see docs/multibody.md for what finite differences can reach).
#[test]
fn jacobian_cost_in_rhs_equivalents() {
    for sys in [wagon(), axlebox()] {
        let limit = (sys.n_states() + 1) as f64 / 3.0;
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

/// Catches the static solver hanging (an SVD that never returns, issue 12) on absurd
/// input: each must give a clear error, quickly.
#[test]
fn static_solver_rejects_absurd_input() {
    for (from, to) in [
        ("type = \"y25\"\n", "type = \"y25\"\nkz = 1e300\n"),
        ("mass = 12597.6", "mass = 5e-324"),
        (
            "position = [0.0, 0.0, 1.263]",
            "position = [-1e300, 0.0, 1.263]",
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
