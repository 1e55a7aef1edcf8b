//! The exploration state machine on hand-made maps: the first plan, the utility's choice between
//! frontiers, REACHED and the recovery, the failure ladder, level 2 and determinism.

use std::f64::consts::{FRAC_PI_2, PI};

use model::angle::wrap;
use model::config::planner::UtilityKindName;
use model::config::{Config, Scenario};
use model::grid::CellIndex;
use planner::explore::{
    Explorer, ExplorerInputs, ExplorerOutput, Finished, PlanReason, PlanRequest, RevisitCandidate,
};
use planner::mapping::{Costmap, CostmapParams, LogOddsGrid, LogOddsParams};
use publishers::msg::control::{ControlState, ControlStatus};

const MS: u64 = 1_000_000;
const S: u64 = 1_000 * MS;
const RES: f64 = 0.05;

fn config() -> Config {
    Config::default_for(Scenario::Hh)
}

/// A `w` × `h` m map at 5 cm whose cell with centre (x, y) is `f(x, y)`: `.` free (driven to the
/// clamp, p = 0.001), `#` occupied (p = 0.999), `?` unknown.
fn map(w: f64, h: f64, f: impl Fn(f64, f64) -> char) -> LogOddsGrid {
    let (nx, ny) = ((w / RES).round() as usize, (h / RES).round() as usize);
    let mut g = LogOddsGrid::new(nx, ny, RES, [0.0, 0.0], LogOddsParams::default()).unwrap();
    for y in 0..ny {
        for x in 0..nx {
            let c = CellIndex::new(x, y);
            let p = g.geometry().cell_center(c);
            let hit = match f(p[0], p[1]) {
                '.' => false,
                '#' => true,
                _ => continue,
            };
            for _ in 0..40 {
                g.update_cell(c, hit);
            }
        }
    }
    g
}

/// Whether `v` lies in [lo, hi].
fn within(v: f64, lo: f64, hi: f64) -> bool {
    v >= lo && v <= hi
}

/// A 4 × 4 m room (walls one cell thick on its border) in an 8 × 4 m map; the east wall has a 1 m
/// doorway (y 1.5–2.5) onto unknown space x > 4.05.
fn room_with_east_door(x: f64, y: f64) -> char {
    if x > 4.05 {
        '?'
    } else if x < 0.05 || !within(y, 0.05, 3.95) || (x > 4.0 && !within(y, 1.5, 2.5)) {
        '#'
    } else {
        '.'
    }
}

/// A 9 × 4 m room with doorways (y 1.5–2.5) in its west and east walls (x = 1.0, x = 8.0), each
/// onto unknown space: a 0.5 m deep walled pocket to the west, open space to the east.
fn two_doors(x: f64, y: f64) -> char {
    let wall_y = !within(y, 0.05, 3.95);
    let door = within(y, 1.5, 2.5);
    if x < 0.45 {
        '#'
    } else if x < 1.0 {
        // The pocket: unknown inside, walled around.
        if wall_y || x < 0.5 || !within(y, 1.45, 2.55) {
            '#'
        } else if within(y, 1.5, 2.5) {
            '?'
        } else {
            '#'
        }
    } else if x < 1.05 {
        if door { '.' } else { '#' }
    } else if x < 8.0 {
        if wall_y { '#' } else { '.' }
    } else if x < 8.05 {
        if door { '.' } else { '#' }
    } else {
        '?'
    }
}

fn status(plan_id: u64, index: u32, state: ControlState, distance: f64) -> ControlStatus {
    let mut s: ControlStatus = bytemuck::Zeroable::zeroed();
    s.plan_id = plan_id;
    s.waypoint_index = index;
    s.state = state as u32;
    s.distance_to_waypoint = distance;
    s
}

/// Drives an explorer as a caller would: passes a fresh grid only when it asks for one (an
/// all-unknown grid otherwise, which would show if it read it) and numbers the plans 1, 2, ….
struct Caller {
    explorer: Explorer,
    next_id: u64,
    stale: LogOddsGrid,
    /// Every output with a plan or a finish, with its time.
    log: Vec<(u64, ExplorerOutput)>,
}

