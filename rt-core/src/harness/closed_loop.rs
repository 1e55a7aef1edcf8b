//! The closed-loop timing harness: the control node against the [`ExactPlant`] on a [`Course`], in
//! lockstep at the control rate, timing the estimation and control halves of every tick. The
//! `nmpc-timing` bench and the latency suite's `nmpc` bench both run this; tests use it untimed.

use std::time::Instant;

use model::config::Config;
use publishers::msg::control::MotorCommand;

use super::course::Course;
use super::planner_stand_in::PlannerStandIn;
use super::plant::{ExactPlant, PlantState, SensorBatch};
use crate::nmpc::SolveBudget;
use crate::node::{ControlInputs, ControlNode, ControlNodeError, ControlOutputs};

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
    planner: PlannerStandIn,
    period_ns: u64,
    now_ns: u64,
    batch: SensorBatch,
    timed: bool,
}

impl ClosedLoop {
    /// The loop for `config` on `course`, following `laps` laps of its route.
    pub fn new(config: &Config, course: Course, laps: usize) -> Result<Self, ControlNodeError> {
        let start = course.start_pose();
        let node = ControlNode::new(config, start, 0.0)?;
        let plant = ExactPlant::new(config, start, 0.0);
        Ok(Self {
            node,
            plant,
            planner: PlannerStandIn::new(course, laps),
            period_ns: (1e9 / config.rt.loop_rate_hz).round() as u64,
            now_ns: 0,
            batch: SensorBatch::with_capacity(64),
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
        self.planner.course()
    }

    /// Runs one tick and returns what happened.
    pub fn tick(&mut self, budget: &SolveBudget) -> TickRecord {
        self.now_ns += self.period_ns;
        let now = self.now_ns;
        self.batch.clear();
        self.plant.advance_to(now, &mut self.batch);
        let truth = self.plant.state();
        // The planner sees the world through its own estimate; the stand-in uses the truth,
        // which is what a perfect map would give.
        let planner = self.planner.step(now, now, [truth.pose[0], truth.pose[1]]);
        let inputs = ControlInputs {
            imu_base: &self.batch.imu_base,
            imu_camera: &self.batch.imu_camera,
            wheel_encoders: &self.batch.wheel_encoders,
            camera_encoder: &self.batch.camera_encoder,
            icp_odometry: &[],
            loc_fix: planner.fix.map_or(&[], std::slice::from_ref),
            plan: planner.plan,
            headings: planner.headings,
            obstacles: planner.obstacles,
        };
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
