//! Elastic multi-patch contact table (`contact::patch_table`) on the Manchester benchmark
//! pair: S1002 wheel (`MBench_S1002_v3.prw`) on UIC60 rail (`MBench_UIC60_v3.prr`, already
//! canted 1:40, so placed with no further inclination), standard gauge 1435 mm, flange-back
//! 1360 mm (the set-up of `tests/contact_conicity.rs`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

use raildyn::contact::geometry::WheelRailPair;
use raildyn::contact::geometry_table::ContactGeometryTable;
use raildyn::contact::hertz::HertzShape;
use raildyn::contact::patch_table::{
    patch_normal_loads, PatchSet, ProfileContactTable, MAX_PATCHES, MIN_CURVATURE_SUM,
};
use raildyn::contact::profile::{ProfileKind, Smoothing};
use raildyn::contact::profile_io::load_profile;
use raildyn::contact::tangential::Material;
use raildyn::contact::track_setup::{RailInclination, TrackSetup};

const Y_MAX: f64 = 15e-3;
const DY: f64 = 0.05e-3;
const WHEEL_LOAD: f64 = 50e3;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

struct Fixture {
    pair: WheelRailPair,
    table: ProfileContactTable,
    rigid: ContactGeometryTable,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let wheel = load_profile(
            &data("profiles/MBench_S1002_v3.prw"),
            ProfileKind::Wheel,
            Smoothing::default(),
        )
        .unwrap();
        let rail = load_profile(
            &data("profiles/MBench_UIC60_v3.prr"),
            ProfileKind::Rail,
            Smoothing::default(),
        )
        .unwrap();
        let setup = TrackSetup {
            inclination: RailInclination::None,
            ..TrackSetup::default()
        };
        let pair = WheelRailPair::symmetric(&wheel, &rail, setup).unwrap();
        // Build times: the fastest of three (the machine is shared).
        let timed = |f: &dyn Fn()| {
            (0..3)
                .map(|_| {
                    let t0 = Instant::now();
                    f();
                    t0.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min)
        };
        let table = ProfileContactTable::build(&pair, Y_MAX, DY).unwrap();
        let rigid = ContactGeometryTable::build(&pair, Y_MAX, DY).unwrap();
        let t_patch = timed(&|| drop(ProfileContactTable::build(&pair, Y_MAX, DY).unwrap()));
        let t_rigid = timed(&|| drop(ContactGeometryTable::build(&pair, Y_MAX, DY).unwrap()));
        eprintln!(
            "build y_max = 15 mm, dy = 0.05 mm ({} entries, {} rayon threads), best of 3: patch \
             table {:.1} ms, rigid table {:.1} ms; {:?}",
            table.entries().len(),
            rayon::current_num_threads(),
            t_patch * 1e3,
            t_rigid * 1e3,
            table.diagnostics()
        );
        Fixture { pair, table, rigid }
    })
}

/// Rigid primary of the left wheel at each node: (y, s_wheel).
fn primary_s(table: &ProfileContactTable) -> Vec<(f64, f64)> {
    table
        .entries()
        .iter()
        .map(|e| (e.y, e.left.primary().unwrap().s_wheel))
        .collect()
}

/// Intervals (index of the left node) where the left rigid primary jumps by more than 1 mm
/// on the wheel, with the jump in s [m].
fn jumps(table: &ProfileContactTable) -> Vec<(usize, f64)> {
    primary_s(table)
        .windows(2)
        .enumerate()
        .filter_map(|(i, w)| {
            let ds = w[1].1 - w[0].1;
            (ds.abs() > 1e-3).then_some((i, ds))
        })
        .collect()
}

fn left_sum(set: &PatchSet, dz: f64, m: &Material) -> f64 {
    patch_normal_loads(set, dz, 0.0, m).iter().sum()
}

