//! The curving study: the 8 runs behind Tables 4.8–4.11 (Level I and
//! Level III, tare and laden, R = 60…1000 m) in parallel, as `raildyn curving --tables`
//! runs them; and one Level I run of the laden wagon through the R = 400 m curve.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use raildyn::analysis::curving::curving_run;
use raildyn::analysis::curving_study::run_all;
use raildyn::scenario;
use raildyn::track::geometry_file;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("curving");
    g.sample_size(10);
    let laden = scenario::embedded("y25_laden_straight").unwrap();
    let track = geometry_file::embedded("curve_r400").unwrap();
    g.bench_function("laden_r400_level_i", |b| {
        b.iter(|| {
            let r = curving_run(&laden, track.clone(), "curve_r400", 0.6, 0.9).unwrap();
            black_box(r.wheelsets[0].max_sum_y_n)
        })
    });
    let base = |load: &str| {
        scenario::embedded(&format!("y25_{load}_straight")).map_err(raildyn::Error::from)
    };
    g.bench_function("study_tables_8_runs", |b| {
        b.iter(|| {
            let out = run_all(&base, 0.9, &|| {});
            assert!(out.iter().all(|(_, r)| r.is_ok()));
            black_box(out.len())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
