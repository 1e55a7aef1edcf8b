//! A robot already nearer to a wall than min_dist, with its goal beyond the wall: the NMPC keeps
//! the wall's points with the constraint "no nearer than now" (`obstacle_clearances`) and does
//! not drive into it, where the reference's rule (drop every point within 3 cm beyond min_dist,
//! original-implementation.md §2.2 `computeObsPos`) leaves the NMPC blind and it drives through.
//! Issue 16 traced the small house's contacts to that rule in a 0.525 m door.
//!
//! A robot inside min_dist that works along a wall of sampled points, pulled into it at a slant,
//! is held off every point it is inside of by a half-plane (`residuals::obstacle_constraint`) and
//! must still slide along the wall: the half-plane may not freeze it or make its QPs infeasible.
//! Walls of 5 cm cells, of the planner's 0.25 m-spaced points, and of those with 1 cm range noise
//! all keep the robot off under d ≥ c alone too: none reproduces the small house's contacts
//! (docs/motion.md), so these tests guard the half-plane, and the sweep measures what it fixes.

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
/// `keep` lets through at each tick (by their distance to the robot); returns the smallest gap to
/// the wall and whether every solve succeeded.
fn run(keep: impl Fn(f64) -> bool) -> (f64, bool) {
    let all = wall();
    let run = closed_loop(
        |p| {
            all.iter()
                .filter(|o| keep((o.position[0] - p[0]).hypot(o.position[1] - p[1])))
                .copied()
                .collect()
        },
        [1.0, 0.3],
        TICKS,
    );
    (run.closest, run.failed == 0)
}

/// The closed loop from [`START_GAP`] off the wall x = 0 towards `goal`, `ticks` solves, the
/// NMPC handed `points(robot position)` at each: the smallest gap to the wall, where the robot
/// ended (y) and how many solves did not succeed.
fn closed_loop(
    mut points: impl FnMut([f64; 2]) -> Vec<ObstaclePoint>,
    goal: [f64; 2],
    ticks: usize,
) -> Slide {
    let mut nmpc = nmpc_with(Scenario::Hh, |c| c.solve_period = PERIOD);
    let min_dist = nmpc.settings().min_dist();
    assert!(START_GAP < min_dist);
    let mut x = [-START_GAP, 0.0, 0.0, 0.0];
    let (mut closest, mut failed) = (START_GAP, 0);
    for _ in 0..ticks {
        let seen = points([x[0], x[1]]);
        let input = NmpcInput {
            state: x,
            goal,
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
        // The gap to the wall (the robot is never past its ends).
        closest = closest.min(-x[0]);
    }
    Slide {
        closest,
        y: x[1],
        failed,
    }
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

/// The wall's points as the planner's tracker lists them for one straight piece
/// (planner/src/obstacles/mod.rs): the piece's nearest point to the robot at `p` (abeam), its
/// end points, its nearest points to the positions 0.5 and 1.0 m ahead (the robot slides in +y),
/// then fillers along it at least `FILL_SPACING` (0.25 m) from every listed point, nearest first.
/// Along the wall they are 0.25 m apart, not 5 cm.
fn planner_wall_points(p: [f64; 2]) -> Vec<ObstaclePoint> {
    const FILL_SPACING: f64 = 0.25;
    let (lo, hi) = (-1.0, 15.0);
    let on_wall = |y: f64| [0.0, f64::clamp(y, lo, hi)];
    let mut listed: Vec<[f64; 2]> = Vec::new();
    for q in [
        on_wall(p[1]),
        [0.0, lo],
        [0.0, hi],
        on_wall(p[1] + 0.5),
        on_wall(p[1] + 1.0),
    ] {
        if listed.iter().all(|l| (l[1] - q[1]).abs() > 0.05) {
            listed.push(q);
        }
    }
    // Listed by distance, as the message is; the end points are far and drop off the list.
    let d = |q: &[f64; 2]| (q[0] - p[0]).hypot(q[1] - p[1]);
    let mut fill: Vec<[f64; 2]> = (0..=320).map(|i| [0.0, lo + 0.05 * i as f64]).collect();
    fill.sort_by(|a, b| d(a).total_cmp(&d(b)));
    for q in fill {
        if listed.len() >= rt_core::nmpc::MAX_OBSTACLES + 2 {
            break;
        }
        if listed.iter().all(|l| (l[1] - q[1]).abs() >= FILL_SPACING) {
            listed.push(q);
        }
    }
    listed.sort_by(|a, b| d(a).total_cmp(&d(b)));
    listed.truncate(rt_core::nmpc::MAX_OBSTACLES);
    listed
        .into_iter()
        .map(|position| ObstaclePoint {
            position,
            velocity: [0.0; 2],
        })
        .collect()
}

/// What the robot did in a [`closed_loop`] off the wall x = 0 (sliding along it: 8 s towards a
/// goal 5 m along it and 1 m behind it).
struct Slide {
    /// Smallest gap to the wall, m.
    closest: f64,
    /// Where along the wall it ended, m.
    y: f64,
    /// Solves that did not succeed.
    failed: usize,
}

fn slide(points: impl Fn([f64; 2]) -> Vec<ObstaclePoint>) -> Slide {
    slide_with_range_noise(points, 0.0, 0)
}

/// [`slide`], each point seen at a range off by Gaussian noise of σ `range_sigma` along its ray
/// from the robot (configs/sensors.toml `range_noise`), drawn anew at every tick from `seed`.
fn slide_with_range_noise(
    points: impl Fn([f64; 2]) -> Vec<ObstaclePoint>,
    range_sigma: f64,
    seed: u64,
) -> Slide {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, range_sigma.max(f64::MIN_POSITIVE)).expect("σ ≥ 0");
    let seen = |p: [f64; 2]| {
        let mut seen = points(p);
        for o in &mut seen {
            let ray = [o.position[0] - p[0], o.position[1] - p[1]];
            let r = ray[0].hypot(ray[1]);
            let e = if range_sigma > 0.0 {
                noise.sample(&mut rng)
            } else {
                0.0
            };
            o.position = [
                o.position[0] + ray[0] / r * e,
                o.position[1] + ray[1] / r * e,
            ];
        }
        seen
    };
    closed_loop(seen, [1.0, 5.0], 160)
}

/// Asserts the robot slid (the test is about motion along the wall, not a robot that stood
/// still), every solve succeeded and it came no nearer than it started (5 mm).
fn assert_slid_clear(run: &Slide) {
    assert!(run.y > 2.0, "the robot reached only y = {:.3}", run.y);
    assert_eq!(run.failed, 0, "{} of 160 solves failed", run.failed);
    assert!(
        run.closest >= START_GAP - 0.005,
        "the robot came {:.4} m near the wall (started at {START_GAP})",
        run.closest
    );
}

#[test]
fn a_robot_inside_min_dist_sliding_along_a_wall_of_map_cells_keeps_its_gap() {
    // (These 5 cm points hold the robot under d ≥ c alone too, at 0.28–0.32 m: what this checks
    // is that the half-planes let it slide.)
    assert_slid_clear(&slide(nearest_wall_points));
}

#[test]
fn a_robot_inside_min_dist_sliding_along_a_wall_as_the_planner_lists_it_keeps_its_gap() {
    assert_slid_clear(&slide(planner_wall_points));
}

#[test]
fn a_robot_inside_min_dist_sliding_along_a_noisy_wall_keeps_its_gap_and_its_solves() {
    // Range noise tilts each half-plane's normal anew at every tick; the QPs must stay solvable.
    for seed in 0..4 {
        assert_slid_clear(&slide_with_range_noise(planner_wall_points, 0.01, seed));
    }
}