/// dz (droll = 0) at which the left wheel carries `load`, by bisection.
fn solve_dz(set: &PatchSet, load: f64, m: &Material) -> f64 {
    let (mut lo, mut hi) = (-2e-3, 0.0); // sum(lo) > load ≥ sum(hi)
    assert!(left_sum(set, lo, m) > load);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if left_sum(set, mid, m) > load {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-17 {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Sweep y over `centre` ± 50 `step`, solving dz for the left wheel load each time: the
/// largest change of any patch's load between neighbours (patches followed by s_wheel,
/// absent = 0) [N], and the range of y where two patches carry load.
fn sweep(table: &ProfileContactTable, centre: f64, step: f64) -> (f64, f64, f64) {
    let m = Material::default();
    let mut prev: Vec<(f64, f64)> = Vec::new();
    let (mut worst, mut first, mut last) = (0.0_f64, f64::NAN, f64::NAN);
    for k in 0..=100 {
        let y = centre - 50.0 * step + k as f64 * step;
        let w = table.lookup(y).unwrap();
        let dz = solve_dz(&w.left, WHEEL_LOAD, &m);
        let loads = patch_normal_loads(&w.left, dz, 0.0, &m);
        let sum: f64 = loads.iter().sum();
        assert!(
            (sum - WHEEL_LOAD).abs() <= 1e-6 * WHEEL_LOAD,
            "y {y}: {sum}"
        );
        assert!(loads.iter().all(|n| n.is_finite() && *n >= 0.0));
        let cur: Vec<(f64, f64)> = w
            .left
            .as_slice()
            .iter()
            .zip(loads)
            .map(|(p, n)| (p.s_wheel, n))
            .collect();
        if cur.iter().filter(|c| c.1 > 0.0).count() >= 2 {
            if first.is_nan() {
                first = y;
            }
            last = y;
        }
        if k > 0 {
            let load_near = |v: &[(f64, f64)], s: f64| {
                v.iter()
                    .find(|q| (q.0 - s).abs() < 1.5e-3)
                    .map_or(0.0, |q| q.1)
            };
            for &(s, _) in cur.iter().chain(&prev) {
                worst = worst.max((load_near(&cur, s) - load_near(&prev, s)).abs());
            }
        }
        prev = cur;
    }
    (worst, first, last)
}

#[test]
fn load_passes_continuously_across_jumps() {
    let f = fixture();
    let m = Material::default();
    let js = jumps(&f.table);
    for &(i, ds) in &js {
        let e = &f.table.entries()[i];
        eprintln!(
            "left rigid primary jumps between y = {:.3} and {:.3} mm: Δs = {:.3} mm, patches {} / {}",
            e.y * 1e3,
            (e.y + f.table.step()) * 1e3,
            ds * 1e3,
            e.left.count,
            f.table.entries()[i + 1].left.count
        );
    }
    // y > 0 moves the left flange toward its rail: the tread jump, the flange-root jump
    // (the first beyond 1 mm) and the flange contact (the last one).
    let positive: Vec<_> = js
        .iter()
        .filter(|(i, ds)| f.table.entries()[*i].y > 0.0 && ds.abs() > 3e-3)
        .collect();
    assert!(positive.len() >= 3, "{positive:?}");
    let mid = |i: usize| f.table.entries()[i].y + 0.5 * f.table.step();
    let tread = mid(positive[0].0);
    let root = mid(positive.iter().find(|(i, _)| mid(*i) > 1e-3).unwrap().0);
    let flange = mid(positive.last().unwrap().0);
    assert!(tread < root && root < flange);

    // At the flange-root jump both patches are within a small gap and share the load.
    let at = f.table.lookup(root).unwrap();
    assert_eq!(at.left.count, 2);
    assert!(at.left.as_slice().iter().all(|p| p.gap < 0.05e-3));
    let dz = solve_dz(&at.left, WHEEL_LOAD, &m);
    let loads = patch_normal_loads(&at.left, dz, 0.0, &m);
    assert!(loads.iter().all(|&n| n > 0.0), "{loads:?}");
    let sum: f64 = loads.iter().sum();
    assert!((sum - WHEEL_LOAD).abs() <= 1e-6 * WHEEL_LOAD, "{sum}");
    eprintln!(
        "flange-root jump y = {:.3} mm: dz = {:.4} mm, loads {:.0} N (s = {:.2} mm) / {:.0} N (s = {:.2} mm)",
        root * 1e3,
        dz * 1e3,
        loads[0],
        at.left.patches[0].s_wheel * 1e3,
        loads[1],
        at.left.patches[1].s_wheel * 1e3
    );

    for (name, y) in [("tread", tread), ("flange root", root)] {
        let (worst, first, last) = sweep(&f.table, y, 0.01e-3);
        eprintln!(
            "{name} jump at y = {:.3} mm, sweep ±0.5 mm in 0.01 mm: largest patch-load change {worst:.0} N \
             ({:.2} % of {WHEEL_LOAD} N); two patches loaded over y = {:.3}…{:.3} mm",
            y * 1e3,
            100.0 * worst / WHEEL_LOAD,
            first * 1e3,
            last * 1e3
        );
        assert!(last > first, "{name}: the load is shared over a range of y");
        assert!(worst < 0.05 * WHEEL_LOAD, "{name}: {worst} N per 0.01 mm");
    }
    // Flange contact: the rigid roll grows fast (≈ 16 mrad/mm) and the root patch lifts off
    // over a few µm of y. Continuous, not a jump: the largest change scales with the step.
    let (coarse, ..) = sweep(&f.table, flange, 0.01e-3);
    let (fine, ..) = sweep(&f.table, flange, 0.001e-3);
    eprintln!(
        "flange contact at y = {:.3} mm: largest patch-load change {coarse:.0} N per 0.01 mm, \
         {fine:.0} N per 0.001 mm",
        flange * 1e3
    );
    assert!(fine < 0.25 * coarse && fine < 0.1 * WHEEL_LOAD);
}

#[test]
fn single_patch_agrees_with_rigid_table() {
    let f = fixture();
    let js = jumps(&f.table);
    let near_jump = |y: f64| {
        js.iter()
            .any(|&(i, _)| (f.table.entries()[i].y - y).abs() < 1e-3)
    };
    let mut checked = 0;
    let mut max_err = 0.0_f64;
    let n = 2000;
    for k in 0..=n {
        let y = -0.0145 + 0.029 * k as f64 / n as f64;
        if near_jump(y) || near_jump(-y) {
            continue;
        }
        let w = f.table.lookup(y).unwrap();
        let r = f.rigid.lookup(y);
        for (set, rigid) in [(&w.left, &r.left), (&w.right, &r.right)] {
            if set.count == 1 && rigid.secondary.is_none() {
                let e = (set.patches[0].rolling_radius - rigid.primary.rolling_radius).abs();
                max_err = max_err.max(e);
                assert!(e < 1e-6, "y {y}: {e}");
                checked += 1;
            }
        }
    }
    eprintln!(
        "single-patch rolling radius vs rigid table: {checked} points, max |Δr| = {max_err:e} m"
    );
    assert!(checked > 1000);
}

#[test]
fn lookup_range_and_nodes() {
    let f = fixture();
    let (y0, y1) = f.table.y_range();
    assert!((y0 + Y_MAX).abs() < 1e-15 && (y1 - Y_MAX).abs() < 1e-12);
    assert!(f.table.lookup(y1 + 1e-6).is_none());
    assert!(f.table.lookup(y0 - 1e-6).is_none());
    assert!(f.table.lookup(f64::NAN).is_none());
    assert!(f.table.lookup(y0).is_some() && f.table.lookup(y1).is_some());
    for e in f.table.entries() {
        let w = f.table.lookup(e.y).unwrap();
        assert_eq!(w.left.count, e.left.count, "y {}", e.y);
        assert_eq!(w.right.count, e.right.count, "y {}", e.y);
        for (a, b) in [(&w.left, &e.left), (&w.right, &e.right)] {
            for (p, q) in a.as_slice().iter().zip(b.as_slice()) {
                assert!((p.gap - q.gap).abs() < 1e-15 && (p.s_wheel - q.s_wheel).abs() < 1e-15);
                assert!((p.rolling_radius - q.rolling_radius).abs() < 1e-15);
                assert!((p.lateral - q.lateral).abs() < 1e-15);
            }
        }
        // Against the rigid solver itself.
        let c = f.pair.solve(e.y, 0.0).unwrap();
        assert!((c.rise - e.rise).abs() < 1e-15 && (c.roll - e.roll).abs() < 1e-15);
        let prim = e.left.primary().unwrap();
        assert_eq!(prim.s_wheel, c.left.primary.s_wheel);
        assert_eq!(prim.gap, 0.0);
    }
    // Centre height: the wheelset axis above the top of rail ≈ the nominal radius.
    let h = f.table.centre_height();
    assert!((h - 0.46).abs() < 2e-3, "{h}");
}

#[test]
fn symmetric_pair_mirrors() {
    let f = fixture();
    let mut max_d = 0.0_f64;
    for k in 0..=600 {
        let y = -0.0149 + 0.0298 * k as f64 / 600.0;
        let p = f.table.lookup(y).unwrap();
        let q = f.table.lookup(-y).unwrap();
        assert!((p.roll + q.roll).abs() < 1e-12, "y {y}");
        assert!((p.rise - q.rise).abs() < 1e-12, "y {y}");
        assert_eq!(p.left.count, q.right.count, "y {y}");
        for (a, b) in p.left.as_slice().iter().zip(q.right.as_slice()) {
            let d = [
                a.lateral + b.lateral,
                a.height - b.height,
                a.rolling_radius - b.rolling_radius,
                a.contact_angle - b.contact_angle,
                a.gap - b.gap,
                a.s_wheel - b.s_wheel,
            ]
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
            max_d = max_d.max(d);
            assert!(d < 1e-9, "y {y}: {a:?} vs {b:?}");
        }
    }
    eprintln!("symmetry: max mirrored difference {max_d:e}");
}

#[test]
fn loads_follow_hertz() {
    let f = fixture();
    let steel = Material::default();
    let other = Material::new(7.0e10, 0.3, "test").unwrap();
    for e in f.table.entries().iter().step_by(7) {
        for set in [&e.left, &e.right] {
            for m in [&steel, &other] {
                let dz = -50e-6;
                let loads = patch_normal_loads(set, dz, 0.0, m);
                for (p, n) in set.as_slice().iter().zip(loads) {
                    let pen = -dz - p.gap;
                    let (a, b) = (
                        p.a_sum.max(MIN_CURVATURE_SUM),
                        p.b_sum.max(MIN_CURVATURE_SUM),
                    );
                    let d1 = HertzShape::new(a, b).unwrap().contact(1.0, m).approach;
                    let want = if pen > 0.0 {
                        (pen * p.contact_angle.cos() / d1).powf(1.5)
                    } else {
                        0.0
                    };
                    assert!((n - want).abs() <= 1e-9 * want.max(1.0), "{n} vs {want}");
                }
            }
        }
    }
    // Approach of the centred tread at 50 and 100 kN, and the load at which the approach
    // reaches the smallest gap at which a patch (dis)appears in the table.
    let e0 = f.table.lookup(0.0).unwrap();
    let g = f.table.diagnostics().min_unmatched_gap;
    for load in [50e3, 100e3] {
        let dz = solve_dz(&e0.left, load, &steel);
        eprintln!(
            "centred tread: {:.0} kN at dz = {:.4} mm",
            load * 1e-3,
            dz * 1e3
        );
    }
    eprintln!(
        "centred tread: approach {:.3} mm (smallest (dis)appearance gap) at {:.0} kN",
        g * 1e3,
        left_sum(&e0.left, -g, &steel) * 1e-3
    );
    // Roll presses one side: droll > 0 lifts the left wheel (lateral > 0).
    let e = f.table.lookup(0.0).unwrap();
    let l0: f64 = patch_normal_loads(&e.left, -50e-6, 0.0, &steel)
        .iter()
        .sum();
    let l1: f64 = patch_normal_loads(&e.left, -50e-6, 1e-5, &steel)
        .iter()
        .sum();
    let r1: f64 = patch_normal_loads(&e.right, -50e-6, 1e-5, &steel)
        .iter()
        .sum();
    assert!(l1 < l0 && r1 > l0);
    assert_eq!(
        patch_normal_loads(&e.left, 1e-6, 0.0, &steel),
        [0.0; MAX_PATCHES]
    );
}
