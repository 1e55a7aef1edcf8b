//! Same seed, configuration and commands ⇒ bit-identical sensor streams; another seed ⇒ other
//! noise (and another texture).

mod common;

use model::config::Config;
use model::world::World;
use nalgebra::Vector3;
use publishers::Header;
use publishers::Message;
use publishers::msg::control::MotorCommand;
use sim_bridge::{STEP_NS, SimNode, SimTick};

/// The bytes of every message of a tick, tagged by topic.
fn bytes(tick: &SimTick<'_>) -> Vec<(u8, Vec<u8>)> {
    let mut out = Vec::new();
    let mut put = |tag: u8, b: Option<&[u8]>| {
        if let Some(b) = b {
            out.push((tag, b.to_vec()));
        }
    };
    put(0, tick.imu_base.map(Message::as_bytes));
    put(1, tick.imu_camera.map(Message::as_bytes));
    put(2, tick.wheel_encoders.map(Message::as_bytes));
    put(3, tick.camera_encoder.map(Message::as_bytes));
    put(4, tick.scan.map(Message::as_bytes));
    put(5, tick.camera.map(Message::as_bytes));
    put(6, tick.ground_truth.map(Message::as_bytes));
    out
}

/// The command of step `n` (every 10 ms): a slowly changing twist and camera rate.
fn command(node: &SimNode, n: u64) -> Option<MotorCommand> {
    (n % 10 == 1).then(|| {
        let t = n as f64 * 1e-3;
        let twist = Vector3::new(
            0.3 * (0.4 * t).sin(),
            0.2 * (0.3 * t).cos(),
            0.5 * (0.2 * t).sin(),
        );
        let rates = node
            .plant()
            .kinematics()
            .motor_rates(&twist, 0.8 * (0.5 * t).sin());
        MotorCommand {
            header: Header {
                stamp_ns: n * STEP_NS,
                seq: n,
            },
            wheel_rates: rates.wheels,
            joint_rate: rates.joint,
            source_stamp_ns: 0,
        }
    })
}

/// Runs two nodes side by side for `seconds`; returns (ticks compared, messages that differed).
fn side_by_side(world: &World, seeds: (u64, u64), seconds: f64) -> (usize, usize, usize) {
    let config = Config::default();
    let start = world.start_pose(None).unwrap();
    let mut a = SimNode::new(&config, world, start, seeds.0).unwrap();
    let mut b = SimNode::new(&config, world, start, seeds.1).unwrap();
    let (mut messages, mut differ, mut imu_differ) = (0, 0, 0);
    for n in 1..=(seconds * 1000.0) as u64 {
        let (ca, cb) = (command(&a, n), command(&b, n));
        let ta = bytes(&a.step(n * STEP_NS, ca.as_ref()).unwrap());
        let tb = bytes(&b.step(n * STEP_NS, cb.as_ref()).unwrap());
        assert_eq!(
            ta.len(),
            tb.len(),
            "the same messages are due at the same steps"
        );
        for ((tag, x), (tag_b, y)) in ta.iter().zip(&tb) {
            assert_eq!(tag, tag_b);
            messages += 1;
            if x != y {
                differ += 1;
                imu_differ += usize::from(*tag <= 1);
            }
        }
    }
    assert_eq!(a.counters().commands_accepted, (seconds * 100.0) as u64);
    (messages, differ, imu_differ)
}

#[test]
fn the_same_seed_gives_bit_identical_streams() {
    for name in ["apartment", "bistro_people"] {
        let world = World::load(name).unwrap();
        let (messages, differ, _) = side_by_side(&world, (42, 42), 30.0);
        assert!(
            messages > 30 * (2 * 150 + 2 * 100 + 10 + 15 + 100) - 10,
            "{messages}"
        );
        assert_eq!(differ, 0, "{name}");
    }
}

#[test]
fn another_seed_gives_other_noise() {
    let world = World::load("apartment").unwrap();
    let (messages, differ, imu_differ) = side_by_side(&world, (1, 2), 5.0);
    // Every IMU sample differs; so does most else once slip moves the robot differently (encoder
    // counts can agree where the noise stays within a tick).
    assert_eq!(imu_differ, 2 * 750, "{imu_differ}");
    assert!(differ * 4 > messages * 3, "{differ} of {messages}");
    let config = Config::default();
    let start = world.start_pose(None).unwrap();
    let a = SimNode::new(&config, &world, start, 1).unwrap();
    let b = SimNode::new(&config, &world, start, 2).unwrap();
    assert_ne!(a.texture().features(), b.texture().features());
}
