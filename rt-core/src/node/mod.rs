//! The control node (DESIGN §4): a pure, deterministic `step(now, inputs) -> outputs` that fuses the
//! sensors into the robot and camera EKFs, follows the plan, solves the NMPC and maps its controls
//! to the four motors through the kinematics. No clock reads, no I/O, no threads, no allocation of
//! its own after construction; every executive (lockstep, multi-process, real time, replay) drives
//! this same code.

pub mod fix_frames;
pub mod inputs;
pub mod pod_serde;
pub mod snapshot;
pub mod watchdog;

use nalgebra::Vector3;
use thiserror::Error;

use model::config::Config;
use model::config::nmpc::FeatureHeadingPick;
use model::kinematics::OmniKinematics;
use publishers::Message;
use publishers::msg::control::{ControlState, ControlStatus, MotorCommand};
use publishers::msg::diagnostics::{Diagnostics, NodeId};
use publishers::msg::plan::{Headings, MAX_OBSTACLES, Obstacles, Plan};
use publishers::msg::state::{SlamSource, State};

use crate::estimation::camera_ekf::{CameraEkf, CameraEstimate};
use crate::estimation::camera_encoder::CameraEncoderRate;
use crate::estimation::imu_pairing::DifferentialImu;
use crate::estimation::merged;
use crate::estimation::robot_ekf::{RobotEkf, RobotEstimate};
use crate::estimation::wheel_odometry::WheelOdometry;
use crate::follower::{FollowerPose, FollowerResume, FollowerSettings, HeadingBlend, PlanFollower};
use crate::nmpc::settings::NmpcSettings;
use crate::nmpc::{Nmpc, NmpcInput, NmpcSolution, ObstaclePoint, SolveBudget, SolveStatus};
use crate::obstacle_select;
use crate::safety::{self, Intervention, SafetySettings, Smoothness};

pub use inputs::{ControlInputs, Measurement, StampMerge, Stream};
use watchdog::{Watchdog, Watched};

/// Why the control node could not be built.
#[derive(Debug, Error)]
pub enum ControlNodeError {
    #[error("NMPC: {0}")]
    Nmpc(#[from] crate::nmpc::NmpcError),
}

/// Period of the diagnostics message, ns (DESIGN §3: 1 Hz).
const DIAGNOSTICS_PERIOD_NS: u64 = 1_000_000_000;

/// An encoder step faster than this many times the motors' limit (the wheel command limit, the
/// camera joint PID's output clamp) is an outlier: no motor reaches twice its command limit.
const OUTLIER_RATE_FACTOR: f64 = 2.0;

/// Cumulative counters of the node since it started.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ControlCounters {
    /// Measurements and latched messages handed in.
    pub received: u64,
    /// Rejected on arrival: invalid, stamp going backwards within its stream, or stamped in the
    /// future of the tick.
    pub rejected: u64,
    /// Ticks whose NMPC solve fell back to the previous plan.
    pub solver_failures: u64,
    /// Ticks on which a motor-critical input was stale (command zeroed).
    pub stale_ticks: u64,
    /// Ticks on which the safety layer scaled the translation down, not to zero.
    pub safety_scaled: u64,
    /// Ticks on which the safety layer stopped the translation.
    pub safety_stopped: u64,
}

/// What one tick produces.
#[derive(Debug, Clone, Copy)]
pub struct ControlOutputs {
    /// `cmd/motors`.
    pub command: MotorCommand,
    /// `state`.
    pub state: State,
    /// `control/status`.
    pub status: ControlStatus,
    /// `diagnostics`, once a second.
    pub diagnostics: Option<Diagnostics>,
    /// This tick's NMPC result, if it ran.
    pub solve: Option<NmpcSolution>,
    /// Obstacle points the NMPC was given this tick.
    pub active_obstacles: usize,
}

/// An owned copy of an [`NmpcInput`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NmpcInputCopy {
    pub state: [f64; 4],
    pub goal: [f64; 2],
    pub heading_ref: f64,
    pub obstacles: [ObstaclePoint; MAX_OBSTACLES],
    pub obstacle_count: usize,
    pub min_dist: f64,
    pub q_obs: f64,
}

impl NmpcInputCopy {
    /// The input it copies.
    pub fn as_input(&self) -> NmpcInput<'_> {
        NmpcInput {
            state: self.state,
            goal: self.goal,
            heading_ref: self.heading_ref,
            obstacles: &self.obstacles[..self.obstacle_count],
            min_dist: self.min_dist,
            q_obs: self.q_obs,
        }
    }
}

