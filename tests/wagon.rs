//! The Y25 wagon on the rig: static load sums, symmetry, mirror of the slants,
//! the friction contribution, closed-form warp check, and acceptance against Tables 4.1/4.2.

use std::sync::OnceLock;

use raildyn::analysis::slant::{run, SlantResult, SlantSettings};
use raildyn::analysis::statics::{field, static_loads, RigSystem};
use raildyn::elements::Element;
use raildyn::model::{embedded, Model};
use raildyn::motion::TimeFunction;
use raildyn::seed::{SlantTable, Q0_LADEN, Q0_TARE, TABLE_4_1, TABLE_4_2, TABLE_4_ANC_TOL};
use raildyn::system::STANDARD_GRAVITY;
use raildyn::track::{RigSettings, Side};

fn slant(load: &str) -> &'static SlantResult {
    static TARE: OnceLock<SlantResult> = OnceLock::new();
    static LADEN: OnceLock<SlantResult> = OnceLock::new();
    let cell = if load == "tare" { &TARE } else { &LADEN };
    cell.get_or_init(|| {
        let m = embedded(&format!("y25_{load}")).unwrap();
        let r = run(&m, &SlantSettings::default(), &mut |_, _| {}).unwrap();
        assert!(r.completed());
        r
    })
}

/// The tare wagon with spherical pivots (`tests/data/y25_tare_spherical_pivot.toml`): no
/// moment between body and frame, so the bogie twist is the warp of one bogie alone.
fn spherical_pivot() -> &'static (Model, SlantResult) {
    static CELL: OnceLock<(Model, SlantResult)> = OnceLock::new();
    CELL.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/y25_tare_spherical_pivot.toml"
        );
        let m = raildyn::model::load(std::path::Path::new(path)).unwrap();
        let r = run(&m, &SlantSettings::default(), &mut |_, _| {}).unwrap();
        assert!(r.completed());
        (m, r)
    })
}

fn seed(load: &str) -> &'static SlantTable {
    if load == "tare" {
        &TABLE_4_1
    } else {
        &TABLE_4_2
    }
}

/// Catches a lost or doubled support force: the eight wheel loads sum to the total weight
/// to 1e-6, and Q0 is the study's once the masses are resolved (within 1 %).
#[test]
fn static_loads_sum_to_weight_and_match_q0() {
    for (load, q0) in [("tare", Q0_TARE), ("laden", Q0_LADEN)] {
        let m = embedded(&format!("y25_{load}")).unwrap();
        let s = static_loads(&m, &RigSettings::default()).unwrap();
        assert!(
            s.relative_error.abs() < 1e-6,
            "{load}: ΣQ {} vs weight {}",
            s.sum,
            s.weight
        );
        let expected = m.system.total_mass() * STANDARD_GRAVITY;
        assert!((s.weight - expected).abs() < 1e-9 * expected);
        for (w, q) in s.wheels.iter().zip(&s.q0) {
            assert!(
                (q - q0).abs() < 0.01 * q0,
                "{load} wheel {w}: Q0 {q} vs {q0}"
            );
        }
    }
}

/// Catches an asymmetric assembly (a mirrored element misplaced): a frictionless,
/// symmetric wagon on a level rig has eight equal wheel loads.
#[test]
fn symmetric_wagon_has_equal_wheel_loads() {
    for load in ["tare", "laden"] {
        let m = embedded(&format!("y25_{load}")).unwrap();
        let s = static_loads(&m, &RigSettings::default()).unwrap();
        let mean = s.sum / 8.0;
        for q in &s.q0 {
            assert!((q - mean).abs() < 1e-6 * mean, "{load}: {:?}", s.q0);
        }
    }
}

