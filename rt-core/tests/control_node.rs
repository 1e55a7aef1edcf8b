//! The control node end to end against the exact plant: it follows the course, it is bit-for-bit
//! deterministic, its watchdogs stop the motors, and bad input is rejected and counted.

use model::config::{Config, Scenario};
use publishers::Message;
use publishers::msg::control::ControlState;
use publishers::msg::localization::IcpOdometry;
use rt_core::harness::{ClosedLoop, Course, ExactPlant, SensorBatch};
use rt_core::nmpc::SolveBudget;
use rt_core::node::{ControlInputs, ControlNode, ControlOutputs};

const TICK: u64 = 10_000_000;
const UNLIMITED: SolveBudget = SolveBudget {
    max_ipm_iterations: None,
    wall: None,
    replays_deadline: false,
};

fn all_valid(o: &ControlOutputs) {
    assert_eq!(o.command.validate(), Ok(()));
    assert_eq!(o.state.validate(), Ok(()));
    assert_eq!(o.status.validate(), Ok(()));
    if let Some(d) = &o.diagnostics {
        assert_eq!(d.validate(), Ok(()));
    }
}

#[test]
fn follows_the_course_between_the_posts() {
    let config = Config::default_for(Scenario::Hh);
    let mut lp = ClosedLoop::new(&config, Course::standard(), 2).unwrap();
    let posts = lp.course().posts().to_vec();
    let mut closest = f64::INFINITY;
    let mut worst_estimate: f64 = 0.0;
    let mut index = 0;
    for _ in 0..4000 {
        let r = lp.tick(&UNLIMITED);
        all_valid(&r.outputs);
        let [x, y, _] = r.plant.pose;
        for p in &posts {
            closest = closest.min((p[0] - x).hypot(p[1] - y));
        }
        let est = r.outputs.state.robot_pose;
        worst_estimate = worst_estimate.max((est[0] - x).hypot(est[1] - y));
        index = r.outputs.status.waypoint_index;
    }
    // 40 s at up to 1 m/s, stopping at every waypoint 2 m apart: at least the first lap's 10.
    assert!(index >= 10, "reached only waypoint {index}");
    assert!(closest > 0.2, "came within {closest} m of a post");
    // Noise-free sensors: the estimate drifts only by encoder quantisation.
    assert!(worst_estimate < 0.15, "estimate off by {worst_estimate} m");
    assert_eq!(lp.node().counters().rejected, 0);
}

#[test]
fn the_same_inputs_give_bit_identical_outputs() {
    let config = Config::default_for(Scenario::Hh);
    let run = || {
        let mut lp = ClosedLoop::new(&config, Course::standard(), 1).unwrap();
        let mut bytes = Vec::new();
        for _ in 0..600 {
            let r = lp.tick(&UNLIMITED);
            bytes.extend_from_slice(r.outputs.command.as_bytes());
            bytes.extend_from_slice(r.outputs.state.as_bytes());
            bytes.extend_from_slice(r.outputs.status.as_bytes());
        }
        bytes
    };
    let (a, b) = (run(), run());
    assert_eq!(a.len(), b.len());
    assert!(a == b, "two identical runs differ");
}

/// The node fed by the exact plant, with a hook to tamper with each tick's sensor batch.
struct Rig {
    node: ControlNode,
    plant: ExactPlant,
    batch: SensorBatch,
    course: Course,
    now: u64,
    seq: u64,
}

impl Rig {
    fn new(scenario: Scenario) -> Self {
        let config = Config::default_for(scenario);
        let course = Course::standard();
        let start = course.start_pose();
        Self {
            node: ControlNode::new(&config, start, 0.0).unwrap(),
            plant: ExactPlant::new(&config, start, 0.0),
            batch: SensorBatch::with_capacity(64),
            course,
            now: 0,
            seq: 0,
        }
    }

    fn tick(&mut self, with_plan: bool, tamper: impl FnOnce(&mut SensorBatch)) -> ControlOutputs {
        self.now += TICK;
        self.seq += 1;
        self.batch.clear();
        self.plant.advance_to(self.now, &mut self.batch);
        tamper(&mut self.batch);
        let header = publishers::Header {
            stamp_ns: self.now,
            seq: self.seq,
        };
        let xy = [self.plant.state().pose[0], self.plant.state().pose[1]];
        let obstacles = self.course.obstacles(header, xy);
        let mut plan = self.course.plan(1, 1, 1.0);
        plan.header = header;
        let inputs = ControlInputs {
            imu_base: &self.batch.imu_base,
            imu_camera: &self.batch.imu_camera,
            wheel_encoders: &self.batch.wheel_encoders,
            camera_encoder: &self.batch.camera_encoder,
            plan: with_plan.then_some(&plan),
            obstacles: Some(&obstacles),
            ..Default::default()
        };
        let out = *self.node.step(self.now, &inputs, &UNLIMITED);
        self.plant.apply(&out.command);
        out
    }
}

fn moving(o: &ControlOutputs) -> bool {
    o.command.wheel_rates.iter().any(|w| w.abs() > 1e-9) || o.command.joint_rate.abs() > 1e-9
}