/// The control node.
pub struct ControlNode {
    kinematics: OmniKinematics,
    slam_source: SlamSource,
    obstacle_discard_dist: f64,
    max_obstacle_inflation: f64,
    robot: RobotEkf,
    camera: CameraEkf,
    wheel_odometry: WheelOdometry,
    camera_encoder: CameraEncoderRate,
    differential_imu: DifferentialImu,
    follower: PlanFollower,
    blend: HeadingBlend,
    feature_heading_pick: FeatureHeadingPick,
    nmpc: Nmpc,
    watchdog: Watchdog,
    last_stamp: [Option<u64>; inputs::STREAMS],
    headings: Headings,
    obstacles: Obstacles,
    fix_frames: fix_frames::FixFrames,
    pending_plan: Plan,
    has_pending_plan: bool,
    obstacle_buf: [ObstaclePoint; MAX_OBSTACLES],
    last_input: Option<NmpcInputCopy>,
    counters: ControlCounters,
    safety: SafetySettings,
    smoothness: Smoothness,
    seq: u64,
    next_diagnostics_ns: u64,
    outputs: ControlOutputs,
}

impl ControlNode {
    /// A node for `config` whose odometry frame starts at `initial_pose` (x, y, θ) with the camera
    /// at `initial_camera_angle` relative to the base.
    pub fn new(
        config: &Config,
        initial_pose: [f64; 3],
        initial_camera_angle: f64,
    ) -> Result<Self, ControlNodeError> {
        let kinematics = OmniKinematics::from_config(&config.robot);
        let est = &config.estimation;
        let sensors = &config.sensors;
        let nmpc = Nmpc::new(NmpcSettings::from_config(&config.nmpc)?)?;
        let tolerance_ns = (est.camera_ekf.imu_pairing_tolerance * 1e9).round() as u64;
        Ok(Self {
            kinematics,
            slam_source: if est.merged {
                SlamSource::Merged
            } else {
                SlamSource::RobotWithExactCamera
            },
            obstacle_discard_dist: config.nmpc.obstacle_discard_dist,
            max_obstacle_inflation: config.nmpc.max_obstacle_inflation,
            robot: RobotEkf::new(&est.robot_ekf, initial_pose),
            camera: CameraEkf::new(&est.camera_ekf, initial_camera_angle),
            wheel_odometry: WheelOdometry::new(
                kinematics,
                sensors.wheel_encoders.ticks_per_rev,
                sensors.wheel_encoders.rate_noise * sensors.wheel_encoders.rate_noise,
                OUTLIER_RATE_FACTOR * config.robot.wheel_rate_limit,
            ),
            camera_encoder: CameraEncoderRate::new(
                sensors.camera_encoder.ticks_per_rev,
                OUTLIER_RATE_FACTOR * config.robot.camera_joint.pid.output_limit,
            ),
            differential_imu: DifferentialImu::new(tolerance_ns),
            follower: PlanFollower::new(FollowerSettings::from_config(&config.nmpc)),
            blend: HeadingBlend::new(
                config.nmpc.heading_blend_near,
                config.nmpc.heading_blend_far,
            ),
            feature_heading_pick: config.nmpc.feature_heading_pick,
            nmpc,
            watchdog: Watchdog::new(&config.rt.stale),
            last_stamp: [None; inputs::STREAMS],
            headings: bytemuck::Zeroable::zeroed(),
            obstacles: bytemuck::Zeroable::zeroed(),
            fix_frames: fix_frames::FixFrames::default(),
            pending_plan: bytemuck::Zeroable::zeroed(),
            has_pending_plan: false,
            obstacle_buf: [ObstaclePoint {
                position: [0.0; 2],
                velocity: [0.0; 2],
            }; MAX_OBSTACLES],
            last_input: None,
            counters: ControlCounters::default(),
            safety: SafetySettings::from_config(config),
            smoothness: Smoothness::from_config(config),
            seq: 0,
            next_diagnostics_ns: 0,
            outputs: ControlOutputs {
                command: bytemuck::Zeroable::zeroed(),
                state: bytemuck::Zeroable::zeroed(),
                status: bytemuck::Zeroable::zeroed(),
                diagnostics: None,
                solve: None,
                active_obstacles: 0,
            },
        })
    }

    /// One tick: [`estimate`](Self::estimate) then [`control`](Self::control).
    pub fn step(
        &mut self,
        now_ns: u64,
        inputs: &ControlInputs<'_>,
        budget: &SolveBudget,
    ) -> &ControlOutputs {
        self.estimate(now_ns, inputs);
        self.control(now_ns, budget)
    }

