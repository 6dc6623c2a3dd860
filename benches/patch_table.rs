//! Per-call cost of the elastic multi-patch contact level (`cargo bench --bench patch_table`):
//! one [`ProfileContactTable::lookup`] plus [`patch_normal_loads`] for both wheels, on the
//! built-in S1002/60E1 1:40 pair, y swept over ±12 mm (through the contact-point jumps);
//! the same on the table in yaw (±10 mrad step 1 mrad, as curving on R ≤ 200 m builds),
//! and that table's build.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use raildyn::contact::geometry::{GeometryOptions, WheelRailPair};
use raildyn::contact::patch_table::{patch_normal_loads, ProfileContactTable};
use raildyn::contact::rail_60e1::rail_60e1;
use raildyn::contact::s1002::s1002;
use raildyn::contact::tangential::Material;
use raildyn::contact::track_setup::TrackSetup;

fn patch_contact(c: &mut Criterion) {
    let pair = WheelRailPair::symmetric(&s1002(), &rail_60e1(), TrackSetup::default())
        .expect("built-in profiles");
    let table = ProfileContactTable::build(&pair, 0.015, 0.05e-3).expect("table");
    let m = Material::default();
    let mut y = 0.0_f64;
    c.bench_function("patch_lookup_and_loads_both_wheels", |b| {
        b.iter(|| {
            y = if y > 0.012 { -0.012 } else { y + 1.37e-5 };
            let w = table.lookup(black_box(y)).expect("in range");
            let l = patch_normal_loads(&w.left, black_box(-60e-6), black_box(1e-5), &m);
            let r = patch_normal_loads(&w.right, black_box(-60e-6), black_box(1e-5), &m);
            black_box((l, r))
        })
    });
    c.bench_function("patch_lookup_only", |b| {
        b.iter(|| {
            y = if y > 0.012 { -0.012 } else { y + 1.37e-5 };
            black_box(table.lookup(black_box(y)))
        })
    });
    let build_yawed = || {
        ProfileContactTable::build_yawed(
            &pair,
            GeometryOptions::default(),
            0.015,
            0.05e-3,
            0.01,
            1e-3,
        )
        .expect("yawed table")
    };
    let yawed = build_yawed();
    let mut yaw = 0.0_f64;
    c.bench_function("patch_lookup_yawed_601x21", |b| {
        b.iter(|| {
            y = if y > 0.012 { -0.012 } else { y + 1.37e-5 };
            yaw = if yaw > 0.0095 { -0.0095 } else { yaw + 3.1e-5 };
            black_box(yawed.lookup_yawed(black_box(y), black_box(yaw)))
        })
    });
    let mut group = c.benchmark_group("patch_table");
    group.sample_size(10);
    group.bench_function("build_601", |b| {
        b.iter(|| ProfileContactTable::build(&pair, 0.015, 0.05e-3).expect("table"))
    });
    group.bench_function("build_601x21_yaw10mrad", |b| b.iter(build_yawed));
    group.finish();
}

criterion_group!(benches, patch_contact);
criterion_main!(benches);
