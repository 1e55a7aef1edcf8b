//! Heap allocations per control step after warm-up, counted by a global allocator around the real
//! node in closed loop. The node itself must not allocate; Clarabel allocates a fixed number of
//! times per QP solve (its `solve()` builds small internal vectors), and that is the only
//! allocation allowed.

use model::config::{Config, Scenario};
use rt_core::harness::{ClosedLoop, Course};
use rt_core::nmpc::SolveBudget;
use test_support::alloc::{CountingAllocator, in_process};

// Every thread's allocations while a tick runs (this binary holds one test).
#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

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
            let (r, counts) = in_process(|| lp.tick(&budget));
            let n = counts.allocations;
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