    /// The estimation half of a tick: admits the inputs and fuses every measurement in stamp
    /// order. Split from [`control`](Self::control) so executives can time the two.
    pub fn estimate(&mut self, now_ns: u64, inputs: &ControlInputs<'_>) {
        for m in StampMerge::new(*inputs) {
            self.counters.received += 1;
            if !self.admit(now_ns, &m) {
                self.counters.rejected += 1;
                continue;
            }
            self.fuse(&m);
        }
        // A new plan is taken in `control`, against the pose estimated there.
        if let Some(h) = inputs.headings {
            self.counters.received += 1;
            if h.validate().is_ok() && h.header.stamp_ns <= now_ns {
                self.headings = *h;
            } else {
                self.counters.rejected += 1;
            }
        }
        if let Some(o) = inputs.obstacles {
            self.counters.received += 1;
            let mut carried = *o;
            if o.validate().is_ok()
                && o.header.stamp_ns <= now_ns
                && self.fix_frames.carry(&mut carried)
            {
                self.obstacles = carried;
                self.watchdog.saw(Watched::Obstacles, o.header.stamp_ns);
            } else {
                self.counters.rejected += 1;
            }
        }
        self.has_pending_plan = false;
        if let Some(p) = inputs.plan {
            self.counters.received += 1;
            if p.validate().is_ok() && p.header.stamp_ns <= now_ns {
                self.pending_plan = *p;
                self.has_pending_plan = true;
            } else {
                self.counters.rejected += 1;
            }
        }
    }

    /// Valid, not from the future, and not older than the last accepted message of its stream.
    fn admit(&mut self, now_ns: u64, m: &Measurement<'_>) -> bool {
        let valid = match m {
            Measurement::WheelEncoders(x) => x.validate().is_ok(),
            Measurement::CameraEncoder(x) => x.validate().is_ok(),
            Measurement::ImuBase(x) | Measurement::ImuCamera(x) => x.validate().is_ok(),
            Measurement::IcpOdometry(x) => x.validate().is_ok(),
            Measurement::LocFix(x) => x.validate().is_ok(),
        };
        let stamp = m.stamp_ns();
        let slot = &mut self.last_stamp[m.stream() as usize];
        if !valid || stamp > now_ns || slot.is_some_and(|t| stamp < t) {
            return false;
        }
        *slot = Some(stamp);
        true
    }

    fn fuse(&mut self, m: &Measurement<'_>) {
        match *m {
            Measurement::WheelEncoders(x) => {
                self.watchdog.saw(Watched::WheelEncoders, x.header.stamp_ns);
                if let Some((t, twist)) = self.wheel_odometry.update(x) {
                    self.robot.fuse_wheel_odometry(t, twist);
                }
            }
            Measurement::CameraEncoder(x) => {
                self.watchdog.saw(Watched::CameraEncoder, x.header.stamp_ns);
                if let Some(sample) = self.camera_encoder.update(x) {
                    self.camera.fuse_encoder(&sample);
                }
            }
            Measurement::ImuBase(x) => {
                let t = x.header.stamp_ns;
                self.watchdog.saw(Watched::ImuBase, t);
                self.robot
                    .fuse_imu_base(t, x.gyro[2], [x.accel[0], x.accel[1]]);
                self.differential_imu.push_base(x);
                self.fuse_imu_pairs();
            }
            Measurement::ImuCamera(x) => {
                let t = x.header.stamp_ns;
                self.watchdog.saw(Watched::ImuCamera, t);
                // The camera IMU turns with the joint: rotate its acceleration by γ into the base
                // frame (the joint axis is vertical, so z needs nothing).
                let (s, c) = self.camera.estimate_at(t).angle.sin_cos();
                let (ax, ay) = (x.accel[0], x.accel[1]);
                self.robot
                    .fuse_imu_camera(t, [c * ax - s * ay, s * ax + c * ay]);
                self.differential_imu.push_camera(x);
                self.fuse_imu_pairs();
            }
            Measurement::IcpOdometry(x) => {
                self.robot
                    .fuse_icp_odometry(x.header.stamp_ns, x.twist, &x.twist_cov);
            }
            Measurement::LocFix(x) => {
                // The jump at one instant: the filter's time, or the fix's if that is later.
                let at = x.header.stamp_ns.max(self.robot.estimate_at(0).stamp_ns);
                let before = self.robot.estimate_at(at).pose;
                self.robot
                    .fuse_loc_fix(x.header.stamp_ns, x.position, &x.position_cov);
                let after = self.robot.estimate_at(at).pose;
                // Every fused fix names a new frame, even one the EKF gated out (a zero jump), so
                // that a sender counting the fixes it sent names the same frames.
                self.fix_frames.record(before, after);
                // The points held are in the frame before; carry cannot fail one jump behind.
                let carried = self.fix_frames.carry(&mut self.obstacles);
                debug_assert!(carried);
            }
        }
    }

