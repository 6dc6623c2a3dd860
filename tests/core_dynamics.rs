//! Physics tests of the multibody core: analytic free vibration, energy conservation and
//! dissipation balance, penalty-joint drift, static load sums, tolerance convergence.

use raildyn::bodies::BodyId;
use raildyn::cases;
use raildyn::solver::{integrate, solve_static, Method, OdeSettings, StaticSettings};
use raildyn::system::{Workspace, STANDARD_GRAVITY};

fn settings(rtol: f64) -> OdeSettings {
    OdeSettings {
        rtol,
        atol_position: rtol * 1e-2,
        atol_velocity: rtol,
        ..OdeSettings::default()
    }
}

/// Catches a wrong mass/stiffness scaling or a phase error in the integrator: the
/// undamped spring-mass follows z0·cos(ωt); the error shrinks with the tolerance.
#[test]
fn free_vibration_matches_cosine_and_converges() {
    let (m, k, z0): (f64, f64, f64) = (2930.0, 1.31e6, 0.02);
    let omega = (k / m).sqrt();
    let sys = cases::spring_mass(m, k, z0);
    let y0 = sys.initial_state();
    let zi = sys.q_index(BodyId(0)) + 2;
    let mut errors = Vec::new();
    for method in [Method::Bdf, Method::Esdirk34] {
        for &rtol in &[1e-5, 1e-7, 1e-9] {
            let mut s = settings(rtol);
            s.method = method;
            let run = integrate(&sys, &y0, 0.0, 1.0, 1e-3, &s, &mut |_| {})
                .completed()
                .unwrap();
            let err = run
                .trajectory
                .t
                .iter()
                .zip(&run.trajectory.y)
                .map(|(t, y)| (y[zi] - z0 * (omega * t).cos()).abs())
                .fold(0.0, f64::max);
            errors.push((method, rtol, err));
        }
    }
    for w in errors.windows(2) {
        if w[0].0 == w[1].0 {
            assert!(
                w[1].2 < w[0].2,
                "error must shrink with tighter rtol: {errors:?}"
            );
        }
    }
    // at rtol 1e-9 the global error over 3.3 periods is far below 1 µm
    for (_, rtol, err) in &errors {
        if *rtol == 1e-9 {
            assert!(*err < 1e-6 * z0 / 0.02, "error {err}");
        }
    }
}

/// Catches gyroscopic or kinematic errors in the rigid-body equations: a spinning,
/// translating conservative pair keeps its total energy to the integration tolerance.
#[test]
fn conservative_system_conserves_energy() {
    let sys = cases::conservative_pair();
    let y0 = sys.initial_state();
    let mut ws = Workspace::new(&sys);
    let e0 = sys.mechanical_energy(0.0, &y0, &mut ws);
    let mut drift = Vec::new();
    for &rtol in &[1e-6, 1e-8] {
        let run = integrate(&sys, &y0, 0.0, 3.0, 1e-2, &settings(rtol), &mut |_| {})
            .completed()
            .unwrap();
        let worst = run
            .trajectory
            .t
            .iter()
            .zip(&run.trajectory.y)
            .map(|(t, y)| (sys.mechanical_energy(*t, y, &mut ws) - e0).abs())
            .fold(0.0, f64::max);
        drift.push(worst);
    }
    let ke0 = sys.kinetic_energy(&y0);
    assert!(drift[1] < 1e-4 * ke0, "energy drift {drift:?} vs KE {ke0}");
    assert!(
        drift[1] < drift[0],
        "drift must shrink with tolerance: {drift:?}"
    );
}

/// Catches friction or damping that creates or loses energy unaccounted: the energy
/// accumulator (∫ Σ dissipated power) equals the mechanical energy lost.
#[test]
fn dissipated_energy_equals_loss() {
    let sys = cases::sliding_block(10.0, 1.0, 0.3, 3.5e6, 50.0);
    let y0 = sys.initial_state();
    let mut ws = Workspace::new(&sys);
    let e0 = sys.mechanical_energy(0.0, &y0, &mut ws);
    let run = integrate(&sys, &y0, 0.0, 2.0, 1e-2, &settings(1e-8), &mut |_| {})
        .completed()
        .unwrap();
    let ei = sys.energy_index().unwrap();
    let ke0 = sys.kinetic_energy(&y0);
    for (t, y) in run.trajectory.t.iter().zip(&run.trajectory.y) {
        let e = sys.mechanical_energy(*t, y, &mut ws);
        let balance = e + y[ei] - e0;
        assert!(
            balance.abs() < 1e-4 * ke0,
            "t={t}: E={e}, dissipated={}, e0={e0}",
            y[ei]
        );
    }
    let last = run.trajectory.last().unwrap();
    // most of the launch energy is gone (friction ~ μmg over ~0.17 m, damper the rest)
    assert!(last[ei] > 0.9 * ke0, "dissipated {} of {ke0}", last[ei]);
}

