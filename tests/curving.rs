//! Curving runs: the Y25 through the study's curves at
//! anc = 0.6 m/s², EN 14363 quantities from the histories.

use raildyn::analysis::curving::{curving_run, sliding_mean_max};
use raildyn::scenario;
use raildyn::track::geometry_file;

fn base(load: &str) -> raildyn::scenario::Scenario {
    raildyn::scenario::embedded(&format!("y25_{load}_straight")).unwrap()
}

/// Catches a curving evaluation with wrong signs or limits: at R = 400 m the speed gives
/// anc = 0.6 m/s², ΣY stays below the Prud'homme limit computed from the model's axle
/// loads, the axle loads sum to the weight, and the mirrored curve gives the same figures.
#[test]
fn r400_tare_and_laden() {
    let track = geometry_file::embedded("curve_r400").unwrap();
    for load in ["tare", "laden"] {
        let r = curving_run(&base(load), track.clone(), "curve_r400", 0.6, 0.9).unwrap();
        let m = curving_run(
            &base(load),
            track.mirrored(),
            "curve_r400 mirrored",
            0.6,
            0.9,
        )
        .unwrap();
        assert!((r.anc_m_s2 - 0.6).abs() < 1e-9);
        let p: f64 = r.wheelsets.iter().map(|w| w.axle_load_n).sum();
        assert!(
            (p / r.run.weight_n - 1.0).abs() < 1e-6,
            "{p} vs {}",
            r.run.weight_n
        );
        for (a, b) in r.wheelsets.iter().zip(&m.wheelsets) {
            eprintln!(
                "{load} R400 ws{}: P {:.1} kN, max ΣY {:.2} kN (2 m {:.2}), limit {:.1} kN, yaw mid {:.3} mrad (Ψ0 {:.3}), y mid {:.2} mm",
                a.index, a.axle_load_n / 1e3, a.max_sum_y_n / 1e3, a.max_sum_y_2m_n / 1e3, a.prudhomme_n / 1e3,
                a.yaw_mid_rad * 1e3, r.psi0_rad * 1e3, a.y_mid_m * 1e3
            );
            assert!(a.max_sum_y_n < a.prudhomme_n);
            // the friction limit cycle (below) adds a round-off-seeded oscillation to
            // the peak: 2 %
            assert!(
                (a.max_sum_y_n / b.max_sum_y_n - 1.0).abs() < 0.02,
                "mirror ΣY {} vs {}",
                a.max_sum_y_n,
                b.max_sum_y_n
            );
            // the Y25's friction limit cycle (docs/stability.md §4) keeps the wheelsets
            // oscillating in the curve, seeded by round-off differently in the mirror run:
            // the 20 m means agree to a tenth of Ψ0
            assert!(
                (a.yaw_mid_rad + b.yaw_mid_rad).abs() < 0.1 * r.psi0_rad,
                "mirror yaw {} vs {}",
                a.yaw_mid_rad,
                b.yaw_mid_rad
            );
        }
        let worst = r
            .wheels
            .iter()
            .map(|w| w.max_y_over_q)
            .fold(f64::MIN, f64::max);
        eprintln!("{load} R400: max Y/Q {worst:.3}");
        assert!(worst.is_finite() && worst < 1.2);
    }
}

/// Catches a wrong Nadal formula: (tan γ − μ)/(1 + μ tan γ) is tan γ without friction and
/// 1.20 at 70° with μ = 0.36 (the figure behind EN 14363's limits), and falls with μ.
#[test]
fn nadal_limit_of_known_cases() {
    use raildyn::analysis::curving::nadal_limit;
    let g = 70f64.to_radians();
    assert!((nadal_limit(g, 0.0) - g.tan()).abs() < 1e-12);
    assert!((nadal_limit(g, 0.36) - 1.2003).abs() < 1e-4);
    assert!(nadal_limit(g, 0.3) > nadal_limit(g, 0.4));
}

/// Catches a wrong window: the 2 m sliding mean of a ramp is its value at the window centre.
#[test]
fn sliding_mean_of_a_ramp() {
    let s: Vec<f64> = (0..1001).map(|k| k as f64 * 0.01).collect();
    let v: Vec<f64> = s.iter().map(|x| 3.0 * x).collect();
    let m = sliding_mean_max(&s, &v, 2.0);
    assert!((m - 3.0 * 9.0).abs() < 1e-9, "{m}");
}