impl Caller {
    fn new(config: &Config, like: &LogOddsGrid) -> Self {
        let mut stale = like.clone();
        stale.clear();
        Self {
            explorer: Explorer::new(config).unwrap(),
            next_id: 1,
            stale,
            log: Vec::new(),
        }
    }

    fn step(
        &mut self,
        now: u64,
        grid: &LogOddsGrid,
        robot: [f64; 3],
        status: Option<&ControlStatus>,
        revisit: &[RevisitCandidate],
    ) -> ExplorerOutput {
        let fresh = self.explorer.wants_map(now, status);
        let inputs = ExplorerInputs {
            now_ns: now,
            grid: if fresh { grid } else { &self.stale },
            robot,
            camera_heading: robot[2],
            status,
            revisit,
            laser: &[],
        };
        let out = self.explorer.step(&inputs).unwrap();
        if out.plan.is_some() {
            self.explorer.plan_sent(self.next_id);
            self.next_id += 1;
        }
        if out.plan.is_some() || out.finished.is_some() {
            self.log.push((now, out.clone()));
        }
        out
    }

    /// The id of the plan last sent.
    fn last_id(&self) -> u64 {
        self.next_id - 1
    }
}

fn plan(out: &ExplorerOutput) -> &PlanRequest {
    out.plan.as_ref().expect("a plan")
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Every point of the plan's polyline, every centimetre, lies in a cell the robot's centre may be
/// in (known, not occupied, not within the robot radius of an obstacle).
fn assert_traversable(grid: &LogOddsGrid, p: &PlanRequest) {
    let costmap = Costmap::new(&grid.to_occupancy_grid(), CostmapParams::default()).unwrap();
    for pair in p.waypoints.windows(2) {
        let (a, b) = (pair[0].position, pair[1].position);
        let n = (dist(a, b) / 0.01).ceil().max(1.0) as usize;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            let cell = costmap.map().cell_of(q).unwrap();
            assert!(
                costmap.is_traversable(cell),
                "{q:?} in {cell:?}: {:?}",
                costmap.cost(cell)
            );
        }
    }
}

#[test]
fn the_first_plan_goes_through_known_free_space_to_the_door_and_looks_through_it() {
    let grid = map(8.0, 4.0, room_with_east_door);
    let robot = [1.025, 2.025, 0.0];
    let mut caller = Caller::new(&config(), &grid);
    let out = caller.step(0, &grid, robot, None, &[]);
    let p = plan(&out);
    assert_eq!(p.reason, PlanReason::NewGoal);
    // The frontier is the doorway column (x 4.0–4.05, y 1.5–2.5), its centroid (4.025, 2.0).
    assert!(dist(p.goal, [4.025, 2.0]) < 0.05, "{:?}", p.goal);
    let last = p.waypoints.last().unwrap();
    assert!(dist(last.position, p.goal) <= 0.5, "{:?}", last.position);
    assert!(dist(p.waypoints[0].position, [1.025, 2.025]) < 1e-12);
    assert_eq!(p.waypoints.len() % 2, 1, "{}", p.waypoints.len());
    // Legs of 0.5 m; the final leg may reach 0.75 m (the waypoints' "last point closer than
    // 0.25 m" rule).
    let legs: Vec<f64> = p
        .waypoints
        .windows(2)
        .map(|w| dist(w[0].position, w[1].position))
        .collect();
    let (final_leg, others) = legs.split_last().unwrap();
    assert!(others.iter().all(|&l| l <= 0.5 + 1e-9), "{legs:?}");
    assert!(*final_leg <= 0.75 + 1e-9, "{legs:?}");
    assert_traversable(&grid, p);
    // Reference §3.3 flags: every 1 m waypoint (even index, the start included) must be reached
    // with its heading, the 0.5 m intermediates are passed through; the last, at an even index,
    // must be reached facing the unknown region (centre (6, 2), bearing 0 from the door): inside
    // the 69° window around the heading.
    for (i, w) in p.waypoints.iter().enumerate() {
        assert_eq!(w.must_reach_heading, u32::from(i % 2 == 0), "waypoint {i}");
    }
    assert_eq!(last.must_reach_heading, 1);
    let bearing = (2.0 - last.position[1]).atan2(6.0 - last.position[0]);
    assert!(
        wrap(last.heading - bearing).abs() <= 34.5f64.to_radians(),
        "{} vs {}",
        last.heading,
        bearing
    );
    let c = caller.explorer.counters();
    assert_eq!((c.goals, c.plans), (1, 1));
}

