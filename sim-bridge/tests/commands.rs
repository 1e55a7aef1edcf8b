//! Motor commands: the watchdog stops the robot 100 ms after the last valid command; NaN, ±∞ and
//! rates beyond the message's range or the robot's wheel-rate limit are rejected and counted, the
//! last valid command staying in force; repeats do not feed the watchdog; steps must be 1 ms apart.

mod common;

use common::{Driver, noise_free, pose, room};
use publishers::msg::control::MotorCommand;
use sim_bridge::{STEP_NS, SimNode, StepError};

fn node() -> Driver {
    let node = SimNode::new(&noise_free(), &room(6.0, 4.0, ""), pose(3.0, 2.0, 0.0), 1).unwrap();
    Driver::new(node)
}

fn step(d: &mut Driver, command: Option<&MotorCommand>) {
    d.step += 1;
    let now = d.now();
    d.node.step(now, command).unwrap();
}

#[test]
fn the_watchdog_stops_the_robot_100_ms_after_the_last_valid_command() {
    let mut d = node();
    let go = d.command([2.0, -2.0, 1.0], 0.5);
    step(&mut d, Some(&go));
    for k in 1..100 {
        step(&mut d, None);
        assert_eq!(d.node.command_in_force().wheels, go.wheel_rates, "step {k}");
    }
    assert_eq!(d.node.counters().watchdog_stops, 0);
    let moving = d.node.plant().wheel_rates();
    assert!((moving[0] - 2.0).abs() < 0.1, "{moving:?}");
    // 100 ms after the command: zero set-points, counted once however long it lasts.
    step(&mut d, None);
    assert_eq!(d.node.command_in_force().wheels, [0.0; 3]);
    assert_eq!(d.node.command_in_force().joint, 0.0);
    for _ in 0..500 {
        step(&mut d, None);
    }
    assert_eq!(d.node.counters().watchdog_stops, 1);
    assert!(d.node.plant().wheel_rates().iter().all(|w| w.abs() < 1e-3));
    assert_eq!(d.node.plant().joint().rate(), 0.0);
    // A new command restarts the robot.
    let again = d.command([1.0, 1.0, 1.0], 0.0);
    step(&mut d, Some(&again));
    assert_eq!(d.node.command_in_force().wheels, again.wheel_rates);
    assert_eq!(d.node.counters().commands_accepted, 2);
}

#[test]
fn bad_commands_are_rejected_counted_and_the_last_valid_one_kept() {
    let mut d = node();
    let good = d.command([3.0, -1.0, 0.5], 0.2);
    step(&mut d, Some(&good));
    let cases = [
        ([f64::NAN, 0.0, 0.0], 0.0, "nan wheel"),
        ([0.0, f64::INFINITY, 0.0], 0.0, "inf wheel"),
        ([0.0, 0.0, 0.0], f64::NAN, "nan joint"),
        ([700.0, 0.0, 0.0], 0.0, "beyond the message's range"),
        ([0.0, 0.0, 0.0], 60.0, "joint beyond the message's range"),
    ];
    for (i, (wheels, joint, what)) in cases.into_iter().enumerate() {
        let bad = d.command(wheels, joint);
        step(&mut d, Some(&bad));
        assert_eq!(d.node.counters().commands_invalid, i as u64 + 1, "{what}");
        assert_eq!(d.node.command_in_force().wheels, good.wheel_rates, "{what}");
    }
    // Valid as a message, but beyond robot.wheel_rate_limit (40 rad/s).
    let limit = noise_free().robot.wheel_rate_limit;
    let fast = d.command([0.0, -(limit + 1.0), 0.0], 0.0);
    step(&mut d, Some(&fast));
    assert_eq!(d.node.counters().commands_over_limit, 1);
    assert_eq!(d.node.command_in_force().wheels, good.wheel_rates);
    let at_limit = d.command([limit, -limit, 0.0], 0.0);
    step(&mut d, Some(&at_limit));
    assert_eq!(d.node.command_in_force().wheels, at_limit.wheel_rates);
    // Rejections do not feed the watchdog: 100 ms after the last *valid* command it fires.
    for _ in 0..99 {
        let bad = d.command([f64::NAN; 3], 0.0);
        step(&mut d, Some(&bad));
    }
    assert_eq!(d.node.command_in_force().wheels, at_limit.wheel_rates);
    let bad = d.command([f64::NAN; 3], 0.0);
    step(&mut d, Some(&bad));
    assert_eq!(d.node.command_in_force().wheels, [0.0; 3]);
    assert_eq!(d.node.counters().watchdog_stops, 1);
    assert_eq!(d.node.counters().commands_accepted, 2);
}

#[test]
fn a_command_handed_again_is_not_new() {
    let mut d = node();
    let go = d.command([1.0, 1.0, 1.0], 0.0);
    for _ in 0..150 {
        step(&mut d, Some(&go));
    }
    let c = d.node.counters();
    assert_eq!((c.commands_accepted, c.commands_repeated), (1, 149));
    assert_eq!(c.watchdog_stops, 1);
    assert_eq!(d.node.command_in_force().wheels, [0.0; 3]);
}

#[test]
fn steps_must_be_exactly_one_millisecond_apart() {
    let mut d = node();
    let err = d.node.step(2 * STEP_NS, None).unwrap_err();
    assert_eq!(
        err,
        StepError {
            now_ns: 0,
            expected_ns: STEP_NS,
            got_ns: 2 * STEP_NS
        }
    );
    assert_eq!(
        err.to_string(),
        "step to 2000000 ns refused: the simulator is at 0 ns and steps by exactly 1 ms (next \
         1000000 ns)"
    );
    step(&mut d, None);
    assert!(d.node.step(STEP_NS, None).is_err());
    assert!(d.node.step(0, None).is_err());
    assert_eq!(d.node.counters().steps, 1);
    step(&mut d, None);
    assert_eq!(d.node.now_ns(), 2 * STEP_NS);
    // A node may start at any time; the first step is 1 ms after it.
    let late = SimNode::new(&noise_free(), &room(6.0, 4.0, ""), pose(3.0, 2.0, 0.0), 1)
        .unwrap()
        .starting_at(5_000_000_000);
    let mut late = late;
    assert!(late.step(STEP_NS, None).is_err());
    let tick = late.step(5_000_000_000 + STEP_NS, None).unwrap();
    assert!(tick.imu_base.is_none());
    assert_eq!(late.ground_truth().header.stamp_ns, 5_001_000_000);
}
