//! Ray casting allocates nothing per ray (DESIGN §10: a test asserts no allocation on the hot path).

use std::f64::consts::TAU;
use std::ops::ControlFlow;

use model::raycast::{RangeLimits, Ray, UnknownCells};
use model::world::World;
use test_support::alloc::{CountingAllocator, this_thread};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn casting_and_visiting_allocate_nothing() {
    let world = World::load("apartment").unwrap();
    let grid = world.grid();
    let start = world.start_pose(None).unwrap();
    let limits = RangeLimits::new(0.1, 50.0).unwrap();
    let rays: Vec<Ray> = (0..3600)
        .map(|k| Ray::from_angle([start.x, start.y], f64::from(k) * TAU / 3600.0).unwrap())
        .collect();
    let before = this_thread().allocations;
    let mut hits = 0usize;
    let mut cells = 0usize;
    for ray in &rays {
        hits += usize::from(
            grid.cast(ray, limits, UnknownCells::Block)
                .range()
                .is_some(),
        );
        grid.visit_cells(ray, 4.0, |_| {
            cells += 1;
            ControlFlow::Continue(())
        });
    }
    assert_eq!(this_thread().allocations - before, 0);
    // The counter does count: one small allocation shows.
    let boxed = std::hint::black_box(Box::new(hits));
    assert_eq!(this_thread().allocations - before, 1, "{boxed}");
    assert_eq!(hits, 3600, "a closed world returns every ray");
    assert!(cells > 3600 * 10);
}