/// Catches a lateral acceleration applied with the wrong sign or not to every body:
/// the left (outer) wheels gain exactly what the right ones lose, the vertical sum still
/// equals the weight, and ΔQ_anc/Q0 is within 10 % of the study's (Tables 4.1/4.2).
#[test]
fn lateral_acceleration_transfers_load_to_the_outer_side() {
    for load in ["tare", "laden"] {
        let r = slant(load);
        let sum: f64 = r.q_anc.iter().sum();
        let sum0: f64 = r.q0.iter().sum();
        assert!((sum - sum0).abs() < 1e-6 * sum0);
        let ratio = r.ratio(&r.q_anc);
        let s = seed(load);
        for (k, ours) in ratio.iter().enumerate() {
            let seed_ratio = (s.q0_kn[k] - s.q_anc_kn[k]) / s.q0_kn[k];
            assert!(
                (ours - seed_ratio).abs() < TABLE_4_ANC_TOL * seed_ratio.abs(),
                "{load} wheel {}: {ours} vs seed {seed_ratio}",
                r.wheels[k],
            );
            // right wheels (j = 1) unload, left wheels load
            if r.wheels[k].ends_with('1') {
                assert!(*ours > 0.0);
            } else {
                assert!(*ours < 0.0);
            }
        }
    }
}

/// Catches friction left out of the dynamic run (or acting the wrong way): at 0.1 m/s the
/// Lenoir friction adds to the unloading of wheel 41 compared with the frictionless
/// quasi-static solution (an acceptance criterion of the slant test), with both readings
/// of the bogie twist.
#[test]
fn friction_adds_to_the_unloading_of_wheel_41() {
    for load in ["tare", "laden"] {
        let r = slant(load);
        let k = r.wheels.iter().position(|w| w == "41").unwrap();
        let d = r.bogie_doubled.as_ref().unwrap();
        for (dynamic, quasi) in [
            (r.ratio(&r.q1)[k], r.ratio(&r.q1_quasi_static)[k]),
            (r.ratio(&d.dynamic)[k], r.ratio(&d.quasi_static)[k]),
        ] {
            assert!(
                dynamic > quasi + 1e-3,
                "{load}: dynamic {dynamic} vs quasi-static {quasi}"
            );
        }
    }
}

