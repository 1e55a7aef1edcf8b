//! The planner's obstacle list steering rt-core's NMPC through a door (the issue behind
//! original-implementation.md §2.2 `computeObsPos`: one point per obstacle surface, not the 10
//! nearest raw returns). Here because it needs both the planner and the control node, and node
//! crates do not depend on each other (DESIGN §1).
//!
//! The scene: a 0.1 m wall along y ∈ [0, 0.1] with a door 0.8 m wide, the left jamb ending at
//! x = 0 and the right one starting at x = 0.8. The robot stands 0.35 m before the wall at
//! x = 0.6, off the door's centre towards the right jamb, whose corner is 0.40 m away; the left
//! jamb's corner is 0.69 m away. The goal is beyond the door and to the left, at (−1, 0.9), so
//! the straight line to it passes 2 cm from the left jamb's corner. The 10 nearest returns all
//! lie on the right jamb (0.40–0.45 m), and nothing tells the NMPC about the left one: its
//! predicted path cuts the left jamb's corner (3 cm from it). The planner's list (one point per
//! straight piece, and the pieces' end points) has both edges of the left jamb's face too, and the
//! predicted path keeps the robot's 0.22 m footprint clear of both jambs (0.26 m from the left).

use model::config::{Config, Scenario};
use model::grid::{Cell, OccupancyGrid};
use model::raycast::{RangeLimits, Ray, UnknownCells};
use planner::obstacles::ObstacleTracker;
use publishers::Header;
use publishers::msg::plan::{MAX_OBSTACLES, Obstacle, Obstacles};
use publishers::msg::scan::{SCAN_BEAMS, Scan};
use rt_core::nmpc::{Nmpc, NmpcInput, NmpcSettings, ObstaclePoint, SolveBudget, SolveStatus};
use rt_core::obstacle_select;

/// The jambs' walls: (lower-left, upper-right) corners, m.
const LEFT: ([f64; 2], [f64; 2]) = ([-3.0, 0.0], [0.0, 0.1]);
const RIGHT: ([f64; 2], [f64; 2]) = ([0.8, 0.0], [3.0, 0.1]);
const ROBOT: [f64; 2] = [0.6, -0.35];
const GOAL: [f64; 2] = [-1.0, 0.9];
const STAMP_NS: u64 = 1_000_000_000;

fn world() -> OccupancyGrid {
    // 8 × 8 m around the origin, 5 cm cells, closed by its edge.
    let mut g = OccupancyGrid::new(160, 160, 0.05, [-4.0, -4.0], Cell::Free).unwrap();
    for (lo, hi) in [LEFT, RIGHT] {
        g.fill_rect(lo, hi, Cell::Occupied);
    }
    g
}

/// The lidar's scan of `grid` from `pose`: 360 beams from −π, exact ranges rounded to 1 cm (no
/// noise: the scene is about geometry).
fn scan(grid: &OccupancyGrid, pose: [f64; 3]) -> Scan {
    let mut s: Scan = bytemuck::Zeroable::zeroed();
    s.header = Header {
        stamp_ns: STAMP_NS,
        seq: 0,
    };
    s.angle_min = -std::f64::consts::PI;
    s.angle_increment = std::f64::consts::TAU / SCAN_BEAMS as f64;
    s.range_min = 0.1;
    s.range_max = 50.0;
    s.count = SCAN_BEAMS as u32;
    let limits = RangeLimits::new(0.0, 50.0).unwrap();
    for i in 0..SCAN_BEAMS {
        let ray = Ray::from_angle([pose[0], pose[1]], pose[2] + s.bearing(i)).unwrap();
        s.ranges[i] = match grid.cast(&ray, limits, UnknownCells::Block).range() {
            Some(r) if r >= 0.1 => (r / 0.01).round() * 0.01,
            _ => f64::INFINITY,
        };
    }
    s
}

/// The old rule: the 10 nearest returns, static.
fn ten_nearest_raw(scan: &Scan, pose: [f64; 3]) -> Obstacles {
    let mut all: Vec<(f64, [f64; 2])> = (0..SCAN_BEAMS)
        .filter(|&i| scan.ranges[i].is_finite())
        .map(|i| {
            let (r, a) = (scan.ranges[i], pose[2] + scan.bearing(i));
            (r, [pose[0] + r * a.cos(), pose[1] + r * a.sin()])
        })
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut msg: Obstacles = bytemuck::Zeroable::zeroed();
    for (o, &(_, position)) in msg.obstacles.iter_mut().zip(&all) {
        *o = Obstacle {
            position,
            velocity: [0.0; 2],
            tracked: 0,
            reserved: 0,
        };
    }
    msg.count = MAX_OBSTACLES as u32;
    msg
}

