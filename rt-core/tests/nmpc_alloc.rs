//! Heap use of `Nmpc::solve` after its first call: nothing but Clarabel's own allocations, counted
//! with a counting global allocator (per thread, since the test harness runs other threads).
//!
//! Measured here with Clarabel 0.11.1: one allocation per `solve()` of a persistent solver (its
//! timer tree: clearing the "solve" timer drops the nested timers, whose maps are rebuilt), none in
//! `update_*`. The NMPC's own code adds none, on successful, failed and stopped solves alike.

use std::cell::Cell;

mod nmpc_common;

use model::config::Scenario;
use nmpc_common::{nmpc_with, plant};
use rt_core::nmpc::layout::Layout as QpLayout;
use rt_core::nmpc::plan::Plan;
use rt_core::nmpc::problem::{QpData, Targets};
use rt_core::nmpc::qp::QpSolver;
use rt_core::nmpc::{
    FailureKind, NmpcInput, NmpcSettings, ObstaclePoint, SolveBudget, SolveStatus, WallDeadline,
};
use test_support::alloc::{CountingAllocator, on_this_thread};

thread_local! {
    static NOW: Cell<u64> = const { Cell::new(0) };
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let (r, counts) = on_this_thread(f);
    (r, counts.allocations)
}

fn fake_now() -> u64 {
    NOW.with(|c| {
        let t = c.get();
        c.set(t + 1);
        t
    })
}

/// Allocations of one `update` + `solve` of a bare persistent Clarabel solver on the NMPC's QP.
fn clarabel_per_qp(settings: &NmpcSettings) -> u64 {
    let n = settings.horizon();
    let layout = QpLayout::new(n, settings.limits());
    let mut plan = Plan::new(n);
    plan.cold_start([0.0; 4]);
    let ramp = vec![0.0; n + 1];
    let targets = Targets {
        goal: [1.0, 1.0],
        heading: 1.0,
        yaw_ramp: &ramp,
        obstacles: &[],
        min_dists: &[],
        min_dist: 0.22,
        half_plane_stages: usize::MAX,
        q_obs: 3.0,
    };
    let mut data = QpData::new(&layout);
    data.fill(&layout, settings, &plan, &targets);
    let mut solver = QpSolver::new(&layout, &data, settings.qp()).unwrap();
    solver.solve(None, None);
    let counts: Vec<u64> = (0..5)
        .map(|_| {
            allocations(|| {
                solver.update(&data).unwrap();
                solver.solve(None, None)
            })
            .1
        })
        .collect();
    assert!(counts.windows(2).all(|w| w[0] == w[1]), "{counts:?}");
    counts[0]
}

#[test]
fn solve_allocates_only_what_clarabel_does() {
    let settings = NmpcSettings::from_config(&nmpc_common::config(Scenario::Hh)).unwrap();
    let per_qp = clarabel_per_qp(&settings);
    println!("Clarabel allocations per QP solve (update_* + solve): {per_qp}");
    assert_eq!(
        per_qp,
        rt_core::nmpc::CLARABEL_ALLOCATIONS_PER_SOLVE,
        "Clarabel now allocates {per_qp} times per solve: update the constant and the closing notes"
    );

    let mut nmpc = nmpc_with(Scenario::Hh, |c| c.solve_period = 0.05);
    let obstacles = [
        ObstaclePoint {
            position: [1.0, 0.5],
            velocity: [0.0, 0.0],
        },
        ObstaclePoint {
            position: [1.5, 1.5],
            velocity: [-0.1, 0.0],
        },
    ];
    let mut x = [0.0; 4];
    let mut qps = 0;
    for tick in 0..80 {
        let state = if tick == 40 { [f64::NAN; 4] } else { x };
        let input = NmpcInput {
            state,
            goal: [2.0, 1.0],
            heading_ref: if tick < 30 { 2.0 } else { -2.5 },
            obstacles: &obstacles,
            min_dist: 0.22,
            q_obs: 3.0,
        };
        // Ticks 50 and 60 are cut short by a deadline, tick 70 by an iteration budget.
        let budget = match tick {
            50 | 60 => SolveBudget {
                max_ipm_iterations: None,
                wall: Some(WallDeadline {
                    now_ns: fake_now,
                    deadline_ns: NOW.with(|c| c.get()) + 3,
                }),
                replays_deadline: false,
            },
            70 => SolveBudget {
                max_ipm_iterations: Some(2),
                wall: None,
                replays_deadline: false,
            },
            _ => SolveBudget::default(),
        };
        let (s, count) = allocations(|| nmpc.solve(&input, &budget));
        if tick > 0 {
            // The first call may set up Clarabel's timers once more.
            assert_eq!(
                count,
                per_qp * s.sqp_iterations as u64,
                "tick {tick}: {count} allocations for {} QPs ({:?})",
                s.sqp_iterations,
                s.status
            );
        }
        let expected = match tick {
            40 => Some(FailureKind::NonFiniteInput),
            50 | 60 => Some(FailureKind::Deadline),
            70 => Some(FailureKind::IpmIterationBudget),
            _ => None,
        };
        if let Some(kind) = expected {
            assert_eq!(s.status, SolveStatus::Fallback(kind), "tick {tick}");
        }
        qps += s.sqp_iterations;
        x = plant(x, s.u0, 0.05, 10);
    }
    assert!(qps > 80);
}
