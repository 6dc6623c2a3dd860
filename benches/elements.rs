//! One force-element evaluation of each type, and one full right-hand side.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use raildyn::bodies::MarkerState;
use raildyn::elements::*;
use raildyn::friction::FrictionLaw;
use raildyn::math::{rotation_from_cardan, Vec3};
use raildyn::motion::TimeFunction;

fn markers() -> (MarkerState, MarkerState) {
    let i = MarkerState {
        position: Vec3::new(0.001, -0.002, 0.02),
        axes: rotation_from_cardan(&Vec3::new(0.001, 0.002, -0.001)),
        velocity: Vec3::new(-1e-4, 0.05, 0.2),
        omega: Vec3::new(0.01, 0.02, -0.03),
    };
    (i, MarkerState::default())
}

fn bench_elements(c: &mut Criterion) {
    let (i, j) = markers();
    let signals = [12_000.0];
    let input = ElementInput::new(0.1, &i, &j, &signals);
    let cases: Vec<(&str, Element)> = vec![
        (
            "bushing",
            Element::Bushing(Bushing {
                stiffness: Vec3::new(5e5, 5e5, 6.55e5),
                damping: Vec3::new(1e3, 1e3, 1e3),
                rot_stiffness: Vec3::new(1e4, 1e4, 1e4),
                rot_damping: Vec3::new(10.0, 10.0, 10.0),
                preload: Vec3::zeros(),
            }),
        ),
        (
            "bump_stop",
            Element::BumpStop(BumpStop::new(1e8, 1e3, -0.03)),
        ),
        (
            "table_spring",
            Element::TableSpring(
                TableSpring::new(&[[0.0, 0.0], [0.02, 2e4], [0.05, 8e4], [0.08, 2e5]], 100.0)
                    .unwrap(),
            ),
        ),
        (
            "friction_surface",
            Element::FrictionSurface(FrictionSurface {
                law: FrictionLaw {
                    mu: 0.3,
                    chi: 3.5e6,
                },
                normal: NormalLoad::Element {
                    source: SignalRef {
                        element: ElementId(0),
                        index: 0,
                        slot: 0,
                    },
                    scale: 1.0,
                },
            }),
        ),
        (
            "joint_revolute",
            Element::Joint(Joint::with_defaults(JointKind::Revolute)),
        ),
        (
            "joint_translational",
            Element::Joint(Joint::with_defaults(JointKind::Translational)),
        ),
        (
            "applied_force",
            Element::AppliedForce(AppliedForce {
                direction: Vec3::new(0.0, 0.0, -1.0),
                magnitude: TimeFunction::Step {
                    start: 0.0,
                    value: 26524.0,
                },
            }),
        ),
        (
            "axlebox_lenoir",
            Element::AxleboxLenoir(raildyn::cases::y25_axlebox()),
        ),
    ];
    let mut g = c.benchmark_group("element_evaluate");
    for (name, e) in &cases {
        g.bench_function(*name, |b| {
            b.iter(|| black_box(e.evaluate(black_box(&input))))
        });
    }
    // the Y25 centre plate (5 rings × 16 sectors), seated, tilted and turning: every
    // quadrature point in contact and sliding
    let bowl = Element::CentreBowl(CentreBowl {
        radius: 0.15,
        inner_radius: 0.0,
        stiffness: 2e9,
        damping: 2e5,
        gap: 0.0,
        friction: FrictionLaw { mu: 0.3, chi: 4e6 },
        quadrature: PlateQuadrature::annulus(0.15, 0.0, 5, 16),
    });
    let seated = MarkerState {
        position: Vec3::new(0.0, 0.0, -3e-4),
        axes: rotation_from_cardan(&Vec3::new(5e-4, -3e-4, 0.01)),
        velocity: Vec3::new(1e-3, -2e-3, 1e-4),
        omega: Vec3::new(1e-3, 2e-3, 0.05),
    };
    let on_bowl = ElementInput::new(0.1, &seated, &j, &signals);
    g.bench_function("centre_bowl", |b| {
        b.iter(|| black_box(bowl.evaluate(black_box(&on_bowl))))
    });
    // the same plate frictionless (the Y25's): seated at every point, its closed form
    let Element::CentreBowl(mut plain) = bowl.clone() else {
        unreachable!()
    };
    plain.friction.mu = 0.0;
    let plain = Element::CentreBowl(plain);
    g.bench_function("centre_bowl_frictionless", |b| {
        b.iter(|| black_box(plain.evaluate(black_box(&on_bowl))))
    });
    // the same, rocking: tilted so that one edge lifts, where the points are summed on
    // the plate's affine penetration and rate fields
    let rocking = MarkerState {
        position: Vec3::new(0.0, 0.0, -1e-4),
        axes: rotation_from_cardan(&Vec3::new(2e-3, -1e-3, 0.01)),
        ..seated
    };
    let rocking = ElementInput::new(0.1, &rocking, &j, &signals);
    g.bench_function("centre_bowl_frictionless_edge_lifted", |b| {
        b.iter(|| black_box(plain.evaluate(black_box(&rocking))))
    });
    g.finish();
}

fn bench_rhs(c: &mut Criterion) {
    let mut g = c.benchmark_group("rhs");
    for name in ["axlebox_detailed", "axlebox_equivalent"] {
        let m = raildyn::model::embedded_study(name).unwrap();
        let (spec, _) = raildyn::analysis::axlebox::case_spec(&m, "tare").unwrap();
        let sys = raildyn::model::validate::assemble(&spec, name).unwrap();
        let mut ws = raildyn::system::Workspace::new(&sys);
        let mut y = sys.initial_state();
        for (k, v) in y.iter_mut().enumerate() {
            *v += 1e-4 * ((k as f64) * 0.7).sin();
        }
        let mut dy = vec![0.0; sys.n_states()];
        g.bench_function(name, |b| {
            b.iter(|| sys.rhs_into(0.1, black_box(&y), &mut ws, &mut dy))
        });
    }
    // the whole Y25 wagon standing on the rig (7 bodies, 85 states)
    let m = raildyn::model::embedded("y25_tare").unwrap();
    let rs = raildyn::analysis::statics::RigSystem::new(
        &m,
        &raildyn::track::RigSettings::default(),
        &|_| raildyn::motion::TimeFunction::Constant { value: 0.0 },
    )
    .unwrap();
    let (y, _, _) = rs
        .equilibrium(0.0, raildyn::analysis::statics::field(0.0), None)
        .unwrap();
    let mut y = y;
    for (k, v) in y.iter_mut().enumerate().skip(42) {
        *v += 1e-3 * ((k as f64) * 0.7).sin();
    }
    let mut ws = raildyn::system::Workspace::new(&rs.system);
    let mut dy = vec![0.0; rs.system.n_states()];
    g.bench_function("y25_tare_on_rig", |b| {
        b.iter(|| rs.system.rhs_into(0.1, black_box(&y), &mut ws, &mut dy))
    });
    g.finish();
}

fn bench_static(c: &mut Criterion) {
    let m = raildyn::model::embedded("y25_tare").unwrap();
    let rs = raildyn::analysis::statics::RigSystem::new(
        &m,
        &raildyn::track::RigSettings::default(),
        &|_| raildyn::motion::TimeFunction::Constant { value: 0.0 },
    )
    .unwrap();
    c.bench_function("static_equilibrium/y25_tare_on_rig", |b| {
        b.iter(|| {
            rs.equilibrium(0.0, raildyn::analysis::statics::field(0.0), None)
                .unwrap()
        })
    });
}

criterion_group!(benches, bench_elements, bench_rhs, bench_static);
criterion_main!(benches);