#[test]
fn shannon_goes_for_the_larger_unknown_region() {
    let grid = map(12.0, 4.0, two_doors);
    // Halfway between the doors: both paths 3.5 m.
    let robot = [4.525, 2.025, 0.0];
    let mut caller = Caller::new(&config(), &grid);
    let p = caller.step(0, &grid, robot, None, &[]).plan.unwrap();
    // East door (x 8.0–8.05), not the pocket's door (x 1.0–1.05), which comes first in the
    // frontier order and would win a tie.
    assert!(p.goal[0] > 8.0 && p.goal[0] < 8.05, "{:?}", p.goal);
}

/// A corridor (y 2.5–3.5) from a known, fully explored hall (x < 5) to a walled pocket of unknown
/// space (x 8–10, y 2–4), with a tiny unknown spot in the hall: many cells to see to the west,
/// many *unknown* cells to the east.
fn hall_and_pocket(x: f64, y: f64) -> char {
    let spot = within(x, 1.5, 1.65) && within(y, 3.0, 3.15);
    if x < 0.05 || !within(y, 0.05, 5.95) {
        '#'
    } else if x < 5.0 {
        if spot { '?' } else { '.' }
    } else if x < 8.0 {
        if within(y, 2.5, 3.5) {
            '.'
        } else if within(y, 2.45, 3.55) || x < 5.05 {
            '#'
        } else {
            '?'
        }
    } else if x < 10.0 {
        if within(y, 2.05, 3.95) {
            '?'
        } else if within(y, 2.0, 4.0) {
            '#'
        } else {
            '?'
        }
    } else if x < 10.05 {
        '#'
    } else {
        '?'
    }
}

#[test]
fn number_of_cells_and_shannon_choose_differently() {
    let grid = map(12.0, 6.0, hall_and_pocket);
    let robot = [6.525, 3.025, 0.0];
    let goal_with = |kind| {
        let mut c = config();
        c.planner.exploration.utility_kind = kind;
        let mut caller = Caller::new(&c, &grid);
        caller.step(0, &grid, robot, None, &[]).plan.unwrap().goal
    };
    let shannon = goal_with(UtilityKindName::Shannon);
    let cells = goal_with(UtilityKindName::NumberOfCells);
    // Shannon: the pocket's opening (x ≈ 7.95); number of cells: the spot in the hall.
    assert!(within(shannon[0], 7.9, 8.0), "{shannon:?}");
    assert!(shannon[0] > 7.0 && cells[0] < 2.0, "{shannon:?} {cells:?}");
}

#[test]
fn reached_leads_to_a_new_goal() {
    let grid = map(12.0, 4.0, two_doors);
    let robot = [4.525, 2.025, 0.0];
    let mut caller = Caller::new(&config(), &grid);
    let first = caller.step(0, &grid, robot, None, &[]).plan.unwrap();
    let n = first.waypoints.len() as u32;
    let id = caller.last_id();
    // Progress only: nothing new (at even waypoints, where level 2 has nothing to do).
    let going = status(id, 2, ControlState::Operating, 0.4);
    assert!(
        caller
            .step(2 * S, &grid, robot, Some(&going), &[])
            .plan
            .is_none()
    );
    // REACHED short of the last waypoint is no arrival.
    let early = status(id, n - 3, ControlState::Reached, 0.1);
    assert!(
        caller
            .step(3 * S, &grid, robot, Some(&early), &[])
            .plan
            .is_none()
    );
    let end = first.waypoints.last().unwrap().position;
    let there = [end[0], end[1], 0.0];
    let reached = status(id, n - 1, ControlState::Reached, 0.05);
    let next = caller.step(4 * S, &grid, there, Some(&reached), &[]);
    let p = plan(&next);
    assert_eq!(p.reason, PlanReason::NewGoal);
    // The other door: the one just reached is within 1 m of the robot and of the previous end.
    assert!(p.goal[0] < 1.1, "{:?}", p.goal);
    assert_eq!(caller.explorer.counters().goals, 2);
}