/// Catches a wrong warp stiffness of the bogie or a twist applied twice over:
/// for a rigid frame on springs k_box at ±b_s and wheels at ±e0, a height difference d
/// between the two wheels of one side warps the wheel plane by d/4 at each corner, so
/// ΔQ = k_box (b_s/e0)² d/4. The quasi-static (frictionless) result follows it within 3 %
/// for the standards' twist (d = Dz+) and for the study's reading (d = 2·Dz+), the other
/// bogie is unaffected, and the study's value lies between the two readings: about 20 %
/// below the doubled one and about 60 % above the standard one.
#[test]
fn bogie_twist_follows_the_warp_closed_form() {
    let (m, r) = spherical_pivot();
    let (kz, kz_outer, gap) = axlebox_springs(m);
    let s = &r.settings;
    // tare: outer springs open (the static deflection is below their gap)
    let k_box = 2.0 * kz;
    assert!(26_524.0 / k_box < gap, "outer springs engaged: {kz_outer}");
    let (b_s, e0): (f64, f64) = (1.0, 0.75);
    let w = r.warp.unwrap();
    assert!((w.k_box - k_box).abs() < 1e-9 * k_box);
    let closed = k_box * (b_s / e0).powi(2) * s.bogie_twist / 4.0;
    assert!((w.dq(s.bogie_twist) - closed).abs() < 1e-9 * closed);
    let doubled = r.bogie_doubled.as_ref().unwrap();
    for wheel in ["41", "42", "31", "32"] {
        let k = r.wheels.iter().position(|w| w == wheel).unwrap();
        let dq = (r.q0[k] - r.q1_quasi_static[k]).abs();
        assert!(
            (dq - closed).abs() < 0.03 * closed,
            "wheel {wheel}: ΔQ {dq} vs closed form {closed}"
        );
        let dq2 = (r.q0[k] - doubled.quasi_static[k]).abs();
        assert!(
            (dq2 - 2.0 * closed).abs() < 0.03 * 2.0 * closed,
            "wheel {wheel}, doubled: ΔQ {dq2} vs closed form {}",
            2.0 * closed
        );
    }
    for wheel in ["21", "22", "11", "12"] {
        let k = r.wheels.iter().position(|w| w == wheel).unwrap();
        assert!(
            (r.q0[k] - r.q1_quasi_static[k]).abs() < 1e-3 * r.q0[k],
            "wheel {wheel}"
        );
    }
    let seed_dq = (TABLE_4_1.q0_kn[0] - TABLE_4_1.bogie_slant_kn()[0]) * 1000.0;
    let ratio = seed_dq / (2.0 * closed);
    assert!(
        (0.7..0.85).contains(&ratio),
        "seed/closed form doubled = {ratio}"
    );
    let ratio = seed_dq / closed;
    assert!((1.4..1.7).contains(&ratio), "seed/closed form = {ratio}");
    // the flat centre bowl of the embedded wagon adds the moment its plate transmits as
    // the frame pitches under the twist, at most its tipping moment W·R (W the load on the
    // plate), which shifts at most W·R/(2·2a+) between a bogie's front and rear wheels
    let bowl = slant("tare");
    let spec = &embedded("y25_tare").unwrap().spec;
    let body = spec.body.iter().find(|b| b.name == "car_body").unwrap();
    let sb = &spec.bump_stop_type["sidebearer"];
    let preload = -sb.gap.unwrap() * sb.stiffness.unwrap();
    let plate_load = body.mass * STANDARD_GRAVITY / 2.0 - 2.0 * preload;
    let radius = spec.centre_bowl_type["y25"].radius.unwrap();
    let bound = plate_load * radius / (2.0 * 1.8);
    for wheel in ["41", "42", "31", "32"] {
        let k = r.wheels.iter().position(|w| w == wheel).unwrap();
        let d = (bowl.q1_quasi_static[k] - r.q1_quasi_static[k]).abs();
        assert!(
            d <= bound,
            "wheel {wheel}: the bowl moves ΔQ by {d} N, beyond its plate's {bound} N"
        );
    }
}

/// Catches the dynamic slant between the pivots read off a residual oscillation or
/// biased by an antisymmetric yaw preload: once settled, the friction the run still holds
/// moves the lowered wheels 41 and 31 by no more than 2 % of Q0 from the frictionless
/// quasi-static unloading, and the difference between the two wheels (the bowl's pitch
/// coupling: 1.3 % of Q0 tare, 2.9 % laden, quasi-statically) is the quasi-static one
/// within 1 % of Q0, so the held friction adds no asymmetry. With the flat bowls the frame rolls
/// relative to the body about the plate's rim while the pivot moves sideways under the
/// sidebearers, so the held friction can unload or load the wheels slightly.
#[test]
fn dynamic_pivot_slant_adds_friction_to_the_quasi_static_unloading() {
    for load in ["tare", "laden"] {
        let r = slant(load);
        assert!(r.settled(), "{load}: a table run has not settled");
        let d = r.ratio(&r.q2);
        let q = r.ratio(&r.q2_quasi_static);
        for wheel in ["41", "31"] {
            let k = r.wheels.iter().position(|w| w == wheel).unwrap();
            assert!(
                (d[k] - q[k]).abs() <= 0.02,
                "{load} wheel {wheel}: dynamic {} vs quasi-static {}",
                d[k],
                q[k]
            );
        }
        assert!(
            ((d[0] - d[2]) - (q[0] - q[2])).abs() < 0.01,
            "{load}: 41 {} vs 31 {} (quasi-static {} vs {})",
            d[0],
            d[2],
            q[0],
            q[2]
        );
    }
}

