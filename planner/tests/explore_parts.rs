//! The exploration state machine's parts on hand-drawn grids with hand-computed answers: the
//! one-to-all search, the candidate filters, the failure ladder and the recovery geometry.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use model::angle::wrap;
use model::grid::{Cell, CellIndex, OccupancyGrid};
use planner::explore::candidates::{CandidateFilter, candidate_paths};
use planner::explore::ladder::{FailureAt, Ladder, Rung};
use planner::explore::recovery::{draw_index, eligible_revisits, emergency_point, spin_waypoints};
use planner::explore::{
    FrontierParams, PathParams, Reach, RevisitCandidate, find_frontiers, plan_path,
};
use planner::mapping::{Costmap, CostmapParams};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const R: f64 = 0.05;

/// A `w` × `h` m grid at 5 cm whose cell with centre (x, y) is `f(x, y)`.
fn grid(w: f64, h: f64, f: impl Fn(f64, f64) -> Cell) -> OccupancyGrid {
    let (nx, ny) = ((w / R).round() as usize, (h / R).round() as usize);
    let mut g = OccupancyGrid::new(nx, ny, R, [0.0, 0.0], Cell::Free).unwrap();
    for y in 0..ny {
        for x in 0..nx {
            let c = CellIndex::new(x, y);
            let p = g.cell_center(c);
            g.set(c, f(p[0], p[1]));
        }
    }
    g
}