/// A closed, fully known 4 × 4 m room.
fn closed_room(x: f64, y: f64) -> char {
    if x < 0.05 || y < 0.05 || x > 3.95 || y > 3.95 {
        '#'
    } else {
        '.'
    }
}

#[test]
fn a_known_closed_room_turns_in_place_then_finishes() {
    let grid = map(4.0, 4.0, closed_room);
    let psi = 0.3;
    let robot = [2.025, 2.025, psi];
    let mut caller = Caller::new(&config(), &grid);
    let spin = caller.step(0, &grid, robot, None, &[]).plan.unwrap();
    assert_eq!(spin.reason, PlanReason::Recovery360);
    // ψ, ψ + 90°, …, ψ + 360°, at the robot, each to be reached with its heading.
    assert_eq!(spin.waypoints.len(), 5);
    for (k, w) in spin.waypoints.iter().enumerate() {
        assert_eq!(w.position, [2.025, 2.025]);
        assert_eq!(w.must_reach_heading, 1);
        let want = psi + k as f64 * FRAC_PI_2;
        assert!(wrap(w.heading - want).abs() < 1e-12, "{k}: {}", w.heading);
    }
    let id = caller.last_id();
    let done = status(id, 4, ControlState::Reached, 0.0);
    let out = caller.step(20 * S, &grid, robot, Some(&done), &[]);
    assert_eq!(out.plan, None);
    assert_eq!(out.finished, Some(Finished::NoReachableFrontier));
    // It stays finished.
    let later = caller.step(30 * S, &grid, robot, None, &[]);
    assert_eq!(later.finished, Some(Finished::NoReachableFrontier));
    assert!(later.plan.is_none());
    assert!(!caller.explorer.wants_map(31 * S, None));
    assert_eq!(caller.explorer.counters().recoveries, 1);
}

#[test]
fn after_the_turn_a_feature_rich_node_is_revisited_with_its_heading() {
    let grid = map(4.0, 4.0, closed_room);
    let robot = [1.025, 1.025, 0.0];
    let nodes = [
        // Too few words, and too far: never drawn.
        RevisitCandidate {
            id: 1,
            position: [3.0, 3.0],
            camera_heading: 0.0,
            words: 10,
        },
        RevisitCandidate {
            id: 2,
            position: [3.025, 3.025],
            camera_heading: 2.0,
            words: 500,
        },
        RevisitCandidate {
            id: 3,
            position: [30.0, 3.0],
            camera_heading: 0.0,
            words: 900,
        },
    ];
    let mut caller = Caller::new(&config(), &grid);
    let spin = caller.step(0, &grid, robot, None, &nodes).plan.unwrap();
    assert_eq!(spin.reason, PlanReason::Recovery360);
    let done = status(caller.last_id(), 4, ControlState::Reached, 0.0);
    let p = caller
        .step(20 * S, &grid, robot, Some(&done), &nodes)
        .plan
        .unwrap();
    assert_eq!(p.reason, PlanReason::Revisit);
    assert_eq!(p.goal, [3.025, 3.025]);
    let last = p.waypoints.last().unwrap();
    assert!(dist(last.position, [3.025, 3.025]) < 1e-12);
    assert_eq!((last.heading, last.must_reach_heading), (2.0, 1));
    assert_traversable(&grid, &p);
}