    fn fuse_imu_pairs(&mut self) {
        while let Some((t, rate)) = self.differential_imu.pop_pair() {
            self.camera.fuse_differential_rate(t, rate);
        }
    }

    /// The control half of a tick: takes a new plan, checks the watchdogs, solves the NMPC towards
    /// the current waypoint and maps its first control to the motors.
    pub fn control(&mut self, now_ns: u64, budget: &SolveBudget) -> &ControlOutputs {
        let robot = self.robot.estimate_at(now_ns);
        let camera = self.camera.estimate_at(now_ns);
        let theta = robot.pose[2];
        let pose = FollowerPose {
            x: robot.pose[0],
            y: robot.pose[1],
            theta,
            camera_yaw: theta + camera.angle,
        };
        if self.has_pending_plan {
            self.follower.take_plan(now_ns, &self.pending_plan, pose);
            self.has_pending_plan = false;
        }
        let plan_active = self.follower.plan_id() != 0;
        let blocked = self.watchdog.motors_blocked(now_ns, plan_active);
        let mut u = [0.0; 4];
        let mut solve = None;
        self.outputs.active_obstacles = 0;
        if blocked {
            self.counters.stale_ticks += 1;
        } else if let Some(target) = self.follower.target(pose) {
            let sol = self.solve(
                &robot,
                pose,
                target.goal,
                target.heading,
                target.heading_distance,
                budget,
            );
            if matches!(sol.status, SolveStatus::Fallback(_)) {
                self.counters.solver_failures += 1;
            }
            u = sol.u0;
            solve = Some(sol);
        }
        if solve.is_none() {
            // Whatever the NMPC planned before a pause is no warm start after it.
            self.nmpc.reset();
        }
        let solved = solve.map(|s| !matches!(s.status, SolveStatus::Fallback(_)));
        let events = self.follower.after_solve(now_ns, pose, solved);
        if events.reset_nmpc {
            self.nmpc.reset();
        }
        if blocked || self.follower.holds_still() {
            u = [0.0; 4];
        }
        self.write_outputs(now_ns, &robot, &camera, pose, u, solve, blocked);
        &self.outputs
    }

    fn solve(
        &mut self,
        robot: &RobotEstimate,
        pose: FollowerPose,
        goal: [f64; 2],
        phi_t: f64,
        heading_distance: f64,
        budget: &SolveBudget,
    ) -> NmpcSolution {
        let phi_opt = HeadingBlend::best_feature_heading(
            self.headings.headings(),
            pose.camera_yaw,
            self.feature_heading_pick,
        )
        .unwrap_or(phi_t);
        let heading_ref = self
            .blend
            .reference(phi_t, phi_opt, heading_distance, pose.camera_yaw);
        let c = &robot.pose_cov;
        let inflation = obstacle_select::covariance_radius(&[c[0], c[1], c[3], c[4]])
            .min(self.max_obstacle_inflation);
        let n = obstacle_select::select(
            &self.obstacles,
            [pose.x, pose.y],
            inflation,
            self.obstacle_discard_dist,
            &mut self.obstacle_buf,
        );
        self.outputs.active_obstacles = n;
        let (min_dist, q_obs) = self.follower.obstacle_params();
        let input = NmpcInput {
            state: [pose.x, pose.y, pose.theta, pose.camera_yaw],
            goal,
            heading_ref,
            obstacles: &self.obstacle_buf[..n],
            min_dist,
            q_obs,
        };
        self.last_input = Some(NmpcInputCopy {
            state: input.state,
            goal: input.goal,
            heading_ref: input.heading_ref,
            obstacles: self.obstacle_buf,
            obstacle_count: n,
            min_dist,
            q_obs,
        });
        self.nmpc.solve(&input, budget)
    }

    /// What the NMPC was last asked to solve (for diagnosis and replay tooling).
    pub fn last_nmpc_input(&self) -> Option<&NmpcInputCopy> {
        self.last_input.as_ref()
    }

    /// The obstacle points held, in the current estimate's frame (carried through the fixes
    /// since they came), before the NMPC's inflation and selection.
    pub fn held_obstacles(&self) -> &Obstacles {
        &self.obstacles
    }

