//! The closed-loop timing harness: the control node against the [`ExactPlant`] on a [`Course`], in
//! lockstep at the control rate, timing the estimation and control halves of every tick. The
//! `nmpc-timing` bench and the latency suite's `nmpc` bench both run this; tests use it untimed.

use std::time::Instant;

use model::config::Config;
use publishers::Header;
use publishers::msg::control::MotorCommand;
use publishers::msg::localization::LocFix;
use publishers::msg::plan::{Headings, Obstacles, Plan};

use super::course::Course;
use super::plant::{ExactPlant, PlantState, SensorBatch};
use crate::nmpc::SolveBudget;
use crate::node::{ControlInputs, ControlNode, ControlNodeError, ControlOutputs};

/// Period of the planner-side messages (headings, obstacles) the harness publishes, ns (10 Hz).
const PLANNER_PERIOD_NS: u64 = 100_000_000;

/// Period of the position fixes the harness feeds in place of SLAM's loop closures, ns (1 Hz).
const FIX_PERIOD_NS: u64 = 1_000_000_000;

/// Standard deviation the fixes claim, m: what a good loop closure gives.
const FIX_SIGMA: f64 = 0.02;

/// One tick as the harness saw it.
#[derive(Debug, Clone, Copy)]
pub struct TickRecord {
    pub now_ns: u64,
    /// Wall time of the estimation half, ns (0 when untimed).
    pub estimate_ns: u64,
    /// Wall time of the control half (NMPC included), ns.
    pub control_ns: u64,
    /// The node's outputs.
    pub outputs: ControlOutputs,
    /// The plant after the tick's command was applied (before it acts).
    pub plant: PlantState,
}

/// Node + plant + course, stepped at the control rate.
pub struct ClosedLoop {
    node: ControlNode,
    plant: ExactPlant,
    course: Course,
    plan: Plan,
    plan_sent: bool,
    period_ns: u64,
    now_ns: u64,
    batch: SensorBatch,
    headings: Headings,
    obstacles: Obstacles,
    planner_seq: u64,
    next_planner_ns: u64,
    fix: LocFix,
    next_fix_ns: u64,
    timed: bool,
}

impl ClosedLoop {
    /// The loop for `config` on `course`, following `laps` laps of its route.
    pub fn new(config: &Config, course: Course, laps: usize) -> Result<Self, ControlNodeError> {
        let start = course.start_pose();
        let node = ControlNode::new(config, start, 0.0)?;
        let plant = ExactPlant::new(config, start, 0.0);
        let mut plan = course.plan(1, laps, 2.0);
        plan.header = Header {
            stamp_ns: 0,
            seq: 1,
        };
        Ok(Self {
            node,
            plant,
            course,
            plan,
            plan_sent: false,
            period_ns: (1e9 / config.rt.loop_rate_hz).round() as u64,
            now_ns: 0,
            batch: SensorBatch::with_capacity(64),
            headings: bytemuck::Zeroable::zeroed(),
            obstacles: bytemuck::Zeroable::zeroed(),
            planner_seq: 0,
            next_planner_ns: 0,
            fix: bytemuck::Zeroable::zeroed(),
            next_fix_ns: FIX_PERIOD_NS,
            timed: false,
        })
    }

    /// Measure wall time of each half-tick (off by default: tests stay clock-free).
    pub fn timed(mut self, on: bool) -> Self {
        self.timed = on;
        self
    }

    pub fn node(&self) -> &ControlNode {
        &self.node
    }

    pub fn plant(&self) -> &ExactPlant {
        &self.plant
    }

    pub fn course(&self) -> &Course {
        &self.course
    }

    /// Runs one tick and returns what happened.
    pub fn tick(&mut self, budget: &SolveBudget) -> TickRecord {
        self.now_ns += self.period_ns;
        let now = self.now_ns;
        self.batch.clear();
        self.plant.advance_to(now, &mut self.batch);
        let truth = self.plant.state();
        let planner_due = now >= self.next_planner_ns;
        if planner_due {
            self.next_planner_ns = now + PLANNER_PERIOD_NS;
            self.planner_seq += 1;
            let header = Header {
                stamp_ns: now,
                seq: self.planner_seq,
            };
            // The planner sees the world through its own estimate; the harness uses the truth,
            // which is what a perfect map would give.
            let xy = [truth.pose[0], truth.pose[1]];
            self.obstacles = self.course.obstacles(header, xy);
            self.headings = self.course.headings(header, xy);
        }
        // Without SLAM the odometry-only pose covariance grows without bound, and the node pulls
        // obstacles towards the robot by it (the reference's covariance radius): the planner's
        // loop-closure fixes are what bound it in a real run, so the harness sends true positions.
        let fix_due = now >= self.next_fix_ns;
        if fix_due {
            self.next_fix_ns = now + FIX_PERIOD_NS;
            self.fix.header = Header {
                stamp_ns: now,
                seq: self.fix.header.seq + 1,
            };
            self.fix.position = [truth.pose[0], truth.pose[1]];
            self.fix.position_cov = [FIX_SIGMA * FIX_SIGMA, 0.0, 0.0, FIX_SIGMA * FIX_SIGMA];
        }
        let inputs = ControlInputs {
            imu_base: &self.batch.imu_base,
            imu_camera: &self.batch.imu_camera,
            wheel_encoders: &self.batch.wheel_encoders,
            camera_encoder: &self.batch.camera_encoder,
            icp_odometry: &[],
            loc_fix: if fix_due {
                std::slice::from_ref(&self.fix)
            } else {
                &[]
            },
            plan: (!self.plan_sent).then_some(&self.plan),
            headings: planner_due.then_some(&self.headings),
            obstacles: planner_due.then_some(&self.obstacles),
        };
        self.plan_sent = true;
        let (estimate_ns, control_ns, outputs) = if self.timed {
            let t0 = Instant::now();
            self.node.estimate(now, &inputs);
            let t1 = Instant::now();
            let out = *self.node.control(now, budget);
            let t2 = Instant::now();
            (
                (t1 - t0).as_nanos() as u64,
                (t2 - t1).as_nanos() as u64,
                out,
            )
        } else {
            (0, 0, *self.node.step(now, &inputs, budget))
        };
        self.plant.apply(&outputs.command);
        TickRecord {
            now_ns: now,
            estimate_ns,
            control_ns,
            outputs,
            plant: truth,
        }
    }

    /// Sends a motor command straight to the plant (fault injection in tests).
    pub fn override_command(&mut self, command: &MotorCommand) {
        self.plant.apply(command);
    }
}
