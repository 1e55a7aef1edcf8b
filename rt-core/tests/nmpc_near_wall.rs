//! A robot already nearer to a wall than min_dist, with its goal beyond the wall: the NMPC keeps
//! the wall's points with the constraint "no nearer than now" (`obstacle_clearances`) and does
//! not drive into it, where the reference's rule (drop every point within 3 cm beyond min_dist,
//! original-implementation.md §2.2 `computeObsPos`) leaves the NMPC blind and it drives through.
//! Issue 16 traced the small house's contacts to that rule in a 0.525 m door.
//!
//! A robot inside min_dist that works along a wall of sampled points, pulled into it at a slant,
//! is held off every point it is inside of by a half-plane (`residuals::obstacle_constraint`) and
//! must still slide along the wall: the half-plane may not freeze it or make its QPs infeasible.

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

/// The nearest [`MAX_OBSTACLES`](rt_core::nmpc::MAX_OBSTACLES) of the points every 5 cm (the
/// map's cell) along the wall x = 0, y ∈ [−1, 15], to the robot at `p`, nearest first (as the
/// planner's tracker hands them over, without its look-ahead). They span only ±0.25 m.
fn nearest_wall_points(p: [f64; 2]) -> Vec<ObstaclePoint> {
    let mut all: Vec<ObstaclePoint> = (0..=320)
        .map(|i| ObstaclePoint {
            position: [0.0, -1.0 + 0.05 * i as f64],
            velocity: [0.0; 2],
        })
        .collect();
    let d = |o: &ObstaclePoint| (o.position[0] - p[0]).hypot(o.position[1] - p[1]);
    all.sort_by(|a, b| d(a).total_cmp(&d(b)));
    all.truncate(rt_core::nmpc::MAX_OBSTACLES);
    all
}

#[test]
fn a_robot_inside_min_dist_sliding_along_a_wall_does_not_ratchet_into_it() {
    let mut nmpc = nmpc_with(Scenario::Hh, |c| c.solve_period = PERIOD);
    let min_dist = nmpc.settings().min_dist();
    let mut x = [-START_GAP, 0.0, 0.0, 0.0];
    let mut closest = START_GAP;
    let mut failed = 0;
    // 8 s towards a goal 5 m along the wall and 1 m behind it. (This synthetic wall does not
    // reproduce the small house's ratchet: under d ≥ c alone the robot also holds, at 0.28–0.32 m;
    // docs/motion.md. What it checks is that the half-planes let the robot slide.)
    for _ in 0..160 {
        let seen = nearest_wall_points([x[0], x[1]]);
        let input = NmpcInput {
            state: x,
            goal: [1.0, 5.0],
            heading_ref: 0.0,
            obstacles: &seen,
            min_dist,
            q_obs: nmpc.settings().q_obs(),
        };
        let s = nmpc.solve(&input, &SolveBudget::default());
        if !matches!(
            s.status,
            SolveStatus::Converged | SolveStatus::SqpIterationCap
        ) {
            failed += 1;
        }
        x = plant(x, s.u0, PERIOD, 10);
        // The gap to the wall segment (the robot is never past its ends).
        closest = closest.min(-x[0]);
    }
    // It did slide: the test is about motion along the wall, not a robot that stood still.
    assert!(x[1] > 2.0, "the robot reached only y = {:.3}", x[1]);
    assert_eq!(failed, 0, "{failed} of 160 solves failed");
    assert!(
        closest >= START_GAP - 0.005,
        "the robot came {closest:.4} m near the wall (started at {START_GAP})"
    );
}
