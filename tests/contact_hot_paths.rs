//! The functions the multibody right-hand side calls at every step: no heap allocation, and
//! all shared data `Send + Sync`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use raildyn::contact::creepage::{creepages, ContactFrame};
use raildyn::contact::fastsim::{FastsimGrid, TractionBound};
use raildyn::contact::geometry::{Side, WheelRailPair};
use raildyn::contact::geometry_table::ContactGeometryTable;
use raildyn::contact::geometry_table_2d::GeometryTable2d;
use raildyn::contact::hertz::hertz;
use raildyn::contact::rail_60e1::rail_60e1;
use raildyn::contact::s1002::s1002;
use raildyn::contact::saturation::PolachParams;
use raildyn::contact::tangential::{Creepages, Material, TangentialModel};
use raildyn::contact::track_setup::TrackSetup;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts calls on the current thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

fn assert_send_sync<T: Send + Sync>() {}

/// Table lookups (1-D and (y, ψ)), creepages, Hertz and every tangential model allocate nothing per call.
/// Catches a Vec or String sneaking into the per-step path (it would cost thousands of
/// allocations per simulated second and serialise parallel runs on the allocator).
#[test]
fn per_step_functions_do_not_allocate() {
    let pair = WheelRailPair::symmetric(&s1002(), &rail_60e1(), TrackSetup::default()).unwrap();
    let table = ContactGeometryTable::build(&pair, 0.010, 0.1e-3).unwrap();
    let table_2d = GeometryTable2d::build(&pair, 0.010, 0.5e-3, 0.01, 5e-3).unwrap();
    let material = Material::default();
    let grid = FastsimGrid { nx: 20, ny: 20 };
    let models = [
        TangentialModel::Linear,
        TangentialModel::Fastsim {
            bound: TractionBound::Parabolic,
            grid,
        },
        TangentialModel::Fastsim {
            bound: TractionBound::Elliptic,
            grid,
        },
        TangentialModel::ShenHedrickElkins,
        TangentialModel::Polach(PolachParams::default()),
    ];
    // the Hertz shape table is built once per process, on first use
    hertz(7.0e4, 10.0, 100.0, &material).unwrap();
    let before = allocations();
    let mut sink = 0.0;
    for k in 0..200 {
        let y = -0.009 + k as f64 * 9e-5;
        let c = table.lookup(y);
        sink += table_2d.lookup(y, 1e-3 * (k as f64 / 20.0 - 5.0)).delta_r();
        for side in [Side::Left, Side::Right] {
            let p = &c.side(side).primary;
            let frame = ContactFrame::from_contact(p, side);
            let cr = creepages([30.0, 0.1, 0.0], [0.0, 30.0 / 0.46, 0.05], &frame, 30.0);
            let (a_sum, b_sum) = p.curvatures.sums();
            let Ok(h) = hertz(7.0e4, a_sum, b_sum.max(1e-3), &material) else {
                continue;
            };
            for m in &models {
                let f = m.forces(h.ellipse(), 7.0e4, Creepages { ..cr }, 0.3, &material);
                sink += f.fx + f.fy + f.mz;
            }
        }
    }
    assert!(sink.is_finite());
    assert_eq!(
        allocations() - before,
        0,
        "allocations in the per-step functions"
    );
    // The counter does see allocations on this thread.
    let v: Vec<u64> = Vec::with_capacity(16);
    assert!(allocations() > before && v.capacity() >= 16);
}

/// The data an integrator shares between threads. Catches an `Rc` or `RefCell` added to
/// them (compile-time check).
#[test]
fn shared_contact_data_is_send_and_sync() {
    assert_send_sync::<ContactGeometryTable>();
    assert_send_sync::<GeometryTable2d>();
    assert_send_sync::<WheelRailPair>();
    assert_send_sync::<TangentialModel>();
    assert_send_sync::<Material>();
    assert_send_sync::<ContactFrame>();
}