    #[allow(clippy::too_many_arguments)]
    fn write_outputs(
        &mut self,
        now_ns: u64,
        robot: &RobotEstimate,
        camera: &CameraEstimate,
        pose: FollowerPose,
        mut u: [f64; 4],
        solve: Option<NmpcSolution>,
        blocked: bool,
    ) {
        self.seq += 1;
        let header = publishers::Header {
            stamp_ns: now_ns,
            seq: self.seq,
        };
        // The safety layer between the NMPC and the motors (DESIGN §4), against the planner's
        // latest obstacle points as they came (not the NMPC's inflated, distance-filtered copy).
        let pose_xyt = [pose.x, pose.y, pose.theta];
        match safety::limit(&self.safety, pose_xyt, &mut u, self.obstacles.obstacles()) {
            Intervention::None => {}
            Intervention::Scaled => self.counters.safety_scaled += 1,
            Intervention::Stopped => self.counters.safety_stopped += 1,
        }
        self.smoothness.push(u);
        let rates = self
            .kinematics
            .motor_rates(&Vector3::new(u[0], u[1], u[2]), u[3]);
        let command = &mut self.outputs.command;
        command.header = header;
        command.wheel_rates = rates.wheels;
        command.joint_rate = rates.joint;

        let mut state = merged::state_message(robot, camera, self.slam_source);
        state.header = header;
        state.fixes = self.fix_frames.count();
        self.outputs.state = state;

        let follower_state = self.follower.state();
        let reported = if blocked && follower_state != ControlState::Waiting {
            ControlState::Invalid
        } else {
            follower_state
        };
        let status = &mut self.outputs.status;
        status.header = header;
        status.plan_id = self.follower.plan_id();
        status.waypoint_index = self.follower.waypoint_index();
        status.state = reported as u32;
        status.solver_iterations = solve.map_or(0, |s| s.sqp_iterations);
        status.consecutive_failures = self.follower.consecutive_failures();
        status.kkt = solve.map_or(0.0, |s| s.kkt);
        status.distance_to_waypoint = self.follower.distance_to_waypoint(pose).min(1.0e5);
        self.outputs.solve = solve;

        self.outputs.diagnostics = None;
        if now_ns >= self.next_diagnostics_ns {
            self.next_diagnostics_ns = now_ns + DIAGNOSTICS_PERIOD_NS;
            let robot_c = self.robot.counters();
            let camera_c = self.camera.counters();
            let mut d: Diagnostics = bytemuck::Zeroable::zeroed();
            d.header = header;
            d.node = NodeId::Control as u32;
            d.received = self.counters.received;
            d.rejected = self.counters.rejected
                + self.wheel_odometry.outliers()
                + self.camera_encoder.outliers()
                + robot_c.invalid
                + camera_c.invalid
                + robot_c.too_old
                + camera_c.too_old;
            d.gated = robot_c.gated + camera_c.gated;
            d.solver_failures = self.counters.solver_failures;
            d.stale_inputs = self.counters.stale_ticks;
            let t = self.totals();
            d.safety_scaled = t.safety_scaled;
            d.safety_stopped = t.safety_stopped;
            d.command_ticks = t.command_ticks;
            d.command_reversals = t.command_reversals;
            d.command_variation = t.command_variation;
            self.outputs.diagnostics = Some(d);
        }
    }

    /// The node's own counters.
    pub fn counters(&self) -> ControlCounters {
        self.counters
    }

    /// The safety layer's interventions and the smoothness counters so far.
    pub fn totals(&self) -> safety::Totals {
        safety::Totals {
            safety_scaled: self.counters.safety_scaled,
            safety_stopped: self.counters.safety_stopped,
            command_ticks: self.smoothness.ticks,
            command_reversals: self.smoothness.reversal_ticks,
            command_variation: self.smoothness.variation,
            encoder_outliers: self.wheel_odometry.outliers() + self.camera_encoder.outliers(),
        }
    }

    /// The smoothness counters of the commands sent so far.
    pub fn smoothness(&self) -> &Smoothness {
        &self.smoothness
    }

    /// Takes the plan `r` names up where a restarted process's earlier incarnation left it
    /// ([`PlanFollower::resume`]).
    pub fn resume_plan(&mut self, r: FollowerResume) {
        self.follower.resume(r);
    }

    /// The robot EKF (read-only), for tests and diagnostics.
    pub fn robot_ekf(&self) -> &RobotEkf {
        &self.robot
    }

    /// The camera EKF (read-only).
    pub fn camera_ekf(&self) -> &CameraEkf {
        &self.camera
    }

    /// IMU samples that found no partner in the differential IMU.
    pub fn unpaired_imu_samples(&self) -> u64 {
        self.differential_imu.unpaired()
    }

    /// The NMPC (read-only): its predicted trajectory.
    pub fn nmpc(&self) -> &Nmpc {
        &self.nmpc
    }
}