#[test]
fn oscillation_climbs_the_ladder_to_the_emergency() {
    let grid = map(12.0, 4.0, two_doors);
    let robot = [4.525, 2.025, 0.0];
    let mut caller = Caller::new(&config(), &grid);
    let first = caller.step(0, &grid, robot, None, &[]).plan.unwrap();
    assert_eq!(first.reason, PlanReason::NewGoal);
    let mut now = 0;
    let mut reasons = Vec::new();
    let mut goals = vec![first.goal];
    for _ in 0..6 {
        let id = caller.last_id();
        // The follower reports OSCILLATING on every tick: only the first counts.
        let osc = status(id, 1, ControlState::Oscillating, 1.0);
        now += 300 * MS;
        assert!(
            caller
                .step(now, &grid, robot, Some(&osc), &[])
                .plan
                .is_none()
        );
        // No plan within a second of the last one, whatever the statuses say.
        now += 300 * MS;
        assert!(
            caller
                .step(now, &grid, robot, Some(&osc), &[])
                .plan
                .is_none()
        );
        now += 500 * MS;
        let out = caller.step(now, &grid, robot, Some(&osc), &[]);
        let p = plan(&out);
        reasons.push(p.reason);
        goals.push(p.goal);
    }
    use PlanReason::*;
    assert_eq!(
        reasons,
        [Replan, Replan, Replan, NewGoal, NewGoal, Emergency]
    );
    // Replans keep the goal; the first new goal avoids the failed one (0.5 m), the second the
    // goal before it (1 m, filter_last).
    assert!(goals[1..4].iter().all(|g| *g == goals[0]), "{goals:?}");
    assert!(dist(goals[4], goals[0]) > 1.0, "{goals:?}");
    assert!(dist(goals[5], goals[4]) > 1.0, "{goals:?}");
    let c = caller.explorer.counters();
    assert_eq!(
        (c.failures, c.replans, c.goals, c.emergencies),
        (6, 3, 3, 1)
    );
    // The emergency ends in a full turn at its last position; reaching it starts over.
    let (_, last) = caller.log.last().unwrap().clone();
    let e = plan(&last);
    let n = e.waypoints.len();
    assert!(
        e.waypoints[n - 5..]
            .iter()
            .all(|w| w.must_reach_heading == 1)
    );
    let done = status(caller.last_id(), n as u32 - 1, ControlState::Reached, 0.0);
    now += 2 * S;
    let p = caller
        .step(now, &grid, robot, Some(&done), &[])
        .plan
        .unwrap();
    assert_eq!(p.reason, NewGoal);
}

#[test]
fn an_oscillating_robot_near_its_waypoint_skips_it() {
    let grid = map(12.0, 4.0, two_doors);
    let robot = [4.525, 2.025, 0.0];
    let mut caller = Caller::new(&config(), &grid);
    let first = caller.step(0, &grid, robot, None, &[]).plan.unwrap();
    let osc = status(caller.last_id(), 3, ControlState::Oscillating, 0.3);
    let p = caller
        .step(2 * S, &grid, robot, Some(&osc), &[])
        .plan
        .unwrap();
    assert_eq!(p.reason, PlanReason::Skip);
    assert_eq!(p.waypoints[..], first.waypoints[4..]);
}

#[test]
fn a_plan_nobody_reports_on_is_sent_again() {
    let grid = map(12.0, 4.0, two_doors);
    let robot = [4.525, 2.025, 0.0];
    let mut caller = Caller::new(&config(), &grid);
    let first = caller.step(0, &grid, robot, None, &[]).plan.unwrap();
    // Statuses for another plan do not count.
    let other = status(99, 0, ControlState::Operating, 1.0);
    assert!(
        caller
            .step(4 * S, &grid, robot, Some(&other), &[])
            .plan
            .is_none()
    );
    let again = caller.step(5 * S, &grid, robot, None, &[]).plan.unwrap();
    assert_eq!(again.reason, PlanReason::Resend);
    assert_eq!(again.waypoints, first.waypoints);
    // Once the control node reports on it, it is left alone.
    let ok = status(caller.last_id(), 2, ControlState::Operating, 1.0);
    caller.step(6 * S, &grid, robot, Some(&ok), &[]);
    assert!(caller.step(10 * S, &grid, robot, None, &[]).plan.is_none());
}