/// A 6 × 3 m room walled on its border, with a wall at x = 3.0–3.05 open for y 2.0–2.8.
fn room(x: f64, y: f64) -> Cell {
    let border = x < 0.05 || y < 0.05 || x > 5.95 || y > 2.95;
    let wall = (3.0..3.05).contains(&x) && !(2.0..2.8).contains(&y);
    if border || wall {
        Cell::Occupied
    } else {
        Cell::Free
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn reach_finds_the_same_cheapest_paths_as_a_star() {
    let cm = Costmap::new(&grid(6.0, 3.0, room), CostmapParams::default()).unwrap();
    let start = [1.025, 0.725];
    let reach = Reach::new(&cm, start, PathParams::default()).unwrap();
    for goal in [
        [5.025, 0.725],
        [4.475, 2.225],
        [1.525, 2.475],
        [2.725, 0.325],
    ] {
        let a = plan_path(&cm, start, goal, PathParams::default())
            .unwrap()
            .unwrap();
        let cell = cm.map().cell_of(goal).unwrap();
        let b = reach.path_to(&cm, cell, goal).unwrap();
        // Equal-cost paths may differ in their cells; their lengths and end points may not.
        assert!((a.length - b.length).abs() < 1e-9, "{goal:?}");
        assert_eq!(b.points.first(), Some(&start));
        assert_eq!(b.points.last(), Some(&goal));
        assert!(b.cells.iter().skip(1).all(|&c| cm.is_traversable(c)));
    }
    // Through the wall only by the opening: the cost to the far side exceeds the straight line.
    let far = cm.map().cell_of([5.025, 0.725]).unwrap();
    assert!(reach.cost(far).unwrap() > 4.9, "{:?}", reach.cost(far));
    // Occupied and inscribed cells are unreachable.
    assert!(!reach.reaches(cm.map().cell_of([3.025, 1.0]).unwrap()));
    assert!(!reach.reaches(cm.map().cell_of([3.225, 1.0]).unwrap()));
}

#[test]
fn a_goal_beside_a_wall_is_reached_within_the_tolerance() {
    let cm = Costmap::new(&grid(6.0, 3.0, room), CostmapParams::default()).unwrap();
    let reach = Reach::new(&cm, [1.025, 0.725], PathParams::default()).unwrap();
    // 0.125 m from the wall: inscribed. The nearest cell outside the 0.22 m radius is 0.1 m away.
    let goal = [2.875, 1.025];
    assert!(!reach.reaches(cm.map().cell_of(goal).unwrap()));
    assert!(reach.path_near(&cm, goal, 0.05).is_none());
    let p = reach.path_near(&cm, goal, 0.5).unwrap();
    let end = *p.points.last().unwrap();
    assert!((dist(end, goal) - 0.1).abs() < 1e-9, "{end:?}");
    assert!(cm.is_traversable(cm.map().cell_of(end).unwrap()));
}

#[test]
fn the_robot_may_start_inside_the_inscribed_band() {
    let cm = Costmap::new(&grid(6.0, 3.0, room), CostmapParams::default()).unwrap();
    // 0.175 m from the bottom wall's centre line.
    let start = [1.025, 0.225];
    assert!(!cm.is_traversable(cm.map().cell_of(start).unwrap()));
    assert!(
        plan_path(&cm, start, [1.025, 1.525], PathParams::default())
            .unwrap()
            .is_none()
    );
    let reach = Reach::new(&cm, start, PathParams::default()).unwrap();
    let p = reach.path_near(&cm, [1.025, 1.525], 0.0).unwrap();
    assert!((p.length - 1.3).abs() < 1e-9, "{}", p.length);
}

/// Free 10 × 4 m, unknown for x ≥ 9 and in three 0.3 × 0.3 m spots: frontiers at known places.
fn spots(x: f64, y: f64) -> Cell {
    let spot = |cx: f64, cy: f64| (x - cx).abs() < 0.15 && (y - cy).abs() < 0.15;
    if x >= 9.0 || spot(2.0, 2.0) || spot(5.0, 2.0) || spot(5.0, 2.6) {
        Cell::Unknown
    } else if x < 0.05 || !(0.05..=3.95).contains(&y) {
        Cell::Occupied
    } else {
        Cell::Free
    }
}

#[test]
fn candidates_are_filtered_sorted_and_spread() {
    let map = grid(10.0, 4.0, spots);
    let cm = Costmap::new(&map, CostmapParams::default()).unwrap();
    let robot = [0.525, 2.025];
    let frontiers = find_frontiers(&map, robot, FrontierParams::default()).unwrap();
    // The three spots and the unknown edge at x = 9.
    assert_eq!(frontiers.len(), 4, "{frontiers:?}");
    let reach = Reach::new(&cm, robot, PathParams::default()).unwrap();
    let filter = CandidateFilter {
        min_distance: 1.0,
        last_end: None,
        last_end_radius: 0.5,
        goal_tolerance: 0.5,
        spacing: 0.5,
        max_paths: 4,
    };
    let all = candidate_paths(&frontiers, &reach, &cm, robot, &filter).unwrap();
    let ends: Vec<[f64; 2]> = all.paths.iter().map(|c| c.end()).collect();
    // Shortest first: the spot at x = 2, then x = 5 (y 2), the edge; the spot at (5, 2.6) ends
    // within 1 m of the one at (5, 2) and is dropped.
    assert_eq!(ends.len(), 3, "{ends:?}");
    assert!(
        ends[0][0] < 2.5 && (4.5..5.5).contains(&ends[1][0]) && ends[2][0] > 8.5,
        "{ends:?}"
    );
    assert!((ends[1][1] - 2.0).abs() < 0.5, "{ends:?}");
    assert!(
        all.paths
            .windows(2)
            .all(|w| w[0].path.length <= w[1].path.length)
    );
    assert_eq!(all.unreachable, 0);
    for c in &all.paths {
        assert_eq!(c.waypoints.len() % 2, 1);
        assert_eq!(c.waypoints[0], robot);
    }
    // Nearer than 1.5 m (the spot at x = 2, 1.475 m away), or within 1 m of the previous end
    // (both spots at x = 5): gone.
    let strict = CandidateFilter {
        min_distance: 1.5,
        last_end: Some([5.0, 2.5]),
        last_end_radius: 1.0,
        ..filter
    };
    let some = candidate_paths(&frontiers, &reach, &cm, robot, &strict).unwrap();
    assert_eq!(some.paths.len(), 1);
    assert!(some.paths[0].end()[0] > 8.5);
    // At most `max_paths`.
    let two = CandidateFilter {
        max_paths: 2,
        ..filter
    };
    assert_eq!(
        candidate_paths(&frontiers, &reach, &cm, robot, &two)
            .unwrap()
            .paths
            .len(),
        2
    );
}

#[test]
fn an_enclosed_frontier_counts_as_unreachable() {
    // A wall across the map at x = 4 keeps the robot from the unknown edge at x = 9.
    let map = grid(10.0, 4.0, |x, y| {
        if (4.0..4.05).contains(&x) {
            Cell::Occupied
        } else {
            spots(x, y)
        }
    });
    let cm = Costmap::new(&map, CostmapParams::default()).unwrap();
    let robot = [1.025, 2.025];
    let frontiers = find_frontiers(&map, robot, FrontierParams::default()).unwrap();
    let reach = Reach::new(&cm, robot, PathParams::default()).unwrap();
    let filter = CandidateFilter {
        min_distance: 0.5,
        last_end: None,
        last_end_radius: 0.5,
        goal_tolerance: 0.5,
        spacing: 0.5,
        max_paths: 4,
    };
    let c = candidate_paths(&frontiers, &reach, &cm, robot, &filter).unwrap();
    assert_eq!((c.paths.len(), c.unreachable), (1, 3));
}

#[test]
fn the_ladder_skips_replans_then_gives_up_the_goal_then_declares_the_emergency() {
    let far = FailureAt {
        at_last: false,
        near_waypoint: false,
    };
    let near = FailureAt {
        at_last: false,
        near_waypoint: true,
    };
    let end = FailureAt {
        at_last: true,
        near_waypoint: true,
    };
    let climb = |ats: &[FailureAt]| {
        let mut l = Ladder::default();
        let mut rungs = Vec::new();
        for &at in ats {
            let (next, rung) = l.on_failure(at, 5, 3);
            l = next;
            rungs.push(rung);
        }
        (l, rungs)
    };
    use Rung::*;
    assert_eq!(
        climb(&[far; 7]).1,
        [
            Replan, Replan, Replan, NewGoal, NewGoal, Emergency, Emergency
        ]
    );
    assert_eq!(climb(&[near, near, far]).1, [Skip, Skip, Replan]);
    // At the last waypoint: a new goal with filter_last, and the next exhausted failure is the
    // emergency.
    let (l, rungs) = climb(&[end, near, near, near, near]);
    assert_eq!(rungs, [NewGoal, Skip, Skip, Skip, Emergency]);
    assert!(l.filter_last);
    // A new goal resets the replans only.
    let (l, _) = climb(&[far, far]);
    let l = l.on_new_goal();
    assert_eq!((l.failed, l.replans), (2, 0));
    // Five replans without a path give the goal up.
    let mut l = Ladder::default();
    let mut gave_up = Vec::new();
    for _ in 0..5 {
        let (next, g) = l.on_failed_replan(5);
        l = next;
        gave_up.push(g);
    }
    assert_eq!(gave_up, [false, false, false, false, true]);
    assert!(l.filter_last);
}

#[test]
fn the_turn_in_place_goes_once_round_in_equal_steps() {
    let w = spin_waypoints([1.0, 2.0], 3.0, 90f64.to_radians());
    let headings: Vec<f64> = w.iter().map(|w| w.heading).collect();
    assert_eq!(w.len(), 5);
    for (k, h) in headings.iter().enumerate() {
        assert!(
            wrap(h - (3.0 + k as f64 * FRAC_PI_2)).abs() < 1e-12,
            "{headings:?}"
        );
    }
    assert!(
        w.iter()
            .all(|w| w.position == [1.0, 2.0] && w.must_reach_heading == 1)
    );
    // 100° does not divide the turn: four steps of 90° instead.
    assert_eq!(spin_waypoints([0.0; 2], 0.0, 100f64.to_radians()).len(), 5);
    // 360°: there and back to the start, one step.
    assert_eq!(spin_waypoints([0.0; 2], 0.0, TAU).len(), 2);
    // A tiny step is capped to fit a plan with room for the emergency's step.
    assert_eq!(spin_waypoints([0.0; 2], 0.0, 0.001).len(), 127);
}

#[test]
fn the_emergency_step_leaves_the_nearest_walls() {
    // A corner: walls x < 0.05 and y < 0.05.
    let map = grid(4.0, 4.0, |x, y| {
        if x < 0.05 || y < 0.05 {
            Cell::Occupied
        } else {
            Cell::Free
        }
    });
    let robot = [0.325, 0.325];
    let p = emergency_point(&map, robot, 1.0, 0.5);
    // Diagonally out of the corner, by the full step.
    assert!((dist(p, robot) - 0.5).abs() < 1e-9, "{p:?}");
    assert!((p[0] - p[1]).abs() < 1e-9, "{p:?}");
    // Nothing within the radius: stay.
    assert_eq!(emergency_point(&map, [2.0, 2.0], 1.0, 0.5), [2.0, 2.0]);
    // The step stops before unknown space.
    let blocked = grid(4.0, 4.0, |x, y| {
        if x < 0.05 {
            Cell::Occupied
        } else if x > 0.6 {
            Cell::Unknown
        } else if y < 0.0 {
            Cell::Occupied
        } else {
            Cell::Free
        }
    });
    let q = emergency_point(&blocked, [0.325, 2.0], 1.0, 0.5);
    assert!(
        q[0] > 0.5 && q[0] <= 0.6 && (q[1] - 2.0).abs() < 1e-9,
        "{q:?}"
    );
}

#[test]
fn revisit_draws_are_uniform_and_independent_of_the_callers_order() {
    let node = |id, x: f64, words| RevisitCandidate {
        id,
        position: [x, 0.0],
        camera_heading: PI,
        words,
    };
    let nodes = [
        node(5, 3.0, 400),
        node(2, 2.0, 401),
        node(9, 0.5, 900),
        node(7, 20.0, 900),
        node(1, 4.0, 399),
        node(3, f64::NAN, 900),
    ];
    let e = eligible_revisits(&nodes, [0.0, 0.0], 10.0, 1.0, 400);
    assert_eq!(e.iter().map(|n| n.id).collect::<Vec<_>>(), [2, 5]);
    let mut reversed = nodes;
    reversed.reverse();
    assert_eq!(eligible_revisits(&reversed, [0.0, 0.0], 10.0, 1.0, 400), e);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut counts = [0usize; 3];
    for _ in 0..3000 {
        counts[draw_index(&mut rng, 3)] += 1;
    }
    assert!(
        counts.iter().all(|&c| (900..1100).contains(&c)),
        "{counts:?}"
    );
}