/// Catches the study's curving tables losing a case or a trend the seed reports: every
/// run completes, tare worse than laden at 60 m, Y/Q rising as the radius falls, ΣY below
/// the Prud'homme limit (docs/curving.md §3); the report's three curving charts carry a
/// line for each run of their level.
#[test]
fn study_tables_keep_the_seed_trends() {
    use raildyn::analysis::curving_study::{run_all, tables};
    let base = |load: &str| {
        scenario::embedded(&format!("y25_{load}_straight")).map_err(raildyn::Error::from)
    };
    let out = run_all(&base, 0.9, &|| {});
    for (run, res) in &out {
        assert!(res.is_ok(), "{run:?}: {:?}", res.as_ref().err());
    }
    let rows = tables(&out);
    assert_eq!(rows.len(), 4 + 16 + 12 + 16);
    let get = |label: &str| {
        rows.iter()
            .find(|r| r.label == label)
            .and_then(|r| r.ours)
            .unwrap_or_else(|| panic!("{label}"))
    };
    let tare60 = get("tare, R = 60 m, max Y/Q (Level I)");
    let laden60 = get("laden, R = 60 m, max Y/Q (Level I)");
    let tare100 = get("tare, R = 100 m, max Y/Q (Level I)");
    let tare200 = get("tare, R = 200 m, max Y/Q (Level I)");
    assert!(tare60 > laden60, "{tare60} {laden60}");
    // Level I: the flange's contact angle and its slip at the larger flange radius make
    // Y/Q rise as the radius falls
    assert!(
        tare60 > tare100 && tare100 > tare200,
        "{tare60} {tare100} {tare200}"
    );
    // Level III: the primary guidance holds the leading wheelset near the bogie's yaw in
    // a tight curve (Ψ/Ψ0 ≥ 0.5 at 200 m, Ψ0 = a/R), and the ratio falls as the radius
    // grows and creep takes over the steering
    let ratio = |load: &str, r: u32| {
        get(&format!(
            "{load}, R = {r} m, wheelset 1, Ψ/Ψ0 (seed Ψ0 = 1 m/R)"
        ))
    };
    assert!(ratio("tare", 200) >= 0.5, "{}", ratio("tare", 200));
    // the seed's curve turns right (its left wheel is the outer one, in flange contact):
    // compared as the mirror image, the leading wheelset's outer and inner Y/Q have the
    // seed's signs, and the outer wheel carries the larger lateral force
    let outer = get("tare, R = 200 m, wheelset 1, Level III outer (seed: left) Y/Q");
    let inner = get("tare, R = 200 m, wheelset 1, Level III inner (seed: right) Y/Q");
    assert!(
        outer > 0.0 && inner < 0.0 && outer > -inner,
        "{outer} {inner}"
    );
    for load in ["laden", "tare"] {
        let y = |w: &str| get(&format!("{load}, R = 200 m, wheelset 1, |Y| {w} wheel"));
        assert!(y("outer (seed: left)") > y("inner (seed: right)"), "{load}");
    }
    let (l200, l400, l1000) = (
        ratio("laden", 200),
        ratio("laden", 400),
        ratio("laden", 1000),
    );
    assert!(
        l200 >= 0.5 && l200 > l400 && l400 > l1000,
        "{l200} {l400} {l1000}"
    );
    for (_, res) in &out {
        for w in &res.as_ref().unwrap().wheelsets {
            assert!(w.max_sum_y_n < w.prudhomme_n, "{w:?}");
        }
    }
    // flange contact: Level I at R = 60 m runs the leading outer wheel on its flange stop
    // (docs/curving.md §3), from the transition on (the curve starts after 50 m of
    // straight), with its contact about b = 0.75 m from the centre line; a wheel without
    // flange force has no flange position
    let tare60 = out
        .iter()
        .find(|(r, _)| r.load == raildyn::analysis::LoadCase::Tare && r.radius_m == 60.0)
        .and_then(|(_, r)| r.as_ref().ok())
        .unwrap();
    let lead = tare60
        .wheels
        .iter()
        .filter(|w| w.name.starts_with('1'))
        .max_by(|a, b| a.max_flange_n.total_cmp(&b.max_flange_n))
        .unwrap();
    assert!(lead.max_flange_n > 0.0, "{lead:?}");
    assert!(
        lead.flange_contact_s_m.is_some_and(|s| s > 45.0),
        "{lead:?}"
    );
    assert!(
        lead.flange_contact_y_m
            .is_some_and(|y| (y.abs() - 0.75).abs() < 0.05),
        "{lead:?}"
    );
    for (_, res) in &out {
        for w in &res.as_ref().unwrap().wheels {
            assert_eq!(
                w.max_flange_n > 0.0,
                w.flange_contact_s_m.is_some(),
                "{w:?}"
            );
        }
    }
    // the report's charts: one line per run of their level
    let figures = raildyn::report::running::curving_figures(&out).unwrap();
    assert_eq!(figures.len(), 3);
    for (a, caption) in &figures {
        let svg = String::from_utf8_lossy(&a.content);
        let level_iii = caption.starts_with("Level III");
        let labels: &[&str] = if level_iii {
            &[
                "laden, R = 200 m",
                "laden, R = 400 m",
                "laden, R = 1000 m",
                "tare, R = 200 m",
            ]
        } else {
            &[
                "tare, R = 200 m",
                "tare, R = 100 m",
                "tare, R = 60 m",
                "laden, R = 60 m",
            ]
        };
        for l in labels {
            assert!(svg.contains(l), "{}: no line `{l}`", a.name);
        }
    }
}

