//! Running stability: one transient run of the tare wagon at 60 m/s after
//! its impulse (8 s simulated: real-time factor = 8 s / time per run) and one whole
//! critical-speed search of the laden baseline (bracket from 55 m/s in 10 m/s steps,
//! bisection to 0.25 m/s; target ≤ 5 s), on both cores (`laden_critical_speed_search`,
//! what `raildyn stability` does) and sequentially (`…_sequential`, the former search and
//! the study's per-case one), in one run. The study: Table 4.5 (laden, three conicities,
//! each a search) as `study_table_4_5`, and with `RAILDYN_BENCH_FULL_STUDY=1` the laden
//! friction study (Table 4.3, `raildyn stability --load laden --study friction`) as
//! `study_friction_laden` and the whole study (`raildyn stability --study all --load
//! both`; ten samples take about 40 minutes) as `study_all`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use raildyn::analysis::running::run;
use raildyn::analysis::stability::{
    scenario_critical_speed, DecayCriterion, SearchSettings, HUNTING_AMPLITUDE,
};
use raildyn::analysis::stability_study::{self as study, Study, StudySettings};
use raildyn::scenario;
use raildyn::track::frame::SpeedProfile;

/// The note of a study case whose scenario the bench does not have.
const MISSING: &str = "no scenario for";

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("stability");
    g.sample_size(10);
    let mut tare = scenario::embedded("y25_tare_straight").unwrap();
    tare.speed = SpeedProfile::Constant { speed: 60.0 };
    tare.duration = 8.0;
    g.bench_function("tare_run_8s_at_60", |b| {
        b.iter(|| black_box(run(&tare, &mut |_| {}).unwrap().steps))
    });
    let laden = scenario::embedded("y25_laden_straight").unwrap();
    let st = SearchSettings {
        wheelset: 1,
        duration: 8.0,
        range: (5.0, 100.0),
        start: 55.0,
        step: 10.0,
        tolerance: 0.25,
        criterion: DecayCriterion::hunting(HUNTING_AMPLITUDE),
        tolerance_check: None,
        scan: None,
        ensemble: 1,
        tighten: 1.0,
    };
    for (name, speculate) in [
        ("laden_critical_speed_search", true),
        ("laden_critical_speed_search_sequential", false),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    scenario_critical_speed(&laden, &st, speculate, &|_, _| {})
                        .unwrap()
                        .critical_speed,
                )
            })
        });
    }
    // the study as `raildyn stability --study …` runs it (cases in parallel)
    // the scenarios the study's cases name, as `raildyn stability --study` builds them: each
    // load case on the default model and on the eq. (15) reading of the axle-box guidance
    let bases = [
        ("tare", scenario::embedded("y25_tare_straight").unwrap()),
        ("laden", laden.clone()),
        (
            "tare_eq15",
            scenario::embedded("y25_tare_eq15_straight").unwrap(),
        ),
        (
            "laden_eq15",
            scenario::embedded("y25_laden_eq15_straight").unwrap(),
        ),
    ];
    let base = |load: &str| {
        bases
            .iter()
            .find(|(l, _)| *l == load)
            .map(|(_, s)| s.clone())
            .ok_or_else(|| raildyn::Error::analysis("stability study", format!("{MISSING} {load}")))
    };
    let settings = StudySettings {
        search: SearchSettings { start: 40.0, ..st },
        eigen_range: (5.0, 100.0),
    };
    use raildyn::analysis::LoadCase;
    let mut studies = vec![("study_table_4_5", Study::Conicity, &LoadCase::ALL[..])];
    if std::env::var_os("RAILDYN_BENCH_FULL_STUDY").is_some() {
        // `raildyn stability --load laden --study friction`
        studies.push(("study_friction_laden", Study::Friction, &[LoadCase::Laden]));
        studies.push(("study_all", Study::All, &LoadCase::ALL[..]));
    }
    for (name, which, loads) in studies {
        let cases = study::cases(which, loads).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| {
                let results = study::run_cases(&cases, &base, &settings, &|_| {});
                // a case whose scenario is missing fails at once: that is no measurement
                assert!(results.iter().all(|r| !r.note.contains(MISSING)));
                black_box(results.len())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