/// The room of the first test, 8 m tall, with the space north of it unknown; `opened`: the east
/// side has been explored (known free) and the north wall has a 1 m doorway (x 1.5–2.5) onto the
/// unknown.
fn room_then_north_door(opened: bool) -> impl Fn(f64, f64) -> char {
    move |x, y| {
        if y > 4.0 {
            return '?';
        }
        if x > 4.05 {
            return if opened { '.' } else { '?' };
        }
        let north_wall = y > 3.95 && !(opened && within(x, 1.5, 2.5));
        if x < 0.05 || y < 0.05 || north_wall || (x > 4.0 && !within(y, 1.5, 2.5)) {
            '#'
        } else {
            '.'
        }
    }
}

#[test]
fn level_2_resends_the_rest_of_the_plan_once_when_the_map_changed() {
    let before = map(8.0, 8.0, room_then_north_door(false));
    let after = map(8.0, 8.0, room_then_north_door(true));
    let robot = [1.025, 2.025, 0.0];
    let mut caller = Caller::new(&config(), &before);
    let first = caller.step(0, &before, robot, None, &[]).plan.unwrap();
    assert_eq!(first.reason, PlanReason::NewGoal);
    let old = first.waypoints[2].heading;
    assert!(old.abs() < 0.6, "{old}");
    let id = caller.last_id();
    // Heading to waypoint 0 (even): nothing to re-optimise.
    let at0 = status(id, 0, ControlState::Received, 0.0);
    assert!(!caller.explorer.wants_map(1500 * MS, Some(&at0)));
    assert!(
        caller
            .step(1500 * MS, &after, robot, Some(&at0), &[])
            .plan
            .is_none()
    );
    // Heading to waypoint 1: waypoint 2's heading is re-optimised on the new map.
    let at1 = status(id, 1, ControlState::Operating, 0.4);
    let moved = [1.3, 2.025, 0.0];
    assert!(caller.explorer.wants_map(2 * S, Some(&at1)));
    let p = caller
        .step(2 * S, &after, moved, Some(&at1), &[])
        .plan
        .unwrap();
    assert_eq!(p.reason, PlanReason::Level2Heading);
    // The rest of the plan from waypoint 1; waypoint 2 now looks at the north doorway: the
    // door's centre (2.0, 4.0) lies in the 69° window around its heading.
    assert_eq!(p.waypoints.len(), first.waypoints.len() - 1);
    let new = p.waypoints[1].heading;
    let door = (4.0 - 2.025f64).atan2(2.0 - 2.025);
    assert!(wrap(new - door).abs() <= 34.5f64.to_radians(), "{new}");
    assert!(wrap(new - old).abs() > 0.5);
    for (k, (a, b)) in p.waypoints.iter().zip(&first.waypoints[1..]).enumerate() {
        assert_eq!(a.position, b.position);
        if k > 2 {
            assert_eq!(a.heading, b.heading, "{k}");
        }
    }
    assert_eq!(p.goal, first.goal);
    // Once: the new plan's statuses at the same waypoints send nothing more.
    let id2 = caller.last_id();
    for (t, index) in [(4, 0), (5, 1), (6, 0)] {
        let s = status(id2, index, ControlState::Operating, 0.4);
        assert!(
            caller
                .step(t * S, &after, moved, Some(&s), &[])
                .plan
                .is_none()
        );
    }
    // Nor do the old plan's.
    let s = status(id, 1, ControlState::Operating, 0.4);
    assert!(
        caller
            .step(7 * S, &after, moved, Some(&s), &[])
            .plan
            .is_none()
    );
    assert_eq!(caller.explorer.counters().level2, 1);
}

