//! The safety layer in a closed loop (DESIGN §4): the control loop, stepped in lockstep at
//! simulated time with an exact plant, is sent to a goal behind a wall at full speed with the
//! NMPC's own obstacle handling switched off (q_obs 0, min_dist 1 cm), so only the safety layer
//! stands between the robot and the wall. With it the true disc never touches the wall and the
//! recording replays bit-identically; without it the same scene ends in contact.

use model::config::Config;
use publishers::Header;
use publishers::msg::control::MotorCommand;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::imu::Imu;
use publishers::msg::localization::LocFix;
use publishers::msg::plan::{MAX_OBSTACLES, Obstacle, Obstacles, Plan, Waypoint};
use publishers::recorder::{RecordingEnd, read_recording};
use publishers::topic;
use publishers::transport::local::LocalTransport;
use publishers::transport::{Publisher, RunId, Subscriber, Transport};
use rt_core::executive::{
    ControlLoop, DEFAULT_RING_BYTES, RecordedClock, RecordingInfo, TickRecorder,
};
use rt_core::harness::{ExactPlant, SensorBatch};
use rt_core::node::ControlNode;
use rt_core::replay::{ReplayOptions, replay};

/// The wall: the line x = WALL_X, from y = −1 to 1 m, a point every 5 cm (a scan's spacing).
const WALL_X: f64 = 1.5;
/// The goal, behind the wall.
const GOAL: [f64; 2] = [3.0, 0.0];
const TICKS: u64 = 600;
const PERIOD_NS: u64 = 10_000_000;
const PLANNER_PERIOD_NS: u64 = 100_000_000;
const FIX_PERIOD_NS: u64 = 1_000_000_000;

fn wall() -> Vec<[f64; 2]> {
    (0..=40).map(|i| [WALL_X, -1.0 + 0.05 * i as f64]).collect()
}

/// The wall points nearest `xy`, as the planner sends the nearest scan points.
fn obstacles(header: Header, xy: [f64; 2]) -> Obstacles {
    let mut pts = wall();
    pts.sort_by(|a, b| {
        let d = |p: &[f64; 2]| (p[0] - xy[0]).hypot(p[1] - xy[1]);
        d(a).total_cmp(&d(b))
    });
    let mut m: Obstacles = bytemuck::Zeroable::zeroed();
    m.header = header;
    for (slot, p) in m.obstacles.iter_mut().zip(&pts) {
        *slot = Obstacle {
            position: *p,
            velocity: [0.0; 2],
            tracked: 0,
            reserved: 0,
        };
    }
    m.count = MAX_OBSTACLES.min(pts.len()) as u32;
    m
}

fn config(safety: bool) -> Config {
    let mut c = Config::default();
    c.rt.safety.enabled = safety;
    c.nmpc.q_obs = 0.0;
    c.nmpc.min_dist = 0.01;
    c.nmpc.obstacle_discard_dist = 0.005;
    c
}

struct Run {
    /// Largest x the robot's true centre reached.
    max_x: f64,
    /// Ticks on which the true disc overlapped the wall.
    contact_ticks: u64,
    totals: rt_core::safety::Totals,
    recording: Vec<u8>,
}

