//! Convergence: a 100× tighter tolerance changes every figure of a
//! post-impulse run of the wagon and of a curve run by less than 1 %.

use raildyn::analysis::running::run;
use raildyn::model::compose::Source;
use raildyn::scenario;

fn figures(text: &str, tight: bool) -> Vec<(String, f64)> {
    figures_scaled(text, if tight { 0.01 } else { 1.0 })
}

/// The run's figures with every tolerance scaled by `scale`.
fn figures_scaled(text: &str, scale: f64) -> Vec<(String, f64)> {
    let mut s = scenario::parse(text, &Source::Embedded("convergence".into()))
        .unwrap_or_else(|e| panic!("{e}"));
    s.ode.rtol *= scale;
    s.ode.atol_position *= scale;
    s.ode.atol_velocity *= scale;
    let r = run(&s, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.failure.is_none(), "{:?}", r.failure);
    let mut f = Vec::new();
    for w in &r.wheelsets {
        f.push((format!("wheelset {} max |y|", w.index), w.max_abs_y_m));
        f.push((format!("wheelset {} max |yaw|", w.index), w.max_abs_yaw_rad));
        f.push((format!("wheelset {} max |ΣY|", w.index), w.max_abs_sum_y_n));
    }
    for w in &r.wheels {
        f.push((format!("wheel {} max Q", w.name), w.max_q_n));
        f.push((format!("wheel {} max |Y|", w.name), w.max_y_n));
    }
    f
}

fn check(text: &str) {
    compare(
        &figures(text, false),
        &figures(text, true),
        "a 100× tighter tolerance",
    );
}

/// Every figure of `a` within 1 % of `b`'s.
fn compare(a: &[(String, f64)], b: &[(String, f64)], what: &str) {
    compare_within(a, b, what, 0.01);
}

/// Every figure of `a` within `limit` (relative) of `b`'s.
fn compare_within(a: &[(String, f64)], b: &[(String, f64)], what: &str, limit: f64) {
    assert_eq!(a.len(), b.len());
    let mut worst = (String::new(), 0.0f64);
    for ((name, x), (_, y)) in a.iter().zip(b) {
        let d = (x - y).abs() / y.abs().max(1e-12);
        if d > worst.1 {
            worst = (name.clone(), d);
        }
    }
    eprintln!("largest change under {what}: {} {:.3e}", worst.0, worst.1);
    assert!(
        worst.1 < limit,
        "{} changed by {:.2} %",
        worst.0,
        100.0 * worst.1
    );
}

const POST_IMPULSE: &str = "name = \"post-impulse\"\nvehicle = \"y25_tare\"\ntrack = \"straight\"\nspeed = 20.0\nduration = 1.0\n\
     [contact]\nlevel = \"conicity\"\nconicity = 0.2\nfriction = 0.3\ncreep_law = \"polach\"\n\
     [impulse]\nwheelset = 1\npeak = 25000.0\nduration = 0.05\nstart = 0.1\n";

/// Catches results that depend on the tolerance: the tare wagon after the 25 kN impulse.
#[test]
fn post_impulse_run_converges() {
    check(POST_IMPULSE);
}

/// The laden wagon (eq. (15) guidance) at 70 m/s after the study's 100 kN impulse, its
/// linearised tread contact as in the embedded straight-track scenario: the start is an
/// exact equilibrium.
const LADEN_IMPULSE: &str = "name = \"laden impulse\"\nvehicle = \"y25_laden_eq15\"\ntrack = \"straight\"\nspeed = 70.0\nduration = 1.0\n\
     [contact]\nlevel = \"conicity\"\nconicity = 0.2\nfriction = 0.3\ncreep_law = \"polach\"\n\
     contact_angle = 0.0444\ncontact_angle_coefficient = 12.66\n\
     [impulse]\nwheelset = 1\npeak = 100000.0\nduration = 0.05\nstart = 0.1\n";

/// Catches a loose tolerance stepping over the impulse: from an exact equilibrium the
/// error estimate is zero, the step grows to the pulse's length, and a step from a
/// half-sine's start to its end sees its zero ends only. At 100× the default tolerances
/// the impulse wheelset's peaks stay within 2 % of the default run's (0.8 % measured; the
/// pulse cut by stops the solver lands on); without the stops the run sees no impulse.
#[test]
fn loose_tolerance_run_still_sees_the_impulse() {
    let (loose, default) = (
        figures_scaled(LADEN_IMPULSE, 100.0),
        figures(LADEN_IMPULSE, false),
    );
    // the impulse wheelset's peaks: displacement, yaw, track force
    compare_within(&loose[..3], &default[..3], "100× looser tolerances", 0.02);
}

const IRREGULAR: &str = "name = \"irregular\"\nvehicle = \"y25_tare\"\ntrack = \"straight\"\nspeed = 20.0\nduration = 1.0\n\
     [contact]\nlevel = \"conicity\"\nconicity = 0.2\nfriction = 0.3\ncreep_law = \"polach\"\n\
     [irregularities.synthesis]\nspectrum = \"erri_b176_high\"\nseed = 7\ns_start = 5.6\nlength = 60.0\nfade_in = 5.0\n";

/// Catches results on irregular track that depend on the tolerance (the wheel loads follow
/// the vertical irregularities through the stiff Hertz contact).
#[test]
fn irregular_track_run_converges() {
    check(IRREGULAR);
}

