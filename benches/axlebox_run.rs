//! A 2 s vertical free-response run of each axle-box model (tare), integrator included,
//! with the old dense finite-difference Jacobian (`/dense_fd`) and the structural sparse
//! one with a dense (`/structural`), sparse (`/structural_sparse_lu`) or blocked
//! (`/structural_blocked_lu`, the default) LU, in one run.

use criterion::{criterion_group, criterion_main, Criterion};
use raildyn::analysis::axlebox::{case_spec, AxleboxSettings};
use raildyn::solver::{integrate, JacobianScheme, LinearSolver, OdeSettings};

fn bench_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("axlebox_2s_vertical_run");
    g.sample_size(10);
    for name in ["axlebox_equivalent", "axlebox_detailed"] {
        let m = raildyn::model::embedded_study(name).unwrap();
        let (spec, _) = case_spec(&m, "tare").unwrap();
        let sys = raildyn::model::validate::assemble(&spec, name).unwrap();
        let y0 = sys.initial_state();
        let settings = AxleboxSettings::default();
        for (variant, jacobian, linear_solver) in [
            ("dense_fd", JacobianScheme::DenseFd, LinearSolver::Dense),
            (
                "structural",
                JacobianScheme::Structural,
                LinearSolver::Dense,
            ),
            (
                "structural_sparse_lu",
                JacobianScheme::Structural,
                LinearSolver::Sparse,
            ),
            (
                "structural_blocked_lu",
                JacobianScheme::Structural,
                LinearSolver::Blocked,
            ),
        ] {
            let ode = OdeSettings {
                jacobian,
                linear_solver,
                ..settings.ode.clone()
            };
            g.bench_function(format!("{name}/{variant}"), |b| {
                b.iter(|| {
                    let run = integrate(&sys, &y0, 0.0, 2.0, settings.dt_out, &ode, &mut |_| {});
                    assert!(run.completed().is_ok());
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_runs);
criterion_main!(benches);