/// Catches an EN 14363 twist with the wrong gradients or not superposed: g+ = 7 ‰ over
/// the 1.8 m wheelbase, g* = (20/9.2 + 2) ‰ over the 9.2 m pivot distance, and in the
/// linear range the quasi-static unloading of wheel 41 is the sum of the two twists'
/// unloadings scaled to these magnitudes (within 0.5 % of Q0); checked on the wagon with
/// spherical pivots, whose body–bogie coupling is linear (a flat bowl tips at its rim).
#[test]
fn en14363_twist_superposes_bogie_and_body_twist() {
    use raildyn::analysis::slant::en14363_limit_twist;
    assert!((en14363_limit_twist(1.8) - 7e-3).abs() < 1e-12);
    assert!((en14363_limit_twist(9.2) - 1e-3 * (20.0 / 9.2 + 2.0)).abs() < 1e-12);
    assert!((en14363_limit_twist(50.0) - 1e-3 * (20.0 / 30.0 + 2.0)).abs() < 1e-12);
    let r = &spherical_pivot().1;
    let (e, c) = r.en14363.as_ref().unwrap();
    assert!((e.wheelbase - 1.8).abs() < 1e-9 && (e.pivot_distance - 9.2).abs() < 1e-9);
    let s = &r.settings;
    let k = 0;
    let bogie = r.ratio(&r.q1_quasi_static)[k] * e.bogie_twist / s.bogie_twist;
    let pivots = r.ratio(&r.q2_quasi_static)[k] * e.body_twist / s.pivot_slant;
    let en = r.ratio(&c.quasi_static)[k];
    assert!(
        (en - bogie - pivots).abs() < 5e-3,
        "EN {en} vs {bogie} + {pivots}"
    );
}

/// Catches absurd rig speeds accepted (1e-9 m/s once grew the history without bound,
/// 1e300 ran): outside 1 mm/s … 10 m/s the study refuses with a clear message.
#[test]
fn absurd_rig_speeds_are_rejected() {
    let m = embedded("y25_tare").unwrap();
    for v in [1e-9, -1.0, 0.0, 1e300, f64::NAN] {
        let s = SlantSettings {
            rig_speed: v,
            ..SlantSettings::default()
        };
        let e = run(&m, &s, &mut |_, _| {}).unwrap_err().to_string();
        assert!(e.contains("rig_speed") && e.contains("m/s"), "{v}: {e}");
    }
}

fn axlebox_springs(m: &Model) -> (f64, f64, f64) {
    m.system
        .elements
        .iter()
        .find_map(|e| match &e.element {
            Element::AxleboxLenoir(a) => Some((a.kz, a.kz_outer, a.outer_gap)),
            _ => None,
        })
        .unwrap()
}

/// Catches a left/right asymmetry in the model or the rig: slanting the left side gives
/// the mirror image of slanting the right side (wheel i1 ↔ i2), quasi-statically, in
/// the dynamic runs with friction, and under the lateral acceleration, at the default
/// integrator tolerance: the dynamic runs' settled friction depends on the integration
/// path, and at rtol 1e-8 a rounding-level change moved the tare pivots slant by 1.1 % of
/// Q0 on one side and not the other (docs/wagon.md §4).
#[test]
fn slant_on_the_other_side_mirrors_the_results() {
    let m = embedded("y25_tare").unwrap();
    let side = |side: Side| {
        let s = SlantSettings {
            side,
            fig42_speeds: vec![],
            doubled_reading: false,
            en14363: false,
            ..SlantSettings::default()
        };
        run(&m, &s, &mut |_, _| {}).unwrap()
    };
    let (right, left) = (side(Side::Right), side(Side::Left));
    let mirror = |w: &str| {
        let (i, j) = w.split_at(1);
        format!("{i}{}", if j == "1" { "2" } else { "1" })
    };
    for (k, w) in right.wheels.iter().enumerate() {
        let km = left.wheels.iter().position(|x| *x == mirror(w)).unwrap();
        for (a, b, what) in [
            (
                right.q1_quasi_static[k],
                left.q1_quasi_static[km],
                "bogie quasi-static",
            ),
            (
                right.q2_quasi_static[k],
                left.q2_quasi_static[km],
                "pivots quasi-static",
            ),
            (right.q1[k], left.q1[km], "bogie dynamic"),
            (right.q2[k], left.q2[km], "pivots dynamic"),
            (right.q_anc[k], left.q_anc[km], "lateral acceleration"),
        ] {
            let tol = 2e-3;
            assert!(
                (a - b).abs() < tol * right.q0[k],
                "{what} wheel {w}: {a} vs mirrored {b}"
            );
        }
    }
}

