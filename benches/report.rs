//! The report as a user makes it: the built binary's `raildyn report` in a temporary
//! directory, timed as process wall time with its start-up (the target: within 90 s on 2
//! cores, the stability study included). `report_quick` is `raildyn report --quick`
//! (every section but the stability study); with `RAILDYN_BENCH_FULL_REPORT=1` also
//! `report_full`, the whole report (ten samples take about 45 minutes). Each sample
//! checks that the command succeeded and wrote its index, so a failing report is no
//! measurement.

use std::path::Path;
use std::process::Command;

use criterion::{criterion_group, criterion_main, Criterion};

/// Run `raildyn report` with `extra` flags into `dir/report`; panics unless it succeeded
/// and wrote `index.html`.
fn report(dir: &Path, extra: &[&str]) {
    let out = dir.join("report");
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_raildyn"))
        .arg("report")
        .arg("--out")
        .arg(&out)
        .args(extra)
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .status()
        .expect("raildyn report starts");
    assert!(status.success(), "raildyn report {extra:?}: {status}");
    assert!(out.join("index.html").is_file(), "no index.html");
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("raildyn-bench-report-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut g = c.benchmark_group("report");
    g.sample_size(10);
    g.bench_function("report_quick", |b| b.iter(|| report(&dir, &["--quick"])));
    if std::env::var_os("RAILDYN_BENCH_FULL_REPORT").is_some() {
        g.bench_function("report_full", |b| b.iter(|| report(&dir, &[])));
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
