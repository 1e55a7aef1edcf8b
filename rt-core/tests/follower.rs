//! Plan following: waypoint advance, status transitions, timeouts and relaxation.

use model::config::{Config, Scenario};
use publishers::msg::control::ControlState;
use publishers::msg::plan::{Plan, Waypoint};
use rt_core::follower::{FollowerPose, FollowerSettings, PlanFollower};

const MS: u64 = 1_000_000;

fn settings() -> FollowerSettings {
    FollowerSettings::from_config(&Config::default_for(Scenario::Hh).nmpc)
}

fn plan(id: u64, wps: &[([f64; 2], f64, bool)]) -> Plan {
    let mut p = <Plan as bytemuck::Zeroable>::zeroed();
    p.plan_id = id;
    p.count = wps.len() as u32;
    for (i, (pos, h, must)) in wps.iter().enumerate() {
        p.waypoints[i] = Waypoint {
            position: *pos,
            heading: *h,
            must_reach_heading: u32::from(*must),
            reserved: 0,
        };
    }
    p
}

fn pose(x: f64, y: f64, camera_yaw: f64) -> FollowerPose {
    FollowerPose {
        x,
        y,
        theta: 0.0,
        camera_yaw,
    }
}

#[test]
fn without_a_plan_the_follower_waits_and_holds_still() {
    let mut f = PlanFollower::new(settings());
    assert_eq!(f.state(), ControlState::Waiting);
    assert!(f.holds_still());
    assert_eq!(f.target(pose(0.0, 0.0, 0.0)), None);
    f.take_plan(
        0,
        &plan(0, &[([1.0, 0.0], 0.0, false)]),
        pose(0.0, 0.0, 0.0),
    );
    assert_eq!(f.state(), ControlState::Waiting);
    assert_eq!(f.plan_id(), 0);
}

#[test]
fn a_plan_is_received_then_operated_then_walked_to_the_end() {
    let mut f = PlanFollower::new(settings());
    let p = plan(7, &[([1.0, 0.0], 0.5, false), ([2.0, 0.0], 1.0, true)]);
    let start = pose(0.0, 0.0, 0.0);
    f.take_plan(0, &p, start);
    assert_eq!(f.state(), ControlState::Received);
    let t = f.target(start).unwrap();
    assert_eq!(t.goal, [1.0, 0.0]);
    // A pass-through waypoint takes the next waypoint's heading as its target.
    assert_eq!(t.heading, 1.0);
    assert!((t.heading_distance - 2.0).abs() < 1e-12);
    f.after_solve(10 * MS, start, Some(true));
    assert_eq!(f.state(), ControlState::Operating);

    // 0.15 m from the pass-through waypoint (< 0.2): it advances, whatever the heading.
    let near1 = pose(0.85, 0.0, -2.0);
    let t = f.target(near1).unwrap();
    assert_eq!(t.goal, [2.0, 0.0]);
    assert_eq!(f.waypoint_index(), 1);
    // The last one demands its heading: position alone is not enough.
    let near2 = pose(1.9, 0.0, 0.5);
    assert_eq!(f.target(near2).unwrap().goal, [2.0, 0.0]);
    assert_eq!(f.state(), ControlState::Operating);
    let there = pose(1.9, 0.0, 1.05);
    assert_eq!(f.target(there), None);
    assert_eq!(f.state(), ControlState::Reached);
    assert!(f.holds_still());
    // The same plan again does not restart it; a new id does.
    f.take_plan(20 * MS, &p, there);
    assert_eq!(f.state(), ControlState::Reached);
    f.take_plan(30 * MS, &plan(8, &[([0.0, 0.0], 0.0, false)]), there);
    assert_eq!(f.state(), ControlState::Received);
    assert_eq!(f.plan_id(), 8);
}

#[test]
fn consecutive_failures_make_it_invalid_and_relax_the_obstacles_until_it_moves() {
    let s = settings();
    let mut f = PlanFollower::new(s);
    let at = pose(0.0, 0.0, 0.0);
    f.take_plan(0, &plan(1, &[([5.0, 0.0], 0.0, false)]), at);
    assert_eq!(f.obstacle_params(), (s.min_dist, s.q_obs));
    let mut now = 0;
    for k in 0..s.max_consecutive_failures {
        now += MS;
        f.after_solve(now, at, Some(false));
        assert_ne!(f.state(), ControlState::Invalid, "too early at {k}");
    }
    now += MS;
    f.after_solve(now, at, Some(false));
    assert_eq!(f.state(), ControlState::Invalid);
    assert!(f.holds_still());
    let (d, q) = f.obstacle_params();
    assert!((d - s.min_dist * 0.9).abs() < 1e-12 && (q - (s.q_obs - 1.0)).abs() < 1e-12);
    // A good solve ends INVALID but keeps the relaxation until the robot has moved.
    now += MS;
    f.after_solve(now, at, Some(true));
    assert_eq!(f.state(), ControlState::Operating);
    assert_ne!(f.obstacle_params(), (s.min_dist, s.q_obs));
    f.after_solve(now + 2000 * MS, pose(0.5, 0.0, 0.0), Some(true));
    assert_eq!(f.obstacle_params(), (s.min_dist, s.q_obs));
}

#[test]
fn no_valid_solution_for_the_patience_makes_it_invalid() {
    let mut f = PlanFollower::new(settings());
    let at = pose(0.0, 0.0, 0.0);
    f.take_plan(0, &plan(1, &[([5.0, 0.0], 0.0, false)]), at);
    f.after_solve(900 * MS, at, None);
    assert_ne!(f.state(), ControlState::Invalid);
    f.after_solve(1001 * MS, at, None);
    assert_eq!(f.state(), ControlState::Invalid);
}

#[test]
fn standing_still_far_from_the_waypoint_is_oscillating_near_it_is_reached() {
    let mut f = PlanFollower::new(settings());
    let at = pose(0.0, 0.0, 0.0);
    f.take_plan(0, &plan(1, &[([5.0, 0.0], 0.0, false)]), at);
    f.after_solve(500 * MS, at, Some(true));
    assert_eq!(f.state(), ControlState::Operating);
    f.after_solve(1000 * MS, at, Some(true));
    assert_eq!(f.state(), ControlState::Oscillating);
    // Moving 0.2 m in the next period clears it.
    f.after_solve(2000 * MS, pose(0.2, 0.0, 0.0), Some(true));
    assert_eq!(f.state(), ControlState::Operating);

    // Stuck 0.3 m from the waypoint (inside 2·dist_tolerance): counted as reached.
    let mut g = PlanFollower::new(settings());
    let near = pose(4.7, 0.0, 0.0);
    g.take_plan(0, &plan(2, &[([5.0, 0.0], 0.0, false)]), near);
    g.after_solve(1000 * MS, near, Some(true));
    assert_eq!(g.state(), ControlState::Reached);
}

#[test]
fn a_pose_jump_asks_for_an_nmpc_reset() {
    let mut f = PlanFollower::new(settings());
    let at = pose(0.0, 0.0, 0.0);
    f.take_plan(0, &plan(1, &[([5.0, 0.0], 0.0, false)]), at);
    let e = f.after_solve(1000 * MS, pose(0.5, 0.0, 0.0), Some(true));
    assert!(!e.reset_nmpc);
    let e = f.after_solve(2000 * MS, pose(2.0, 0.0, 0.0), Some(true));
    assert!(e.reset_nmpc);
}
