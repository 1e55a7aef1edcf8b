//! Heap allocations per control step after warm-up, counted by a global allocator around the real
//! node in closed loop. The node itself must not allocate; Clarabel allocates a fixed number of
//! times per QP solve (its `solve()` builds small internal vectors), and that is the only
//! allocation allowed.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use model::config::{Config, Scenario};
use rt_core::harness::{ClosedLoop, Course};
use rt_core::nmpc::SolveBudget;

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn a_control_step_allocates_only_inside_clarabel() {
    for scenario in [Scenario::A, Scenario::Hh, Scenario::Oc, Scenario::Y0] {
        let config = Config::default_for(scenario);
        let mut lp = ClosedLoop::new(&config, Course::standard(), 1).unwrap();
        let budget = SolveBudget {
            max_ipm_iterations: None,
            wall: None,
            replays_deadline: false,
        };
        for _ in 0..200 {
            lp.tick(&budget);
        }
        let (mut qp_solves, mut ticks_with_solve) = (0u64, 0u64);
        let mut worst_tick = 0u64;
        let mut total = 0u64;
        for _ in 0..500 {
            ALLOCS.store(0, Ordering::Relaxed);
            COUNTING.store(true, Ordering::Relaxed);
            let r = lp.tick(&budget);
            COUNTING.store(false, Ordering::Relaxed);
            let n = ALLOCS.load(Ordering::Relaxed);
            total += n;
            worst_tick = worst_tick.max(n);
            if let Some(s) = r.outputs.solve {
                qp_solves += u64::from(s.sqp_iterations);
                ticks_with_solve += 1;
            }
        }
        assert!(
            ticks_with_solve > 400,
            "{scenario}: the NMPC ran on only {ticks_with_solve} ticks"
        );
        let per_qp = rt_core::nmpc::CLARABEL_ALLOCATIONS_PER_SOLVE;
        assert!(
            total <= qp_solves * per_qp,
            "{scenario}: {total} allocations in 500 ticks with {qp_solves} QP solves (Clarabel makes {per_qp} per solve)"
        );
        eprintln!(
            "{scenario}: {total} allocations over 500 ticks, {qp_solves} QP solves, worst tick {worst_tick}"
        );
    }
}