/// Catches a load sum that drifts during the slants (a rig that pushes the wagon up or a
/// lost contact force): in every quasi-static step the wheel loads still sum to the weight.
#[test]
fn slants_keep_the_vertical_load_sum() {
    for load in ["tare", "laden"] {
        let r = slant(load);
        let w: f64 = r.q0.iter().sum();
        for sw in &r.sweeps {
            for q in &sw.q {
                let s: f64 = q.iter().sum();
                assert!((s - w).abs() < 1e-6 * w, "{load} {:?}: {s} vs {w}", sw.kind);
            }
        }
    }
}

/// Catches a rig predictor or equilibrium that depends on the path: the quasi-static end
/// state reached in 12 steps equals one reached in 4 steps.
#[test]
fn quasi_static_solution_is_path_independent() {
    let m = embedded("y25_tare").unwrap();
    let coarse = SlantSettings {
        quasi_static_steps: 4,
        fig42_speeds: vec![],
        doubled_reading: false,
        en14363: false,
        hold: 0.2,
        max_hold: 0.2,
        ..SlantSettings::default()
    };
    let r4 = run(&m, &coarse, &mut |_, _| {}).unwrap();
    let r12 = slant("tare");
    for k in 0..8 {
        assert!((r4.q1_quasi_static[k] - r12.q1_quasi_static[k]).abs() < 1e-6 * r12.q0[k]);
        assert!((r4.q2_quasi_static[k] - r12.q2_quasi_static[k]).abs() < 1e-6 * r12.q0[k]);
    }
}

/// Catches a wheel that cannot lift: lowering one actuator step by step far below its
/// wheel (past the ≈45 mm where the bogie's warp stiffness has taken all its load) leaves
/// that wheel without load — the pad is unilateral — while the others carry the weight.
#[test]
fn a_wheel_can_lift_off() {
    let m = embedded("y25_tare").unwrap();
    let mut rs = RigSystem::new(&m, &RigSettings::default(), &|_| TimeFunction::Constant {
        value: 0.0,
    })
    .unwrap();
    let (mut y, q0, _) = rs.equilibrium(0.0, field(0.0), None).unwrap();
    let mut prev = vec![0.0; 8];
    let mut q = q0.clone();
    for step in 1..=12 {
        let d = -0.005 * step as f64;
        let mut now = vec![0.0; 8];
        now[0] = d;
        rs.set_motion(&|w| TimeFunction::Constant {
            value: if w.label == "41" { d } else { 0.0 },
        });
        // the predictor follows the actuator only while the wheel is on it
        if q[0] > 0.0 {
            rs.predict(&mut y, &prev, &now, &|_| (0.75, 0.46));
        }
        let (yn, qn, _) = rs.equilibrium(0.0, field(0.0), Some(&y)).unwrap();
        y = yn;
        q = qn;
        prev = now;
    }
    assert_eq!(q[0], 0.0, "wheel 41 must be off its pad: {q:?}");
    let total: f64 = q.iter().sum();
    let total0: f64 = q0.iter().sum();
    assert!((total - total0).abs() < 1e-6 * total0);
}
