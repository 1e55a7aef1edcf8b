//! A 1 m waypoint that must be reached with its heading is held until the camera's world heading
//! is within `angle_tolerance` (0.1 rad) of it (original-implementation.md §2.2 "Goal reached",
//! §3.3 flag −1), in closed loop: the control node against the exact plant (no obstacles, no
//! feature headings). Which joint produces
//! the turn is only a limit (§2.2 "Variants"): in A the base turns, in OC the camera, in HH both.

use model::angle::wrap;
use model::config::{Config, Scenario};
use publishers::Header;
use publishers::msg::control::ControlState;
use publishers::msg::plan::{Obstacles, Plan, Waypoint};
use rt_core::harness::plant::{ExactPlant, SensorBatch};
use rt_core::nmpc::SolveBudget;
use rt_core::node::{ControlInputs, ControlNode};

const PERIOD_NS: u64 = 10_000_000;

/// The heading the 1 m waypoints demand: most of a half turn (2.8 s at the 1 rad/s rotation
/// budget), far longer than the 0.5 m drive to the waypoint takes, so the robot must wait there.
const HEADING: f64 = 2.8;

/// (0.5, 0) passed through, then (1, 0) to be reached facing [`HEADING`], (1.5, 0) passed through,
/// and the end (2, 0) facing it too.
fn plan() -> Plan {
    let wps = [
        ([0.5, 0.0], HEADING, false),
        ([1.0, 0.0], HEADING, true),
        ([1.5, 0.0], HEADING, false),
        ([2.0, 0.0], HEADING, true),
    ];
    let mut p = <Plan as bytemuck::Zeroable>::zeroed();
    p.header = Header {
        stamp_ns: 0,
        seq: 1,
    };
    p.plan_id = 1;
    p.count = wps.len() as u32;
    for (i, (position, heading, must)) in wps.into_iter().enumerate() {
        p.waypoints[i] = Waypoint {
            position,
            heading,
            must_reach_heading: u32::from(must),
            reserved: 0,
        };
    }
    p
}

/// What the run showed about waypoint 1 (the first must-reach one).
struct Hold {
    /// Ticks the follower stayed on waypoint 1 with the robot already within the distance
    /// tolerance but the camera heading still off by more than the angle tolerance.
    held_ticks: usize,
    /// True camera world-heading error when the follower moved past waypoint 1, rad.
    error_at_advance: f64,
    /// True base yaw and joint angle then, rad.
    theta_at_advance: f64,
    gamma_at_advance: f64,
    reached_end: bool,
}

fn run(scenario: Scenario) -> Hold {
    let config = Config::default_for(scenario);
    let mut node = ControlNode::new(&config, [0.0; 3], 0.0).unwrap();
    let mut plant = ExactPlant::new(&config, [0.0; 3], 0.0);
    let mut batch = SensorBatch::with_capacity(64);
    let plan = plan();
    let tolerance = config.nmpc.dist_tolerance;
    let angle_tolerance = config.nmpc.angle_tolerance;
    let mut hold = Hold {
        held_ticks: 0,
        error_at_advance: f64::NAN,
        theta_at_advance: f64::NAN,
        gamma_at_advance: f64::NAN,
        reached_end: false,
    };
    let mut index = 0;
    for tick in 1..=2000u64 {
        let now = tick * PERIOD_NS;
        batch.clear();
        plant.advance_to(now, &mut batch);
        let truth = plant.state();
        // An empty obstacle list at 10 Hz, as the planner sends in open space: the watchdog stops
        // a robot on a plan whose obstacle list goes stale.
        let mut obstacles = <Obstacles as bytemuck::Zeroable>::zeroed();
        obstacles.header = Header {
            stamp_ns: now,
            seq: tick,
        };
        let inputs = ControlInputs {
            imu_base: &batch.imu_base,
            imu_camera: &batch.imu_camera,
            wheel_encoders: &batch.wheel_encoders,
            camera_encoder: &batch.camera_encoder,
            icp_odometry: &[],
            loc_fix: &[],
            plan: (tick == 1).then_some(&plan),
            headings: None,
            obstacles: tick.is_multiple_of(10).then_some(&obstacles),
        };
        let out = *node.step(now, &inputs, &SolveBudget::default());
        plant.apply(&out.command);
        let [x, y, theta] = truth.pose;
        let camera_error = wrap(theta + truth.camera_angle - HEADING).abs();
        let near_wp1 = (x - 1.0).hypot(y) < tolerance;
        let now_index = out.status.waypoint_index;
        if now_index == 1 && near_wp1 && camera_error > angle_tolerance {
            hold.held_ticks += 1;
        }
        if index == 1 && now_index == 2 {
            hold.error_at_advance = camera_error;
            hold.theta_at_advance = theta;
            hold.gamma_at_advance = truth.camera_angle;
        }
        index = now_index;
        if out.status.state == ControlState::Reached as u32 {
            hold.reached_end = true;
            break;
        }
    }
    hold
}

/// The follower's own test is on its estimate; the truth may differ by the estimation error.
const ESTIMATE_SLACK: f64 = 0.03;

fn assert_held(scenario: Scenario, hold: &Hold) {
    assert!(hold.reached_end, "{scenario:?}: the plan was not finished");
    // The robot arrives (0.5 m at up to 1 m/s) before the camera has turned 2.8 rad (at most
    // 1 rad/s): the follower must wait there, not pass through.
    assert!(
        hold.held_ticks >= 10,
        "{scenario:?}: waypoint 1 was held for {} ticks only",
        hold.held_ticks
    );
    assert!(
        hold.error_at_advance < 0.1 + ESTIMATE_SLACK,
        "{scenario:?}: advanced with the camera {} rad off",
        hold.error_at_advance
    );
}

#[test]
fn in_a_the_base_turns_to_the_heading_before_the_waypoint_is_left() {
    let hold = run(Scenario::A);
    assert_held(Scenario::A, &hold);
    // The camera is locked: the whole turn is the base's.
    assert!(
        hold.gamma_at_advance.abs() < 0.01,
        "{}",
        hold.gamma_at_advance
    );
    assert!(
        (hold.theta_at_advance - HEADING).abs() < 0.15,
        "{}",
        hold.theta_at_advance
    );
}

#[test]
fn in_oc_the_camera_turns_and_in_hh_it_takes_part() {
    let hold = run(Scenario::Oc);
    assert_held(Scenario::Oc, &hold);
    // The base cannot turn: the whole turn is the camera joint's.
    assert!(
        hold.theta_at_advance.abs() < 0.01,
        "{}",
        hold.theta_at_advance
    );
    assert!(
        (hold.gamma_at_advance - HEADING).abs() < 0.15,
        "{}",
        hold.gamma_at_advance
    );
    let hold = run(Scenario::Hh);
    assert_held(Scenario::Hh, &hold);
    // Both may turn, at equal rate weights: the camera carries a good part of it.
    assert!(hold.gamma_at_advance > 0.3, "{}", hold.gamma_at_advance);
}