/// Catches a cant that enters the speed or the inertial terms with the wrong sign or
/// scale: in a curve with 60 mm cant the speed for anc = 0.6 m/s² satisfies
/// V²cos φ/R − g sin φ = anc (faster than without cant), and in both curves the wheelsets'
/// steady lateral forces on the track sum to M·anc, the lateral force balance of the whole
/// wagon in the track plane, within 3 %.
#[test]
fn canted_curve_balances_the_uncompensated_acceleration() {
    let mut speeds = Vec::new();
    for cant_mm in [0.0, 60.0] {
        let track = geometry_file::embedded_with_cant("curve_r400", cant_mm).unwrap();
        let r = curving_run(&base("laden"), track, "curve_r400", 0.6, 0.9).unwrap();
        let phi = (cant_mm * 1e-3 / 1.5f64).asin();
        let g = 9.80665;
        let anc = r.speed_m_s.powi(2) * phi.cos() / 400.0 - g * phi.sin();
        assert!((anc - 0.6).abs() < 1e-3, "anc {anc} at {cant_mm} mm");
        assert!((r.cant_m - cant_mm * 1e-3).abs() < 1e-9);
        let mass = r.run.weight_n / g;
        let sum: f64 = r.wheelsets.iter().map(|w| w.sum_y_mid_n).sum();
        eprintln!(
            "cant {cant_mm} mm: V {:.3} m/s, Σ ΣY {:.0} N against M·anc {:.0} N",
            r.speed_m_s,
            sum,
            mass * 0.6
        );
        assert!(
            (sum.abs() / (mass * 0.6) - 1.0).abs() < 0.03,
            "{sum} vs {}",
            mass * 0.6
        );
        speeds.push(r.speed_m_s);
    }
    assert!(speeds[1] > speeds[0] * 1.2, "{speeds:?}");
}