fn drive(safety: bool) -> Run {
    let config = config(safety);
    let radius = config.robot.footprint_radius;
    let start = [0.0, 0.0, 0.0];
    let transport = LocalTransport::new(&RunId::new("safety-wall").unwrap());
    let dir = std::env::temp_dir().join(format!(
        "swivel-safety-wall-{}-{safety}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("control.mcap");
    let info = RecordingInfo::new(&config, RecordedClock::Simulated, start, 0.0, 0);
    let (recorder, handle) = TickRecorder::start(&path, DEFAULT_RING_BYTES, &info).unwrap();
    let node = ControlNode::new(&config, start, 0.0).unwrap();
    let mut control = ControlLoop::new(&config, node, &transport, Some(recorder)).unwrap();
    control.set_lossless_recording(true);
    control.set_keyframe_interval(100);

    let mut imu_base = transport.publisher(topic::IMU_BASE).unwrap();
    let mut imu_camera = transport.publisher(topic::IMU_CAMERA).unwrap();
    let mut wheels = transport.publisher(topic::ENCODERS_WHEELS).unwrap();
    let mut camera = transport.publisher(topic::ENCODERS_CAMERA).unwrap();
    let mut plan_pub = transport.publisher(topic::PLAN).unwrap();
    let mut obstacles_pub = transport.publisher(topic::OBSTACLES).unwrap();
    let mut fix_pub = transport.publisher(topic::LOC_FIX).unwrap();
    let mut commands = transport.subscriber(topic::CMD_MOTORS).unwrap();

    let mut plan: Plan = bytemuck::Zeroable::zeroed();
    plan.plan_id = 1;
    plan.count = 1;
    plan.waypoints[0] = Waypoint {
        position: GOAL,
        heading: 0.0,
        must_reach_heading: 1,
        reserved: 0,
    };
    let mut plant = ExactPlant::new(&config, start, 0.0);
    let mut batch = SensorBatch::with_capacity(64);
    let (mut max_x, mut contact_ticks) = (f64::NEG_INFINITY, 0);
    let mut planner_seq = 0;
    for k in 1..=TICKS {
        let now = k * PERIOD_NS;
        batch.clear();
        plant.advance_to(now, &mut batch);
        let truth = plant.state();
        max_x = max_x.max(truth.pose[0]);
        // The true disc against the wall segment (the robot stays within |y| < 1).
        if truth.pose[0] + radius > WALL_X {
            contact_ticks += 1;
        }
        batch
            .imu_base
            .iter()
            .for_each(|m: &Imu| imu_base.send(m).unwrap());
        batch
            .imu_camera
            .iter()
            .for_each(|m: &Imu| imu_camera.send(m).unwrap());
        batch
            .wheel_encoders
            .iter()
            .for_each(|m: &WheelEncoders| wheels.send(m).unwrap());
        batch
            .camera_encoder
            .iter()
            .for_each(|m: &CameraEncoder| camera.send(m).unwrap());
        let xy = [truth.pose[0], truth.pose[1]];
        if k == 1 {
            plan.header = Header {
                stamp_ns: now,
                seq: 1,
            };
            plan_pub.send(&plan).unwrap();
        }
        if (now - PERIOD_NS).is_multiple_of(PLANNER_PERIOD_NS) {
            planner_seq += 1;
            let header = Header {
                stamp_ns: now,
                seq: planner_seq,
            };
            let mut m = obstacles(header, xy);
            // In the world frame the fixes pull the estimate to: the frame after every fix sent
            // so far, this tick's included (the node fuses it first).
            m.fixes = (now / FIX_PERIOD_NS) as u32;
            obstacles_pub.send(&m).unwrap();
        }
        if now.is_multiple_of(FIX_PERIOD_NS) {
            let fix = LocFix {
                header: Header {
                    stamp_ns: now,
                    seq: now / FIX_PERIOD_NS,
                },
                position: xy,
                position_cov: [4e-4, 0.0, 0.0, 4e-4],
            };
            fix_pub.send(&fix).unwrap();
        }
        plan_pub.update_connections().unwrap();
        obstacles_pub.update_connections().unwrap();
        control.step_simulated(now);
        let cmd: Option<MotorCommand> = commands.latest().unwrap();
        if let Some(cmd) = cmd {
            plant.apply(&cmd);
        }
    }
    let totals = control.node().totals();
    eprintln!("safety {safety}: max x {max_x:.3} m, {contact_ticks} contact ticks, {totals:?}");
    drop(control);
    handle.finish().unwrap();
    let recording = std::fs::read(&path).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    Run {
        max_x,
        contact_ticks,
        totals,
        recording,
    }
}

#[test]
fn a_robot_driven_at_a_wall_stops_without_contact_and_replays_bit_identically() {
    let run = drive(true);
    let radius = Config::default().robot.footprint_radius;
    assert_eq!(
        run.contact_ticks,
        0,
        "the disc reached x = {:.3} (wall at {WALL_X})",
        run.max_x + radius
    );
    // It did drive up to the wall (stopping far short would prove nothing) ...
    assert!(
        run.max_x + radius > WALL_X - 0.1,
        "stopped at x = {:.3}",
        run.max_x
    );
    // ... and the layer is what stopped it.
    assert!(run.totals.safety_scaled + run.totals.safety_stopped > 0);
    assert_eq!(run.totals.command_ticks, TICKS);

    let r = read_recording(&run.recording);
    assert_eq!(r.end, RecordingEnd::Complete);
    let outcome = replay(&r.messages, ReplayOptions::default()).unwrap();
    assert_eq!(outcome.divergence, None);
    assert_eq!(outcome.ticks, TICKS);
    assert!(outcome.keyframes_matched >= 5);
}

#[test]
fn without_the_safety_layer_the_same_scene_makes_contact() {
    let run = drive(false);
    assert!(run.contact_ticks > 0, "max x {:.3}", run.max_x);
    assert_eq!(run.totals.safety_scaled + run.totals.safety_stopped, 0);
}