#[test]
fn with_mid_optimizer_off_there_is_no_level_2() {
    let before = map(8.0, 8.0, room_then_north_door(false));
    let after = map(8.0, 8.0, room_then_north_door(true));
    let mut c = config();
    c.planner.exploration.mid_optimizer = false;
    let robot = [1.025, 2.025, 0.0];
    let mut caller = Caller::new(&c, &before);
    caller.step(0, &before, robot, None, &[]).plan.unwrap();
    let at1 = status(caller.last_id(), 1, ControlState::Operating, 0.4);
    assert!(
        caller
            .step(2 * S, &after, robot, Some(&at1), &[])
            .plan
            .is_none()
    );
}

/// A whole episode: a plan, failures, a new goal, a reach, the turn, the revisits and the finish.
fn episode() -> Vec<(u64, ExplorerOutput)> {
    let grid = map(12.0, 4.0, two_doors);
    let closed = map(12.0, 4.0, |x, y| match two_doors(x, y) {
        '?' => '#',
        c => c,
    });
    let nodes: Vec<RevisitCandidate> = (0..6)
        .map(|i| RevisitCandidate {
            id: 10 - i,
            position: [2.0 + i as f64, 1.0 + 0.3 * i as f64],
            camera_heading: 0.5 * i as f64 - PI,
            words: 400 + i,
        })
        .collect();
    let robot = [4.525, 2.025, 0.1];
    let mut c = config();
    c.planner.recovery.revisit_draws = 3;
    let mut caller = Caller::new(&c, &grid);
    caller.step(0, &grid, robot, None, &nodes);
    let mut now = 0;
    for k in 0..4 {
        now += 1100 * MS;
        let osc = status(caller.last_id(), 1 + k % 2, ControlState::Oscillating, 0.6);
        caller.step(now, &grid, robot, Some(&osc), &nodes);
    }
    for _ in 0..8 {
        now += 1100 * MS;
        let n = caller
            .log
            .last()
            .unwrap()
            .1
            .plan
            .as_ref()
            .map_or(1, |p| p.waypoints.len());
        let done = status(caller.last_id(), n as u32 - 1, ControlState::Reached, 0.0);
        caller.step(now, &closed, robot, Some(&done), &nodes);
    }
    caller.log
}

#[test]
fn the_same_inputs_give_bit_identical_plans() {
    let (a, b) = (episode(), episode());
    let reasons: Vec<_> = a
        .iter()
        .map(|(_, o)| o.plan.as_ref().map(|p| p.reason))
        .collect();
    // The episode covers the ladder, the turn, the revisits and the finish.
    assert!(reasons.contains(&Some(PlanReason::Replan)), "{reasons:?}");
    assert!(
        reasons.contains(&Some(PlanReason::Recovery360)),
        "{reasons:?}"
    );
    assert!(reasons.contains(&Some(PlanReason::Revisit)), "{reasons:?}");
    assert!(a.last().unwrap().1.finished.is_some(), "{reasons:?}");
    assert_eq!(a.len(), b.len());
    for ((ta, oa), (tb, ob)) in a.iter().zip(&b) {
        assert_eq!(ta, tb);
        assert_eq!(oa.finished, ob.finished);
        let (Some(pa), Some(pb)) = (&oa.plan, &ob.plan) else {
            assert_eq!(oa.plan.is_some(), ob.plan.is_some());
            continue;
        };
        assert_eq!(pa.reason, pb.reason);
        assert_eq!(pa.goal.map(f64::to_bits), pb.goal.map(f64::to_bits));
        assert_eq!(pa.waypoints.len(), pb.waypoints.len());
        for (wa, wb) in pa.waypoints.iter().zip(&pb.waypoints) {
            assert_eq!(wa.position.map(f64::to_bits), wb.position.map(f64::to_bits));
            assert_eq!(wa.heading.to_bits(), wb.heading.to_bits());
            assert_eq!(wa.must_reach_heading, wb.must_reach_heading);
        }
    }
}