/// Catches a `[solver] method` that is ignored or integrates another system: the one-step
/// L-stable ESDIRK34 gives the BDF figures of the irregular run within 1 %.
#[test]
fn one_step_method_agrees_with_bdf() {
    let esdirk = IRREGULAR.replace("[contact]", "[solver]\nmethod = \"esdirk34\"\n[contact]");
    let s = scenario::parse(&esdirk, &Source::Embedded("m".into())).unwrap();
    assert_eq!(s.ode.method, raildyn::solver::Method::Esdirk34);
    compare(
        &figures(IRREGULAR, false),
        &figures(&esdirk, false),
        "ESDIRK34 instead of BDF",
    );
}

/// Catches curving results that depend on the tolerance: the tare wagon entering the
/// R = 400 m curve (straight, 40 m clothoid, circle) at anc ≈ 0.6 m/s².
#[test]
fn curve_run_converges() {
    check(
        "name = \"curve\"\nvehicle = \"y25_tare\"\ntrack = \"curve_r400\"\nstart = 40.0\nspeed = 15.5\nduration = 4.0\n\
         [contact]\nlevel = \"conicity\"\nconicity = 0.2\nfriction = 0.3\ncreep_law = \"polach\"\n",
    );
}

/// Catches an asymmetry of the vehicle on track (a sign in the frame's curvature terms, a
/// left/right mix-up of the wheel signals): the tare wagon in a left and in the mirrored
/// right R = 400 m curve gives mirror-image wheelset displacements and yaw angles, and the
/// wheel loads swap sides.
#[test]
fn left_and_right_curves_mirror() {
    let text = "name = \"curve\"\nvehicle = \"y25_tare\"\ntrack = \"curve_r400\"\nstart = 40.0\nspeed = 15.5\nduration = 4.0\n\
                [contact]\nlevel = \"conicity\"\nconicity = 0.2\nfriction = 0.3\ncreep_law = \"polach\"\n\
                [solver]\nrtol = 1e-7\natol_position = 1e-9\natol_velocity = 1e-7\n";
    // at tolerances 10× tighter than the defaults: the two runs take different step
    // sequences, and at the default tolerance the peak load of a rear wheel, reached in a
    // stick–slip event of its axle box, differs by up to 0.15 % between them (4.5e-5 here,
    // 7e-6 at 100×: the mirror holds to the integrator's accuracy)
    let left = scenario::parse(text, &Source::Embedded("left".into())).unwrap();
    let mut right = left.clone();
    right.geometry = right.geometry.mirrored();
    let (a, b) = (
        run(&left, &mut |_| {}).unwrap(),
        run(&right, &mut |_| {}).unwrap(),
    );
    let ya = a.history("wheelsets").unwrap();
    let yb = b.history("wheelsets").unwrap();
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for (k, name) in ya.columns.iter().enumerate() {
        if !(name.contains("_y_") || name.contains("yaw")) {
            continue;
        }
        for (p, q) in ya.column(k).iter().zip(yb.column(k)) {
            worst = worst.max((p + q).abs());
            scale = scale.max(p.abs());
        }
    }
    eprintln!("mirror: largest |left + right| {worst:.3e} against largest |left| {scale:.3e}");
    assert!(scale > 1e-4, "the wagon must move in the curve");
    assert!(
        worst < 1e-6 * scale.max(1.0) + 1e-3 * scale,
        "mirror mismatch {worst} vs {scale}"
    );
    for wa in &a.wheels {
        let partner = b
            .wheels
            .iter()
            .find(|w| w.name[..1] == wa.name[..1] && w.name != wa.name)
            .unwrap();
        assert!(
            (wa.max_q_n / partner.max_q_n - 1.0).abs() < 1e-3,
            "{} {} vs {} {}",
            wa.name,
            wa.max_q_n,
            partner.name,
            partner.max_q_n
        );
    }
}

const PROFILE: &str = "name = \"profile post-impulse\"\nvehicle = \"y25_tare\"\ntrack = \"straight\"\nspeed = 20.0\nduration = 1.0\n\
     [contact]\nlevel = \"profile\"\nfriction = 0.3\ncreep_law = \"fastsim\"\n\
     [impulse]\nwheelset = 1\npeak = 25000.0\nduration = 0.05\nstart = 0.1\n";

/// Catches profile-level results that depend on the tolerance (the tabulated FASTSIM
/// is checked with a tighter-tolerance run): S1002/UIC60 after the 25 kN impulse.
#[test]
fn profile_fastsim_run_converges() {
    check(PROFILE);
}

/// Catches a FASTSIM table that changes the answer (a cheaper FASTSIM must stay within
/// 2 % of the 25 × 25 result): the profile-level run with the table (nodes on 25 × 25)
/// gives the figures of the same run sweeping 25 × 25 at every evaluation within 2 %.
#[test]
fn tabulated_fastsim_gives_the_direct_sweeps_run() {
    let direct = PROFILE.replace(
        "creep_law = \"fastsim\"\n",
        "creep_law = \"fastsim\"\nfastsim_table = false\nfastsim_strips = 25\n",
    );
    compare_within(
        &figures(PROFILE, false),
        &figures(&direct, false),
        "the table instead of the direct 25 × 25 sweep",
        0.02,
    );
}
