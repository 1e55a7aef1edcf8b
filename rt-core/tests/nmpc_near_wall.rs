//! A robot already nearer to a wall than min_dist, with its goal beyond the wall: the NMPC keeps
//! the wall's points with the constraint "no nearer than now" (`obstacle_clearances`) and does
//! not drive into it, where the reference's rule (drop every point within 3 cm beyond min_dist,
//! original-implementation.md §2.2 `computeObsPos`) leaves the NMPC blind and it drives through.
//! Issue 16 traced the small house's contacts to that rule in a 0.525 m door.

mod nmpc_common;

use model::config::Scenario;
use nmpc_common::{nmpc_with, plant};
use rt_core::nmpc::{NmpcInput, ObstaclePoint, SolveBudget, SolveStatus};

/// Time between solves, s (the config's solve_period is set to it).
const PERIOD: f64 = 0.05;
/// Ticks: 5 s.
const TICKS: usize = 100;
/// The robot starts this far from the wall x = 0, m: inside min_dist (0.27), outside the
/// footprint (0.22).
const START_GAP: f64 = 0.24;

/// Ten points along the wall x = 0, y ∈ [−0.9, 0.9].
fn wall() -> Vec<ObstaclePoint> {
    (0..10)
        .map(|i| ObstaclePoint {
            position: [0.0, -0.9 + 0.2 * i as f64],
            velocity: [0.0; 2],
        })
        .collect()
}

/// Runs the closed loop towards a goal behind the wall, handing the NMPC the wall points that
/// `keep` lets through at each tick; returns the smallest gap to the wall and whether every
/// solve succeeded.
fn run(keep: impl Fn(f64) -> bool) -> (f64, bool) {
    let mut nmpc = nmpc_with(Scenario::Hh, |c| c.solve_period = PERIOD);
    let min_dist = nmpc.settings().min_dist();
    assert!(START_GAP < min_dist);
    let all = wall();
    let mut x = [-START_GAP, 0.0, 0.0, 0.0];
    let (mut closest, mut all_solved) = (START_GAP, true);
    for _ in 0..TICKS {
        let seen: Vec<ObstaclePoint> = all
            .iter()
            .filter(|o| keep((o.position[0] - x[0]).hypot(o.position[1] - x[1])))
            .copied()
            .collect();
        let input = NmpcInput {
            state: x,
            goal: [1.0, 0.3],
            heading_ref: 0.0,
            obstacles: &seen,
            min_dist,
            q_obs: nmpc.settings().q_obs(),
        };
        let s = nmpc.solve(&input, &SolveBudget::default());
        all_solved &= matches!(
            s.status,
            SolveStatus::Converged | SolveStatus::SqpIterationCap
        );
        x = plant(x, s.u0, PERIOD, 10);
        closest = closest.min(-x[0]);
    }
    (closest, all_solved)
}

#[test]
fn a_robot_inside_min_dist_comes_no_nearer_to_the_wall() {
    let (closest, solved) = run(|_| true);
    assert!(solved, "every solve succeeds with the near points kept");
    // The give is 1 mm per solve; the soft obstacle cost keeps it from adding up.
    assert!(
        closest >= START_GAP - 0.005,
        "the robot came {closest:.4} m near the wall (started at {START_GAP})"
    );
}

#[test]
fn dropping_the_near_points_as_the_reference_does_drives_into_the_wall() {
    // The reference's rule with our min_dist: points within min_dist + 3 cm are dropped.
    let (closest, _) = run(|d| d >= 0.30);
    assert!(
        closest < 0.22,
        "blind to the near wall, the robot should reach it; it stayed {closest:.4} m away"
    );
}