#[test]
fn without_a_plan_it_waits_and_holds_still() {
    let mut rig = Rig::new(Scenario::Hh);
    for _ in 0..50 {
        let o = rig.tick(false, |_| {});
        assert_eq!(o.status.state, ControlState::Waiting as u32);
        assert!(!moving(&o));
        all_valid(&o);
    }
}

#[test]
fn stale_wheel_encoders_stop_the_motors_until_they_return() {
    let mut rig = Rig::new(Scenario::Hh);
    let mut o = rig.tick(true, |_| {});
    for _ in 0..100 {
        o = rig.tick(true, |_| {});
    }
    assert!(moving(&o), "should be driving after 1 s");
    let stale_before = rig.node.counters().stale_ticks;
    // Encoders go silent: within the 50 ms limit (+ one tick) the command must be zero.
    let mut stopped_after = None;
    for k in 0..20 {
        o = rig.tick(true, |b| b.wheel_encoders.clear());
        if !moving(&o) && stopped_after.is_none() {
            stopped_after = Some(k);
        }
    }
    let k = stopped_after.expect("never stopped");
    assert!(k <= 6, "stopped only after {k} ticks");
    assert!(!moving(&o));
    assert_eq!(o.status.state, ControlState::Invalid as u32);
    assert!(rig.node.counters().stale_ticks > stale_before);
    for _ in 0..30 {
        o = rig.tick(true, |_| {});
    }
    assert!(moving(&o), "should drive again once the encoders are back");
}

#[test]
fn bad_measurements_are_rejected_counted_and_never_reach_the_filters() {
    let mut rig = Rig::new(Scenario::Hh);
    for _ in 0..100 {
        rig.tick(true, |_| {});
    }
    let before = rig.node.counters().rejected;
    // 1: a NaN gyro.
    rig.tick(true, |b| b.imu_base[0].gyro[2] = f64::NAN);
    // 2: an infinite acceleration on the camera IMU.
    rig.tick(true, |b| b.imu_camera[0].accel[0] = f64::INFINITY);
    // 3: a wheel-encoder stamp going backwards within its stream.
    rig.tick(true, |b| {
        let mut old = b.wheel_encoders[0];
        old.header.stamp_ns -= 50 * TICK;
        b.wheel_encoders.push(old);
    });
    // 4: a stamp from the future.
    rig.tick(true, |b| b.imu_base[0].header.stamp_ns += 10 * TICK);
    assert_eq!(rig.node.counters().rejected - before, 4);

    // 5: an ICP twist with a negative covariance, through the ICP input.
    let now = rig.now + TICK;
    let mut icp: IcpOdometry = bytemuck::Zeroable::zeroed();
    icp.header.stamp_ns = now - TICK;
    icp.twist_cov = [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    icp.interval = 0.1;
    let out = *rig.node.step(
        now,
        &ControlInputs {
            icp_odometry: std::slice::from_ref(&icp),
            ..Default::default()
        },
        &UNLIMITED,
    );
    assert_eq!(rig.node.counters().rejected - before, 5);
    all_valid(&out);
    for v in out.state.robot_pose.iter().chain(&out.state.robot_pose_cov) {
        assert!(v.is_finite());
    }
}

/// Issue 18 item 3: 10⁹ ticks added to two wheel-encoder samples (and one camera-joint sample)
/// once made the pose jump to 10⁷ m and left the node INVALID for good. The steps are outliers no
/// wheel can make: dropped, counted in the diagnostics, and the run goes on as if they were not.
#[test]
fn glitched_encoder_counts_are_dropped_and_the_run_drives_on() {
    let mut clean = Rig::new(Scenario::Hh);
    let mut glitched = Rig::new(Scenario::Hh);
    for _ in 0..150 {
        clean.tick(true, |_| {});
        glitched.tick(true, |_| {});
    }
    let (mut a, mut b) = (clean.tick(true, |_| {}), glitched.tick(true, |_| {}));
    for k in 0..300 {
        a = clean.tick(true, |_| {});
        b = glitched.tick(true, |batch| {
            if k == 10 || k == 11 {
                for m in &mut batch.wheel_encoders {
                    m.ticks[0] += 1_000_000_000;
                    m.ticks[2] -= 1_000_000_000;
                }
            }
            if k == 20 {
                for m in &mut batch.camera_encoder {
                    m.ticks += 1_000_000_000;
                }
            }
        });
        all_valid(&b);
        assert_ne!(b.status.state, ControlState::Invalid as u32, "tick {k}");
    }
    assert!(moving(&b), "the glitched run stopped");
    // One interval's twist less than the clean run: the estimate stays within millimetres.
    let d = (a.state.robot_pose[0] - b.state.robot_pose[0])
        .hypot(a.state.robot_pose[1] - b.state.robot_pose[1]);
    assert!(d < 0.01, "the glitches moved the estimate {d} m");
    assert!((a.state.camera_angle - b.state.camera_angle).abs() < 0.01);
    // Counted: at least the two wheel samples and the joint sample (each glitched sample also
    // spoils the step back from it).
    let rejected = |rig: &mut Rig| {
        // The diagnostics come once a second.
        (0..100)
            .find_map(|_| rig.tick(true, |_| {}).diagnostics)
            .unwrap()
            .rejected
    };
    let extra = rejected(&mut glitched) - rejected(&mut clean);
    assert!((3..=6).contains(&extra), "{extra} more rejects");
}