/// Distance from `p` to the rectangle `(lo, hi)`, m.
fn to_rect(p: [f64; 2], (lo, hi): ([f64; 2], [f64; 2])) -> f64 {
    let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
    let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
    dx.hypot(dy)
}

/// The NMPC's predicted states after a few solves from the robot's pose towards the goal with
/// `msg`'s obstacles, selected as the control node does.
fn predicted_path(config: &Config, msg: &Obstacles) -> Vec<[f64; 4]> {
    let c = &config.nmpc;
    let mut points = [ObstaclePoint {
        position: [0.0; 2],
        velocity: [0.0; 2],
    }; rt_core::nmpc::MAX_OBSTACLES];
    let n = obstacle_select::select(msg, ROBOT, 0.0, c.obstacle_discard_dist, &mut points);
    assert_eq!(
        n, msg.count as usize,
        "none is nearer than the discard distance"
    );
    let mut nmpc = Nmpc::new(NmpcSettings::from_config(c).unwrap()).unwrap();
    let heading = (GOAL[1] - ROBOT[1]).atan2(GOAL[0] - ROBOT[0]);
    let input = NmpcInput {
        state: [ROBOT[0], ROBOT[1], heading, heading],
        goal: GOAL,
        heading_ref: heading,
        obstacles: &points[..n],
        min_dist: c.min_dist,
        q_obs: c.q_obs,
    };
    for _ in 0..5 {
        let s = nmpc.solve(&input, &SolveBudget::default());
        assert!(
            matches!(
                s.status,
                SolveStatus::Converged | SolveStatus::SqpIterationCap
            ),
            "{s:?}"
        );
    }
    nmpc.predicted_states().to_vec()
}

/// The closest the footprint's centre comes to each jamb along `path`, m.
fn clearance(path: &[[f64; 4]]) -> (f64, f64) {
    let near = |wall| {
        path.iter()
            .map(|x| to_rect([x[0], x[1]], wall))
            .fold(f64::INFINITY, f64::min)
    };
    (near(LEFT), near(RIGHT))
}

#[test]
fn door_the_ten_nearest_points_let_the_plan_cut_the_far_jamb_and_one_per_piece_does_not() {
    let config = Config::default_for(Scenario::Hh);
    let radius = config.robot.footprint_radius;
    let grid = world();
    let pose = [ROBOT[0], ROBOT[1], 0.0];
    let scan = scan(&grid, pose);

    // The old rule: all ten points on the right jamb.
    let old = ten_nearest_raw(&scan, pose);
    assert!(
        old.obstacles()
            .iter()
            .all(|o| to_rect(o.position, RIGHT) < 0.02),
        "{old:?}"
    );
    // The new one lists the left jamb's corner too.
    let mut tracker = ObstacleTracker::new(&config).unwrap();
    tracker.offer_scan(&scan, pose);
    let new = tracker.obstacles(STAMP_NS, pose, []);
    assert!(
        new.obstacles()
            .iter()
            .any(|o| o.position[0].hypot(o.position[1]) < 0.08),
        "{new:?}"
    );

    let old_path = predicted_path(&config, &old);
    let new_path = predicted_path(&config, &new);
    let (old_left, old_right) = clearance(&old_path);
    let (new_left, new_right) = clearance(&new_path);
    eprintln!(
        "clearance left/right: 10 nearest {old_left:.3}/{old_right:.3} m, \
         one per piece {new_left:.3}/{new_right:.3} m"
    );
    assert!(
        old_left < radius,
        "the old rule's plan kept {old_left} m from the left jamb: {old_path:?}"
    );
    assert!(
        new_left >= radius && new_right >= radius,
        "the new rule's plan came within {new_left}/{new_right} m: {new_path:?}"
    );
    // And it does go through the door: the plan ends beyond the wall.
    let end = new_path.last().unwrap();
    assert!(
        end[1] > 0.1,
        "the plan stopped before the door: {new_path:?}"
    );
}
