//! RTI (one SQP iteration per solve) against the fully converged SQP on the same states: as the
//! RTI closed loop settles, its first control approaches the converged one.

mod nmpc_common;

use model::config::Scenario;
use nmpc_common::{nmpc_with, plant};
use rt_core::nmpc::{NmpcInput, ObstaclePoint, SolveBudget, SolveStatus};

const PERIOD: f64 = 0.05;

#[test]
fn rti_approaches_the_converged_sqp_as_the_loop_settles() {
    let mut rti = nmpc_with(Scenario::Hh, |c| {
        c.solve_period = PERIOD;
        c.max_sqp_iterations = 1;
    });
    // Converged: SQP to a tight KKT tolerance, warm-started by its own previous solutions.
    let mut sqp = nmpc_with(Scenario::Hh, |c| {
        c.solve_period = PERIOD;
        c.max_sqp_iterations = 50;
        c.kkt_tolerance = 1e-7;
    });
    let obstacles = [ObstaclePoint {
        position: [1.0, 0.9],
        velocity: [0.0, 0.0],
    }];
    let mut x = [0.0, 0.0, 0.0, 0.4];
    let mut gaps = Vec::new();
    for tick in 0..160 {
        let input = NmpcInput {
            state: x,
            goal: [2.0, 1.0],
            heading_ref: 2.0,
            obstacles: &obstacles,
            min_dist: 0.22,
            q_obs: 3.0,
        };
        let r = rti.solve(&input, &SolveBudget::default());
        let s = sqp.solve(&input, &SolveBudget::default());
        assert_eq!(r.sqp_iterations, 1);
        assert!(
            !matches!(r.status, SolveStatus::Fallback(_)),
            "tick {tick}: {r:?}"
        );
        assert!(
            !matches!(s.status, SolveStatus::Fallback(_)),
            "tick {tick}: {s:?}"
        );
        let gap =
            r.u0.iter()
                .zip(s.u0)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
        gaps.push(gap);
        // The loop runs on RTI's commands; the converged SQP only watches.
        x = plant(x, r.u0, PERIOD, 10);
    }
    let worst = |range: std::ops::Range<usize>| gaps[range].iter().cloned().fold(0.0, f64::max);
    let (start, middle, end) = (worst(0..10), worst(60..100), worst(120..160));
    // A cold start is one Gauss-Newton step from u = 0: far from converged.
    assert!(start > 0.05, "{start}");
    assert!(middle < start / 10.0, "{start} → {middle}");
    assert!(end < 1e-3, "{start} → {middle} → {end}");
    assert!(end <= middle, "{middle} → {end}");
}
