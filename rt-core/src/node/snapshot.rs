//! The control node's state as bytes (a recording's keyframe): everything a tick changes, so that a
//! node built from the same configuration and given these bytes continues bit for bit as the
//! original did. What follows from the configuration alone (kinematics, limits, the NMPC's layout
//! and solver) is rebuilt, not stored.
//!
//! Saving writes into a caller's buffer and allocates nothing, so the real-time loop can take a
//! keyframe. The encoding is postcard's (serde): fixed-width little-endian floats, so every bit
//! survives.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::plan::{Headings, MAX_OBSTACLES, Obstacles, Plan};
use publishers::msg::state::State;

use super::fix_frames::FixFrames;
use super::pod_serde::{PodOwned, PodRef};
use super::{ControlCounters, ControlNode, ControlOutputs, NmpcInputCopy, inputs};
use crate::estimation::camera_ekf::CameraEkf;
use crate::estimation::camera_encoder::CameraEncoderRate;
use crate::estimation::imu_pairing::DifferentialImu;
use crate::estimation::robot_ekf::RobotEkf;
use crate::estimation::wheel_odometry::WheelOdometry;
use crate::follower::PlanFollower;
use crate::nmpc::{NmpcSolution, NmpcWarm, NmpcWarmRef, ObstaclePoint};
use crate::node::watchdog::Watchdog;
use crate::safety::Smoothness;

/// Why a snapshot could not be taken or restored.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum SnapshotError {
    #[error("the control node's state does not fit in {capacity} bytes")]
    TooLarge { capacity: usize },
    #[error("the snapshot cannot be decoded: {0}")]
    Decode(String),
    #[error("the snapshot was taken with a different NMPC horizon")]
    Horizon,
}

#[derive(Serialize)]
struct Saved<'a> {
    robot: &'a RobotEkf,
    camera: &'a CameraEkf,
    wheel_odometry: &'a WheelOdometry,
    camera_encoder: &'a CameraEncoderRate,
    differential_imu: &'a DifferentialImu,
    follower: &'a PlanFollower,
    nmpc: NmpcWarmRef<'a>,
    watchdog: &'a Watchdog,
    last_stamp: &'a [Option<u64>; inputs::STREAMS],
    headings: PodRef<'a, Headings>,
    obstacles: PodRef<'a, Obstacles>,
    fix_frames: &'a FixFrames,
    pending_plan: PodRef<'a, Plan>,
    has_pending_plan: bool,
    obstacle_buf: &'a [ObstaclePoint; MAX_OBSTACLES],
    last_input: &'a Option<NmpcInputCopy>,
    counters: &'a ControlCounters,
    smoothness: &'a Smoothness,
    seq: u64,
    next_diagnostics_ns: u64,
    command: PodRef<'a, MotorCommand>,
    state: PodRef<'a, State>,
    status: PodRef<'a, ControlStatus>,
    diagnostics: Option<PodRef<'a, Diagnostics>>,
    solve: &'a Option<NmpcSolution>,
    active_obstacles: usize,
}

#[derive(Deserialize)]
struct Loaded {
    robot: RobotEkf,
    camera: CameraEkf,
    wheel_odometry: WheelOdometry,
    camera_encoder: CameraEncoderRate,
    differential_imu: DifferentialImu,
    follower: PlanFollower,
    nmpc: NmpcWarm,
    watchdog: Watchdog,
    last_stamp: [Option<u64>; inputs::STREAMS],
    headings: PodOwned<Headings>,
    obstacles: PodOwned<Obstacles>,
    fix_frames: FixFrames,
    pending_plan: PodOwned<Plan>,
    has_pending_plan: bool,
    obstacle_buf: [ObstaclePoint; MAX_OBSTACLES],
    last_input: Option<NmpcInputCopy>,
    counters: ControlCounters,
    smoothness: Smoothness,
    seq: u64,
    next_diagnostics_ns: u64,
    command: PodOwned<MotorCommand>,
    state: PodOwned<State>,
    status: PodOwned<ControlStatus>,
    diagnostics: Option<PodOwned<Diagnostics>>,
    solve: Option<NmpcSolution>,
    active_obstacles: usize,
}

impl ControlNode {
    /// Writes the node's state into `buf` and returns how many bytes it took. No allocation.
    pub fn save_state(&self, buf: &mut [u8]) -> Result<usize, SnapshotError> {
        // Exhaustive, so that a new field must be sorted into "saved" or "from the configuration".
        let ControlNode {
            kinematics: _,
            slam_source: _,
            obstacle_discard_dist: _,
            max_obstacle_inflation: _,
            blend: _,
            feature_heading_pick: _,
            safety: _,
            robot,
            camera,
            wheel_odometry,
            camera_encoder,
            differential_imu,
            follower,
            nmpc,
            watchdog,
            last_stamp,
            headings,
            obstacles,
            fix_frames,
            pending_plan,
            has_pending_plan,
            obstacle_buf,
            last_input,
            counters,
            smoothness,
            seq,
            next_diagnostics_ns,
            outputs,
        } = self;
        let ControlOutputs {
            command,
            state,
            status,
            diagnostics,
            solve,
            active_obstacles,
        } = outputs;
        let saved = Saved {
            robot,
            camera,
            wheel_odometry,
            camera_encoder,
            differential_imu,
            follower,
            nmpc: nmpc.warm_state(),
            watchdog,
            last_stamp,
            headings: PodRef(headings),
            obstacles: PodRef(obstacles),
            fix_frames,
            pending_plan: PodRef(pending_plan),
            has_pending_plan: *has_pending_plan,
            obstacle_buf,
            last_input,
            counters,
            smoothness,
            seq: *seq,
            next_diagnostics_ns: *next_diagnostics_ns,
            command: PodRef(command),
            state: PodRef(state),
            status: PodRef(status),
            diagnostics: diagnostics.as_ref().map(PodRef),
            solve,
            active_obstacles: *active_obstacles,
        };
        let capacity = buf.len();
        postcard::to_slice(&saved, buf)
            .map(|used| used.len())
            .map_err(|_| SnapshotError::TooLarge { capacity })
    }

    /// Replaces the node's state by one [`save_state`](Self::save_state) wrote, from a node built
    /// with the same configuration. On error the node is unchanged.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), SnapshotError> {
        let l: Loaded =
            postcard::from_bytes(bytes).map_err(|e| SnapshotError::Decode(e.to_string()))?;
        if !self.nmpc.restore_warm_state(l.nmpc) {
            return Err(SnapshotError::Horizon);
        }
        self.robot = l.robot;
        self.camera = l.camera;
        self.wheel_odometry = l.wheel_odometry;
        self.camera_encoder = l.camera_encoder;
        self.differential_imu = l.differential_imu;
        self.follower = l.follower;
        self.watchdog = l.watchdog;
        self.last_stamp = l.last_stamp;
        self.headings = l.headings.0;
        self.obstacles = l.obstacles.0;
        self.fix_frames = l.fix_frames;
        self.pending_plan = l.pending_plan.0;
        self.has_pending_plan = l.has_pending_plan;
        self.obstacle_buf = l.obstacle_buf;
        self.last_input = l.last_input;
        self.counters = l.counters;
        self.smoothness = l.smoothness;
        self.seq = l.seq;
        self.next_diagnostics_ns = l.next_diagnostics_ns;
        self.outputs = ControlOutputs {
            command: l.command.0,
            state: l.state.0,
            status: l.status.0,
            diagnostics: l.diagnostics.map(|d| d.0),
            solve: l.solve,
            active_obstacles: l.active_obstacles,
        };
        Ok(())
    }
}