/// Catches a penalty joint whose violation is not bounded by load/stiffness: a point
/// mass on a revolute joint swings from horizontal; the hinge gap stays below the peak
/// joint load (≤ 3mg + margin at the bottom) divided by the penalty stiffness.
#[test]
fn joint_drift_is_load_over_stiffness() {
    let (m, l, k) = (5.0, 0.5, 1e8);
    let (sys, hinge) = cases::pendulum(m, l, k);
    let y0 = sys.initial_state();
    let run = integrate(&sys, &y0, 0.0, 1.0, 1e-3, &settings(1e-7), &mut |_| {})
        .completed()
        .unwrap();
    let mut ws = Workspace::new(&sys);
    let mut worst: f64 = 0.0;
    let mut lowest: f64 = 0.0;
    for (t, y) in run.trajectory.t.iter().zip(&run.trajectory.y) {
        sys.evaluate_elements(*t, y, &mut ws);
        let i = ws.markers[sys.elements[hinge.0].i.0].position;
        let j = ws.markers[sys.elements[hinge.0].j.0].position;
        worst = worst.max((i - j).norm());
        lowest = lowest.min(y[2]);
    }
    let bound = 3.5 * m * STANDARD_GRAVITY / k;
    assert!(worst < bound, "hinge gap {worst} > {bound}");
    assert!(
        (lowest + l).abs() < 1e-3,
        "pendulum must swing down to -l, got {lowest}"
    );
}

/// Catches a static solver that does not balance the load: a mass on a bushing in
/// gravity settles at mg/k and the spring force equals the weight.
#[test]
fn static_equilibrium_balances_weight() {
    let (m, k) = (100.0, 1e5);
    let mut sys = cases::spring_mass(m, k, 0.0);
    sys.gravity = nalgebra::Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    let (y, info) =
        solve_static(&sys, &sys.initial_state(), 0.0, &StaticSettings::default()).unwrap();
    assert!(
        (y[2] + m * STANDARD_GRAVITY / k).abs() < 1e-9,
        "z = {}",
        y[2]
    );
    assert!(info.residual < 1e-8 * m * STANDARD_GRAVITY);
}

/// Catches stops that break a run: stops outside the run, at its ends, repeated (to
/// round-off) or unsorted are accepted, the samples are those of the run without stops, and the states agree with it
/// to the tolerance (the steps land on the stops, the solution is the same).
#[test]
fn stops_inside_a_run_keep_its_samples_and_solution() {
    let (m, k, z0): (f64, f64, f64) = (2930.0, 1.31e6, 0.02);
    let sys = cases::spring_mass(m, k, z0);
    let y0 = sys.initial_state();
    let zi = sys.q_index(BodyId(0)) + 2;
    let s = settings(1e-7);
    let plain = integrate(&sys, &y0, 0.0, 1.0, 1e-2, &s, &mut |_| {})
        .completed()
        .unwrap();
    let stops = [
        0.5,
        -1.0,
        0.25,
        0.5,
        0.5 + 1e-15,
        2.0,
        1.0,
        1.0 - 1e-15,
        0.0,
        1e-15,
        0.3330001,
    ];
    let stopped = raildyn::solver::integrate_with_stops(
        &sys,
        &y0,
        0.0,
        1.0,
        1e-2,
        &stops,
        &s,
        &mut |_, _| None,
    )
    .completed()
    .unwrap();
    assert_eq!(plain.trajectory.t, stopped.trajectory.t);
    let worst = plain
        .trajectory
        .y
        .iter()
        .zip(&stopped.trajectory.y)
        .map(|(a, b)| (a[zi] - b[zi]).abs())
        .fold(0.0, f64::max);
    // both within their global error at rtol 1e-7 (2.2e-7 m between them measured)
    assert!(worst < 1e-4 * z0, "largest difference {worst} m");
    assert!(stopped.info.steps > 0);
}
