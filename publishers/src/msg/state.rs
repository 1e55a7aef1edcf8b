//! The control node's state estimate (`state`): robot, camera and the merged x_sum.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::msg::ground_truth::MAX_COORD;
use crate::validate::{ANGLE_BOUND, Invalid, covariance, in_range, pose};

/// Which estimate the planner's SLAM must use as odometry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum SlamSource {
    /// The merged x_sum = [x, y, θ+γ] with summed yaw variance (paper §III-D).
    Merged = 0,
    /// The robot estimate with γ taken as exact (the `_NC` scenarios).
    RobotWithExactCamera = 1,
}

impl SlamSource {
    /// The wire value.
    pub fn from_wire(v: u32) -> Option<Self> {
        match v {
            0 => Some(SlamSource::Merged),
            1 => Some(SlamSource::RobotWithExactCamera),
            _ => None,
        }
    }
}

/// The estimate at one control tick.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.State")]
pub struct State {
    pub header: Header,
    /// Robot pose x, y (m), θ (rad, wrapped), in the odometry frame.
    pub robot_pose: [f64; 3],
    /// Covariance of `robot_pose`, row-major 3×3.
    pub robot_pose_cov: [f64; 9],
    /// Robot body twist vx, vy (m/s), ω (rad/s).
    pub robot_twist: [f64; 3],
    /// Covariance of `robot_twist`, row-major 3×3.
    pub robot_twist_cov: [f64; 9],
    /// Camera angle relative to the base γ, rad, wrapped.
    pub camera_angle: f64,
    /// Variance of γ, rad².
    pub camera_angle_var: f64,
    /// Camera joint rate γ̇, rad/s.
    pub camera_rate: f64,
    /// Variance of γ̇, (rad/s)².
    pub camera_rate_var: f64,
    /// Merged pose x, y (m), θ+γ (rad, wrapped): the camera's pose in the odometry frame.
    pub merged_pose: [f64; 3],
    /// Covariance of `merged_pose`: the robot's, with yaw variance = robot + camera yaw variance.
    pub merged_pose_cov: [f64; 9],
    /// Merged twist vx, vy (m/s), ω + γ̇ (rad/s).
    pub merged_twist: [f64; 3],
    /// Covariance of `merged_twist`, yaw-rate variance summed likewise.
    pub merged_twist_cov: [f64; 9],
    /// [`SlamSource`] wire value.
    pub slam_source: u32,
    /// Position fixes (`loc/fix`) the control node has fused so far, wrapping: each moves the
    /// frame the estimate is in by a jump (zero for one its EKF gated out). [`Obstacles::fixes`](super::plan::Obstacles) names the
    /// frame its points are in this way, so that the control node can move them with the jumps
    /// since.
    pub fixes: u32,
}

impl State {
    fn check(&self) -> Result<(), Invalid> {
        if SlamSource::from_wire(self.slam_source).is_none() {
            return Err(Invalid::UnknownVariant {
                field: "slam_source",
                value: u64::from(self.slam_source),
            });
        }
        pose("robot_pose", &self.robot_pose, MAX_COORD)?;
        pose("merged_pose", &self.merged_pose, MAX_COORD)?;
        in_range("robot_twist", &self.robot_twist, -100.0, 100.0)?;
        in_range("merged_twist", &self.merged_twist, -200.0, 200.0)?;
        in_range(
            "camera_angle",
            &[self.camera_angle],
            -ANGLE_BOUND,
            ANGLE_BOUND,
        )?;
        in_range("camera_rate", &[self.camera_rate], -100.0, 100.0)?;
        in_range("camera_angle_var", &[self.camera_angle_var], 0.0, f64::MAX)?;
        in_range("camera_rate_var", &[self.camera_rate_var], 0.0, f64::MAX)?;
        covariance("robot_pose_cov", &self.robot_pose_cov, 3)?;
        covariance("robot_twist_cov", &self.robot_twist_cov, 3)?;
        covariance("merged_pose_cov", &self.merged_pose_cov, 3)?;
        covariance("merged_twist_cov", &self.merged_twist_cov, 3)
    }
}
impl_message!(State, "swivel.State");