/// Catches a quasi-static curving state that misses the curve's inertial terms or a
/// wheelset: the laden wagon's frictionless steady state at R = 400 m exists, its
/// wheelsets' lateral forces on the track sum to M·anc within 1 %, its two bogies (the same
/// geometry, no friction memory) sit alike, and its offsets are those of the dynamic run
/// within 5 % (the friction of the dynamic run changes the yaws, not the offsets).
#[test]
fn quasi_static_state_of_the_wagon_in_the_curve() {
    let track = geometry_file::embedded("curve_r400").unwrap();
    let r = curving_run(&base("laden"), track, "curve_r400", 0.6, 0.9).unwrap();
    assert!(r.quasi_static_note.is_none(), "{:?}", r.quasi_static_note);
    let q: Vec<_> = r
        .wheelsets
        .iter()
        .map(|w| w.quasi_static.expect("every wheelset"))
        .collect();
    let mass = r.run.weight_n / 9.80665;
    let sum: f64 = q.iter().map(|w| w.sum_y_n).sum();
    eprintln!(
        "quasi-static: Σ ΣY {sum:.0} N against M·anc {:.0} N; {q:?}",
        mass * 0.6
    );
    assert!((sum.abs() / (mass * 0.6) - 1.0).abs() < 0.01);
    for (a, b) in [(0, 2), (1, 3)] {
        assert!(
            (q[a].y_m / q[b].y_m - 1.0).abs() < 1e-3,
            "{:?} {:?}",
            q[a],
            q[b]
        );
        assert!((q[a].yaw_rad / q[b].yaw_rad - 1.0).abs() < 1e-2);
    }
    for (w, qs) in r.wheelsets.iter().zip(&q) {
        assert!(
            (qs.y_m / w.y_mid_m - 1.0).abs() < 0.05,
            "ws{}: {} vs {}",
            w.index,
            qs.y_m,
            w.y_mid_m
        );
    }
}

/// Catches a yawed profile table that breaks the curving run or its balance: the tare wagon
/// on profile contact (Level III) through R = 200 m tabulates the contact in yaw (±10 mrad,
/// `yawed_table_range`); its wheelset yaws stay inside that range, the wheelsets' steady
/// lateral forces sum to M·anc within 3 %, and against the same run on the table in y
/// only (the contact point under the axle) the mid-arc offsets agree within 0.5 mm and each
/// wheelset's steady ΣY within 10 % + 0.6 kN: the leading wheelset yaws about 7 mrad, so
/// its flange contact leads the axle by a few mm, which the 1-D table cannot see (0.5 kN
/// measured on both wheelsets).
#[test]
fn yawed_profile_table_in_a_tight_curve() {
    use raildyn::analysis::curving::yawed_table_range;
    assert_eq!(yawed_table_range(200.0, 0.9), 0.01);
    assert_eq!(yawed_table_range(60.0, 0.9), 0.03);
    assert_eq!(yawed_table_range(400.0, 0.9), 0.0);
    let track = geometry_file::embedded("curve_r200").unwrap();
    let mut s = base("tare");
    s.contact.set_level("profile");
    s.contact.creep_law = Some("fastsim".into());
    let yawed = curving_run(&s, track.clone(), "curve_r200", 0.6, 0.9).unwrap();
    let mut flat = s.clone();
    flat.contact.table_yaw_range = Some(0.0);
    let plain = curving_run(&flat, track, "curve_r200", 0.6, 0.9).unwrap();
    assert_eq!(yawed.contact_table_yaw_range, 0.01);
    assert_eq!(plain.contact_table_yaw_range, 0.0);
    let mass = yawed.run.weight_n / 9.80665;
    let sum: f64 = yawed.wheelsets.iter().map(|w| w.sum_y_mid_n).sum();
    eprintln!(
        "yawed table: Σ ΣY {sum:.0} N against M·anc {:.0} N",
        mass * 0.6
    );
    assert!((sum.abs() / (mass * 0.6) - 1.0).abs() < 0.03, "{sum}");
    for (a, b) in yawed.wheelsets.iter().zip(&plain.wheelsets) {
        eprintln!(
            "ws{}: yawed table ΣY {:.2} kN, y {:.2} mm, yaw {:.3} (peak {:.3}) mrad; \
             1-D table ΣY {:.2} kN, y {:.2} mm, yaw {:.3} mrad",
            a.index,
            a.sum_y_mid_n / 1e3,
            a.y_mid_m * 1e3,
            a.yaw_mid_rad * 1e3,
            a.yaw_peak_rad * 1e3,
            b.sum_y_mid_n / 1e3,
            b.y_mid_m * 1e3,
            b.yaw_mid_rad * 1e3
        );
        assert!(a.yaw_peak_rad.abs() < 0.01, "{}", a.yaw_peak_rad);
        assert!((a.y_mid_m - b.y_mid_m).abs() < 0.5e-3);
        assert!(
            (a.sum_y_mid_n - b.sum_y_mid_n).abs() < 0.1 * b.sum_y_mid_n.abs() + 600.0,
            "{} vs {}",
            a.sum_y_mid_n,
            b.sum_y_mid_n
        );
    }
}
