//! `SimNode::step` allocates nothing after warm-up (DESIGN §10), whatever the sensors produce.

use model::config::Config;
use model::world::World;
use nalgebra::Vector3;
use publishers::Header;
use publishers::msg::control::MotorCommand;
use sim_bridge::{STEP_NS, SimNode};
use test_support::alloc::{CountingAllocator, this_thread};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn stepping_allocates_nothing_after_warm_up() {
    for name in ["apartment", "bistro_people"] {
        let world = World::load(name).unwrap();
        let config = Config::default();
        let start = world.start_pose(None).unwrap();
        let mut node = SimNode::new(&config, &world, start, 7).unwrap();
        let kinematics = *node.plant().kinematics();
        let run = |node: &mut SimNode, from: u64, to: u64| {
            let mut features = 0;
            for n in from..to {
                let command = (n % 10 == 0).then(|| {
                    let t = n as f64 * 1e-3;
                    let twist = Vector3::new(0.2 * (0.3 * t).sin(), 0.1, 0.4 * (0.2 * t).cos());
                    let rates = kinematics.motor_rates(&twist, 0.9 * (0.7 * t).sin());
                    // Now and then a bad command, which is rejected and counted.
                    let wheel_rates = if n % 370 == 0 {
                        [f64::NAN; 3]
                    } else {
                        rates.wheels
                    };
                    MotorCommand {
                        header: Header {
                            stamp_ns: n * STEP_NS,
                            seq: n,
                        },
                        wheel_rates,
                        joint_rate: rates.joint,
                        source_stamp_ns: 0,
                    }
                });
                let tick = node.step(n * STEP_NS, command.as_ref()).unwrap();
                features += tick.camera.map_or(0, |f| f.feature_count as u64);
            }
            features
        };
        run(&mut node, 1, 2001);
        let before = this_thread().allocations;
        let features = run(&mut node, 2001, 32_001);
        assert_eq!(this_thread().allocations - before, 0, "{name}");
        assert!(features > 0, "{name}");
        assert!(node.counters().commands_invalid > 0);
        // The counter counts.
        let before = this_thread().allocations;
        drop(std::hint::black_box(vec![1u8; 16]));
        assert_eq!(this_thread().allocations - before, 1);
    }
}
